"""``ctether sweep``: grids and Monte Carlo over scenario fields, resumable.

Thin layer over :func:`coulomb_tether.sweep.sweep`; the progress bar is drawn here.
"""

import sys
import time
from pathlib import Path


def register(subparsers):
    """Add the ``sweep`` subcommand to ``subparsers``."""
    p = subparsers.add_parser(
        "sweep", help="grids and Monte Carlo over scenario fields (resumable)",
        description="Run every point of a sweep spec (grid axes over scenario fields by "
        "dotted key, random draws with a seed) and stream the per-point metrics into "
        "DIR/sweep.zarr (settling time s, max |dL| m, max |q1| C, saturated time s, final "
        "out-of-plane amplitude rad, Hurwitz verdict, status). Run the same command "
        "again after an interruption: finished batches are kept. The spec format is in "
        "docs/sweeps.md.")
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep spec")
    p.add_argument("--out", metavar="DIR",
                   help="output folder (default: a folder named after the spec, in the "
                   "current folder)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask distributed scheduler (e.g. tcp://host:8786) "
                   "instead of local processes")
    p.add_argument("--workers", metavar="N", type=int,
                   help="local worker processes (default: the usable cores)")
    p.set_defaults(func=cmd_sweep)


class _Bar:
    """done/total, rate and ETA on stderr: redrawn in place on a terminal, else a line
    at most every few seconds."""

    def __init__(self, stream=None):
        stream = sys.stderr if stream is None else stream   # as it is now (tests swap it)
        self.stream, self.tty = stream, stream.isatty()
        self.start = self.first = None
        self.last_line = 0.0

    def __call__(self, done, total):
        now = time.monotonic()
        if self.start is None:
            self.start, self.first = now, done      # points from earlier runs: no rate
            return
        rate = (done - self.first) / max(now - self.start, 1e-9)
        eta = (total - done) / rate if rate > 0 else float("inf")
        width = 30
        fill = int(width * done / total) if total else width
        text = (f"[{'#' * fill}{'.' * (width - fill)}] {done}/{total} points  "
                f"{rate:.0f} points/s  ETA {_duration(eta)}")
        if self.tty:
            self.stream.write("\r" + text + ("\n" if done == total else ""))
            self.stream.flush()
        elif done == total or now - self.last_line >= 5.0:
            self.last_line = now
            print(text, file=self.stream, flush=True)


def _duration(s):
    if s == float("inf"):
        return "--"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else \
        f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


def cmd_sweep(args):
    import numpy as np

    from ..errors import ScenarioError
    from ..sweep import sweep
    from ..sweep.store import STORE

    if args.scheduler is not None and args.workers is not None:
        raise ScenarioError("--workers", "not used with --scheduler (the cluster has its "
                            "own workers)", args.workers)
    if args.workers is not None and args.workers < 1:
        raise ScenarioError("--workers", "must be at least 1", args.workers)
    out = Path(args.out) if args.out is not None else Path(Path(args.spec).stem)
    client = None
    if args.scheduler is not None:
        try:
            from distributed import Client

            client = Client(args.scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise ScenarioError("--scheduler", f"cannot connect ({' '.join(str(exc).split())})",
                                args.scheduler) from None
    try:
        ds = sweep(args.spec, out=out, workers=args.workers, client=client,
                   progress=_Bar())
    finally:
        if client is not None:
            client.close()
    status = ds["status"].values
    failed = int(np.count_nonzero(status != 0))
    dims = " x ".join(f"{d} {n}" for d, n in ds["status"].sizes.items())
    print(f"sweep: {status.size} points ({dims}), {failed} failed "
          f"(see 'status'/'message'); wrote {out / STORE}")
    return 0

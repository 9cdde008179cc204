"""Cold start of ``ctether``: the first run (compiling), a second run (cached), the report.

Every command runs in a fresh subprocess (``python -m coulomb_tether.cli``), as a user
types it. Without ``--small`` the numba cache is a new, empty temporary folder
(``NUMBA_CACHE_DIR``), so the timings are those after a fresh install:

(a) the first ``ctether simulate radial-regulation --out first.nc``, which compiles
    the kernels it needs (each compilation is listed with its time);
(b) a second one (cached; the best and the median of a few), with the import time of
    each top-level package (``python -X importtime``) and the heavy modules it loaded;
(c) with ``--full``, the README's first command, ``ctether reproduce --out DIR``, from
    another empty cache.

Checked against an independent reference: the cached run writes the same dataset as
the compiling one, bit for bit (cached machine code is the code just compiled).
``--small`` (the CI size) uses the user's cache as it is (the first run compiles only
if it is stale) and runs (b) once. Wall times are what a user waits for; the CPU times
beside them are less disturbed by other processes on a shared machine.
"""

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: modules that a command should import only when it uses them
HEAVY = ("matplotlib", "xarray", "sympy", "scipy.integrate", "scipy.optimize", "dask",
         "distributed", "pandas", "netCDF4")
BARS = {"first": 20.0, "second": 1.0, "report": 120.0}       # s, issue 15 item 3

# Runs the CLI in this process, then prints the heavy modules it imported and, when
# numba compiled anything, each compilation (function, CPU seconds, exclusive of the
# compilations it triggered): CPU time, which other processes on a shared machine
# slow down less than the wall clock.
_CHILD = r"""
import json, sys, time
heavy = json.loads(sys.argv[1])
compiles, stack = [], []
if sys.argv[2] == "1":
    from numba.core import event

    class Listener(event.Listener):
        def on_start(self, e):
            stack.append([time.process_time(), 0.0])

        def on_end(self, e):
            t0, inner = stack.pop()
            dt = time.process_time() - t0
            if stack:
                stack[-1][1] += dt
            f = e.data["dispatcher"].py_func
            compiles.append((f"{f.__module__}.{f.__qualname__}", dt - inner))

    event.register("numba:compile", Listener())
from coulomb_tether.cli import main
code = main(sys.argv[3:])
loaded = [m for m in heavy if m in sys.modules]
print("@@" + json.dumps({"code": code, "heavy": loaded, "compiles": compiles}))
sys.exit(code)
"""


def _run(args, cache, compiles=False, importtime=False):
    """Run ``ctether args`` in a subprocess; ``((wall s, CPU s), report dict, stderr)``."""
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    cmd = [sys.executable] + (["-X", "importtime"] if importtime else [])
    cmd += ["-c", _CHILD, json.dumps(HEAVY), "1" if compiles else "0", *args]
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    dt = time.perf_counter() - t0, _children_cpu() - cpu0
    if proc.returncode != 0:
        raise RuntimeError(f"ctether {' '.join(args)} failed ({proc.returncode}): "
                           f"{proc.stderr.strip().splitlines()[-1:]}")
    line = next(s for s in proc.stdout.splitlines() if s.startswith("@@"))
    return dt, json.loads(line[2:]), proc.stderr


def _children_cpu():
    use = resource.getrusage(resource.RUSAGE_CHILDREN)
    return use.ru_utime + use.ru_stime


def import_breakdown(stderr, top=12):
    """``([(package, seconds)], total)``: the self import time of each top-level package,
    largest first, from the ``-X importtime`` lines in ``stderr``."""
    per = {}
    for line in stderr.splitlines():
        if not line.startswith("import time:") or "self [us]" in line:
            continue
        self_us, _, name = line[len("import time:"):].split("|", 2)
        root = name.strip().split(".")[0]
        per[root] = per.get(root, 0.0) + int(self_us) * 1e-6
    ranked = sorted(per.items(), key=lambda kv: -kv[1])
    return ranked[:top], sum(per.values())


def _same_dataset(a, b):
    """``(largest |a - b| over the float variables, bit for bit)`` of two NetCDF files,
    read raw with netCDF4; ``(inf, False)`` when their structure or attributes differ."""
    import netCDF4
    import numpy as np

    worst, same = 0.0, True
    with netCDF4.Dataset(a) as da, netCDF4.Dataset(b) as db:
        da.set_auto_maskandscale(False)
        db.set_auto_maskandscale(False)
        if list(da.variables) != list(db.variables) or da.ncattrs() != db.ncattrs() or any(
                repr(da.getncattr(k)) != repr(db.getncattr(k)) for k in da.ncattrs()):
            return float("inf"), False
        for name in da.variables:
            x, y = da.variables[name][...], db.variables[name][...]
            if x.dtype != y.dtype or x.shape != y.shape:
                return float("inf"), False
            if x.dtype.kind == "f":
                same = same and x.tobytes() == y.tobytes()
                gap = np.abs(x - y)[~(np.isnan(x) & np.isnan(y))]
                worst = max(worst, float(gap.max()) if gap.size else 0.0)
            elif x.tolist() != y.tolist():
                return float("inf"), False
    return worst, same


def _simulate(out):
    return ["simulate", "radial-regulation", "--out", str(out)]


def main(small=False, full=False, repeats=3):
    with tempfile.TemporaryDirectory(prefix="ctether-coldstart-") as tmp:
        tmp = Path(tmp)
        cache = None if small else tmp / "numba-cache"
        where = "the user's numba cache" if small else "an empty numba cache"
        print(f"bench_coldstart: every command in a fresh subprocess, from {where}")
        first = tmp / "first.nc"
        (dt_first, cpu_first), rep, _ = _run(_simulate(first), cache, compiles=True)
        if small:
            print(f"(a) first 'ctether simulate radial-regulation --out': {dt_first:.2f} s "
                  f"(CPU {cpu_first:.2f} s; the user's cache: compiles only if stale)")
        else:
            print(f"(a) first 'ctether simulate radial-regulation --out', compiling: "
                  f"{dt_first:.2f} s, CPU {cpu_first:.2f} s (bar < {BARS['first']:g} s: "
                  f"{'met' if dt_first < BARS['first'] else 'NOT met'})")
        total = sum(t for _, t in rep["compiles"])
        if rep["compiles"]:
            print(f"    {len(rep['compiles'])} compilations, CPU {total:.2f} s; the largest "
                  "(exclusive of the compilations they trigger):")
            for name, t in sorted(rep["compiles"], key=lambda c: -c[1])[:10]:
                print(f"    {t:7.2f} s  {name}")
        times, cpus = [], []
        second = tmp / "second.nc"
        for _ in range(1 if small else repeats):
            (dt, cpu), rep2, _ = _run(_simulate(second), cache, compiles=True)
            times.append(dt)
            cpus.append(cpu)
        best = min(times)
        print(f"(b) second 'ctether simulate radial-regulation --out' (cached): best "
              f"{best:.2f} s, median {statistics.median(times):.2f} s of {len(times)}, CPU "
              f"best {min(cpus):.2f} s (bar < {BARS['second']:g} s: "
              f"{'met' if best < BARS['second'] else 'NOT met'})")
        print(f"    compilations in the cached run: {len(rep2['compiles'])}")
        _, rep3, err = _run(_simulate(second), cache, importtime=True)
        ranked, total_import = import_breakdown(err)
        print(f"    import time (self, per top-level package; -X importtime, "
              f"{total_import:.2f} s in all):")
        for name, t in ranked:
            print(f"    {t:7.3f} s  {name}")
        print(f"    heavy modules imported by the whole command (writing included): "
              f"{', '.join(rep3['heavy']) or 'none'}")
        print(f"    not imported: {', '.join(m for m in HEAVY if m not in rep3['heavy'])}")
        diff, same = _same_dataset(first, second)
        print(f"max |second - first| over the dataset {diff:g} (bit for bit: {same})")
        if full:
            report_cache = tmp / "numba-cache-report"
            (dt, cpu), _, _ = _run(["reproduce", "--out", str(tmp / "report")], report_cache)
            print(f"(c) 'ctether reproduce --out DIR' from an empty cache: {dt:.1f} s, CPU "
                  f"{cpu:.1f} s (bar < {BARS['report']:g} s: "
                  f"{'met' if dt < BARS['report'] else 'NOT met'})")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--small", action="store_true",
                        help="CI size: the user's cache, the cached run only")
    parser.add_argument("--full", action="store_true",
                        help="also time the README's first command from an empty cache")
    parser.add_argument("--repeats", type=int, default=3, help="cached runs timed (b)")
    args = parser.parse_args()
    main(args.small, args.full, args.repeats)

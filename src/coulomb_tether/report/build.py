"""Build the reproduction report: one self-contained ``index.html``.

Figures are embedded as base64 PNG, so the page opens anywhere with no other files.
An entry that fails is shown as failed (with its error) rather than hidden, and makes
:func:`build_report` raise :class:`ReportError` after the page is written.
"""

import base64
import dataclasses
import html
import io as _io
import os
import time
import traceback
from pathlib import Path

from .._version import __version__
from ..io import HTML, OutputError, OutputPlan
from .registry import Context, entries


class ReportError(RuntimeError):
    """One or more report entries failed; the page was still written."""


def _png(fig):
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return base64.b64encode(buf.getvalue()).decode("ascii")


_VERDICT_CLASS = {"agrees": "ok", "disagrees": "bad", "no comparison": "na"}


def _rows_html(rows):
    out = []
    for r in rows:
        out.append(
            f"<tr><td>{html.escape(r.quantity)}</td><td>{html.escape(r.dissertation)}</td>"
            f"<td>{html.escape(r.computed)}</td>"
            f'<td class="{_VERDICT_CLASS[r.verdict]}">{r.verdict}</td>'
            f"<td>{html.escape(r.tolerance)}</td><td>{html.escape(r.note)}</td></tr>")
    return "\n".join(out)


_TABLE_HEAD = ("<table class='numbers'><thead><tr><th>quantity</th><th>dissertation</th>"
               "<th>computed</th><th>agreement</th><th>tolerance</th><th>note</th></tr>"
               "</thead><tbody>")

_CSS = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
table.numbers { border-collapse: collapse; width: 100%; font-size: .9em; }
table.numbers td, table.numbers th { border: 1px solid #ddd; padding: .3em .5em; text-align: left; }
td.ok { background: #e6f5e6; } td.bad { background: #fbe3e3; } td.na { background: #f3f3f3; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: .9em; color: #444; }
.warning { background: #fff4d6; border-left: 4px solid #e0a800; padding: .4em .8em; }
.failed { background: #fbe3e3; border-left: 4px solid #c00; padding: .4em .8em; white-space: pre-wrap; }
.meta { color: #666; font-size: .85em; }
"""


def build_report(out_dir, *, full=False, only=None, progress=False, jobs=1):
    """Build every registered entry and write ``out_dir/index.html`` atomically.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        Output folder (created if missing); checked before any entry is built.
    full : bool
        Dissertation resolution instead of the fast default.
    only : list of str, optional
        Build only entries whose key starts with one of these prefixes.
    progress : bool
        Show a progress bar on stderr.
    jobs : int
        Worker processes building entries side by side (1: in this process). The
        entries are independent and each worker compiles the kernels its entries need
        (the numba cache on disk is shared, so a kernel one worker has written is loaded,
        not compiled, by the other): see :func:`_build_in_workers`. The page is the
        same whatever the number of workers.

    Returns
    -------
    pathlib.Path
        The written ``index.html``.

    Raises
    ------
    coulomb_tether.io.OutputError
        ``out_dir/index.html`` cannot be written (raised before any entry is built).
    ReportError
        If any entry failed (the page, showing the failure, is written first).
    ValueError
        ``jobs`` is not a positive integer, or ``only`` matches no entry.
    """
    if not str(out_dir).strip():
        raise OutputError("out_dir", "empty path: give a folder", str(out_dir))
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs = {jobs!r}: expected a positive integer (worker processes)")
    path = Path(out_dir) / "index.html"
    plan = OutputPlan({"out_dir": (path, HTML)})  # before the (long) build
    ctx = Context(full=full)
    todo = [e for e in entries() if not only or any(e.key.startswith(p) for p in only)]
    if not todo:
        raise ValueError(f"--only {only}: no report entry matches")
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(todo), desc="report", unit="entry")
    built = {}

    def done(e, result):
        built[e.key] = result
        if bar is not None:
            bar.set_postfix_str(e.key)
            bar.update()

    if jobs == 1 or len(todo) == 1:
        for e in todo:
            if bar is not None:
                bar.set_postfix_str(e.key)
            done(e, _build_entry(e, ctx))
    else:
        _build_in_workers(todo, ctx, min(jobs, len(todo)), done)
    if bar is not None:
        bar.close()
    sections = [(e, *built[e.key]) for e in todo]       # report order, however built
    failures = [e.key for e, sec, err, _ in sections if err is not None]
    all_rows = [r for _, sec, err, _ in sections if err is None for r in sec.rows]
    page = _page(sections, all_rows, ctx)
    with plan.transaction() as tx:
        tx.write_text("out_dir", page)
    if failures:
        raise ReportError(f"report entries failed: {', '.join(failures)} (see {path})")
    return path


def default_jobs():
    """Worker processes for ``ctether reproduce``: the CPUs this process may use, at
    most 2 (each worker compiles the kernels its entries need, so more workers than
    kernel families compile the same code twice)."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:                     # (not on Linux)
        cpus = os.cpu_count() or 1
    return max(1, min(2, cpus))


def _build_entry(e, ctx):
    """``(section, error, seconds)`` of entry ``e``; its figures rendered to PNG."""
    t0 = time.perf_counter()
    try:
        sec = _rendered(e.build(ctx))
        err = None
    except Exception:  # an entry's failure is reported, not hidden
        sec, err = None, traceback.format_exc()
    return sec, err, time.perf_counter() - t0


def _rendered(sec):
    """``sec`` with each figure replaced by its PNG (base64): what crosses processes."""
    figures = [dataclasses.replace(f, figure=_png(f.figure)) for f in sec.figures]
    return dataclasses.replace(sec, figures=figures)


def _worker_build(key, full):
    """A worker's task: entry ``key`` looked up in its own registry (``entries()``)."""
    for e in entries():
        if e.key == key:
            return _build_entry(e, Context(full=full))
    raise KeyError(f"report entry {key!r} is not registered in the worker process")


def _build_in_workers(todo, ctx, jobs, done):
    """Build ``todo`` in ``jobs`` fresh worker processes; ``done(e, result)`` as each
    finishes.

    First the workers compile the kernel families of :mod:`coulomb_tether.precompile`'s
    first stage side by side, one family each (handing out the entries at once made
    both workers compile the same kernels, each for itself); then one compiles the later
    stages while the others take the entries in report order, each the next one when it
    is free, and find their kernels in the disk cache.
    A worker process that dies fails its entry (the page says so).
    """
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed

    from ..precompile import STAGES, compile_family

    # spawn: a fresh interpreter, not a fork of this one and its threads
    with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        # (a family that fails to compile is no failure of the report: each entry
        # then compiles what it needs, and reports its own error)
        first, *later = STAGES
        for f in [pool.submit(compile_family, name) for name in first]:
            f.exception()
        # the later stages go first in the queue: one worker compiles them while the
        # others start on the entries (the first entries that need them come late)
        for name in (name for stage in later for name in stage):
            pool.submit(compile_family, name)
        futures = {pool.submit(_worker_build, e.key, ctx.full): e for e in todo}
        for f in as_completed(futures):
            try:
                result = f.result()
            except Exception:  # the worker process itself failed
                result = (None, traceback.format_exc(), 0.0)
            done(futures[f], result)


def _page(sections, rows, ctx):
    n_ok = sum(r.verdict == "agrees" for r in rows)
    n_bad = sum(r.verdict == "disagrees" for r in rows)
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<title>coulomb-tether reproduction report</title>",
        f"<style>{_CSS}</style></head><body>",
        "<h1>Two-craft Coulomb tether formations: reproduction report</h1>",
        f"<p class='meta'>coulomb-tether {__version__}; resolution: "
        f"{'full (dissertation)' if ctx.full else 'default (fast)'}; generated "
        f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}.</p>",
        f"<h2 id='numbers'>Numbers: dissertation vs computed</h2>"
        f"<p>{n_ok} agree, {n_bad} disagree, {len(rows) - n_ok - n_bad} with no comparison.</p>",
        _TABLE_HEAD, _rows_html(rows), "</tbody></table>",
    ]
    for e, sec, err, seconds in sections:
        parts.append(f"<h2 id='{html.escape(e.key)}'>{html.escape(e.title)}</h2>")
        parts.append(f"<p class='meta'>chapter {e.chapter}; built in {seconds:.1f} s</p>")
        if err is not None:
            parts.append(f"<div class='failed'>This entry failed:\n{html.escape(err)}</div>")
            continue
        for w in sec.warnings:
            parts.append(f"<p class='warning'>{html.escape(w)}</p>")
        if sec.text:
            parts.append(sec.text)
        for f in sec.figures:
            parts.append(
                f"<figure><img alt='{html.escape(f.label)}' src='data:image/png;base64,"
                f"{f.figure}'><figcaption><b>{html.escape(f.label)}.</b> "
                f"{html.escape(f.caption)}</figcaption></figure>")
        if sec.rows:
            parts += [_TABLE_HEAD, _rows_html(sec.rows), "</tbody></table>"]
    parts.append("</body></html>")
    return "\n".join(parts)

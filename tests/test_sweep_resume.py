"""Sweeps survive a kill -9 of the process and a killed Dask worker, loss-free.

Each interrupted sweep is finished and compared, every variable bit for bit, with an
uninterrupted one; blocks finished before the kill are not recomputed (their chunk
files are the very files written before it).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import coulomb_tether as ct
from coulomb_tether.sweep import open_sweep
from _sweep_checks import same_dataset

#: 4 x 48 points in 24 blocks of 8; each block a fraction of a second
SPEC = """
scenario = "radial-regulation"
batch = 8
[set]
"simulation.duration" = 259200.0
"simulation.samples" = 201
[grid]
"control.C1" = [11.0, 12.0, 13.0, 14.0]
[draws]
count = 48
seed = 3
"initial.dL" = {uniform = [-1.0, 1.0]}
"initial.theta" = {uniform = [-0.1, 0.1]}
"""


@pytest.fixture(scope="module")
def reference():
    return ct.sweep(SPEC, workers=1)


def _same(a, b):
    same_dataset(a, b, coords=True)


def _done(store):
    folder = Path(store) / "block_done" / "c"
    return sorted(int(p.name) for p in folder.iterdir()) if folder.exists() else []


def _chunk_files(store, blocks):
    """inode of each data chunk file of ``blocks`` (rank order of the plan: C1, draws)."""
    out = {}
    for b in blocks:
        i, d = divmod(b, 6)                       # 6 blocks of 8 draws per C1 value
        path = Path(store) / "max_abs_dL" / "c" / str(i) / str(d)
        out[b] = path.stat().st_ino
    return out


def _session(sid):
    out = subprocess.run(["pgrep", "-s", str(sid)], capture_output=True, text=True).stdout
    return [int(p) for p in out.split()]


def test_kill_minus_9_then_rerun_is_loss_free(reference, tmp_path):
    spec = tmp_path / "mc.toml"
    spec.write_text(SPEC)
    store = tmp_path / "mc" / "sweep.zarr"
    cmd = [sys.executable, "-m", "coulomb_tether.cli", "sweep", str(spec), "--workers", "2"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(_done(store)) < 3 and time.monotonic() < deadline \
                and proc.poll() is None:
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    done = _done(store)
    assert 3 <= len(done) < 24, f"killed after {len(done)} of 24 blocks"
    before = _chunk_files(store, done)
    # the orphaned workers notice the killed parent and leave (once their block ends:
    # a compiled kernel holds the interpreter)
    left = _session(proc.pid)
    deadline = time.monotonic() + 30
    while left and time.monotonic() < deadline:
        time.sleep(0.2)
        left = _session(proc.pid)
    for pid in left:                     # never leave them running, even on failure
        os.kill(pid, signal.SIGKILL)
    assert not left, f"orphaned workers {left} outlived the killed sweep"
    r = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "192 points" in r.stdout
    assert _chunk_files(store, done) == before      # not recomputed, not rewritten
    _same(open_sweep(tmp_path / "mc"), reference)


def test_killed_dask_worker_then_finish(reference, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=50) as cluster, \
            distributed.Client(cluster) as client:
        pids = client.run(os.getpid)
        victim = sorted(pids)[0]
        killed = []

        def progress(done, total):
            # after the first blocks came back, kill a worker outright (SIGKILL)
            if done >= 16 and not killed:
                os.kill(pids[victim], signal.SIGKILL)
                killed.append(victim)

        ds = ct.sweep(SPEC, client=client, out=tmp_path, progress=progress)
    assert killed
    _same(ds, reference)
    _same(open_sweep(tmp_path), reference)


def test_rerun_of_a_finished_sweep_computes_nothing(reference, tmp_path):
    ct.sweep(SPEC, workers=1, out=tmp_path)
    before = _chunk_files(tmp_path / "sweep.zarr", range(24))
    calls = []
    ds = ct.sweep(SPEC, workers=1, out=tmp_path, progress=lambda d, t: calls.append(d))
    assert calls == [192]                 # done at once: every block was recorded
    assert _chunk_files(tmp_path / "sweep.zarr", range(24)) == before
    _same(ds, reference)

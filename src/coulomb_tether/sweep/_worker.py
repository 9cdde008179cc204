"""What a local sweep worker needs, loaded once by the fork server before it forks any.

Local workers (:mod:`.run`) are forked from a fork server where the platform has one
(Linux, macOS): the server imports this module once, and every worker it forks starts
with the package, NumPy and numba imported and numba's compiler target initialised,
instead of paying for them itself (about 0.5 s of CPU each, measured on the 2-core
machine of ``benchmarks/bench_sweep.py``). The server is single-threaded when it forks:
nothing here runs a parallel kernel, which would start numba's thread pool, and
threads do not survive a fork.
"""

from ..dynamics.observe import atan2
from ..ensemble import ensemble_metrics  # noqa: F401  (imported for the workers)
from .run import run_task  # noqa: F401

# numba initialises its target context (its typing and lowering registries) on the
# first compiled call in a process; a small serial cached function does it here
atan2(1.0, 1.0)

"""Per-run performance metrics of the nonlinear model (SI units).

What a sweep records for each point and ``simulate_ensemble(reduce="metrics")`` for each
run. For each run, with ``t_k`` the output samples (``simulation.samples`` of them), up
to the run's end (a failed run's samples after its event are left out):

settling_time : s
    Time of the first sample after the last one at which ``|dL| > settle_dL`` (default
    1 cm): from then on every sample lies within the threshold. 0 when no sample
    exceeds it; ``inf`` when the last sample does, or when the run failed (it did not
    settle). Resolution: the sample spacing.
max_abs_dL : m
    Largest ``|dL|`` over the samples.
max_abs_q1 : C
    Largest ``|q1|`` (craft 1's commanded charge) over the samples.
saturated_time : s
    Time the commanded charge spent clipped to ``control.q_max``: a saturated sample
    stands for the interval up to the next sample (0 without a limit).
final_dL : m
    ``dL`` at the last sample (NaN when the run failed before it).
final_out_of_plane : rad
    Largest ``|angle|`` of the configuration's decoupled (out-of-plane) angle over the
    final orbit ``t >= t_end - 2 pi / Omega`` (the whole run if it is shorter): theta
    for the radial and phi for the along-track tether. The orbit-normal tether has no
    decoupled angle (its decoupled mode is dL): NaN. NaN when the run failed.
status : int
    The engine's code: 0 finished, 1 collision, 2 non-finite state, 3 step size became
    too small, 4 too many steps.
t_stop : s
    When the run ended (the duration for a finished run).

They are computed in the compiled kernel as each run finishes
(:func:`coulomb_tether.dynamics.observe.integrate_observe_many`), from the same
channels a single run reports: no time history is held. dL and q1 are the bits of
``simulate``'s channels at every sample, so every metric but the saturated time (a sum,
taken in another order) is the bits of the same definition applied to ``simulate``'s
output.
"""

import math

import numpy as np

#: metric name -> (dtype, unit, long name), in the order of the datasets
RUN_METRICS = {
    "settling_time": ("f8", "s", "time after which |dL| stays within settle_dL"),
    "max_abs_dL": ("f8", "m", "largest |dL| over the run"),
    "max_abs_q1": ("f8", "C", "largest |q1| over the run"),
    "saturated_time": ("f8", "s", "time the commanded charge was clipped to q_max"),
    "final_dL": ("f8", "m", "dL at the end of the run"),
    "final_out_of_plane": ("f8", "rad", "largest |decoupled angle| over the final orbit"),
    "status": ("i1", "1", "0 finished, 1 collision, 2 non-finite state, 3 step size "
               "became too small, 4 too many steps"),
    "t_stop": ("f8", "s", "time the run ended"),
}

#: the measured metrics: all but the run's outcome (``status``, ``t_stop``)
MEASURES = tuple(name for name in RUN_METRICS if name not in ("status", "t_stop"))

#: the settling threshold on |dL| unless told otherwise, m
SETTLE_DL = 0.01


def out_of_plane_angle(configuration):
    """Name of the decoupled angle of ``configuration``, or None (orbit-normal)."""
    from .configurations import get_configuration

    config = get_configuration(configuration)
    names = [m for m in config.decoupled if m in config.angles]
    return names[0] if names else None


def final_orbit_start(time, omega):
    """Index of the first sample of the final orbit, ``t >= t_end - 2 pi / Omega``.

    Parameters
    ----------
    time : numpy.ndarray (T,), s
    omega : float, rad/s
    """
    return int(np.argmax(time >= time[-1] - 2.0 * math.pi / omega))


def finish(stats, time, status, t_stop):
    """The metrics from the kernel's per-run statistics.

    Parameters
    ----------
    stats : numpy.ndarray (N, 6)
        :data:`coulomb_tether.dynamics.observe.METRIC_STATS` of each run.
    time : numpy.ndarray (T,), s
        The sample times.
    status : numpy.ndarray (N,), int
    t_stop : numpy.ndarray (N,), s

    Returns
    -------
    dict
        ``{name: array (N,)}`` for every name of :data:`RUN_METRICS`.
    """
    last = stats[:, 0].astype(np.int64)
    end = time.size - 1
    settle = np.where(last < 0, 0.0, time[np.minimum(last + 1, end)])
    settle = np.where((last == end) | (status != 0), math.inf, settle)
    return {
        "settling_time": settle,
        "max_abs_dL": stats[:, 1].copy(),
        "max_abs_q1": stats[:, 2].copy(),
        "saturated_time": stats[:, 3].copy(),
        "final_dL": stats[:, 4].copy(),
        "final_out_of_plane": stats[:, 5].copy(),
        "status": status.astype(np.int8),
        "t_stop": np.asarray(t_stop, dtype=float),
    }

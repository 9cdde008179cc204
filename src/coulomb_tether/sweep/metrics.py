"""Per-point metrics of a sweep, from a run's sampled time histories (SI units).

For each run, with ``t_k`` the output samples (``simulation.samples`` of them) of the
nonlinear model, up to the run's end (a failed run's samples after its event are NaN
and are left out):

settling_time : s
    Time of the first sample after the last one at which ``|dL| > settle_dL`` (the
    spec's ``[metrics] settle_dL``, default 1 cm): from then on every sample lies within
    the threshold. 0 when no sample exceeds it; ``inf`` when the last sample does, or
    when the run failed (it did not settle). Resolution: the sample spacing.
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
    decoupled angle (its decoupled mode is dL): NaN. NaN when the run failed before
    the final orbit began.
hurwitz : 0 or 1
    Routh-Hurwitz verdict on the coupled modes of the point's linear model (as
    ``ctether analyze``).
status : int
    The engine's code: 0 finished, 1 collision, 2 non-finite state, 3 step size became
    too small, 4 too many steps (``message`` spells it out).
t_stop : s
    When the run ended (the duration for a finished run).
"""

import math

import numpy as np

#: metric name -> (dtype, unit, long name)
METRICS = {
    "settling_time": ("f8", "s", "time after which |dL| stays within settle_dL"),
    "max_abs_dL": ("f8", "m", "largest |dL| over the run"),
    "max_abs_q1": ("f8", "C", "largest |q1| over the run"),
    "saturated_time": ("f8", "s", "time the commanded charge was clipped to q_max"),
    "final_dL": ("f8", "m", "dL at the end of the run"),
    "final_out_of_plane": ("f8", "rad", "largest |decoupled angle| over the final orbit"),
    "hurwitz": ("i1", "1", "1 when the coupled linear modes are Hurwitz"),
    "status": ("i1", "1", "0 finished, 1 collision, 2 non-finite state, 3 step size "
               "became too small, 4 too many steps"),
    "t_stop": ("f8", "s", "time the run ended"),
}


def out_of_plane_angle(configuration):
    """Name of the decoupled angle of ``configuration``, or None (orbit-normal)."""
    from ..configurations import get_configuration

    config = get_configuration(configuration)
    names = [m for m in config.decoupled if m in config.angles]
    return names[0] if names else None


def hurwitz_verdict(scenario):
    """1 when the coupled closed-loop modes of ``scenario`` are Hurwitz, else 0."""
    from ..configurations import get_configuration
    from ..stability.polynomials import char_poly
    from ..stability.routh import hurwitz

    config = get_configuration(scenario.configuration)
    gains = config.gains(scenario.to_dict()["control"])
    return int(hurwitz(char_poly(config, scenario.reference.L0, gains)))


def from_histories(time, dL, q1, saturated, angle, status, t_stop, omega, settle_dL):
    """The metrics of runs sampled at ``time``.

    Parameters
    ----------
    time : numpy.ndarray (T,), s
    dL : numpy.ndarray (N, T), m
    q1 : numpy.ndarray (N, T), C
    saturated : numpy.ndarray (N, T)
        1 where the commanded charge was clipped.
    angle : numpy.ndarray (N, T) or None, rad
        The decoupled angle (None: the configuration has none).
    status : numpy.ndarray (N,), int
    t_stop : numpy.ndarray (N,), s
    omega : float, rad/s
    settle_dL : float, m

    Returns
    -------
    dict
        ``{name: array (N,)}`` for every name of :data:`METRICS` but ``hurwitz``.
    """
    time = np.asarray(time, dtype=float)
    dL, q1 = np.atleast_2d(dL), np.atleast_2d(q1)
    n = dL.shape[0]
    status = np.asarray(status).reshape(n)
    failed = status != 0
    absdl = np.abs(dL)
    with np.errstate(invalid="ignore"):
        over = absdl > settle_dL                      # NaN compares False
    any_over = over.any(axis=1)
    last = time.size - 1 - np.argmax(over[:, ::-1], axis=1)
    settle = np.where(any_over, time[np.minimum(last + 1, time.size - 1)], 0.0)
    settle = np.where((any_over & (last == time.size - 1)) | failed, math.inf, settle)
    final_orbit = time >= time[-1] - 2.0 * math.pi / omega
    if angle is None:
        oop = np.full(n, np.nan)
    else:
        tail = np.abs(np.atleast_2d(angle)[:, final_orbit])
        # a failed run's tail holds NaN where it had stopped: its amplitude is unknown
        oop = tail.max(axis=1)
    sat = (np.nan_to_num(np.atleast_2d(saturated)[:, :-1]) * np.diff(time)).sum(axis=1)
    return {
        "settling_time": settle,
        "max_abs_dL": _nanmax(absdl),
        "max_abs_q1": _nanmax(np.abs(q1)),
        "saturated_time": sat,
        "final_dL": dL[:, -1].copy(),
        "final_out_of_plane": oop,
        "status": status.astype(np.int8),
        "t_stop": np.asarray(t_stop, dtype=float).reshape(n),
    }


def _nanmax(a):
    # every sample NaN (a run that failed at once): NaN, without numpy's warning
    finite = ~np.isnan(a)
    return np.where(finite.any(axis=1), np.max(np.where(finite, a, -np.inf), axis=1),
                    np.nan)


def from_ensemble(ds, settle_dL):
    """The metrics of every run of a :func:`~coulomb_tether.simulate_ensemble` dataset
    (``reduce="none"``)."""
    angle = out_of_plane_angle(ds.attrs["configuration"])
    return from_histories(ds["time"].values, ds["dL"].values, ds["q1"].values,
                          ds["saturated"].values,
                          None if angle is None else ds[angle].values,
                          ds["status"].values, ds["t_stop"].values, ds.attrs["omega"],
                          settle_dL)


def from_simulation(ds, settle_dL):
    """The metrics of one :func:`~coulomb_tether.simulate` run (``model="nonlinear"``),
    as a dict of floats: what a sweep records for the same scenario."""
    angle = out_of_plane_angle(ds.attrs["configuration"])
    time = ds["time"].values
    m = from_histories(time, ds["dL"].values, ds["q1"].values, ds["saturated"].values,
                       None if angle is None else ds[angle].values, np.zeros(1, int),
                       np.array([time[-1]]), ds.attrs["omega"], settle_dL)
    return {k: v[0].item() for k, v in m.items()}

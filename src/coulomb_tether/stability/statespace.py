"""Export of the linearised models to python-control (``control.StateSpace``).

Works for every configuration through the protocol: the state, input and gain
structure come from ``config.linear_model``. Nondimensional time tau = Omega t
(lengths in metres, angles in radians), as the rest of the linear analysis.
"""

import numpy as np


def state_space(config, l_ref, gains, *, closed_loop=False, omega=None):
    """The configuration's linear model as a :class:`control.StateSpace`.

    Parameters
    ----------
    config : configuration module
        e.g. :mod:`coulomb_tether.configurations.along_track`.
    l_ref : float, m
        Reference separation.
    gains : dict
        Nondimensional (tilde) gains; only used when ``closed_loop`` is true.
    closed_loop : bool
        False (default): the plant ``x' = A0 x + B u`` with the charge input ``u_Q``
        and the thrust inputs (``u_F1`` ...), in metres per tau^2
        (``u_Q = L_ref dQ / Q0``, ``u_F = F / (mu_red Omega^2)``); closing it with
        ``u = K x`` (``model.K``) gives the dissertation's loop. True: ``A0 + B K``
        with the same inputs, now additive to the feedback.
    omega : float, rad/s, optional
        When given, the model is returned in seconds: rates (states named ``...'``)
        become per second (named ``..._dot``), inputs are accelerations in m/s^2
        (``dQ k_c (m1 + m2) / (m1 m2 L_ref^2)`` and ``F / mu_red``), and the
        eigenvalues are Omega times the nondimensional ones.

    Returns
    -------
    control.StateSpace
        Outputs: the full state (C = I, D = 0); states, inputs and outputs named.
    """
    import control

    model = config.linear_model(l_ref, gains)
    A = model.A if closed_loop else model.A0
    B = model.B
    states = list(model.states)
    if omega is not None:
        # x_SI = T x with T = diag(1 for deviations, omega for rates)
        T = np.diag([omega if s.endswith("'") else 1.0 for s in states])
        A = omega * T @ A @ np.linalg.inv(T)
        B = T @ B / omega               # u = u_SI / omega^2 (m/tau^2 from m/s^2)
        states = [s[:-1] + "_dot" if s.endswith("'") else s for s in states]
    n = len(states)
    names = [s.replace("'", "_rate") for s in states]
    return control.ss(A, B, np.eye(n), np.zeros((n, B.shape[1])),
                      states=names, inputs=list(model.inputs), outputs=names)

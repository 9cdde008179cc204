"""Exact propagation of the linearised models (matrix exponential)."""

import numpy as np
from scipy.linalg import expm


def initial_state(problem, initial):
    """Linear-model state (a1, a1', dL, dL', a2, a2') from [initial] (SI) values."""
    a1, a2 = problem.config.angles
    w = problem.omega
    return np.array([initial[a1], initial[f"{a1}_rate"] / w, initial["dL"],
                     initial["dL_rate"] / w, initial[a2], initial[f"{a2}_rate"] / w])


def propagate_linear(A, x0, tau):
    """``x(tau_k) = expm(A tau_k) x0`` for uniformly spaced ``tau`` (exact, no drift).

    Parameters
    ----------
    A : numpy.ndarray (n, n)
        State matrix in nondimensional time.
    x0 : numpy.ndarray (n,)
    tau : numpy.ndarray (k,)
        Sample times tau = Omega t, starting at 0.

    Returns
    -------
    numpy.ndarray (k, n)
    """
    tau = np.asarray(tau, dtype=float)
    return np.einsum("kij,j->ki", expm(A[None, :, :] * tau[:, None, None]), x0)

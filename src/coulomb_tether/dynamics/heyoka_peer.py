"""The peer engine: heyoka's Taylor integrator on the Encke relative form (optional).

heyoka (``pip install coulomb-tether[bench]``) integrates to about 1e-14 m over three
days at the speed of the default engine (see benchmarks/README.md). It covers the
charge-controlled formations (no thrusters or perturbations). When heyoka is missing,
:func:`available` is False and callers fall back to the compiled engine.
"""

import numpy as np

from .layout import CONFIG, INV_DEBYE, L_REF, PERTURB1, PERTURB2, Q_MAX, REF_KIND


def available():
    """True when heyoka can be imported."""
    try:
        import heyoka  # noqa: F401
    except ImportError:
        return False
    return True


def supports(problem):
    """True for charge control about a constant reference: no thrusters, perturbations,
    plasma, reference profile or charge limit (the Taylor system is built for that)."""
    p = problem.p
    return (p[CONFIG] == 0 and not np.any(p[PERTURB1:PERTURB2 + 3] != 0)
            and p[INV_DEBYE] == 0 and p[REF_KIND] == 0 and p[Q_MAX] == 0)


def system(problem):
    """The Encke equations of ``problem`` as heyoka's ``[(variable, expression), ...]``."""
    import heyoka as hy

    p = problem.p
    Rn, w1, w2, qref, C1, C2, lref = (float(v) for v in p[:L_REF + 1])
    st = hy.make_vars(*[f"y{i}" for i in range(12)])
    x1, v1, x2, v2 = st[0:3], st[3:6], st[6:9], st[9:12]
    r = [a - b for a, b in zip(x1, x2)]
    rd = [a - b for a, b in zip(v1, v2)]
    L = hy.sqrt(r[0] ** 2 + r[1] ** 2 + r[2] ** 2)
    Ld = (r[0] * rd[0] + r[1] * rd[1] + r[2] * rd[2]) / L
    s = (qref - C1 * (L - lref) - C2 * Ld) / L**3           # Eq. 4.18, 4.20 / Q0

    def craft(x, v, wc):
        q = (2.0 * Rn * x[0] + x[0] ** 2 + x[1] ** 2 + x[2] ** 2) / Rn**2
        sq = hy.sqrt(1.0 + q)
        c = q * (sq**2 + sq + 1.0) / ((sq + 1.0) * sq**3)
        g = [-x[0] + c * (Rn + x[0]), -x[1] + c * x[1], -x[2] + c * x[2]]
        return [v[0], v[1], v[2],
                2.0 * v[1] + x[0] + g[0] + wc * s * r[0],
                -2.0 * v[0] + x[1] + g[1] + wc * s * r[1],
                g[2] + wc * s * r[2]]

    return list(zip(st, craft(x1, v1, w1) + craft(x2, v2, -w2)))


def integrator(problem, tol=None):
    """A ``heyoka.taylor_adaptive`` for the Encke form of ``problem`` (nondimensional).

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    tol : float, optional
        heyoka's tolerance (default: machine epsilon).
    """
    import heyoka as hy

    kwargs = {} if tol is None else {"tol": tol}
    return hy.taylor_adaptive(system(problem), list(problem.y0), compact_mode=False,
                              **kwargs)


def propagate(problem, ta=None):
    """States (samples, 12) of ``problem`` at ``problem.tau`` with heyoka.

    Parameters
    ----------
    problem : coulomb_tether.dynamics.problem.Problem
    ta : heyoka.taylor_adaptive, optional
        A reusable integrator from :func:`integrator` (rebuilt when omitted).
    """
    ta = integrator(problem) if ta is None else ta
    ta.time = float(problem.tau[0])
    ta.state[:] = problem.y0
    outcome, *_, grid = ta.propagate_grid(np.asarray(problem.tau, dtype=float))
    return np.asarray(grid), outcome

#!/usr/bin/env python3
"""Mutation check: every single-term change to a physics line must turn a test red.

Each mutant replaces one exact snippet of one source file (the snippet must occur
exactly once) in a fresh copy of the repository, then runs the test files named for
it there. A mutant is *caught* when those tests fail, *survived* when they pass (a
channel nobody checks), *stale* when its snippet is no longer in the source (the
mutant list needs updating: counted as a failure of the check). The unmutated copy
must pass the same tests first, or nothing is concluded.

numba recompiles per mutant (the numba cache lives inside each copy), so a run takes
about 1-2 minutes per mutant per core; ``--jobs 2`` on two cores.

Usage::

    python tools/mutate.py                 # all mutants, 2 jobs
    python tools/mutate.py --list          # print the mutants
    python tools/mutate.py -k observe      # only mutants whose id contains 'observe'
    python tools/mutate.py --jobs 1 --python .venv/bin/python

Exit code 0 when every mutant is caught, 1 otherwise.
"""

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PKG = "src/coulomb_tether/"


@dataclass(frozen=True)
class Mutant:
    """One single-term change: ``find`` (exactly once in ``path``) becomes ``replace``."""

    id: str
    path: str
    find: str
    replace: str
    tests: tuple


# Test files by what they check.
CHANNELS = ("tests/test_channels.py",)
ENGINE = ("tests/test_engine.py", "tests/test_channels.py", "tests/test_taylor.py")
TAYLOR = ("tests/test_taylor.py", "tests/test_lanes.py")
TAYLOR1 = ("tests/test_taylor.py",)
LANES_T = ("tests/test_lanes.py",)
SIMD_T = ("tests/test_simd.py",)
TS = PKG + "dynamics/taylor.py"
RADIAL = ("tests/test_configurations_radial.py", "tests/test_simulation_radial.py")
ALONG = ("tests/test_configurations_along_track.py",)
NORMAL = ("tests/test_configurations_orbit_normal.py",)
SRP = ("tests/test_srp.py",)
ES = ("tests/test_electrostatics.py",)
FS = ("tests/test_freespace.py",)
RECONFIG = ("tests/test_reconfiguration.py",)
METRICS = ("tests/test_metrics.py",)
PROFILES = ("tests/test_profiles.py",)
OOP = ("tests/test_outofplane.py",)
OOPF = PKG + "outofplane.py"

EQ = PKG + "dynamics/equations.py"
OBS = PKG + "dynamics/observe.py"

MUTANTS = [
    # --- equations of motion (Encke relative form) -------------------------------
    Mutant("eom-gravity-bracket", EQ, "c = q * (s * s + s + 1.0) / ((s + 1.0) * s * s * s)",
           "c = q * (s * s + s + 1.0) / ((s + 1.0) * s * s)", ENGINE),
    Mutant("eom-gravity-x", EQ, "return -x + c * (Rn + x), -y + c * y, -z + c * z",
           "return -x + c * (Rn - x), -y + c * y, -z + c * z", ENGINE),
    Mutant("eom-coriolis-x", EQ, "2.0 * vy + x + gx + ax", "2.0 * vy - x + gx + ax", ENGINE),
    Mutant("eom-coriolis-y", EQ, "-2.0 * vx + y + gy + ay", "-1.0 * vx + y + gy + ay", ENGINE),
    Mutant("eom-out-of-plane", EQ, "gz + az\n", "gz - az\n", CHANNELS + NORMAL),
    Mutant("eom-coulomb-power", EQ, "    return Q / (L * L * L)", "    return Q / (L * L)",
           ENGINE),
    Mutant("eom-craft2-weight", EQ, "    w1, w2 = p[W1], -p[W2]\n    if p[CONFIG] == 0.0",
           "    w1, w2 = p[W1], p[W2]\n    if p[CONFIG] == 0.0", ENGINE),
    Mutant("eom-lane-weight", EQ, "        w = -PL[W2 * S + l]", "        w = -PL[W1 * S + l]",
           ("tests/test_lanes.py",) + CHANNELS),
    Mutant("eom-debye", EQ, "Q *= screening_factor(L * p[INV_DEBYE], p[YUKAWA] != 0.0)",
           "Q *= screening_factor(L * p[INV_DEBYE], p[YUKAWA] == 0.0)",
           ("tests/test_simulation_radial.py", "tests/test_channels.py")),
    Mutant("eom-srp-rotation", EQ, "return (c * a0 + sn * a1, -sn * a0 + c * a1, a2,",
           "return (c * a0 - sn * a1, -sn * a0 + c * a1, a2,", SRP + CHANNELS),
    # --- equations of motion (Cowell inertial form) ------------------------------
    Mutant("eom-inertial-gravity", EQ, "    a = -mu / (r * r * r)", "    a = -mu / (r * r)",
           ENGINE),
    Mutant("eom-inertial-hill-rate", EQ, "hvx = c * ddx + sn * ddy + hy",
           "hvx = c * ddx + sn * ddy - hy", CHANNELS),
    # --- control laws ------------------------------------------------------------
    Mutant("control-charge-stiffness", PKG + "control.py",
           "return q_ref - L_ref * L_ref * (C1 * (L - L_ref) + C2 * (L_rate - L_ref_rate))",
           "return q_ref - L_ref * L_ref * (C1 * (L + L_ref) + C2 * (L_rate - L_ref_rate))",
           RADIAL),
    Mutant("control-charge-damping", PKG + "control.py",
           "return q_ref - L_ref * L_ref * (C1 * (L - L_ref) + C2 * (L_rate - L_ref_rate))",
           "return q_ref - L_ref * L_ref * (C1 * (L - L_ref) - C2 * (L_rate - L_ref_rate))",
           RADIAL),
    Mutant("control-charge-reference-scaling", PKG + "control.py",
           "return q_ref - L_ref * L_ref * (C1", "return q_ref - L_ref * (C1",
           RECONFIG),
    Mutant("control-reference-charge-cube", PKG + "control.py",
           "q = q_static * (L_ref * L_ref * L_ref)", "q = q_static * (L_ref * L_ref)",
           RECONFIG),
    Mutant("control-feedforward", PKG + "control.py",
           "        q += L_ref_accel * (L_ref * L_ref)", "        q -= L_ref_accel * (L_ref * L_ref)",
           RECONFIG),
    Mutant("control-saturation", PKG + "control.py", "        if Q < -q_max:\n            return -q_max, True",
           "        if Q < -q_max:\n            return q_max, True", RECONFIG),
    Mutant("control-thrust-gain-order", PKG + "control.py",
           "lr, p[P.GAINS],\n                                   p[P.GAINS + 1])",
           "lr, p[P.GAINS + 1],\n                                   p[P.GAINS])", ALONG),
    Mutant("control-thrust-reference-length", PKG + "control.py",
           "    lr = reference_state(tau, p)[0]", "    lr = p[P.L_REF]", RECONFIG),
    Mutant("control-along-track-f1", PKG + "configurations/along_track.py",
           "    f1 = l_ref * k1 * psi", "    f1 = l_ref * k1 * psi * 0.5", ALONG + CHANNELS),
    Mutant("control-along-track-b3", PKG + "configurations/along_track.py",
           "b3x, b3y, b3z = -x * z / (rho * L), -y * z / (rho * L), rho / L",
           "b3x, b3y, b3z = x * z / (rho * L), -y * z / (rho * L), rho / L",
           ALONG + CHANNELS),
    Mutant("control-orbit-normal-f2", PKG + "configurations/orbit_normal.py",
           "    f2 = l_ref * (k1 * phi + k3 * phi_rate)", "    f2 = l_ref * (k1 * phi - k3 * phi_rate)",
           NORMAL + CHANNELS),
    Mutant("control-orbit-normal-phi-rate", PKG + "configurations/orbit_normal.py",
           "phi_rate = (y * (x * vx + z * vz) - rho2 * vy) / (rho * L2)",
           "phi_rate = (y * (x * vx + z * vz) - rho2 * vy) / (rho * L)", NORMAL + CHANNELS),
    # --- the observer ------------------------------------------------------------
    Mutant("observe-charge-rate", OBS,
           "Qn, saturated = charge_about(L, T[1, j], lr, lrd, lrdd, p)",
           "Qn, saturated = charge_about(L, 0.0, lr, lrd, lrdd, p)", CHANNELS),
    Mutant("observe-constant-reference-branch", OBS, "if p[REF_KIND] == 0.0:",
           "if p[REF_KIND] != 0.0:", RECONFIG),
    Mutant("observe-angle-dispatch", OBS,
           "T[2, j], T[3, j] = along_track_angles(T[2, j], T[3, j], T[8, j])",
           "T[2, j], T[3, j] = orbit_normal_angles(T[2, j], T[3, j], T[8, j])", CHANNELS),
    # --- the metrics reduction (sweeps, reduce="metrics") --------------------------
    Mutant("metrics-max-q1", OBS, "q = T[5, j]", "q = T[4, j]", METRICS),
    Mutant("metrics-saturated-interval", OBS, "sat += tau[j + 1] - tau[j]",
           "sat += tau[j + 1]", METRICS),
    Mutant("metrics-final-dL", OBS,
           "out[4] = T[1, samples - 1] if count == samples else np.nan",
           "out[4] = T[1, samples - 2] if count == samples else np.nan", METRICS),
    Mutant("metrics-last-over", OBS, "            last = j\n            break",
           "            last = j - 1\n            break", METRICS),
    Mutant("metrics-angle-abs", OBS, "mx = max(mx, abs(T[c, j]))", "mx = max(mx, T[c, j])",
           METRICS),
    Mutant("observe-dL-reference", OBS, "T[1, j] = (L - lr) * l0", "T[1, j] = (L - 1.0) * l0",
           RECONFIG),
    Mutant("observe-cm-weights", OBS, "cx = w1 * Y[o] + w2 * Y[o + 6]",
           "cx = w2 * Y[o] + w1 * Y[o + 6]", CHANNELS),
    Mutant("observe-cm-rotation", OBS, "ux, uy, uz = cvx - py, cvy + px, cvz",
           "ux, uy, uz = cvx - py, cvy - px, cvz", CHANNELS),
    Mutant("observe-q2-sign", OBS, "T[6, j] = q1 if Q > 0 else (-q1 if Q < 0 else 0.0)",
           "T[6, j] = -q1 if Q > 0 else (-q1 if Q < 0 else 0.0)", CHANNELS),
    Mutant("observe-thrust-f2", OBS, "T[9, j] = (b[3] * ax + b[4] * ay + b[5] * az) * scale",
           "T[9, j] = (b[3] * ax - b[4] * ay + b[5] * az) * scale", CHANNELS),
    Mutant("observe-thrust-f3", OBS, "T[10, j] = (b[6] * ax + b[7] * ay + b[8] * az) * scale",
           "T[10, j] = (b[6] * ax + b[7] * ay - b[8] * az) * scale", CHANNELS),
    Mutant("observe-radial-theta", OBS, "return atan2(y, x), atan2(-z, math.sqrt(x * x + y * y))",
           "return atan2(y, x), atan2(z, math.sqrt(x * x + y * y))", CHANNELS),
    Mutant("observe-along-track-axes", OBS,
           "return (c1, s1, 0.0, -s1 * c2, c1 * c2, s2, s1 * s2, -c1 * s2, c2)",
           "return (c1, s1, 0.0, -s1 * c2, c1 * c2, s2, s1 * s2, c1 * s2, c2)", CHANNELS),
    # --- problem set-up ----------------------------------------------------------
    Mutant("setup-initial-split", PKG + "dynamics/problem.py",
           "y0[..., 6:9], y0[..., 9:12] = -m1 / M * r, -m1 / M * rdot",
           "y0[..., 6:9], y0[..., 9:12] = -m2 / M * r, -m1 / M * rdot", CHANNELS),
    Mutant("setup-debye-compensation", PKG + "dynamics/problem.py",
           "    return q / screening_factor(scenario) if", "    return q if",
           ("tests/test_configurations_radial.py",)),
    Mutant("control-debye-compensation", PKG + "control.py",
           "        Q /= screening_factor(lr * p[P.INV_DEBYE], p[P.YUKAWA] != 0.0)",
           "        Q *= screening_factor(lr * p[P.INV_DEBYE], p[P.YUKAWA] != 0.0)",
           ("tests/test_simulation_radial.py", "tests/test_channels.py")),
    # --- SRP ---------------------------------------------------------------------
    Mutant("srp-magnitude", PKG + "perturbations.py",
           "magnitude = cr * area * flux / (mass * light_speed * distance**2)",
           "magnitude = cr * area * flux / (mass * light_speed * distance)", SRP),
    Mutant("srp-direction", PKG + "perturbations.py",
           "return np.array([ce * math.cos(azimuth), ce * math.sin(azimuth), math.sin(elevation)])",
           "return np.array([ce * math.cos(azimuth), ce * math.sin(azimuth), math.cos(elevation)])",
           SRP),
    # --- screening and electrostatics -------------------------------------------
    Mutant("screening-yukawa", PKG + "screening.py", "        f *= 1.0 + x", "        f *= 1.0 - x",
           ES),
    Mutant("es-ring-power", PKG + "electrostatics.py",
           "acc += w_m[m] * screening_factor(s * inv_lam, yukawa) / (s2 * s)",
           "acc += w_m[m] * screening_factor(s * inv_lam, yukawa) / (s2 * s2)", ES),
    Mutant("es-mesh-weight", PKG + "electrostatics.py", "        weight = np.cos(psi)",
           "        weight = np.sin(psi)", ES),
    # --- free-space dynamics (chapter 3) ----------------------------------------
    Mutant("fs-force-power", PKG + "freespace/force.py",
           "    return screening_factor(d * inv_lam, yukawa) / (d * d)",
           "    return screening_factor(d * inv_lam, yukawa) / d", FS),
    Mutant("fs-sensitivity", PKG + "freespace/force.py",
           "        dy += [y[3], a_signed * (f + fp * y[2])]",
           "        dy += [y[3], a_signed * (f - fp * y[2])]", FS),
    Mutant("fs-potential-integrand", PKG + "freespace/quadrature.py",
           "        num += g * screening_factor(s * inv_lam, yukawa)",
           "        num += g * screening_factor(2.0 * s * inv_lam, yukawa)", FS),
    Mutant("fs-phase-time", PKG + "freespace/quadrature.py",
           "        i1 += wo[j] * 2.0 * math.sqrt(c1) * d * math.sqrt(d)",
           "        i1 += wo[j] * 2.0 * math.sqrt(c1) * d * d", FS),
    Mutant("fs-voltage", PKG + "freespace/force.py",
           "    return math.sqrt(a_coef * K_C * mu / (r1 * r2))",
           "    return math.sqrt(a_coef * K_C * mu / (r1 + r2))", FS),
    Mutant("screening-slope", PKG + "screening.py", "        g *= x\n", "        g *= 1.0 + x\n", FS),
    # --- reference charges and linear models ------------------------------------
    Mutant("qref-radial", PKG + "configurations/radial.py",
           "    return -3.0 * charge_unit(m1, m2, l_ref, omega, k_c)",
           "    return -2.0 * charge_unit(m1, m2, l_ref, omega, k_c)", RADIAL),
    Mutant("linear-radial-coupling", PKG + "configurations/radial.py",
           "          [-3, -2 * k, 2 * k / l_ref, -2 / l_ref, 0, 0],",
           "          [-3, -2 * k, 2 * k / l_ref, 2 / l_ref, 0, 0],", RADIAL),
    Mutant("linear-radial-rate-damping", PKG + "configurations/radial.py",
           "          [-3, -2 * k, 2 * k / l_ref, -2 / l_ref, 0, 0],",
           "          [-3, -1 * k, 2 * k / l_ref, -2 / l_ref, 0, 0],",
           ("tests/test_linear_reconfiguration.py",)),
    # --- reference profiles (chapters 6, 8) --------------------------------------
    Mutant("profile-ramp-rate", PKG + "profiles.py", "        return l0 + rate * (t - t0), rate, 0.0",
           "        return l0 + rate * (t - t1), rate, 0.0", PROFILES),
    Mutant("profile-smooth-accel", PKG + "profiles.py",
           "    Ldd = rate * (_sech2(x0) / (2.0 * sig0) - _sech2(x1) / (2.0 * sig1))",
           "    Ldd = rate * (_sech2(x0) / (2.0 * sig0) - _sech2(x1) / (2.0 * sig0))", PROFILES),
    Mutant("profile-sigma-min", PKG + "profiles.py",
           "return abs(rate) / (6.0 * omega**2 * L + 2.0 * k_c * Q * (m1 + m2) / (m1 * m2 * L * L))",
           "return abs(rate) / (6.0 * omega**2 * L + 2.0 * k_c * Q * (m1 + m2) / (m1 * m2 * L))",
           PROFILES),
    # --- chapter 7: the uncontrolled out-of-plane angle ---------------------------
    Mutant("oop-constant-A", OOPF,
           "c * math.cos(self.phase0) + self.L0 * self.x0 * math.sin(self.phase0)",
           "c * math.cos(self.phase0) - self.L0 * self.x0 * math.sin(self.phase0)", OOP),
    Mutant("oop-initial-u-rate", OOPF,
           "        v0 = (self.rate * self.x0 + self.L0 * self.xdot0) / self.w\n"
           "        return (u0",
           "        v0 = (self.L0 * self.xdot0) / self.w\n        return (u0", OOP),
    Mutant("oop-amplitude-rate-term", OOPF,
           "(self.rate * self.x0 + self.L0 * self.xdot0) / self.w)\n",
           "(self.L0 * self.xdot0) / self.w)\n", OOP),
    Mutant("oop-angle-rate-term", OOPF, "return udot / L - self.rate * u / (L * L)",
           "return udot / L + self.rate * u / (L * L)", OOP),
    Mutant("oop-damping-term", OOPF, "c = 2.0 * float(Ld) / float(L)",
           "c = 1.0 * float(Ld) / float(L)", OOP),
    Mutant("oop-envelope-end-length", OOPF, "    L1 = float(profile.evaluate(t_end)[0])",
           "    L1 = float(profile.evaluate(t_start)[0])", OOP),
    Mutant("oop-envelope-rate", OOPF, "u, ud = L1 * x, float(Ld) * x + L1 * xd",
           "u, ud = L1 * x, L1 * xd", OOP),
    Mutant("oop-worst-scaling", OOPF, "S = np.diag([1.0, 1.0 / w])", "S = np.diag([1.0, w])",
           OOP),
    Mutant("oop-oscillator-frequency", OOPF, "omega * math.sqrt(w2)", "omega * w2", OOP),
    # --- the engine's tableau (Verner 9(8)) ----------------------------------------
    Mutant("engine-verner-stage", PKG + "dynamics/tableaus.py",
           '        0: "2.025763914393969636805657604282571047511",',
           '        0: "2.025773914393969636805657604282571047511",',
           ("tests/test_tableau_verner.py",)),
    Mutant("engine-verner-error-weight", PKG + "dynamics/tableaus.py",
           '    15: "0.04834231373823958314376726739772871714902",',
           '    15: "0.04844231373823958314376726739772871714902",',
           ("tests/test_tableau_verner.py",)),
    # --- the Taylor series (charge-only equations, linear model, step rule) ---------
    Mutant("taylor-sqrt-recurrence", TS, "Lm = (Pm - sl) / (2.0 * L0)",
           "Lm = (Pm + sl) / (2.0 * L0)", TAYLOR),
    Mutant("taylor-square-middle", TS, "sa = 2.0 * (ax + ay + az) + (xa * xa",
           "sa = 1.0 * (ax + ay + az) + (xa * xa", TAYLOR),
    Mutant("taylor-power-exponent", TS, "ua = (-1.5 * ua1 - ua2) / (k * wa0)",
           "ua = (-1.5 * ua1 + ua2) / (k * wa0)", TAYLOR),
    Mutant("taylor-inverse-cube", TS, "mk = (-3.0 * m1 - m2) / (k * L0)",
           "mk = (-2.0 * m1 - m2) / (k * L0)", TAYLOR),
    Mutant("taylor-range-rate", TS, "ge = g1 * A[k, _L] + g2 * (m * A[m, _L])",
           "ge = g1 * A[k, _L] + g2 * (k * A[m, _L])", TAYLOR),
    Mutant("taylor-hill-radial", TS,
           "st(X, m, 3, (2.0 * ld(X, k, 4) + Rn * ca + gax + w1 * fx",
           "st(X, m, 3, (2.0 * ld(X, k, 4) + gax + w1 * fx", TAYLOR),
    Mutant("taylor-craft2-weight", TS,
           "st(X, m, 10, (-2.0 * ld(X, k, 9) + gby - w2 * fy",
           "st(X, m, 10, (-2.0 * ld(X, k, 9) + gby + w2 * fy", TAYLOR),
    Mutant("taylor-out-of-plane", TS, "st(X, m, 5, (gaz - ld(X, k, 2) + w1 * fz",
           "st(X, m, 5, (gaz + ld(X, k, 2) + w1 * fz", TAYLOR),
    Mutant("taylor-linear-transpose", TS, "acc += a[1 + i * n + j] * X[k, j]",
           "acc += a[1 + j * n + i] * X[k, j]", TAYLOR),
    Mutant("taylor-order-rule", TS, "int(math.ceil(1.0 - 0.5 * math.log(rtol)))",
           "int(math.ceil(0.5 - 0.5 * math.log(rtol)))", TAYLOR),
    Mutant("taylor-step-safety", TS, "return min((scale / n1) ** e1, (scale / n2) ** e2) * shrink",
           "return min((scale / n1) ** e1, (scale / n2) ** e2) * shrink * 2.7", TAYLOR),
    Mutant("taylor-mixed-scale", TS, "scale = max(n0, floor)", "scale = n0", TAYLOR),
    Mutant("taylor-sample-offset", TS, "b2 = fma(b2, t1, c2)", "b2 = fma(b2, t0, c2)",
           TAYLOR),
    Mutant("taylor-sample-clamp", TS, "i3 = min(i0 + 3, n - 1)", "i3 = min(i0 + 2, n - 1)",
           TAYLOR),
    Mutant("taylor-sample-step-start", TS, "T[g, j - g * WIDTH] = t_eval[kn + j] - t",
           "T[g, j - g * WIDTH] = t_eval[kn + j] - t_eval[kn]", TAYLOR),
    Mutant("taylor-contact-bisection", TS,
           "if distance(ym[0], ym[1], ym[2], ym[6], ym[7], ym[8]) < contact:",
           "if distance(ym[0], ym[1], ym[2], ym[6], ym[7], ym[8]) > contact:", TAYLOR),
    Mutant("taylor-screening-recurrence", TS, "A[k, e] = -inv * se / k",
           "A[k, e] = inv * se / k", TAYLOR),
    Mutant("taylor-yukawa-factor", TS, "A[k, f] = A[k, e] + inv * sf",
           "A[k, f] = A[k, e] - inv * sf", TAYLOR),
    Mutant("taylor-compensation", TS, "return (qref - lr2 * ld(A, 0, _G)) / fref",
           "return (qref - lr2 * ld(A, 0, _G)) * fref", TAYLOR),
    # the series beyond charge only: perturbations, moving references, the charge limit
    Mutant("series-perturbation-rotation", TS, "c, s = -s / (k + 1), c / (k + 1)",
           "c, s = s / (k + 1), c / (k + 1)", TAYLOR1),
    Mutant("series-perturbation-hill-y", TS, "A[k, col + 1] = -s * a0 + c * a1",
           "A[k, col + 1] = s * a0 + c * a1", TAYLOR1),
    Mutant("series-tanh-derivative", TS, "A[m, _TH] = A[k, _SH] / (s0 * m)",
           "A[m, _TH] = A[k, _SH] / (s1 * m)", TAYLOR1),
    Mutant("series-sech2-recurrence", TS, "A[m, _SH] = -2.0 * st0 / (s0 * m)",
           "A[m, _SH] = -1.0 * st0 / (s0 * m)", TAYLOR1),
    Mutant("series-reference-integral", TS, "A[m, _LR] = A[k, _LRD] / m",
           "A[m, _LR] = A[k, _LRD]", TAYLOR1),
    Mutant("series-feedforward", TS, "(A[k - i, _LRDD] if ff else 0.0)", "0.0", TAYLOR1),
    Mutant("series-reference-cube", TS, "sq += A[i, _LR2] * (qs * A[k - i, _LR]",
           "sq += A[i, _LR] * (qs * A[k - i, _LR]", TAYLOR1),
    Mutant("series-rate-error", TS,
           "ge = g1 * (A[k, _L] - A[k, _LR]) + g2 * (m * A[m, _L] - A[k, _LRD])",
           "ge = g1 * (A[k, _L] - A[k, _LR]) + g2 * (m * A[m, _L] + A[k, _LRD])", TAYLOR1),
    Mutant("series-compensation-division", TS, "return (num - s) / A[0, den]",
           "return (num + s) / A[0, den]", TAYLOR1),
    Mutant("series-ramp-corner", TS, "t_new, h = corner, corner - t", "pass", TAYLOR1),
    Mutant("series-clipped-constant", TS, "                    qc = 0.0\n",
           "                    qc = qc\n", TAYLOR1),
    Mutant("series-limit-crossing", TS, "t_new, h = t + hc, hc", "pass", TAYLOR1),
    Mutant("series-limit-bisection", TS,
           "if _limit_gap(A, p, mid, branch, qmax) < 0.0:",
           "if _limit_gap(A, p, mid, branch, qmax) > 0.0:", TAYLOR1),
    Mutant("series-charge-radius", TS,
           "h = min(h, _charge_radius(A, p, prm[Q_MAX]) * shrink)", "pass", TAYLOR1),
    # the linear model about a moving reference (jet_ltv)
    Mutant("series-ltv-reciprocal", TS, "_quotient(A, k, 1.0 if k == 0 else 0.0, ol, ol + 1)",
           "_quotient(A, k, 1.0, ol, ol + 1)", TAYLOR1),
    Mutant("series-ltv-rate-series", TS, "A[k, ol + 2] = l0 * A[k, _LRD]",
           "A[k, ol + 2] = l0 * A[0, _LRD]", TAYLOR1),
    Mutant("series-ltv-blend", TS, "A[k, dst + q] += cb * prm[o + q]",
           "A[k, dst + q] = cb * prm[o + q]", TAYLOR1),
    Mutant("series-ltv-state-cauchy", TS, "acc += A[l, o + j] * X[k - l, j]",
           "acc += A[l, o + j] * X[k, j]", TAYLOR1),
    Mutant("series-ltv-thrust-cauchy", TS, "acc += A[l, o + i] * X[k - l, i]",
           "acc += A[l, o + i] * X[k, i]", TAYLOR1),
    Mutant("series-ltv-disturbance-cauchy", TS, "acc += A[l, o + c] * A[k - l, ow + c]",
           "acc += A[l, o + c] * A[0, ow + c]", TAYLOR1),
    Mutant("series-ltv-charge-input", TS, "A[k, ou] = -ek", "A[k, ou] = ek", TAYLOR1),
    Mutant("series-ltv-clipped-input", TS, "branch * qmax * fk - A[k, _QR], _LR2, ov)",
           "branch * qmax * fk + A[k, _QR], _LR2, ov)", TAYLOR1),
    Mutant("series-ltv-feedback-error", TS, "A[k, _G] = ek / l0", "A[k, _G] = ek", TAYLOR1),
    Mutant("series-ltv-limit-events", TS, "limited = model != LINEAR and prm[Q_MAX] > 0.0",
           "limited = model == RELATIVE and prm[Q_MAX] > 0.0", TAYLOR1),
    # --- the Taylor series of the thrust laws (one frame for both, the branch cut) ---
    Mutant("taylor-thrust-rho2", TS,
           "sp += A[i, _U] * A[m - i, _U] + A[i, _U + 1] * A[m - i, _U + 1]",
           "sp += A[i, _U] * A[m - i, _U] - A[i, _U + 1] * A[m - i, _U + 1]", TAYLOR1),
    Mutant("taylor-thrust-inv-rho", TS, "sr += (k + j) * A[d, _P2] * A[j, _IR]",
           "sr += (k - j) * A[d, _P2] * A[j, _IR]", TAYLOR1),
    Mutant("taylor-thrust-inv-rho2", TS, "A[k, _IR2] = -sr2 / A[0, _P2]",
           "A[k, _IR2] = sr2 / A[0, _P2]", TAYLOR1),
    Mutant("taylor-thrust-inv-L", TS, "A[k, _IL] = -sl / A[0, _L]",
           "A[k, _IL] = sl / A[0, _L]", TAYLOR1),
    Mutant("taylor-thrust-azimuth-rate", TS, "sw += (m - 2.0 * i) * A[i, _U] * A[m - i, _U + 1]",
           "sw += (m - 1.0 * i) * A[i, _U] * A[m - i, _U + 1]", TAYLOR1),
    Mutant("taylor-thrust-elevation-rate", TS, "sn += (m - 1.5 * i) * A[i, _P2]",
           "sn += (m - 1.0 * i) * A[i, _P2]", TAYLOR1),
    Mutant("taylor-thrust-inv-rho-L", TS, "sj += A[i, _IR] * A[k - i, _IL]",
           "sj += A[i, _IR] * A[k - i, _IR]", TAYLOR1),
    Mutant("taylor-thrust-azimuth-product", TS, "saz += A[i, _W] * A[k - i, _IR2]",
           "saz += A[i, _W] * A[k - i, _IR]", TAYLOR1),
    Mutant("taylor-thrust-azimuth-integral", TS, "A[m, _AZ] = saz / m",
           "A[m, _AZ] = saz * m", TAYLOR1),
    Mutant("taylor-thrust-elevation-numerator", TS, "snl += A[i, _N] * A[k - i, _IL]",
           "snl += A[i, _N] * A[k - i, _IR]", TAYLOR1),
    Mutant("taylor-thrust-elevation-product", TS, "sel += A[i, _NL] * A[k - i, _J]",
           "sel += A[i, _NL] * A[k - i, _IL]", TAYLOR1),
    Mutant("taylor-thrust-elevation-integral", TS, "A[m, _EL] = sel / m",
           "A[m, _EL] = sel * m", TAYLOR1),
    Mutant("taylor-thrust-elevation-term", TS, "A[k, _H] = cel * A[k, _EL] + crate * sel",
           "A[k, _H] = cel * A[k, _ELD] + crate * sel", TAYLOR1),
    Mutant("taylor-thrust-azimuth-term", TS, "sg += A[i, _AZ] * A[k - i, _IR]",
           "sg += A[i, _AZ] * A[k - i, _IR2]", TAYLOR1),
    Mutant("taylor-thrust-elevation-axis", TS, "sb += A[i, _H] * A[k - i, _J]",
           "sb += A[i, _H] * A[k - i, _IL]", TAYLOR1),
    Mutant("taylor-thrust-elevation-u3", TS, "sbu += A[i, _B] * A[k - i, _U + 2]",
           "sbu += A[i, _B] * A[k - i, _U + 1]", TAYLOR1),
    Mutant("taylor-thrust-assembly", TS,
           "a2 += -g * A[k - i, _U] - bu * A[k - i, _U + 1]",
           "a2 += g * A[k - i, _U] - bu * A[k - i, _U + 1]", TAYLOR1),
    Mutant("taylor-thrust-assembly-u3", TS, "a3 += A[i, _B] * A[k - i, _P2]",
           "a3 += A[i, _BU] * A[k - i, _P2]", TAYLOR1),
    # (the signs of u1 and u3 are a symmetry of the law, reflections that map it onto
    # itself: only u2's sign, which moves the azimuth by pi, is a mutant)
    Mutant("taylor-thrust-frame", TS, "return 0, 2, 1, -1.0, 1.0, -1.0",
           "return 0, 2, 1, -1.0, -1.0, -1.0", TAYLOR1),
    Mutant("taylor-thrust-gains", TS, "return code, k2, -k1, -k3",
           "return code, k2, -k1, k3", TAYLOR1),
    Mutant("taylor-thrust-weight", TS, "            fx += A[k, _T]\n",
           "            fx -= A[k, _T]\n", TAYLOR1),
    Mutant("taylor-cut-event", TS,
           "if not abs(_azimuth(ym, code) - az0) > math.pi:",
           "if not abs(_azimuth(ym, code) - az0) > 2.0 * math.pi:", TAYLOR1),
    Mutant("taylor-cut-bisection", TS,
           "if abs(_azimuth(ym, code) - az0) > math.pi:",
           "if abs(_azimuth(ym, code) - az0) < math.pi:", TAYLOR1),
    # the thrust laws with a moving reference, the limit, perturbations: every relative run
    Mutant("series-thrust-moving-lref", TS, "st += A[i, _LR] * A[k - i, _TL + c]",
           "st += A[0, _LR] * A[k - i, _TL + c]", TAYLOR1),
    Mutant("series-thrust-moving-flag", TS,
           "    _thrust_order(X, A, k, code, caz, cel, crate, lref, moving)",
           "    _thrust_order(X, A, k, code, caz, cel, crate, lref, False)", TAYLOR1),
    Mutant("series-cut-step-end", TS, "t_new, h = t + hz, hz", "h = hz", TAYLOR1),
    Mutant("series-cut-with-limit", TS, "                if hz < h:\n",
           "                if hz < h and not limited:\n", TAYLOR1),
    Mutant("series-rule-relative", TS,
           "return model == LINEAR or model == LTV or model == RELATIVE",
           "return model == LINEAR or model == LTV", TAYLOR1),
    Mutant("engine-series-rule", PKG + "dynamics/taylor.py",
           "if not 0.0 < rtol <= RTOL_MAX:", "if not 0.0 < rtol < RTOL_MAX:", TAYLOR),
    Mutant("engine-series-pure-absolute", PKG + "dynamics/taylor.py",
           "if not 0.0 < rtol <= RTOL_MAX:", "if not 0.0 <= rtol <= RTOL_MAX:", TAYLOR),
    Mutant("series-lean-reference", TS,
           "return prm[RN], prm[W1], prm[W2], prm[C1], prm[C2], lr, qref",
           "return prm[RN], prm[W1], prm[W2], prm[C1], prm[C2], 1.5 * lr, qref", TAYLOR1),
    # the lanes: the series of WIDTH runs side by side, and their driver
    Mutant("lanes-parameter-rows", TS,
           "row(PL, 4), row(PL, 5), row(PL, 6), 1.0, False)",
           "row(PL, 3), row(PL, 5), row(PL, 6), 1.0, False)", LANES_T),
    Mutant("lanes-parameter-load", TS, "            PL[j, l] = vals[j]\n        run[l] = r",
           "            PL[j, l] = vals[0]\n        run[l] = r", LANES_T),
    Mutant("lanes-state-update", TS, "                        X[0, i, l] = y[i]",
           "                        X[0, i, 0] = y[i]", LANES_T),
    Mutant("taylor-clip-end", TS, "        return -1, t_end - t, t_end",
           "        return -1, h, t_end", TAYLOR),
    Mutant("taylor-clip-underflow", TS, "    if h < 10.0 * np.abs(np.nextafter(t, np.inf) - t):\n        return 3, h, t",
           "    if h < 10.0 * np.abs(np.nextafter(t, np.inf) - t):\n        return -1, h, t", TAYLOR),
    Mutant("lanes-budget", TS, "            elif steps[l] >= max_steps:",
           "            elif steps[l] > max_steps:", LANES_T),
    Mutant("lanes-loop-test", TS, "            if not t[l] < t_end:",
           "            if t[l] > t_end:", LANES_T),
    Mutant("lanes-refill", TS, "        nxt += 1\n        done, t0 = _begin(Y0[r], t_eval, out[r])",
           "        nxt += 2\n        done, t0 = _begin(Y0[r], t_eval, out[r])", LANES_T),
    Mutant("lanes-dispatch", PKG + "dynamics/engine.py",
           "        if model == _RELATIVE and lean(P[r]):",
           "        if model == _RELATIVE:", LANES_T),
    Mutant("simd-load-stride", PKG + "dynamics/simd.py",
           "    flat = builder.mul(builder.add(builder.mul(i, cols), c),",
           "    flat = builder.mul(builder.add(builder.mul(i, cols), i),", SIMD_T),
    Mutant("simd-fma-order", PKG + "dynamics/simd.py",
           "f\"llvm.fma.v{WIDTH}f64\")\n            return builder.call(fn, vals)",
           "f\"llvm.fma.v{WIDTH}f64\")\n            return builder.call(fn, vals[::-1])", SIMD_T),
    Mutant("simd-negation", PKG + "dynamics/simd.py", "return builder.fneg(args[0])",
           "return builder.fsub(ir.Constant(_VT, 0.0), args[0])", SIMD_T),
    Mutant("engine-lean-run", PKG + "dynamics/engine.py",
           "return model == _LINEAR or (model == _RELATIVE and lean(p))",
           "return model == _LINEAR and (model == _RELATIVE and lean(p))",
           ("tests/test_taylor.py", "tests/test_ensemble.py")),
    Mutant("engine-series-batch-rows", PKG + "dynamics/engine.py",
           "integrate_run_lean(\n                model, Y0[r], P[r], t_eval, rtol, atol, "
           "contact[r], max_steps, out[r])",
           "integrate_run_lean(\n                model, Y0[r], P[r], t_eval, rtol, atol, "
           "contact[r], max_steps, out[0])", ("tests/test_ensemble.py", "tests/test_lanes.py")),
    Mutant("linear-psi-dl-disturbance", PKG + "configurations/base.py",
           "    return [0, -2 * rate / l_ref, 0, -accel, 0, 0]",
           "    return [0, -1 * rate / l_ref, 0, -accel, 0, 0]",
           ("tests/test_linear_reconfiguration.py",)),
]


def _copy_repo(dest):
    for name in ("src", "tests", "pyproject.toml"):
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns(
                "__pycache__", "*.egg-info", ".numba_cache"))
        else:
            shutil.copy2(src, dest / name)


def _run_tests(copy, tests, python, timeout):
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy / "src")
    env["NUMBA_CACHE_DIR"] = str(copy / ".numba")     # every copy compiles its own
    env["MPLBACKEND"] = "Agg"
    present = [t for t in tests if (copy / t).exists()]
    if not present:
        return None, "none of its test files exist: " + ", ".join(tests)
    cmd = [python, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", *present]
    try:
        r = subprocess.run(cmd, cwd=copy, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired:
        return False, f"timed out after {timeout} s (counted as caught: the run did not pass)"
    last = (r.stdout.strip().splitlines() or [""])[-1]
    return r.returncode == 0, last


def run_mutant(m, python, timeout):
    """``(verdict, detail, seconds)`` for mutant ``m``."""
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix=f"mutant-{m.id}-") as tmp:
        copy = Path(tmp)
        _copy_repo(copy)
        target = copy / m.path
        text = target.read_text(encoding="utf-8") if target.exists() else ""
        count = text.count(m.find)
        if count != 1:
            return "stale", f"snippet found {count} times in {m.path}", 0.0
        target.write_text(text.replace(m.find, m.replace), encoding="utf-8")
        passed, detail = _run_tests(copy, m.tests, python, timeout)
    seconds = time.perf_counter() - t0
    if passed is None:
        return "stale", detail, seconds
    return ("survived" if passed else "caught"), detail, seconds


def baseline(tests, python, timeout):
    """The unmutated copy must pass every test file the mutants use."""
    with tempfile.TemporaryDirectory(prefix="mutant-baseline-") as tmp:
        copy = Path(tmp)
        _copy_repo(copy)
        return _run_tests(copy, tests, python, timeout)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2, help="mutants run at once (default 2)")
    ap.add_argument("--python", default=sys.executable, help="interpreter with the test deps")
    ap.add_argument("-k", dest="select", help="only mutants whose id contains this text")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--timeout", type=float, default=900, help="seconds per test run")
    ap.add_argument("--no-baseline", action="store_true", help="skip the unmutated run")
    args = ap.parse_args(argv)
    mutants = [m for m in MUTANTS if not args.select or args.select in m.id]
    if args.list:
        for m in mutants:
            print(f"{m.id:32} {m.path[len(PKG):] if m.path.startswith(PKG) else m.path}")
        return 0
    if not mutants:
        print("no mutant selected", file=sys.stderr)
        return 2
    if not args.no_baseline:
        tests = sorted({t for m in mutants for t in m.tests})
        ok, detail = baseline(tests, args.python, args.timeout)
        print(f"baseline (unmutated): {'pass' if ok else 'FAIL'}: {detail}", flush=True)
        if not ok:
            print("the unmutated tests fail: fix them before judging mutants", file=sys.stderr)
            return 1
    results = {}
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {m.id: pool.submit(run_mutant, m, args.python, args.timeout)
                   for m in mutants}
        for m in mutants:
            verdict, detail, seconds = futures[m.id].result()
            results[m.id] = verdict
            print(f"{verdict:9} {m.id:32} {seconds:6.0f} s  {detail}", flush=True)
    caught = sum(v == "caught" for v in results.values())
    survived = [k for k, v in results.items() if v == "survived"]
    stale = [k for k, v in results.items() if v == "stale"]
    print(f"\n{caught} caught, {len(survived)} survived, {len(stale)} stale "
          f"of {len(results)} mutants")
    for k in survived:
        print(f"  survived: {k}")
    for k in stale:
        print(f"  stale: {k}")
    return 0 if not survived and not stale else 1


if __name__ == "__main__":
    sys.exit(main())

"""The layout of the engine's parameter vector ``p``: one named offset per entry.

The compiled right-hand sides, the observer, the control laws, the ensembles and the
problem builder all read ``p`` through these names, never through bare indices
(numba folds module-level integers into constants, so the names cost nothing).
Nondimensional units as in :mod:`coulomb_tether.dynamics.equations`: lengths in
units of the reference length L0, time tau = Omega t, charge products in units of
``Q0 = Omega^2 L0^3 m1 m2 / ((m1 + m2) k_c)``.
"""

#: chief orbit radius / L0 (the gravitational parameter is RN^3)
RN = 0
#: Coulomb acceleration weight of craft 1, m2 / M
W1 = 1
#: Coulomb acceleration weight of craft 2, m1 / M
W2 = 2
#: reference charge product / Q0 (Debye compensation included)
Q_REF = 3
#: stiffness gain C1~ of the charge feedback (Debye compensation included)
C1 = 4
#: damping gain C2~ of the charge feedback (Debye compensation included)
C2 = 5
#: initial reference length / L0 (1: the length unit); L_ref(tau) follows the profile
L_REF = 6
#: L0 / lambda_d (0: vacuum)
INV_DEBYE = 7
#: 1.0 for the Yukawa screening law, 0.0 for the dissertation's (Eq. 4.2)
YUKAWA = 8
#: configuration code (radial 0, along-track 1, orbit-normal 2): selects the thrust
#: law and the observer's angles
CONFIG = 9
#: first of the three thruster gains K1~, K2~, K3~
GAINS = 10
#: first of the three inertial components of craft 1's perturbing acceleration
#: (units of Omega^2 L0)
PERTURB1 = 13
#: the same for craft 2
PERTURB2 = 16
#: reference profile code (:data:`coulomb_tether.profiles.KINDS`: 0 constant)
REF_KIND = 19
#: manoeuvre rate K_L (L0 per tau)
REF_RATE = 20
#: ramp start and end, or the smooth transition centres (tau)
REF_T0 = 21
REF_T1 = 22
#: smooth transition widths sigma (tau)
REF_SIG0 = 23
REF_SIG1 = 24
#: 1.0: the reference charge carries the L''_ref term (Eq. 8.11)
FEEDFORWARD = 25
#: 1.0: the controller divides its charge by the screening factor at L_ref(tau)
COMPENSATE = 26
#: charge-product limit q_max^2 / Q0 (0: no limit)
Q_MAX = 27
#: length of the parameter vector
NPARAM = 28
#: entries the lean (charge-only, vacuum) lane right-hand side reads: RN..L_REF
NLEAN = L_REF + 1

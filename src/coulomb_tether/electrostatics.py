"""Coulomb force between charged spheres: point charges and discretized shells (chapter 2).

SI units throughout: radii and distances in m, charges in C, forces in N, Debye
lengths in m (``math.inf`` for vacuum). Mesh sizes are the one exception: they are
given in degrees, as in the dissertation (Sec. 2.2).

Models
------
* Point charges (Eq. 2.6 in vacuum, Eq. 2.9 in plasma).
* Discretized spheres (Eq. 2.4, 2.5 in vacuum, Eq. 2.8 in plasma): each sphere's
  surface is cut into elements at polar angles ``psi`` (latitude, -90..90 deg) and
  ``theta`` (longitude, 0..360 deg); every element carries a point charge and the force
  is the vector sum over all element pairs.
* The continuum limit of the discretized model (two uniformly charged shells), by 1-D
  quadrature (:func:`shell_force`); in vacuum it is the point-charge force (shell
  theorem), with Yukawa screening it has the closed form of :func:`yukawa_shell_force`.

Element charges
---------------
Eq. 2.1-2.3 print the area element as ``r cos(psi) dtheta dpsi``; it is
``r^2 cos(psi) dtheta dpsi``, so ``dq = q cos(psi) dpsi dtheta / (4 pi)``. On a
discrete mesh the weights ``cos(psi_i)`` are scaled so that the element charges sum to
``q``: the mesh error is then pure geometry, and it tends to zero as the mesh is
refined (both derived in docs/dissertation-notes.md).

Screening
---------
``screening="dissertation"`` (default) applies the Debye factor as Eq. 2.7-2.9 write it:
``F = k_c q dq exp(-s/lambda_d) / s^2``. ``screening="yukawa"`` uses the gradient of the
screened potential ``k_c q exp(-s/lambda_d) / s``, which carries an extra factor
``(1 + s/lambda_d)`` (the Eq. 4.2 erratum in docs/dissertation-notes.md). Both reduce
to Coulomb's law as ``lambda_d -> inf``.

Sign convention
---------------
Sphere 1 sits at the origin and sphere 2 at distance ``d`` along the mesh's polar axis
(``+z``, the axis of Eq. 2.4); forces are the force *on sphere 2* along the line of
centres, positive when repulsive.
"""

import math
from dataclasses import dataclass

import numba
import numpy as np

from .constants import K_C
from .screening import SCREENINGS, debye_factor, screening_factor

__all__ = [
    "MESHES",
    "SCREENINGS",
    "PANELS",
    "SphereMesh",
    "SphereForce",
    "sphere_mesh",
    "debye_factor",
    "point_charge_force",
    "percent_error",
    "discretized_force",
    "axial_discretized_force",
    "sphere_force",
    "shell_force",
    "yukawa_shell_force",
    "mesh_error_study",
    "error_map",
]

#: Mesh kinds: ``"midpoint"`` (the dissertation's uniform psi, theta grid) and
#: ``"equal-area"`` (rings of equal area, centres uniform in sin(psi)).
MESHES = ("midpoint", "equal-area")

#: Axis ranges of the Fig. 2.6 panels: ``d / lambda_d`` and ``d / r`` (Sec. 2.3).
PANELS = {
    "a": {"d_over_lambda": (0.1, 1.0), "d_over_r": (2.5, 10.0)},
    "b": {"d_over_lambda": (0.1, 5.0), "d_over_r": (2.5, 10.0)},
}

_MODE = {"vacuum": 0, "dissertation": 1, "yukawa": 2}


def _check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} = {value!r}: expected one of {', '.join(choices)}")


def _mode(debye_length, screening):
    _check_choice("screening", screening, SCREENINGS)
    if not debye_length > 0.0:
        raise ValueError(f"debye_length = {debye_length!r}: must be positive (m)")
    if math.isinf(debye_length):
        return _MODE["vacuum"], 0.0
    return _MODE[screening], 1.0 / debye_length


# --------------------------------------------------------------------------- mesh


@dataclass(frozen=True)
class SphereMesh:
    """Rings and elements of a discretized sphere (Eq. 2.4).

    Attributes
    ----------
    radius : float, m
        Sphere radius.
    charge : float, C
        Total charge.
    psi : numpy.ndarray, rad
        Latitude of each ring's element centres, shape ``(n_psi,)``.
    theta : numpy.ndarray, rad
        Longitudes of the element centres, shape ``(n_theta,)``, same for every ring.
    ring_charge : numpy.ndarray, C
        Charge of each ring, shape ``(n_psi,)``; every element of ring ``i`` carries
        ``ring_charge[i] / n_theta``.
    """

    radius: float
    charge: float
    psi: np.ndarray
    theta: np.ndarray
    ring_charge: np.ndarray

    @property
    def n_elements(self):
        """Number of elements, ``n_psi * n_theta``."""
        return self.psi.size * self.theta.size

    def element_charges(self):
        """Element charges ``dq``, C, shape ``(n_psi * n_theta,)`` (ring-major)."""
        return np.repeat(self.ring_charge / self.theta.size, self.theta.size)

    def positions(self, centre=(0.0, 0.0, 0.0)):
        """Element positions, m, shape ``(n_psi * n_theta, 3)`` (Eq. 2.4), ring-major.

        Parameters
        ----------
        centre : array_like, m
            Position of the sphere's centre.
        """
        psi = self.psi[:, None]
        theta = self.theta[None, :]
        r = self.radius
        x = r * np.cos(psi) * np.cos(theta)
        y = r * np.cos(psi) * np.sin(theta)
        z = r * np.sin(psi) * np.ones_like(theta)
        p = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
        return p + np.asarray(centre, dtype=float)


def _mesh_counts(mesh_deg):
    if not (math.isfinite(mesh_deg) and 0.0 < mesh_deg <= 90.0):
        raise ValueError(f"mesh_deg = {mesh_deg!r}: must be in (0, 90] degrees")
    n_psi = max(1, int(round(180.0 / mesh_deg)))
    return n_psi, 2 * n_psi


def sphere_mesh(radius, charge, mesh_deg=10.0, *, mesh="midpoint", normalize=True):
    """Discretize a uniformly charged sphere (Eq. 2.1-2.4, with the corrected weights).

    Parameters
    ----------
    radius : float, m
        Sphere radius.
    charge : float, C
        Total charge ``q``; the element charges sum to it.
    mesh_deg : float, deg
        Mesh size ``d`` (``d psi = d theta``). ``180 / mesh_deg`` is rounded to the
        nearest integer ``n_psi``; the mesh actually used is ``180 / n_psi`` degrees
        in ``psi`` and in ``theta`` (``2 n_psi`` longitudes).
    mesh : {"midpoint", "equal-area"}
        ``"midpoint"``: centres at ``psi_i = -90 deg + (i + 1/2) d``,
        ``theta_j = (j + 1/2) d``, ring charge proportional to ``cos(psi_i)`` (Eq. 2.3).
        ``"equal-area"``: ring centres at the mid-points of ``n_psi`` bands of equal
        area (uniform in ``sin(psi)``), equal ring charges.
    normalize : bool
        Scale the element charges to sum to ``q`` (default). ``False`` keeps
        Eq. 2.3 literally, ``dq = q cos(psi_i) dpsi dtheta / (4 pi)``, whose midpoint
        sum exceeds ``q`` by the factor ``(dpsi/2) / sin(dpsi/2)``.

    Returns
    -------
    SphereMesh
    """
    _check_choice("mesh", mesh, MESHES)
    n_psi, n_theta = _mesh_counts(mesh_deg)
    step = math.pi / n_psi
    theta = (np.arange(n_theta) + 0.5) * step
    if mesh == "midpoint":
        psi = -0.5 * math.pi + (np.arange(n_psi) + 0.5) * step
        weight = np.cos(psi)
    else:
        psi = np.arcsin(-1.0 + (np.arange(n_psi) + 0.5) * (2.0 / n_psi))
        weight = np.ones(n_psi)
    if normalize or mesh == "equal-area":
        ring_charge = charge * weight / math.fsum(weight)
    else:
        ring_charge = charge * weight * step / 2.0  # Eq. 2.3 summed over theta
    return SphereMesh(float(radius), float(charge), psi, theta, ring_charge)


# --------------------------------------------------------------------------- point charges


def point_charge_force(q1, q2, d, debye_length=math.inf, screening="dissertation"):
    """Force between two point charges, on charge 2 along the line from 1 to 2.

    Eq. 2.6 in vacuum, Eq. 2.9 with Debye screening.

    Parameters
    ----------
    q1, q2 : float, C
        The charges.
    d : float, m
        Distance between them.
    debye_length : float, m
        Debye length ``lambda_d``; ``inf`` for vacuum.
    screening : {"dissertation", "yukawa"}
        Screening law (see :func:`debye_factor`).

    Returns
    -------
    float, N
        Positive when repulsive.
    """
    return K_C * q1 * q2 / d**2 * debye_factor(d, debye_length, screening)


def percent_error(point, discretized):
    """Percentage error of the point-charge model, Eq. 2.10.

    Parameters
    ----------
    point : float or numpy.ndarray, N
        Point-charge force ``F_p``.
    discretized : float or numpy.ndarray, N
        Discretized-model force ``F_d``.

    Returns
    -------
    float or numpy.ndarray, %
        ``(|F_p| - |F_d|) / |F_p| * 100``: negative where the discretized force is
        the larger.
    """
    point = np.abs(point)
    return (point - np.abs(discretized)) / point * 100.0


# --------------------------------------------------------------------------- kernels


@numba.njit(cache=True, inline="always")
def _screen(s, inv_lam, mode):
    """The screening factor at distance ``s`` for a :data:`_MODE` code (1 in vacuum)."""
    if mode == 0:
        return 1.0
    return screening_factor(s * inv_lam, mode == 2)


@numba.njit(cache=True)
def _pair_sum(p1, dq1, p2, dq2, inv_lam, mode):
    """Brute-force Eq. 2.5 / 2.8: force on the charges (p2, dq2), without k_c."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    for j in range(p2.shape[0]):
        gx = 0.0
        gy = 0.0
        gz = 0.0
        for i in range(p1.shape[0]):
            rx = p2[j, 0] - p1[i, 0]
            ry = p2[j, 1] - p1[i, 1]
            rz = p2[j, 2] - p1[i, 2]
            s2 = rx * rx + ry * ry + rz * rz
            s = math.sqrt(s2)
            c = dq1[i] * _screen(s, inv_lam, mode) / (s2 * s)
            gx += c * rx
            gy += c * ry
            gz += c * rz
        fx += dq2[j] * gx
        fy += dq2[j] * gy
        fz += dq2[j] * gz
    out = np.empty(3)
    out[0] = fx
    out[1] = fy
    out[2] = fz
    return out


@numba.njit(cache=True)
def _ring_sum(z1, a1, Q1, z2, a2, Q2, d, cos_m, w_m, inv_lam, mode):
    """Axial force on sphere 2 (without k_c) from ring pairs and azimuth differences.

    For two spheres on a common polar axis the elements of ring ``i`` (sphere 1,
    height ``z1``, radius ``a1``) and ring ``k`` (sphere 2) are separated by
    ``s^2 = dz^2 + a1^2 + a2^2 - 2 a1 a2 cos(m dtheta)``; each azimuth difference
    ``m`` occurs ``n_theta`` times, and ``m``, ``n_theta - m`` give the same distance,
    so the pair sum is ``sum_ik Q1_i Q2_k dz sum_m w_m f(s) / s^3`` with the
    multiplicities folded into ``w_m``.
    """
    total = 0.0
    for i in range(z1.size):
        for k in range(z2.size):
            dz = d + z2[k] - z1[i]
            base = dz * dz + a1[i] * a1[i] + a2[k] * a2[k]
            ab2 = 2.0 * a1[i] * a2[k]
            acc = 0.0
            if mode == 0:
                for m in range(cos_m.size):
                    s2 = base - ab2 * cos_m[m]
                    acc += w_m[m] / (s2 * math.sqrt(s2))
            else:
                yukawa = mode == 2
                for m in range(cos_m.size):
                    s2 = base - ab2 * cos_m[m]
                    s = math.sqrt(s2)
                    acc += w_m[m] * screening_factor(s * inv_lam, yukawa) / (s2 * s)
            total += Q1[i] * Q2[k] * dz * acc
    return total


@numba.njit(cache=True)
def _ring_sum_cells(z1, a1, Q1, z2, a2, Q2, d, cos_m, w_m, inv_lam, mode):
    """:func:`_ring_sum` for many cells: distance ``d[c]`` (m), ``inv_lam[c]`` (1/m)."""
    out = np.empty(d.size)
    for c in range(d.size):
        out[c] = _ring_sum(z1, a1, Q1, z2, a2, Q2, d[c], cos_m, w_m, inv_lam[c], mode)
    return out


def _azimuth_weights(n_theta):
    """Distinct azimuth differences ``m dtheta`` (m = 0..n_theta/2) and weights."""
    m = np.arange(n_theta // 2 + 1)
    mult = np.where((m == 0) | (2 * m == n_theta), 1.0, 2.0)
    return np.cos(m * (2.0 * math.pi / n_theta)), mult / n_theta


def _rings(mesh):
    return (
        mesh.radius * np.sin(mesh.psi),
        mesh.radius * np.cos(mesh.psi),
        np.ascontiguousarray(mesh.ring_charge),
    )


def _check_geometry(r1, r2, d):
    for name, value in (("r1", r1), ("r2", r2), ("d", d)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} = {value!r}: must be positive and finite (m)")
    if d <= r1 + r2:
        raise ValueError(f"d = {d!r}: spheres overlap (d must exceed r1 + r2 = {r1 + r2!r} m)")


def axial_discretized_force(
    r1, r2, d, q1, q2, debye_length=math.inf, mesh_deg=10.0, *, mesh="midpoint",
    screening="dissertation", normalize=True,
):
    """Discretized-sphere force for spheres on the mesh's common polar axis (fast).

    Eq. 2.5 (vacuum) or Eq. 2.8 (plasma) summed ring pair by ring pair
    (:func:`_ring_sum`): the cost is ``n_psi^2 (n_theta/2 + 1)`` instead of
    ``(n_psi n_theta)^2``. Same result as :func:`discretized_force` with
    ``separation=(0, 0, d)``, to rounding.

    Parameters
    ----------
    r1, r2 : float, m
        Sphere radii.
    d : float, m
        Centre-to-centre distance; sphere 2 sits at ``(0, 0, d)``.
    q1, q2 : float, C
        Total sphere charges.
    debye_length : float, m
        Debye length ``lambda_d``; ``inf`` for vacuum.
    mesh_deg : float, deg
        Mesh size (see :func:`sphere_mesh`), the same on both spheres.
    mesh : {"midpoint", "equal-area"}
        Mesh kind.
    normalize : bool
        Element charges sum to ``q`` (see :func:`sphere_mesh`).
    screening : {"dissertation", "yukawa"}
        Screening law.

    Returns
    -------
    float, N
        Force on sphere 2 along ``+z`` (positive when repulsive).
    """
    _check_geometry(r1, r2, d)
    mode, inv_lam = _mode(debye_length, screening)
    m1 = sphere_mesh(r1, q1, mesh_deg, mesh=mesh, normalize=normalize)
    m2 = sphere_mesh(r2, q2, mesh_deg, mesh=mesh, normalize=normalize)
    cos_m, w_m = _azimuth_weights(m1.theta.size)
    return K_C * _ring_sum(*_rings(m1), *_rings(m2), float(d), cos_m, w_m, inv_lam, mode)


def discretized_force(
    r1, r2, separation, q1, q2, debye_length=math.inf, mesh_deg=10.0, *,
    mesh="midpoint", screening="dissertation", engine="numba", normalize=True,
):
    """Discretized-sphere force vector for any placement (brute-force Eq. 2.5 / 2.8).

    Both meshes keep the orientation of Eq. 2.4 (polar axis ``+z``); sphere 2's
    centre sits at ``separation`` from sphere 1's.

    Parameters
    ----------
    r1, r2 : float, m
        Sphere radii.
    separation : array_like, m
        Vector from the centre of sphere 1 to the centre of sphere 2, shape ``(3,)``.
    q1, q2 : float, C
        Total sphere charges.
    debye_length : float, m
        Debye length ``lambda_d``; ``inf`` for vacuum.
    mesh_deg : float, deg
        Mesh size (see :func:`sphere_mesh`).
    mesh : {"midpoint", "equal-area"}
        Mesh kind.
    screening : {"dissertation", "yukawa"}
        Screening law.
    normalize : bool
        Element charges sum to ``q`` (see :func:`sphere_mesh`).
    engine : {"numba", "numpy"}
        Compiled loop, or a plain vectorised NumPy double sum (the reference of
        ``benchmarks/bench_electrostatics.py``).

    Returns
    -------
    numpy.ndarray, N
        Force on sphere 2, shape ``(3,)``.
    """
    sep = np.asarray(separation, dtype=float)
    if sep.shape != (3,) or not np.all(np.isfinite(sep)):
        raise ValueError(f"separation = {separation!r}: expected a finite 3-vector (m)")
    _check_geometry(r1, r2, float(np.linalg.norm(sep)))
    _check_choice("engine", engine, ("numba", "numpy"))
    mode, inv_lam = _mode(debye_length, screening)
    m1 = sphere_mesh(r1, q1, mesh_deg, mesh=mesh, normalize=normalize)
    m2 = sphere_mesh(r2, q2, mesh_deg, mesh=mesh, normalize=normalize)
    p1, dq1 = m1.positions(), m1.element_charges()
    p2, dq2 = m2.positions(sep), m2.element_charges()
    if engine == "numba":
        return K_C * _pair_sum(p1, dq1, p2, dq2, inv_lam, mode)
    return K_C * _numpy_pair_sum(p1, dq1, p2, dq2, inv_lam, mode)


def _numpy_pair_sum(p1, dq1, p2, dq2, inv_lam, mode):
    """Plain vectorised NumPy double sum over all element pairs (no k_c)."""
    r = p2[None, :, :] - p1[:, None, :]
    s = np.sqrt(np.einsum("ijk,ijk->ij", r, r))
    c = np.outer(dq1, dq2) / s**3
    if mode != 0:
        c = c * debye_factor(s, 1.0 / inv_lam, "yukawa" if mode == 2 else "dissertation")
    return np.einsum("ij,ijk->k", c, r)


# --------------------------------------------------------------------------- continuum


def yukawa_shell_force(r1, r2, d, q1, q2, debye_length):
    """Exact force between two uniformly charged shells with Yukawa screening.

    The screened potential outside a shell is that of a point charge
    ``q sinh(r/lambda_d) / (r/lambda_d)`` at its centre, so the force is the
    point-charge Yukawa force scaled by ``S1 S2``, ``S = sinh(x)/x``, ``x = r/lambda_d``.

    Parameters
    ----------
    r1, r2 : float, m
        Shell radii.
    d : float, m
        Centre-to-centre distance, ``d > r1 + r2``.
    q1, q2 : float, C
        Shell charges.
    debye_length : float, m
        Debye length ``lambda_d``.

    Returns
    -------
    float, N
        Force on shell 2 along the line of centres (positive when repulsive).
    """

    def s(x):
        return math.sinh(x) / x if x > 0.0 else 1.0

    return (
        point_charge_force(q1, q2, d, debye_length, "yukawa")
        * s(r1 / debye_length)
        * s(r2 / debye_length)
    )


def _pair_potential(s, inv_lam, mode):
    """Potential U(s) with -U'(s) = screened force law f(s), no k_c."""
    from scipy.special import exp1

    if mode == 0:
        return 1.0 / s
    if mode == 2:
        return math.exp(-s * inv_lam) / s
    # integral_s^inf exp(-t/l) / t^2 dt
    return math.exp(-s * inv_lam) / s - inv_lam * exp1(s * inv_lam)


def shell_force(r1, r2, d, q1, q2, debye_length=math.inf, screening="dissertation"):
    """Continuum limit of the discretized model: two uniformly charged shells.

    With a central pair force ``f(s) = -U'(s)``, the interaction energy of two shells
    is ``W(D) = N(D) / (4 r1 r2 D)``, ``N(D) = sum_{+-,+-} +-K(D +- r2 +- r1)``, with
    ``K'' = s U(s)`` (the 1-D shell average, applied twice), and the force is
    ``-dW/dD``. ``K`` and ``K'`` come from adaptive quadrature, so this is the
    "exact" value that the discretized model of Eq. 2.8 converges to as the mesh is
    refined. In vacuum it equals Eq. 2.6 (shell theorem).

    Parameters
    ----------
    r1, r2 : float, m
        Shell radii.
    d : float, m
        Centre-to-centre distance, ``d > r1 + r2``.
    q1, q2 : float, C
        Shell charges.
    debye_length : float, m
        Debye length ``lambda_d``; ``inf`` for vacuum.
    screening : {"dissertation", "yukawa"}
        Screening law.

    Returns
    -------
    float, N
        Force on shell 2 along the line of centres (positive when repulsive).
    """
    from scipy.integrate import quad

    _check_geometry(r1, r2, d)
    mode, inv_lam = _mode(debye_length, screening)
    if mode == 0:
        return point_charge_force(q1, q2, d)
    x0 = d - r1 - r2  # all arguments lie in [x0, d + r1 + r2]

    def g(s):
        return s * _pair_potential(s, inv_lam, mode)

    # K'(x) = G(x) = int_x0^x g,  K(x) = int_x0^x (x - s) g(s) ds  (the linear terms
    # dropped by starting at x0 cancel in the four-term difference N).
    def G(x):
        return quad(g, x0, x, epsabs=0.0, epsrel=1e-13, limit=200)[0] if x > x0 else 0.0

    def K(x):
        if x <= x0:
            return 0.0
        return quad(lambda s: (x - s) * g(s), x0, x, epsabs=0.0, epsrel=1e-13, limit=200)[0]

    args = [(d + r2 + r1, 1.0), (d + r2 - r1, -1.0), (d - r2 + r1, -1.0), (d - r2 - r1, 1.0)]
    n = sum(sign * K(x) for x, sign in args)
    dn = sum(sign * G(x) for x, sign in args)
    dw = (dn * d - n) / (4.0 * r1 * r2 * d * d)
    return -K_C * q1 * q2 * dw


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class SphereForce:
    """Forces on sphere 2 along the line of centres, discretized and point-charge.

    Attributes
    ----------
    discretized : float, N
        Discretized-sphere force ``F_d`` (Eq. 2.5 / 2.8).
    point : float, N
        Point-charge force ``F_p`` (Eq. 2.6 / 2.9).
    error_percent : float, %
        Eq. 2.10, ``(|F_p| - |F_d|) / |F_p| * 100``.
    mesh_deg : float, deg
        The mesh size actually used (``180 / n_psi``).
    n_elements : int
        Elements per sphere.
    """

    discretized: float
    point: float
    error_percent: float
    mesh_deg: float
    n_elements: int

    def to_dict(self):
        """``{"discretized": N, "point": N, "error_percent": %}``."""
        return {
            "discretized": self.discretized,
            "point": self.point,
            "error_percent": self.error_percent,
        }


def sphere_force(
    r1, r2, d, q1, q2, debye_length=math.inf, mesh_deg=10.0, *, mesh="midpoint",
    screening="dissertation", normalize=True,
):
    """Discretized-sphere and point-charge forces between two uniformly charged spheres.

    Parameters
    ----------
    r1, r2 : float, m
        Sphere radii.
    d : float, m
        Centre-to-centre distance, ``d > r1 + r2``.
    q1, q2 : float, C
        Total sphere charges.
    debye_length : float, m
        Debye length ``lambda_d``; ``inf`` (default) for vacuum.
    mesh_deg : float, deg
        Mesh size (see :func:`sphere_mesh`); 10 deg as chosen in Sec. 2.2.
    mesh : {"midpoint", "equal-area"}
        Mesh kind.
    screening : {"dissertation", "yukawa"}
        Screening law (see the module docstring).
    normalize : bool
        Element charges sum to ``q`` (default); ``False`` for Eq. 2.3 literally.

    Returns
    -------
    SphereForce
        Forces on sphere 2 along the line of centres (N) and the Eq. 2.10 error (%).
    """
    f_d = axial_discretized_force(
        r1, r2, d, q1, q2, debye_length, mesh_deg, mesh=mesh, screening=screening,
        normalize=normalize,
    )
    f_p = point_charge_force(q1, q2, d, debye_length, screening)
    n_psi, n_theta = _mesh_counts(mesh_deg)
    return SphereForce(
        discretized=float(f_d),
        point=float(f_p),
        error_percent=float(percent_error(f_p, f_d)),
        mesh_deg=180.0 / n_psi,
        n_elements=n_psi * n_theta,
    )


#: Default mesh sizes of the Fig. 2.4 study, deg (each divides 180).
MESH_STUDY_DEG = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 9.0, 10.0, 12.0, 15.0, 18.0, 20.0, 30.0)


def mesh_error_study(
    mesh_deg=MESH_STUDY_DEG, *, r1=1.0, r2=1.0, d=3.0, q1=1e-6, q2=1e-6,
    mesh="midpoint", normalize=True,
):
    """Fig. 2.4: Eq. 2.10 error of the discretized model in vacuum against mesh size.

    In vacuum the point-charge force is exact (shell theorem), so the error is pure
    discretization error and tends to zero with the mesh size.

    Parameters
    ----------
    mesh_deg : sequence of float, deg
        Mesh sizes.
    r1, r2 : float, m
        Sphere radii (the dissertation does not give its test spheres; default two
        1 m spheres).
    d : float, m
        Centre-to-centre distance (default 3 m, i.e. ``d / r = 3``).
    q1, q2 : float, C
        Sphere charges (the error does not depend on them).
    mesh : {"midpoint", "equal-area"}
        Mesh kind.
    normalize : bool
        Element charges sum to ``q`` (default); ``False`` for Eq. 2.3 literally.

    Returns
    -------
    xarray.Dataset
        Dimension ``mesh_deg`` (deg); variables ``error_percent`` (%),
        ``discretized`` and ``point`` (N), ``n_elements``.
    """
    import xarray as xr

    res = [
        sphere_force(r1, r2, d, q1, q2, math.inf, m, mesh=mesh, normalize=normalize)
        for m in mesh_deg
    ]
    used = np.array([r.mesh_deg for r in res])
    ds = xr.Dataset(
        {
            "error_percent": ("mesh_deg", [r.error_percent for r in res], {
                "units": "%", "long_name": "Eq. 2.10 error of the point-charge model"}),
            "discretized": ("mesh_deg", [r.discretized for r in res], {
                "units": "N", "long_name": "discretized-sphere force on sphere 2"}),
            "point": ("mesh_deg", [r.point for r in res], {
                "units": "N", "long_name": "point-charge force on sphere 2"}),
            "n_elements": ("mesh_deg", [r.n_elements for r in res], {
                "units": "1", "long_name": "elements per sphere"}),
        },
        coords={"mesh_deg": ("mesh_deg", used, {"units": "deg", "long_name": "mesh size"})},
        attrs={
            "title": "Fig. 2.4: discretized-sphere error in vacuum against mesh size",
            "r1_m": float(r1), "r2_m": float(r2), "d_m": float(d),
            "q1_C": float(q1), "q2_C": float(q2), "mesh": mesh,
            "normalize": int(bool(normalize)),
        },
    )
    return ds


def error_map(
    panel="a", *, n=41, mesh_deg=10.0, d_over_lambda=None, d_over_r=None, radius=1.0,
    q1=1e-6, q2=1e-6, mesh="midpoint", screening="dissertation", exact=False,
):
    """Fig. 2.6: Eq. 2.10 error over ``d / lambda_d`` and ``d / r`` (two equal spheres).

    Parameters
    ----------
    panel : {"a", "b"}
        Axis ranges of Fig. 2.6(a) (``d / lambda_d`` 0.1..1) or (b) (0.1..5); ``d / r``
        from 2.5 to 10 in both (the dissertation does not state it; below 2.5 the
        facing rings of a 10 deg mesh are too close for the mesh to resolve).
    n : int
        Grid points along each axis.
    mesh_deg : float, deg
        Mesh size (see :func:`sphere_mesh`).
    d_over_lambda, d_over_r : tuple of float, optional
        ``(min, max)`` overriding the panel's ranges (dimensionless).
    radius : float, m
        Radius ``r`` of both spheres (the error depends only on the ratios).
    q1, q2 : float, C
        Sphere charges (the error does not depend on them).
    mesh : {"midpoint", "equal-area"}
        Mesh kind.
    screening : {"dissertation", "yukawa"}
        Screening law.
    exact : bool
        Also compute the continuum limit (:func:`shell_force`, 1-D quadrature per
        cell, slower): variables ``shell`` (N) and ``error_exact_percent`` (%, Eq. 2.10
        with ``F_d`` replaced by the exact shell force).

    Returns
    -------
    xarray.Dataset
        Dimensions ``d_over_r``, ``d_over_lambda``; variables ``error_percent`` (%),
        ``discretized`` and ``point`` (N, force on sphere 2), ``d`` and
        ``debye_length`` (m).
    """
    import xarray as xr

    _check_choice("panel", panel, tuple(PANELS))
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise ValueError(f"n = {n!r}: must be an integer >= 2")
    _check_choice("screening", screening, SCREENINGS)
    lo_l, hi_l = d_over_lambda or PANELS[panel]["d_over_lambda"]
    lo_r, hi_r = d_over_r or PANELS[panel]["d_over_r"]
    if not (0.0 < lo_l < hi_l and math.isfinite(hi_l)):
        raise ValueError(f"d_over_lambda = {(lo_l, hi_l)!r}: need 0 < min < max")
    if not (2.0 < lo_r < hi_r and math.isfinite(hi_r)):
        raise ValueError(f"d_over_r = {(lo_r, hi_r)!r}: need 2 < min < max (no overlap)")
    x_l = np.linspace(lo_l, hi_l, n)
    x_r = np.linspace(lo_r, hi_r, n)
    dd, ll = np.meshgrid(x_r * radius, x_l, indexing="ij")
    debye = dd / ll
    m = sphere_mesh(radius, q1, mesh_deg, mesh=mesh)
    m2 = sphere_mesh(radius, q2, mesh_deg, mesh=mesh)
    cos_m, w_m = _azimuth_weights(m.theta.size)
    f_d = K_C * _ring_sum_cells(
        *_rings(m), *_rings(m2), dd.ravel(), cos_m, w_m, (1.0 / debye).ravel(),
        _MODE[screening],
    ).reshape(dd.shape)
    f_p = point_charge_force(q1, q2, dd, debye, screening)
    dims = ("d_over_r", "d_over_lambda")
    extra = {}
    if exact:
        shell = np.vectorize(
            lambda d, lam: shell_force(radius, radius, d, q1, q2, lam, screening)
        )(dd, debye)
        extra = {
            "shell": (dims, shell, {
                "units": "N", "long_name": "continuum (exact shell) force on sphere 2"}),
            "error_exact_percent": (dims, percent_error(f_p, shell), {
                "units": "%", "long_name": "Eq. 2.10 error against the exact shells"}),
        }
    return xr.Dataset(
        {
            **extra,
            "error_percent": (dims, percent_error(f_p, f_d), {
                "units": "%", "long_name": "Eq. 2.10 error of the point-charge model"}),
            "discretized": (dims, f_d, {
                "units": "N", "long_name": "discretized-sphere force on sphere 2"}),
            "point": (dims, f_p, {"units": "N", "long_name": "point-charge force"}),
            "d": (dims, dd, {"units": "m", "long_name": "centre-to-centre distance"}),
            "debye_length": (dims, debye, {"units": "m", "long_name": "Debye length"}),
        },
        coords={
            "d_over_r": ("d_over_r", x_r, {"units": "1", "long_name": "d / r"}),
            "d_over_lambda": ("d_over_lambda", x_l, {
                "units": "1", "long_name": "d / lambda_d"}),
        },
        attrs={
            "title": f"Fig. 2.6({panel}): point-charge vs discretized-sphere error",
            "panel": panel, "radius_m": float(radius), "q1_C": float(q1),
            "q2_C": float(q2), "mesh_deg": 180.0 / m.psi.size, "mesh": mesh,
            "screening": screening,
        },
    )

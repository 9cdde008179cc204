"""Report entries for chapter 2: the mesh study (Fig. 2.4) and the error maps (Fig. 2.6)."""

import math

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ... import electrostatics as es  # noqa: E402
from ...figures.electrostatics import plot_error_map, plot_mesh_study  # noqa: E402
from ..registry import Digits, Figure, Monotone, Row, Section, Within, entry  # noqa: E402

#: The Fig. 2.4 test setup used here (the dissertation does not state its own).
R, D_OVER_R = 1.0, 3.0


@entry("fig-2.4", title="Choice of discretization mesh (Fig. 2.4)", chapter=2, order=4.0)
def build_mesh_study(ctx):
    meshes = es.MESH_STUDY_DEG if ctx.full else (2.0, 3.0, 5.0, 6.0, 10.0, 15.0, 20.0, 30.0)
    ds = es.mesh_error_study(meshes, r1=R, r2=R, d=D_OVER_R * R)
    err = ds["error_percent"]
    e10 = abs(float(err.sel(mesh_deg=10.0)))
    raw10 = abs(es.sphere_force(R, R, D_OVER_R * R, 1e-6, 1e-6, normalize=False).error_percent)
    e_fine = abs(float(err.isel(mesh_deg=0)))
    m_fine = float(ds.mesh_deg[0])
    e5 = abs(float(err.sel(mesh_deg=5.0)))
    order = math.log2(e10 / e5)
    largest_ok = max(float(m) for m, e in zip(ds.mesh_deg.values, err.values) if abs(e) < 1.0)

    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    plot_mesh_study(ds, ax=ax)
    rows = [
        Row("10 deg mesh: vacuum error (Eq. 2.10) within the 1 % acceptance",
            "below 1 %", f"{e10:.3f} %", Within(hi=1.0, unit="%"), None, e10,
            "two 1 m spheres at d/r = 3 with element charges summing to q (the printed "
            "Eq. 2.1-2.3 area element lacks cos(psi)); the dissertation's test spheres are "
            "not stated"),
        Row("10 deg mesh: vacuum error (Eq. 2.10), element charges scaled to q", "0.46 %",
            f"{e10:.3f} %", Digits("%"), "0.46", e10,
            "the quoted error depends on the unstated test geometry (sphere radii and "
            "separation); here d/r = 3"),
        Row("10 deg mesh, Eq. 2.3 weights taken literally (not scaled to q)", "0.46 %",
            f"{raw10:.3f} %", Digits("%"), "0.46", raw10,
            "the unscaled midpoint weights add about 2 (dpsi^2 / 24) = 0.25 %; "
            "the dissertation's own mesh is not described further"),
        Row("error tends to zero as the mesh is refined (shell theorem): order",
            "(not stated; midpoint rule: 2)",
            f"{e_fine:.2g} % at {m_fine:g} deg; order {order:.3f} from 10 and 5 deg",
            Digits(), "2.0", order,
            "the observed order log2(e(10 deg) / e(5 deg)) against the midpoint rule's 2"),
        Row("largest mesh under 1 % at d/r = 3", "10 deg chosen", f"{largest_ok:g} deg",
            note="10 deg keeps a margin; the error grows as the spheres approach"),
    ]
    text = (
        "<p>Two uniformly charged spheres in vacuum attract exactly like point charges "
        "(shell theorem), so the Eq. 2.10 error of the discretized model (Eq. 2.4, 2.5) "
        "is pure discretization error. With element charges proportional to "
        "cos(psi) and scaled to sum to q (a correction of Eq. 2.1-2.3: the area element is "
        "r<sup>2</sup> cos(psi) dpsi dtheta) the error falls at second order in the mesh "
        f"size; at 10 deg it is {e10:.3f} % for two 1 m spheres 3 m apart, well within "
        "the 1 % acceptance of Sec. 2.2 and below the quoted 0.46 %.</p>"
    )
    return Section(figures=[Figure("Fig. 2.4", "Percentage error of the point-charge model "
                                   "against the discretized surface model in vacuum, for "
                                   "different mesh sizes (two 1 m spheres, d/r = 3).", fig)],
                   rows=rows, text=text)


@entry("fig-2.6", title="Point charge vs discretized spheres under Debye screening "
       "(Fig. 2.6)", chapter=2, order=6.0)
def build_error_maps(ctx):
    n = 101 if ctx.full else 41
    maps = {p: es.error_map(p, n=n, mesh_deg=10.0) for p in ("a", "b")}
    a, b = maps["a"]["error_percent"], maps["b"]["error_percent"]
    a_far = float(a.sel(d_over_r=10.0, d_over_lambda=1.0))
    b_min = float(b.min())
    corner = b.where(b == b.min(), drop=True)
    c_r, c_l = float(corner.d_over_r[0]), float(corner.d_over_lambda[0])
    # is the large error physics or mesh? compare with the continuum (exact shells)
    exact = es.shell_force(1.0, 1.0, c_r, 1e-6, 1e-6, c_r / c_l)
    e_exact = float(es.percent_error(es.point_charge_force(1e-6, 1e-6, c_r, c_r / c_l), exact))
    # monotone growth with d / lambda_d along every d / r
    grows = bool((b.diff("d_over_lambda") < 0).all())

    fig, axs = plt.subplots(1, 2, figsize=(12.0, 4.5))
    for ax, (p, ds) in zip(axs, maps.items()):
        plot_error_map(ds, ax=ax)
        ax.set_title(f"({p}) d/lambda_d from {float(ds.d_over_lambda[0]):g} to "
                     f"{float(ds.d_over_lambda[-1]):g}")
    fig.tight_layout()

    rows = [
        Row("Fig. 2.6(a): negligible difference at large d/r, even at d/lambda_d = 1",
            "insignificant", f"{a_far:.2f} % at d/r = 10, d/lambda_d = 1",
            Within(-1.0, 1.0, "%", "the 1 % acceptance of Sec. 2.2"), None, a_far,
            "insignificant is read as within the 1 % acceptance the dissertation uses for "
            "the mesh; d/r = 10 is the edge of the assumed range"),
        Row("discretized force higher than point-charge force in plasma",
            "F_d > F_p everywhere",
            f"error from {float(b.min()):.4g} % to {float(b.max()):.3g} %",
            Within(hi=0.0, unit="%", why="largest Eq. 2.10 error over map (b)"), None,
            float(b.max()), "Eq. 2.10 is negative where F_d > F_p"),
        Row("Fig. 2.6(b): more than 100 % far beyond the Debye length at low d/r",
            "> 100 %", f"{b_min:.4g} % at d/r = {c_r:g}, d/lambda_d = {c_l:g}",
            Within(lo=100.0, unit="%", why="|error| at the corner"), None, abs(b_min)),
        Row("same corner, continuum limit (exact shells, no mesh)", "-",
            f"{e_exact:.4g} %",
            note="the large error is physical, not a mesh artefact (10 deg mesh within "
            f"{abs(b_min - e_exact):.2g} points)"),
        Row("|error| falls as d/lambda_d grows (Sec. 2.3: 'considerable when d/lambda_d "
            "is low')", "decreasing in d/lambda_d",
            "monotone growth" if grows else "not monotone",
            Monotone("decreasing", axis=list(b.dims).index("d_over_lambda"),
                     what="of |error| along d/lambda_d at every d/r of map (b)"),
            None, np.abs(b.values),
            "Sec. 2.3 and 2.4 prose reads inverted; the figures' own statement for "
            "panel (b) agrees with the computation: the error grows with d/lambda_d"),
        Row("both maps, 10 deg mesh", "-", f"{n} x {n} cells each",
            note="d/r from 2.5 to 10 assumed (the range is not stated); two equal spheres"),
    ]
    text = (
        "<p>Eq. 2.8 (each element pair screened by exp(-s/lambda_d), as the dissertation "
        "writes it; the Yukawa gradient with its extra (1 + s/lambda_d) is available as "
        "<code>screening=\"yukawa\"</code>) against the point-charge force Eq. 2.9, for "
        "two equal spheres on a 10 deg mesh. The error of Eq. 2.10 is negative "
        "everywhere: the facing surfaces lie well within the Debye length while the "
        "centres do not, so the discretized force is the larger, and the gap grows with "
        "d/lambda_d and as the spheres approach. Where Sec. 2.3 says the difference is "
        "considerable when d/lambda_d is <em>low</em>, and Sec. 2.4 that the point "
        "charge fails when the Debye length is comparable to or <em>greater</em> than the "
        "separation, the computation (and the text's own description of panel b) shows "
        "the opposite trend: the model fails when the Debye length is short compared "
        "with the separation.</p>"
    )
    return Section(
        figures=[Figure("Fig. 2.6", "Percentage error (Eq. 2.10) of the point-charge model "
                        "against the discretized surface model for two equal spheres under "
                        "plasma screening: (a) d/lambda_d from 0.1 to 1, (b) from 0.1 to 5.",
                        fig)],
        rows=rows, text=text,
    )

#!/usr/bin/python3
"""Checks cases/ergunBed against Ergun's equation and the fluidised bed's weight
(CFDEMcoupling ErgunTestMPI, references.md section 5).

1. The bed at the end of settling (the lagrangian output at settleTime): N spheres, solid
   volume Vs = sum(pi d^3/6); the solid fraction profile phi(z) over the cross-section A
   (the inlet patch's area, from constant/polyMesh: the wall is a polygon); the bed height
   L = the height where phi falls to half its bulk value, and the mean voidage
   eps = 1 - Vs / (A L). (The bulk voidage, 1 - mean phi between 2 d above the floor and
   2 d below the surface, is printed too.)
2. Per inlet step: dp = (p_inlet - p_outlet) rho_f from the patch area averages
   (postProcessing/pressureDrop, outletPressure), averaged over the second half of the
   step (the tutorial's probes, cell values near the bottom and top, are printed too);
   - below U_mf: against Ergun, dp = L [150 mu U (1-eps)^2 / (eps^3 d^2)
     + 1.75 rho_f U^2 (1-eps) / (eps^3 d)] with the measured eps and L (and, for
     comparison only, the tutorial script's eps = 0.451335, L = 0.0156 m);
   - above U_mf: against the bed weight per area, N V_p (rho_p - rho_f) g / A;
   U_mf: where Ergun (measured eps, L) reaches the bed weight; steps within 10 % of U_mf
   are reported but not judged (the bed is neither fixed nor fluidised there).
3. ergunBed.png: dp against U with the Ergun lines, the plateau and U_mf; dp(t); phi(z).

    check.py [--case DIR] [--tol 0.13] [--weight-tol 0.03]

Exit status 0: every judged step within the tolerance; 1: one is not; 2: missing data.
"""
import argparse
import math
import os
import re
import sys

import numpy as np

ROOT = os.environ.get("DEM_ROOT") or os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", "..")
sys.path.insert(0, os.path.join(ROOT, "etc", "python"))
from demcase import foam  # noqa: E402
from demcase.references import ergun, ergun_velocity  # noqa: E402

TUTORIAL_EPS = 0.451335
TUTORIAL_L = 0.0156
# The measured figures (tests/cases.rs has the same limits): below U_mf 9.35 % from Ergun
# (short variant, Allrun -test, with multi-rate steps; 11.0 % before them, 7.56 % before the
# second-order dashpot of issue 12: each code settles another packing of about the same
# voidage; ./sweep's settings give 9.2-11.6 %; the looser ring of cell columns along the wall
# accounts for about 2 points of it, the parallel-channel line; between two probes inside
# the bed, against Ergun on that slab's voidage, the error is 2.34 %: the bed's surface layer
# (README) makes most of the rest), above U_mf 2.1 % from the bed weight (0.03-2.9 % over
# ./sweep; the full bed 1.5 %).
# Wider than 2-3 times the figures, because:
# below U_mf 13 %, 1.2 times the figure: the error is the model's (the cell-centre voidage
# on cells of about 3 d), not noise, much the same at every resolution setting of ./sweep
# (7.5 to 11.4 % before the dashpot change), and Ergun's correlation itself is good to
# about 10 %;
# above U_mf 3 %: the fluidised bed's pressure drop is the bed's weight whatever the drag
# law, up to the noise of the fluidised bed (+-20 Pa on 170 Pa, averaged over the step):
# ./sweep's settings give 0.03 to 2.2 %.
ERGUN_TOL = 0.13
WEIGHT_TOL = 0.03


def fail(message):
    print("check.py: " + message, file=sys.stderr)
    sys.exit(2)


def lagrangian(case, time):
    folder = os.path.join(case, time, "lagrangian", "dem")
    x = foam.positions(os.path.join(folder, "positions"))
    d = foam.lagrangian_field(os.path.join(folder, "d"))[:, 0]
    if len(d) != len(x):
        fail("%s: %d positions, %d diameters" % (folder, len(x), len(d)))
    return x, d


def solid_profile(z, r, area, dz):
    """Solid fraction in slabs of height dz from z = 0: exact sphere slices."""
    top = (z + r).max()
    edges = np.arange(0.0, top + dz, dz)

    def below(h):  # volume of each sphere below the heights h (one row a sphere)
        s = np.clip(h[None, :] - (z - r)[:, None], 0.0, (2 * r)[:, None])
        return math.pi * s * s * (3 * r[:, None] - s) / 3.0

    cumulative = below(edges).sum(0)
    return edges, np.diff(cumulative) / (area * dz)


def bed(z, r, area, d):
    """Height (phi = half its bulk value) and bulk solid fraction, by a few iterations."""
    dz = 0.02 * d
    edges, phi = solid_profile(z, r, area, dz)
    mid = 0.5 * (edges[1:] + edges[:-1])
    top = z.max()
    for _ in range(5):
        inner = (mid > 2 * d) & (mid < top - 2 * d)
        bulk = phi[inner].mean()
        above = np.nonzero(phi >= 0.5 * bulk)[0]
        top = mid[above[-1]]
    return top, bulk, mid, phi


def zone_ergun(U, zones, L, d, mu, rho):
    """Ergun over the bed as parallel channels, one per zone of (area, voidage): the same
    pressure gradient G = dp/L through each, the zones' superficial flows adding up to U
    times the total area (exact for a bed uniform in z whose flow has no cross-flow: the
    fluid of an unresolved CFD-DEM sees each cell column's voidage, and a looser ring of
    columns along the wall carries more of the flow). Returns dp, Pa."""
    from scipy.optimize import brentq
    area = sum(a for a, _ in zones)

    def flow(G):
        total = 0.0
        for a, eps in zones:
            # G = A u + B u^2 for each zone's superficial u
            A = 150 * mu * (1 - eps) ** 2 / (eps ** 3 * d * d)
            B = 1.75 * rho * (1 - eps) / (eps ** 3 * d)
            total += a * (-A + math.sqrt(A * A + 4 * B * G)) / (2 * B)
        return total - U * area

    G_uniform = ergun(U, sum(a * e for a, e in zones) / area, 1.0, d, mu, rho)
    return L * brentq(flow, 1e-6 * G_uniform, 1e3 * G_uniform)


def zones_of(x, dia, half, area, L):
    """The voidage of the bed's core columns (|x|, |y| < half) and ring columns (the rest of
    the cross-section `area`) over the height L, the solid counted by centre as the solver's
    cell-centre voidage counts it, all of it as in the bed's mean voidage: [(area, eps)]."""
    vp = math.pi / 6 * dia ** 3
    core = (np.abs(x[:, 0]) < half) & (np.abs(x[:, 1]) < half)
    ring = ~core
    a_core = 4 * half * half
    a_ring = area - a_core
    return [(a_core, 1 - vp[core].sum() / (a_core * L)), (a_ring, 1 - vp[ring].sum() / (a_ring * L))]


def steps_of(case):
    """settleTime and the (U, start, end) of each inlet step, from system/caseParameters."""
    text = foam.case_file(case, "system", "caseParameters")
    settle = foam.scalar(text, "settleTime", "system/caseParameters")
    table = re.search(r"inletSteps\s*\((.*?)\)\s*;", text, flags=re.S).group(1)
    steps = [tuple(float(v) for v in row) for row in re.findall(foam.VECTOR, table)]
    return settle, steps


def series(case, name, filename):
    return foam.time_series(os.path.join(case, "postProcessing", name, "0", filename))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--case", default=os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--tol", type=float, default=ERGUN_TOL,
                        help="relative tolerance below U_mf (vs Ergun)")
    parser.add_argument("--weight-tol", type=float, default=WEIGHT_TOL,
                        help="relative tolerance above U_mf (vs the bed weight)")
    args = parser.parse_args()
    case = args.case
    tols = {"Ergun": args.tol, "bed weight": args.weight_tol}

    try:
        rho, nu = foam.transport(case)
        rho_p = foam.scalar(foam.case_file(case, "constant", "demProperties"), "density",
                            "constant/demProperties")
        g, _ = foam.gravity(case)
        settle, steps = steps_of(case)
        area = foam.patch_area(case, "inlet")
    except foam.FoamError as error:
        fail(str(error))
    mu = rho * nu

    # The bed at the end of settling
    times = [name for t, name in foam.times(case, has=os.path.join("lagrangian", "dem"))]
    at = min(times, key=lambda t: abs(float(t) - settle), default=None)
    if at is None or abs(float(at) - settle) > 1e-9:
        fail("no lagrangian output at settleTime %g" % settle)
    x, dia = lagrangian(case, at)
    if np.ptp(dia) > 0:
        fail("mono-disperse beds only (d from %g to %g)" % (dia.min(), dia.max()))
    d = dia[0]
    n = len(x)
    vs = (math.pi / 6 * dia ** 3).sum()
    L, bulk, mid, phi = bed(x[:, 2], 0.5 * dia, area, d)
    eps = 1 - vs / (area * L)
    weight = vs * (rho_p - rho) * g / area
    umf = ergun_velocity(weight, eps, L, d, mu, rho)
    half = foam.scalar(foam.case_file(case, "system", "caseParameters"), "coreHalfSide",
                       "system/caseParameters")
    zones = zones_of(x, dia, half, area, L)
    # The bed's interior, between two probes away from the inlet and the surface: the
    # voidage of that slab (exact sphere slices), against the pressure difference there
    params = foam.case_file(case, "system", "caseParameters")
    za, zb = [float(v) for v in re.search(r"interiorProbes\s*\(([^)]*)\)", params).group(1).split()]
    edges, slab_phi = solid_profile(x[:, 2], 0.5 * dia, area, 0.02 * d)
    centres = 0.5 * (edges[1:] + edges[:-1])
    eps_interior = 1 - slab_phi[(centres > za) & (centres < zb)].mean()
    print("ergunBed: interior probes at z = %.2f and %.2f mm, voidage between them %.4f"
          % (1e3 * za, 1e3 * zb, eps_interior))
    print("ergunBed: voidage of the core columns %.4f, of the ring columns along the wall %.4f "
          "(solid by centre, as the solver's cell voidage; the mean %.4f)"
          % (zones[0][1], zones[1][1], eps))
    umf_viscous = d * d * (rho_p - rho) * g / (150 * mu) * eps ** 3 / (1 - eps)
    dat = os.path.join(case, "postProcessing", "dem", "0", "dem.dat")
    ke = foam.time_series(dat) if os.path.exists(dat) else None

    print("ergunBed: cross-section A = %.6e m^2 (inlet patch; pi R^2 of the circle through "
          "its corners would be larger)" % area)
    print("ergunBed: bed at t = %s s: N = %d particles, d = %g m, solid volume %.6e m^3"
          % (at, n, d, vs))
    print("ergunBed: bed height L = %.5f m, mean voidage eps = %.4f (1 - Vs/(A L)); bulk "
          "voidage %.4f (2 d from the floor and the surface)" % (L, eps, 1 - bulk))
    if ke is not None:
        row = ke[np.argmin(abs(ke[:, 0] - settle))]
        print("ergunBed: kinetic energy at the end of settling %.3e J (%.3e J a particle)"
              % (row[3], row[3] / max(row[1], 1)))
    print("ergunBed: tutorial script for comparison: eps = %g, L = %g m" % (TUTORIAL_EPS, TUTORIAL_L))
    print("ergunBed: bed weight per area N V_p (rho_p - rho_f) g / A = %.2f Pa" % weight)
    umf_tutorial = d * d * (rho_p - rho) * g / (150 * mu) * TUTORIAL_EPS ** 3 / (1 - TUTORIAL_EPS)
    print("ergunBed: U_mf = %.5f m/s (Ergun = bed weight; viscous formula %.5f m/s; tutorial "
          "script %.5f m/s)" % (umf, umf_viscous, umf_tutorial))

    # Pressure drop per step
    try:
        pin = series(case, "pressureDrop", "surfaceFieldValue.dat")
        pout = series(case, "outletPressure", "surfaceFieldValue.dat")
        probes = series(case, "probes", "p")
    except foam.FoamError as error:
        fail(str(error))
    if len(pin) != len(pout) or len(pin) == 0:
        fail("pressureDrop and outletPressure have %d and %d rows" % (len(pin), len(pout)))
    t = pin[:, 0]
    dp = (pin[:, 1] - pout[:, 1]) * rho
    dp_probes = (probes[:, 1] - probes[:, -1]) * rho
    dp_interior = (probes[:, 2] - probes[:, 3]) * rho

    print()
    print("%-9s %10s %10s %10s %9s %10s   %s" % ("U m/s", "dp Pa", "probes Pa", "ref Pa",
                                                "error %", "tutorial", "judged against"))
    worst = {"Ergun": 0.0, "bed weight": 0.0}
    worst_zones = 0.0
    worst_interior = 0.0
    status = 0
    rows = []
    for u, t0, t1 in steps:
        window = (t > 0.5 * (t0 + t1)) & (t <= t1 + 1e-12)
        if not window.any():
            fail("no pressure data between %g and %g s" % (0.5 * (t0 + t1), t1))
        measured = dp[window].mean()
        pr = dp_probes[(probes[:, 0] > 0.5 * (t0 + t1)) & (probes[:, 0] <= t1 + 1e-12)].mean()
        tut = ergun(u, TUTORIAL_EPS, TUTORIAL_L, d, mu, rho)
        if abs(u - umf) <= 0.1 * umf:
            kind, ref = "none (within 10 % of U_mf)", min(ergun(u, eps, L, d, mu, rho), weight)
        elif u < umf:
            kind, ref = "Ergun", ergun(u, eps, L, d, mu, rho)
            by_zone = zone_ergun(u, zones, L, d, mu, rho)
            inner = dp_interior[(probes[:, 0] > 0.5 * (t0 + t1)) & (probes[:, 0] <= t1 + 1e-12)].mean()
            inner_ref = ergun(u, eps_interior, zb - za, d, mu, rho)
            worst_interior = max(worst_interior, abs(inner - inner_ref) / inner_ref)
            print("%-9g %10.2f %10s %10.2f %+8.2f %% %10s   Ergun between the interior probes"
                  % (u, inner, "", inner_ref, 100 * (inner - inner_ref) / inner_ref, ""))
            worst_zones = max(worst_zones, abs(measured - by_zone) / by_zone)
            print("%-9g %10.2f %10s %10.2f %+8.2f %% %10s   Ergun on core and ring as parallel "
                  "channels" % (u, measured, "", by_zone, 100 * (measured - by_zone) / by_zone, ""))
        else:
            kind, ref = "bed weight", weight
        error = (measured - ref) / ref
        verdict = ""
        if kind in worst:
            ok = abs(error) <= tols[kind]
            verdict = "PASS" if ok else "FAIL"
            status |= 0 if ok else 1
            worst[kind] = max(worst[kind], abs(error))
        rows.append((u, measured, pr, ref, kind))
        print("%-9g %10.2f %10.2f %10.2f %+8.2f %% %10.2f   %s %s"
              % (u, measured, pr, ref, 100 * error, tut, kind, verdict))
    print()
    for kind, where in (("Ergun", "below U_mf"), ("bed weight", "above U_mf")):
        judged = [r for r in rows if r[4] == kind]
        if judged:
            print("ergunBed: %d step(s) %s: largest error %.2f %% from %s (tolerance %g %%)"
                  % (len(judged), where, 100 * worst[kind], kind, 100 * tols[kind]))
        else:
            print("ergunBed: no step %s" % where)
            status = 1
    print("ergunBed: below U_mf against Ergun on the core and ring columns as parallel "
          "channels: largest error %.2f %%" % (100 * worst_zones))
    print("ergunBed: below U_mf between the interior probes against Ergun on their slab: "
          "largest error %.2f %%" % (100 * worst_interior))
    print("ergunBed check: %s" % ("PASS" if status == 0 else "FAIL"))

    plot(case, rows, t, dp, (eps, L, d, mu, rho), weight, umf, steps, mid, phi, bulk, L)
    return status


def plot(case, rows, t, dp, ergun_args, weight, umf, steps, mid, phi, bulk, L):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("check.py: no matplotlib: ergunBed.png not written")
        return
    eps, _, d, mu, rho = ergun_args
    fig, (a, b, c) = plt.subplots(1, 3, figsize=(15, 4.6),
                                  gridspec_kw={"width_ratios": [1.3, 1.3, 0.7]})
    umax = max(r[0] for r in rows) * 1.1
    U = np.linspace(0, umax, 200)
    a.plot(U, ergun(U, *ergun_args), "k-", label="Ergun, eps = %.4f, L = %.2f mm" % (eps, 1e3 * L))
    a.plot(U, ergun(U, TUTORIAL_EPS, TUTORIAL_L, d, mu, rho), "k:",
           label="Ergun, tutorial eps = %g, L = %g mm" % (TUTORIAL_EPS, 1e3 * TUTORIAL_L))
    a.axhline(weight, color="tab:red", ls="--", label="bed weight / A = %.1f Pa" % weight)
    a.axvline(umf, color="tab:gray", ls="-.", label="U_mf = %.4f m/s" % umf)
    a.plot([r[0] for r in rows], [r[1] for r in rows], "o", color="tab:blue",
           label="demPimpleFoam (patch averages)")
    a.plot([r[0] for r in rows], [r[2] for r in rows], "s", mfc="none", color="tab:blue",
           label="demPimpleFoam (tutorial's probes)")
    a.set_xlim(0, umax)
    a.set_ylim(0, 1.35 * weight)
    a.set_xlabel("superficial velocity U (m/s)")
    a.set_ylabel("pressure drop (Pa)")
    a.set_title("ergunBed: pressure drop across the bed")
    a.legend(fontsize=8, loc="lower right")
    b.plot(t, dp, "-", color="tab:blue", lw=1)
    for u, t0, t1 in steps:
        b.axvspan(0.5 * (t0 + t1), t1, color="tab:green", alpha=0.15)
    b.axhline(weight, color="tab:red", ls="--")
    b.set_ylim(0, 1.35 * weight)
    b.set_xlabel("t (s)")
    b.set_ylabel("(p_inlet - p_outlet) rho_f (Pa)")
    b.set_title("dp(t); shaded: averaging windows")
    c.plot(phi, 1e3 * mid, "-", color="tab:brown")
    c.axvline(bulk, color="k", ls=":", lw=1)
    c.axhline(1e3 * L, color="k", ls="--", lw=1)
    c.set_xlabel("solid fraction")
    c.set_ylabel("z (mm)")
    c.set_title("bed after settling")
    c.set_ylim(0, 1e3 * L * 1.4)
    fig.tight_layout()
    fig.savefig(os.path.join(case, "ergunBed.png"), dpi=110)
    print("check.py: wrote ergunBed.png")


if __name__ == "__main__":
    sys.exit(main())

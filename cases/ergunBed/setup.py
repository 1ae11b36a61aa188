#!/usr/bin/python3
"""Writes the variant-dependent files of cases/ergunBed (README.md):

    system/blockMeshDict        the cylinder as a 5-block O-grid (the tutorial's topology)
    system/caseParameters       endTime, inlet velocity table, probe points (#included by
                                system/controlDict and 0/U)
    constant/particlePositions  `particles ( ... );`, #included by constant/demProperties:
                                a jittered square lattice inside the cylinder

    setup.py full|test|volume [CASE]      (CASE: the case folder, default this script's)

full    the CFDEMcoupling ErgunTestMPI bed: 10000 spheres, R = 13.8 mm, H = 55.3 mm;
test    the short variant for the test suite: about 2000 spheres, R = 9.1 mm, H = 27.5 mm;
volume  the test mesh and particles, no inflow, a few steps (volumeCheck).

Deterministic (numpy's generator with a fixed seed).
"""
import math
import os
import sys

import numpy as np

case = os.path.dirname(os.path.abspath(__file__))

D = 1e-3            # particle diameter, m
SEED = 20261213

VARIANTS = {
    # R, H: cylinder radius and height (m); core: cells along a side of the O-grid's
    # square core (the ring has 4 core of them around); ring: cells from the core to the
    # wall; layers: cells in z; half: the core's half side over R; n: particles.
    # settle: s at rest; steps: (inlet velocity m/s, seconds held).
    "full": dict(R=13.8e-3, H=55.3e-3, core=4, ring=1, layers=14, half=0.6, n=10000,
                 settle=0.2,
                 steps=[(0.002, 0.025), (0.005, 0.025), (0.01, 0.025), (0.0125, 0.025),
                        (0.02, 0.05), (0.025, 0.05)]),
    "test": dict(R=9.1e-3, H=27.5e-3, core=4, ring=1, layers=11, half=0.55, n=2000,
                 settle=0.12,
                 steps=[(0.005, 0.02), (0.01, 0.02), (0.025, 0.04)]),
}
VARIANTS["volume"] = dict(VARIANTS["test"], settle=0.005, steps=[])

LATTICE = 1.15 * D      # lattice spacing
JITTER = 0.07 * D       # each coordinate moved by up to +-JITTER: gaps stay > 0
MARGIN = 0.05 * D       # clearance from the walls at the start
DT = 5e-4               # s: the fluid step (system/controlDict)

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
  =========                 |
  \\\\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\\\    /   O peration     | Version:  v1912
    \\\\  /    A nd           | Website:  www.openfoam.com
     \\\\/     M anipulation  |
\\*---------------------------------------------------------------------------*/
FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    location    "%s";
    object      %s;
}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //
// Written by setup.py %s: edit setup.py, not this file.

"""
FOOTER = "\n// ************************************************************************* //\n"


def write(path, location, variant, body):
    with open(os.path.join(case, path), "w") as f:
        f.write(HEADER % (location, os.path.basename(path), variant) + body + FOOTER)


def block_mesh(v, variant):
    R, H, a = v["R"], v["H"], v["half"] * v["R"]
    c = R / math.sqrt(2.0)
    n, m, nz = v["core"], v["ring"], v["layers"]
    pts = []
    for z in (0.0, H):
        pts += [(a, a, z), (-a, a, z), (-a, -a, z), (a, -a, z),
                (c, c, z), (-c, c, z), (-c, -c, z), (c, -c, z)]
    vertices = "\n".join("    (%.12g %.12g %.12g)  // %d" % (p + (i,)) for i, p in enumerate(pts))
    facets = 4 * n
    body = """// Vertical cylinder R = %(R)g m, H = %(H)g m, axis z, as the CFDEMcoupling ErgunTestMPI
// O-grid (square core + 4 ring blocks) but coarser: core %(n)d x %(n)d cells of %(dc).2f mm,
// ring %(n)d x %(m)d, %(nz)d layers of %(dz).3f mm: %(cells)d cells of about %(size).1f mm (d = 1 mm; the
// cell-centre voidage needs several d). The wall is a %(facets)d-sided prism (flat faces between
// the arc's points), inscribed radius %(rin).3f mm.
// inlet (z = 0) is a wall for the particles (they rest on it) and an inlet for the fluid.
scale   1;

vertices
(
%(vertices)s
);

blocks
(
    hex (2 3 0 1 10 11 8 9) (%(n)d %(n)d %(nz)d) simpleGrading (1 1 1)
    hex (1 0 4 5 9 8 12 13) (%(n)d %(m)d %(nz)d) simpleGrading (1 1 1)
    hex (6 2 1 5 14 10 9 13) (%(m)d %(n)d %(nz)d) simpleGrading (1 1 1)
    hex (6 7 3 2 14 15 11 10) (%(n)d %(m)d %(nz)d) simpleGrading (1 1 1)
    hex (3 7 4 0 11 15 12 8) (%(m)d %(n)d %(nz)d) simpleGrading (1 1 1)
);

edges
(
    arc 4 5 (0 %(R).12g 0)
    arc 5 6 (-%(R).12g 0 0)
    arc 6 7 (0 -%(R).12g 0)
    arc 7 4 (%(R).12g 0 0)
    arc 12 13 (0 %(R).12g %(H).12g)
    arc 13 14 (-%(R).12g 0 %(H).12g)
    arc 14 15 (0 -%(R).12g %(H).12g)
    arc 15 12 (%(R).12g 0 %(H).12g)
);

boundary
(
    inlet
    {
        type wall;
        faces ((0 3 2 1) (0 4 7 3) (4 0 1 5) (1 2 6 5) (3 7 6 2));
    }
    outlet
    {
        type patch;
        faces ((8 11 10 9) (8 12 15 11) (12 8 9 13) (9 10 14 13) (11 15 14 10));
    }
    wall
    {
        type wall;
        faces ((5 4 12 13) (5 13 14 6) (6 14 15 7) (7 15 12 4));
    }
);
"""
    dz = H / nz
    area = 0.5 * facets * R * R * math.sin(2 * math.pi / facets)
    size = (area * dz / (n * n + 4 * n * m)) ** (1.0 / 3.0)
    write("system/blockMeshDict", "system", variant, body % dict(
        R=R, H=H, n=n, m=m, nz=nz, dc=2e3 * a / n, dz=1e3 * dz, facets=facets,
        cells=(n * n + 4 * n * m) * nz, size=1e3 * size,
        rin=1e3 * R * math.cos(math.pi / facets), vertices=vertices))
    return R * math.cos(math.pi / facets)


def particles(v, variant, r_in):
    """A square lattice of spacing LATTICE, layer on layer from the bottom, each point moved
    by up to +-JITTER in x, y and z; only points whose sphere stays MARGIN inside the
    inscribed circle of the wall polygon (and above the bottom) are kept, up to n."""
    rng = np.random.default_rng(SEED)
    r = 0.5 * D
    reach = r_in - r - MARGIN - math.sqrt(2.0) * JITTER
    k = int(reach / LATTICE) + 1
    grid = np.arange(-k, k + 1) * LATTICE
    X, Y = np.meshgrid(grid, grid)
    inside = np.hypot(X, Y) <= reach
    layer = np.column_stack([X[inside], Y[inside]])
    n = v["n"]
    layers = -(-n // len(layer))
    z0 = r + MARGIN + JITTER
    pos = np.vstack([np.column_stack([layer, np.full(len(layer), z0 + i * LATTICE)])
                     for i in range(layers)])[:n]
    pos += rng.uniform(-JITTER, JITTER, pos.shape)
    top = pos[:, 2].max() + r
    if top > v["H"] - 2 * D:
        sys.exit("setup.py: the lattice (top %.4g m) does not fit below H = %g m" % (top, v["H"]))
    lines = ["    { position (%.9g %.9g %.9g); diameter %g; material glass; }" % (x, y, z, D)
             for x, y, z in pos]
    body = """// %d spheres d = %g m on a square lattice of spacing %g m, %d a layer, %d layers
// (jitter +-%g m, seed %d), top at z = %.4g m, inside radius %.4g m.
particles
(
%s
);
""" % (n, D, LATTICE, len(layer), layers, JITTER, SEED, top, reach + r, "\n".join(lines))
    write("constant/particlePositions", "constant", variant, body)
    return len(layer), layers, top


def parameters(v, variant):
    t = v["settle"]
    steps = []
    for u, hold in v["steps"]:
        steps.append((t, t + hold, u))
        t += hold
    # The superficial velocity as a function of time: 0 while settling, then the steps
    # (nested conditionals of OpenFOAM's expressions; each switch half a fluid step
    # before the step's start, so the first fluid step of it has the new value)
    us = "%.6g" % (steps[-1][2] if steps else 0.0)
    for k in reversed(range(len(steps))):
        before = steps[k - 1][2] if k > 0 else 0.0
        us = "(time() < %.6g ? %.6g : %s)" % (steps[k][0] + 0.5 * DT, before, us)
    H = v["H"]
    body = """// Phase 1: settling with the fluid at rest until settleTime; phase 2: the superficial
// inlet velocity in steps: (U m/s, from s, to s) (read by check.py)
settleTime      %g;
endTime         %.6g;
inletSteps
(
%s
);

// The inlet's U: the superficial velocity divided by the voidage of the inlet faces (the
// solver's voidage is zeroGradient on every patch, so the face voidage is that of the
// bed's first cell, and voidagePhi = eps U.Sf on the patch carries U_s A)
inletVelocityExpr "vector(0, 0, %s) / voidage";

// On the axis near the bottom and the top, as the tutorial's probes (z = 0.0001, 0.0529
// for H = 0.0553), moved off the cell faces of the core
probeLocations
(
    (1e-4 1e-4 1e-4)
    (1e-4 1e-4 %.6g)
);
""" % (v["settle"], t, "\n".join("    (%g %.6g %.6g)" % (u, t0, t1) for t0, t1, u in steps),
       us, H - 0.0024)
    write("system/caseParameters", "system", variant, body)
    return t


def main():
    global case
    if len(sys.argv) not in (2, 3) or sys.argv[1] not in VARIANTS:
        sys.exit("usage: setup.py %s [CASE]" % "|".join(VARIANTS))
    variant = sys.argv[1]
    if len(sys.argv) == 3:
        case = os.path.abspath(sys.argv[2])
    v = VARIANTS[variant]
    r_in = block_mesh(v, variant)
    per_layer, layers, top = particles(v, variant, r_in)
    end = parameters(v, variant)
    print("setup.py %s: R = %g m, H = %g m, %d cells, %d particles (%d a layer, %d layers, "
          "top %.4g m), settle %g s, end %g s"
          % (variant, v["R"], v["H"], (v["core"] ** 2 + 4 * v["core"] * v["ring"]) * v["layers"],
             v["n"], per_layer, layers, top, v["settle"], end))


if __name__ == "__main__":
    main()

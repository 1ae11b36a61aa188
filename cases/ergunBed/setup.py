#!/usr/bin/python3
"""Writes the variant-dependent files of cases/ergunBed (README.md):

    system/blockMeshDict        the cylinder as the tutorial's 5-block O-grid, coarser in
                                the plane, with layers refined where the bed's surface is
                                expected
    system/caseParameters       settleTime, endTime, writeInterval, inletSteps,
                                inletVelocityExpr, probeLocations (#included by
                                system/controlDict and 0/U; check.py reads it too)
    constant/particlePositions  `particles ( ... );`, #included by constant/demProperties:
                                a jittered square lattice inside the cylinder

    setup.py full|test|volume [CASE]      (CASE: the case folder, default this script's)

full    the CFDEMcoupling ErgunTestMPI bed: 10000 spheres, R = 13.8 mm, H = 55.3 mm;
test    the short variant for the test suite: 2600 spheres, R = 7.5 mm, H = 35 mm (an
        octagonal column: 2 x 2 core cells), the same bed height, three shorter steps;
volume  the test mesh and particles, fluid at rest, 10 fluid steps (volumeCheck).

Deterministic (numpy's generator with a fixed seed). /usr/bin/python3 + numpy.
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
    # wall; half: the core's half side over R; n: particles (layers in z: z_segments).
    # settle: s at rest; steps: (superficial inlet velocity m/s, seconds held);
    # write: the write interval, s (a divisor of settle).
    "full": dict(R=13.8e-3, H=55.3e-3, core=4, ring=1, half=0.6, n=10000, settle=0.2,
                 steps=[(0.002, 0.025), (0.005, 0.025), (0.01, 0.025), (0.0125, 0.025),
                        (0.02, 0.05), (0.025, 0.05)], write=0.025),
    "test": dict(R=7.5e-3, H=35e-3, core=2, ring=1, half=0.5, n=2600, settle=0.2,
                 steps=[(0.005, 0.015), (0.01, 0.015), (0.025, 0.03)], write=0.01),
}
VARIANTS["volume"] = dict(VARIANTS["test"], settle=0.005, steps=[], write=0.005)

LATTICE = 1.15 * D      # lattice spacing
JITTER = 0.07 * D       # each coordinate moved by up to +-JITTER: gaps stay > 0
MARGIN = 0.05 * D       # clearance from the walls at the start
DT = 5e-4               # s: the fluid step (system/controlDict)
EPS_GUESS = 0.445       # the settled bed's mean voidage, to place the refined band
BAND = 3e-3             # m: the band either side of the expected surface ...
BAND_CELL = 1e-3        # m: ... has layers of this height
BED_CELL = 2.2e-3       # m: layers below the band (about)
FREE_CELL = 4e-3        # m: layers above the band (about)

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


def z_segments(v, area):
    """Cell layers in z: (z_bottom, z_top, cells) of each stacked block row. The bed's
    surface, where the voidage jumps from about 0.45 to 1, is expected at
    N V_p / (A (1 - EPS_GUESS)); a band of BAND either side of it has layers of
    BAND_CELL, below it layers of about BED_CELL, above it of about FREE_CELL."""
    surface = v["n"] * math.pi / 6 * D ** 3 / (area * (1 - EPS_GUESS))
    levels = [0.0, surface - BAND, surface + BAND, v["H"]]
    sizes = [BED_CELL, BAND_CELL, FREE_CELL]
    return [(z0, z1, max(1, int(round((z1 - z0) / h))))
            for z0, z1, h in zip(levels, levels[1:], sizes)], surface


def block_mesh(v, variant):
    R, H, a = v["R"], v["H"], v["half"] * v["R"]
    c = R / math.sqrt(2.0)
    n, m = v["core"], v["ring"]
    facets = 4 * n
    area = 0.5 * facets * R * R * math.sin(2 * math.pi / facets)
    segments, surface = z_segments(v, area)
    levels = [z0 for z0, _, _ in segments] + [H]
    pts = []
    for z in levels:
        pts += [(a, a, z), (-a, a, z), (-a, -a, z), (a, -a, z),
                (c, c, z), (-c, c, z), (-c, -c, z), (c, -c, z)]
    vertices = "\n".join("    (%.12g %.12g %.12g)  // %d" % (p + (i,)) for i, p in enumerate(pts))
    # The 5 blocks of a row (vertex indices of the bottom level; +8 = the level above)
    row = [((2, 3, 0, 1), (n, n)), ((1, 0, 4, 5), (n, m)), ((6, 2, 1, 5), (m, n)),
           ((6, 7, 3, 2), (n, m)), ((3, 7, 4, 0), (m, n))]
    blocks, edges, walls = [], [], []
    for k, (z0, z1, nz) in enumerate(segments):
        o = 8 * k
        for quad, (cx, cy) in row:
            ids = [i + o for i in quad] + [i + o + 8 for i in quad]
            blocks.append("    hex (%s) (%d %d %d) simpleGrading (1 1 1)"
                          % (" ".join(map(str, ids)), cx, cy, nz))
        walls += ["(%d %d %d %d)" % (o + i, o + j, o + j + 8, o + i + 8)
                  for i, j in ((5, 4), (6, 5), (7, 6), (4, 7))]
    for k, z in enumerate(levels):
        o = 8 * k
        edges += ["    arc %d %d (0 %.12g %.12g)" % (o + 4, o + 5, R, z),
                  "    arc %d %d (%.12g 0 %.12g)" % (o + 5, o + 6, -R, z),
                  "    arc %d %d (0 %.12g %.12g)" % (o + 6, o + 7, -R, z),
                  "    arc %d %d (%.12g 0 %.12g)" % (o + 7, o + 4, R, z)]
    top = 8 * len(segments)
    inlet = "(0 3 2 1) (0 4 7 3) (4 0 1 5) (1 2 6 5) (3 7 6 2)"
    outlet = " ".join("(%s)" % " ".join(str(top + i) for i in f) for f in
                      ((0, 3, 2, 1), (0, 4, 7, 3), (4, 0, 1, 5), (1, 2, 6, 5), (3, 7, 6, 2)))
    layers = ", ".join("%d of %.2f mm from z = %.2f mm" % (nz, 1e3 * (z1 - z0) / nz, 1e3 * z0)
                       for z0, z1, nz in segments)
    cells = (n * n + 4 * n * m) * sum(nz for _, _, nz in segments)
    body = """// Vertical cylinder R = %(R)g m, H = %(H)g m, axis z: the CFDEMcoupling ErgunTestMPI
// O-grid (square core + 4 ring blocks) with fewer, larger cells. In the plane: core
// %(n)d x %(n)d cells of %(dc).2f mm, ring %(n)d x %(m)d, %(size).1f mm on average (the cell-centre
// voidage needs cells of several d, d = 1 mm). In z: %(layers)s;
// layers of %(band).1f mm where the bed's surface is expected (z = %(surface).1f mm), as the
// pressure equation loses about half a layer of the bed's resistance there. %(cells)d cells.
// The wall is a %(facets)d-sided prism (flat faces between the arcs' points), inscribed
// radius %(rin).3f mm, cross-section %(area).5e m^2.
// inlet (z = 0) is a wall for the particles (they rest on it) and an inlet for the fluid.
scale   1;

vertices
(
%(vertices)s
);

blocks
(
%(blocks)s
);

edges
(
%(edges)s
);

boundary
(
    inlet
    {
        type wall;
        faces (%(inlet)s);
    }
    outlet
    {
        type patch;
        faces (%(outlet)s);
    }
    wall
    {
        type wall;
        faces (%(walls)s);
    }
);
"""
    write("system/blockMeshDict", "system", variant, body % dict(
        R=R, H=H, n=n, m=m, dc=2e3 * a / n, facets=facets, layers=layers, cells=cells,
        size=1e3 * math.sqrt(area / (n * n + 4 * n * m)), band=1e3 * BAND_CELL,
        surface=1e3 * surface, rin=1e3 * R * math.cos(math.pi / facets), area=area,
        vertices=vertices, blocks="\n".join(blocks), edges="\n".join(edges),
        inlet=inlet, outlet=outlet, walls=" ".join(walls)))
    return R * math.cos(math.pi / facets), cells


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


def interior_probes(v):
    """Two cell-centre heights inside the bed, away from the inlet and the surface: the
    centres of the second and the last-but-one layer below the surface band (the probes are
    cell values, so the pressure there is that of those heights)."""
    facets = 4 * v["core"]
    area = 0.5 * facets * v["R"] ** 2 * math.sin(2 * math.pi / facets)
    z0, z1, n = z_segments(v, area)[0][0]
    h = (z1 - z0) / n
    return z0 + 1.5 * h, z0 + (n - 1.5) * h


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
// The O-grid's square core, half its side, m: the core and ring cell columns (check.py)
coreHalfSide    %g;
// The heights of the two interior probes (the second and third of probeLocations), m
interiorProbes  (%.6g %.6g);
writeInterval   %g;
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
    (1e-4 1e-4 %.6g)
    (1e-4 1e-4 %.6g)
);
""" % (v["settle"], t, v["half"] * v["R"], *interior_probes(v), v["write"], "\n".join("    (%g %.6g %.6g)" % (u, t0, t1) for t0, t1, u in steps),
       us, *interior_probes(v), H - 0.0024)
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
    r_in, cells = block_mesh(v, variant)
    per_layer, layers, top = particles(v, variant, r_in)
    end = parameters(v, variant)
    print("setup.py %s: R = %g m, H = %g m, %d cells, %d particles (%d a layer, %d layers, "
          "top %.4g m), settle %g s, end %g s"
          % (variant, v["R"], v["H"], cells,
             v["n"], per_layer, layers, top, v["settle"], end))


if __name__ == "__main__":
    main()

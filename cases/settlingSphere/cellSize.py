#!/usr/bin/python3
"""The settling sphere against the particle-to-cell size (issue 13): the terminal velocity
error against Schiller-Naumann from dx/d = 8 down to dx/d = 0.5, at particle Reynolds
numbers about 0.1, 1 and 100, in 3D and in a 2D mesh (one cell thick, front and back empty).

Each run is a copy of the case (run.cellSize/<name>, made by ./cellSize with caseCopy) with
glass in water, as the issue's user: rho_p = 2500, rho_f = 1000 kg/m^3, nu = 1e-6 m^2/s,
g from constant/g. d is set by the target Re (demcase.references.diameter_for_reynolds).
The mesh (blockMesh, written here):
  - across (x, and z in 3D): a square column of WIDTH d (default: 40 d, or 160 Re^-0.3 d
    or 6 kernel radii where wider, 8 times that in 2D: 319 d at Re 0.1, 160 d at Re 1,
    96 d at Re 100 and dx/d 8; so wide that the fluid the sphere drags down and the
    column sends back up costs under 0.03 point: column_width; walls all round); a
    core of an odd number of cells of dx (at least 3 cells and 2 d) on the axis, so the
    sphere falls through cell centres, and cells growing by at most 1.3 a cell from the
    core to the walls (the far field of the point force is smooth; the core holds what the
    sphere sees). At --width 40 and dx/d = 8 the column is 5 uniform cells: the issue's column;
  - along y: uniform cells dx over twice the planned fall (room for a sphere twice as
    fast as v_SN), WIDTH/2 of growing cells above and below;
  - 2D: one cell of depth dx (cubic cells: the same voidage as 3D at each dx/d; or of
    --depth D d, as a user's 2D mesh of fixed depth), front and back `empty`, the sphere on the mid-plane. The solver does not hold particles to the
    mid-plane; nothing pushes a lone sphere off it (the fluid has no z velocity, the
    sphere no spin about x or y), which the run checks: `offPlane` is the largest
    |z - z0| over the run, `lateral` the largest |x - x0| (and |z - z0| in 3D), in d.
The sphere starts at rest on the axis. It falls `develop` = max(distance the ODE needs to
come within 1e-3 of v_t, 4 (d/Re + R)) (four Oseen lengths nu/v_t = d/Re and four radii
R = max(4 d, 2 dx) of the default kernel: the disturbance field's set-up), times 4 in 3D
and 8 in 2D (DEVELOP: after 4 (d/Re + R) alone the corrected 3D sphere at Re 1 was still
0.18 point slow at dx/d 2 and 1; it settles over about 3 R. In 2D the line force's
disturbance settles slowly, algebraically: at Re 1, dx/d 2, +1.80, +4.47, +5.86 and
+6.51 % after 1, 2, 4 and 8 times 4 (d/Re + R); CELLSIZE_DEVELOP=F makes every fall F
times longer still), then a window
of k whole cells (k dx >= 4 d,
k >= 2). Measured: the mean velocity over the window (its k dx over the time the track
takes to cross it: the swing of a sphere crossing cell faces averages out), its error
against Schiller-Naumann, the swing (max - min of v over the window as sampled at the
fluid steps, % of v_SN) and the drift (the window's mean velocity minus that of the same
window one cell earlier, % of v_SN: whether the run had settled). The fluid step is the
smaller of 0.2 dx / v_SN and 2 tau (7 tau diverged at Re 0.1, dx/d = 0.5; CELLSIZE_TAU_STEP=S
makes it S tau), rounded down to two digits.

CELLSIZE_FRAME=S (0 < S < 1) runs the same fall in the sphere's frame: the fluid, the side
walls and the sphere at the start move up at (1 - S) v_SN (an inlet below, an outlet above),
so the sphere falls through the mesh at S v_SN and the uniform cells need only cover its
short path and 2 (R + d/Re) beyond it (10-40 times fewer cells); the window of k cells takes
1/S times as long (so the fall is develop + k dx / S), and the velocities read back add
(1 - S) v_SN. Checked against the still column (2D of depth 4 d, S = 0.1): Re 0.1 dx/d 2
+0.099 % against +0.018, dx/d 1 -0.377 against -0.456, Re 1 dx/d 0.75 at twice the fall
+0.225 against +0.117: the sphere's frame reads 0.08-0.11 point fast (it has no closed
column's return flow); a margin of 8 (R + d/Re) instead of 2 moved Re 1 of depth dx, dx/d 1,
by 0.005 point.

    cellSize.py --list [--quick] [--re 0.1,1,100] [--dx 8,4,...] [--dim 3D,2D]
                       [--width 40] [--depth D] [--option "KEY VALUE"]... [--no-baseline]
        the runs, one a line: name, Re, dx/d, dimension, width, depth, option (tabs);
        --depth: the 2D mesh's depth in d (default 0: one cubic cell, depth dx);
        --option adds a variant with `KEY VALUE;` in demProperties' coupling { } (e.g. the
        corrections of issue 13, items 2-3; "KEY VALUE; KEY2 VALUE2" sets several); the
        baseline is "none" (the solver's defaults), left out with --no-baseline
    cellSize.py --setup RUN RE DXD DIM WIDTH DEPTH OPTION
        edits the copy RUN (fluid, particle, mesh, 2D patches, the option); prints
        `deltaT endTime` for ./cellSize (setEntry)
    cellSize.py --row RUN          one line of cellSize.dat from RUN's track.dat
    cellSize.py --report DAT PNG   the table by dx/d x Re x 3D/2D, the worst rows, the plot
"""
import json
import math
import os
import re
import sys

import numpy as np
from scipy.optimize import brentq

here = os.path.dirname(os.path.abspath(__file__))
ROOT = os.environ.get("DEM_ROOT") or os.path.join(here, "..", "..")
sys.path.insert(0, os.path.join(ROOT, "etc", "python"))
from demcase import foam, references, sweep  # noqa: E402

RHO_P, RHO_F, NU = 2500.0, 1000.0, 1e-6       # glass in water (the issue)
RE_ALL = (0.1, 1.0, 100.0)
DX_ALL = (8.0, 4.0, 2.0, 1.5, 1.0, 0.75, 0.5)
DIM_ALL = ("3D", "2D")
QUICK = dict(re=(1.0,), dx=(4.0, 1.0), dim=("3D", "2D"))
WIDTH = 40.0                                   # least column width / d
WALL_RE = 160.0                                # ... and WALL_RE Re^-0.3 d (the return flow)
WALL_2D = 8.0                                  # 2D: this times the 3D width
KERNEL_D, KERNEL_DX = 4.0, 2.0                 # the kernel's default radius: d and dx
GROWTH = 1.3                                   # largest cell-to-cell growth off the core
COURANT = 0.2                                  # sphere travel per fluid step / dx
TAU_STEP = 2.0                                 # largest fluid step / tau (7 tau diverged)
DEVELOP = {"3D": 4.0, "2D": 8.0}               # the fall before the window / 4 (d/Re + R)
ROOM = 2.0                                     # uniform cells for a sphere ROOM times v_SN
SETUP = "cellSize.json"


def env_factor(name, default, least):
    """A number >= least from the environment variable name, or default."""
    text = os.environ.get(name, str(default))
    try:
        factor = float(text)
    except ValueError:
        factor = -math.inf
    if not factor >= least:
        sys.exit("cellSize.py: %s = %s: need a number >= %g" % (name, text, least))
    return factor


def develop_factor():
    """CELLSIZE_DEVELOP=F: every fall before the window F times as long (the check that a
    run had settled: README, "Set-up")."""
    return env_factor("CELLSIZE_DEVELOP", 1, 1.0)


def tau_step():
    """CELLSIZE_TAU_STEP=S: the fluid step at most S tau instead of TAU_STEP (at Re 0.1
    the Courant step is 7-40 tau: runs 4-15 times shorter; README, "Set-up")."""
    return env_factor("CELLSIZE_TAU_STEP", TAU_STEP, 0.1)


def frame_drift():
    """CELLSIZE_FRAME=S (0 < S < 1): the run in the sphere's frame: the fluid enters from
    below at (1 - S) v_SN, so the sphere falls through the mesh at S v_SN (crossing cells,
    as in the still column, only S times slower), and only the cells round its short path
    are fine: 10-40 times fewer cells (README, "Set-up"). 0 (default): the still column."""
    drift = env_factor("CELLSIZE_FRAME", 0, 0.0)
    if drift >= 1.0:
        sys.exit("cellSize.py: CELLSIZE_FRAME = %g: need a number below 1" % drift)
    return drift


def column_width(re_target, dxd, dim):
    """The column width in d: 40 d, or 6 radii of the default kernel, or WALL_RE Re^-0.3
    where these are wider; eight times that in 2D. A closed column sends the fluid the
    sphere drags down back up past it, which slows the sphere (measured with the
    correction of issue 13, 2026-12-24):
      - 3D Re 1, dx/d 1: +0.571 % at 40 d, +0.867 at 80, +0.895 at 160, +0.910 at 320;
      - 3D Re 0.1, dx/d 8: -0.303 % at 160 d, -0.107 at 320, -0.076 at 640;
      - 3D Re 100: 40 d and 160 d within 0.007 point;
      - 2D (a line force's return flow decays only as 1/r) Re 1, dx/d 4: -2.35 % at 48 d,
        -0.26 at 192, -0.11 at 768."""
    width = max(WIDTH, round(WALL_RE * re_target ** -0.3), 6.0 * max(KERNEL_D, KERNEL_DX * dxd))
    return width * (WALL_2D if dim == "2D" else 1.0)


def kernel_setting(option, key, default):
    """The kernel radius's factor `key` (kernelDiameters, kernelCellSizes) an option sets,
    or the default."""
    m = re.search(r"(?:^|;)\s*%s\s+([0-9.eE+-]+)" % key, option)
    return float(m.group(1)) if m else default


def option_name(option):
    """A run-folder name of an option: 'none', or 'KEY-VALUE'."""
    return "none" if option == "none" else re.sub(r"[^A-Za-z0-9.]+", "-", option.strip())


def runs(args):
    re_list, dx_list, dim_list = RE_ALL, DX_ALL, DIM_ALL
    if "--quick" in args:
        re_list, dx_list, dim_list = QUICK["re"], QUICK["dx"], QUICK["dim"]
    options, width, depth, i = ["none"], None, 0.0, 0
    while i < len(args):
        a = args[i]
        if a in ("--re", "--dx", "--dim", "--width", "--depth", "--option") \
                and i + 1 >= len(args):
            sys.exit("cellSize: %s needs a value" % a)
        if a == "--re":
            re_list = [float(x) for x in args[i + 1].split(",")]
        elif a == "--dx":
            dx_list = [float(x) for x in args[i + 1].split(",")]
        elif a == "--dim":
            dim_list = args[i + 1].split(",")
            if any(x not in DIM_ALL for x in dim_list):
                sys.exit("cellSize: --dim takes 3D and/or 2D, not %s" % args[i + 1])
        elif a == "--width":
            width = float(args[i + 1])
        elif a == "--depth":
            depth = float(args[i + 1])
        elif a == "--option":
            if len(args[i + 1].split()) < 2:
                sys.exit("cellSize: --option wants \"KEY VALUE\", not '%s'" % args[i + 1])
            options.append(args[i + 1])
        elif a not in ("--quick", "--no-baseline"):
            sys.exit(__doc__)
        i += 1 if a in ("--quick", "--no-baseline") else 2
    if "--no-baseline" in args:
        options.remove("none")
    drift = frame_drift()
    frame = "-frame%g" % drift if drift > 0 else ""
    for option in options:
        for dim in dim_list:
            for re_target in re_list:
                for dxd in dx_list:
                    thick = "-z%g" % depth if dim == "2D" and depth > 0 else ""
                    w = width or column_width(re_target, dxd, dim)
                    name = "%s-Re%g-dx%g-w%g%s-%s%s" % (dim, re_target, dxd, w, thick,
                                                       option_name(option), frame)
                    print("\t".join((name, "%g" % re_target, "%g" % dxd, dim, "%g" % w,
                                     "%g" % depth, option)))


def sub(path, pattern, replacement, count=1):
    with open(path) as f:
        text = f.read()
    new, n = re.subn(pattern, replacement, text, count=count, flags=re.M)
    if n == 0:
        sys.exit("cellSize.py: no '%s' in %s" % (pattern, path))
    with open(path, "w") as f:
        f.write(new)


def graded(length, dx):
    """Cells growing from dx over `length` at most GROWTH a cell: (cells, growth r)."""
    if length <= 1.5 * dx:
        return 1, 1.0
    n = int(math.ceil(math.log(1.0 + length * (GROWTH - 1.0) / dx) / math.log(GROWTH)))
    if n * dx >= length:
        return max(1, int(round(length / dx))), 1.0
    r = brentq(lambda r: dx * (r ** n - 1.0) / (r - 1.0) - length, 1.0 + 1e-12, GROWTH + 1e-9)
    return n, r


def odd_at_least(x):
    n = int(math.ceil(x - 1e-9))
    return n if n % 2 else n + 1


def across(width, dx, d):
    """Segments (length, cells, blockMesh grading) of a column side: growing cells, the
    odd core, growing cells; a single uniform segment when the core fills the width."""
    n_all = odd_at_least(width / dx - 1e-9)
    core = odd_at_least(max(3.0, 2.0 * d / dx))
    if core >= n_all - 2:
        return [(n_all * dx, n_all, 1.0)]
    side = 0.5 * (width - core * dx)
    n, r = graded(side, dx)
    return [(side, n, 1.0 / r ** (n - 1)), (core * dx, core, 1.0), (side, n, r ** (n - 1))]


def block_mesh(segments, two_d, open_ends=False):
    """blockMeshDict text for the segments of each axis (x, y, z): one hex block per
    combination, all outer faces in the patch walls except z faces in 2D (frontAndBack)
    and, with open_ends, the y faces (inlet at the bottom, outlet at the top)."""
    edges = [np.concatenate(([0.0], np.cumsum([s[0] for s in axis]))) for axis in segments]
    nv = [len(e) for e in edges]

    def v(i, j, k):
        return i + nv[0] * (j + nv[1] * k)

    verts = ["    (%.9e %.9e %.9e)" % (edges[0][i], edges[1][j], edges[2][k])
             for k in range(nv[2]) for j in range(nv[1]) for i in range(nv[0])]
    blocks = []
    for k in range(nv[2] - 1):
        for j in range(nv[1] - 1):
            for i in range(nv[0] - 1):
                corners = (v(i, j, k), v(i + 1, j, k), v(i + 1, j + 1, k), v(i, j + 1, k),
                           v(i, j, k + 1), v(i + 1, j, k + 1), v(i + 1, j + 1, k + 1),
                           v(i, j + 1, k + 1))
                blocks.append("    hex (%s) (%d %d %d) simpleGrading (%.9g %.9g %.9g)"
                              % (" ".join(map(str, corners)), segments[0][i][1],
                                 segments[1][j][1], segments[2][k][1], segments[0][i][2],
                                 segments[1][j][2], segments[2][k][2]))
    patches = []
    if two_d:
        faces = []
        for k in (0, 1):
            for j in range(nv[1] - 1):
                for i in range(nv[0] - 1):
                    quad = (v(i, j, k), v(i, j + 1, k), v(i + 1, j + 1, k), v(i + 1, j, k))
                    faces.append("            (%s)" % " ".join(map(str, quad if k == 0
                                                                  else quad[::-1])))
        patches.append(patch("frontAndBack", "empty", faces))
    if open_ends:
        for name, j in (("inlet", 0), ("outlet", nv[1] - 1)):
            faces = []
            for k in range(nv[2] - 1):
                for i in range(nv[0] - 1):
                    quad = (v(i, j, k), v(i + 1, j, k), v(i + 1, j, k + 1), v(i, j, k + 1))
                    faces.append("            (%s)" % " ".join(map(str, quad if j == 0
                                                                  else quad[::-1])))
            patches.append(patch(name, "patch", faces))
    return ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       "
            "dictionary;\n    object      blockMeshDict;\n}\n\n"
            "// Written by cellSize.py: the settling column of the cell-size sweep\n"
            "scale 1;\n\nvertices\n(\n%s\n);\n\nblocks\n(\n%s\n);\n\n"
            "boundary\n(\n%s\n);\n\ndefaultPatch { name walls; type wall; }\n"
            % ("\n".join(verts), "\n".join(blocks), "\n".join(patches)))


def patch(name, kind, faces):
    """One entry of blockMeshDict's boundary list."""
    return ("    %s\n    {\n        type %s;\n        faces\n        (\n%s\n        );\n    }"
            % (name, kind, "\n".join(faces)))


def round2(x):
    """x rounded down to two significant digits."""
    e = math.floor(math.log10(x))
    return math.floor(x / 10 ** (e - 1)) * 10 ** (e - 1)


def setup(run, re_target, dxd, dim, width, depth, option):
    g, down = foam.gravity(run)
    if not np.allclose(down, (0.0, -1.0, 0.0)):
        sys.exit("cellSize.py: constant/g must point along -y")
    d = references.diameter_for_reynolds(re_target, RHO_P, RHO_F, NU, g)
    sphere = references.Sphere(d, RHO_P, RHO_F, NU, g, down)
    v_t, tau = sphere.terminal(), sphere.tau()
    t_settle, x_settle = sphere.time_to(1e-3)
    dx, w = dxd * d, width * d
    # the disturbance's set-up: four Oseen lengths nu/v_t = d/Re and four kernel radii
    # (the longer of the two; 40 d at Re 0.1: 10 d left the corrected error 1 point low)
    radius = max(kernel_setting(option, "kernelDiameters", KERNEL_D) * d,
                 kernel_setting(option, "kernelCellSizes", KERNEL_DX) * dx)
    develop = max(x_settle, 4.0 * (d / re_target + radius))
    develop *= DEVELOP[dim] * develop_factor()
    k = max(2, int(math.ceil(4.0 * d / dx - 1e-9)))
    # the sphere's frame: the fluid comes up at u_in, the sphere falls through the mesh at
    # drift v_SN (the window of k cells takes 1/drift times as long), with uniform cells
    # `margin` (its disturbance's near field) beyond its path
    drift = frame_drift()
    fall = develop + k * dx / (drift or 1.0)
    u_in = (1.0 - drift) * v_t
    margin = 2.0 * (radius + d / re_target) if drift > 0 else 0.0
    # room for a sphere ROOM times as fast (through the mesh) as planned: uniform cells
    n_fall = int(math.ceil((ROOM * fall * (drift or 1.0) + 2.0 * margin) / dx)) + 2
    side_y, n_y = 0.5 * w, graded(0.5 * w, dx)
    y_axis = [(side_y, n_y[0], 1.0 / n_y[1] ** (n_y[0] - 1)), (n_fall * dx, n_fall, 1.0),
              (side_y, n_y[0], n_y[1] ** (n_y[0] - 1))]
    x_axis = across(w, dx, d)
    width_true = sum(s[0] for s in x_axis)
    z_axis = [(depth * d if depth > 0 else dx, 1, 1.0)] if dim == "2D" else x_axis
    depth = sum(s[0] for s in z_axis)
    with open(os.path.join(run, "system", "blockMeshDict"), "w") as f:
        f.write(block_mesh((x_axis, y_axis, z_axis), dim == "2D", open_ends=drift > 0))
    # the release: on the axis, on a cell centre `margin` (half a cell) below the top of
    # the uniform cells
    below_top = int(round(margin / dx)) + 0.5
    start = (0.5 * width_true, side_y + (n_fall - below_top) * dx, 0.5 * depth)

    dem = os.path.join(run, "constant", "demProperties")
    sub(dem, r"^(\s*diameter\s+)[^;]*;", r"\g<1>%.9e;" % d)
    sub(dem, r"^(\s*position\s+)\([^)]*\);", r"\g<1>(%.9e %.9e %.9e);" % start)
    sub(dem, r"(\{\s*density\s+)[^;]*;", r"\g<1>%g;" % RHO_P)
    if option != "none":
        key, value = option.split(None, 1)
        sub(dem, r"^(coupling\s*\{)", r"\g<1>\n    %s %s;" % (key, value))
    transport = os.path.join(run, "constant", "transportProperties")
    sub(transport, r"^(nu\s+\[[^\]]*\]\s*)[^;]*;", r"\g<1>%g;" % NU)
    sub(transport, r"^(rho\s+\[[^\]]*\]\s*)[^;]*;", r"\g<1>%g;" % RHO_F)
    if dim == "2D":
        for field in ("U", "p"):
            sub(os.path.join(run, "0", field), r"^(boundaryField\s*\{)",
                r"\g<1>\n    frontAndBack { type empty; }")
    if drift > 0:
        # the fluid, the walls and the sphere at the start all move up at u_in: the still
        # column seen from a frame falling at u_in
        up = "(0 %.9e 0)" % u_in
        sub(dem, r"^(\s*velocity\s+)\([^)]*\);", r"\g<1>%s;" % up)
        velocity = os.path.join(run, "0", "U")
        sub(velocity, r"^internalField\s+[^;]*;", "internalField   uniform %s;" % up)
        sub(velocity, r"type\s+noSlip;", "type fixedValue; value uniform %s;" % up)
        sub(velocity, r"^(boundaryField\s*\{)", r"\g<1>\n    inlet { type fixedValue; "
            "value uniform %s; }\n    outlet { type zeroGradient; }" % up)
        sub(os.path.join(run, "0", "p"), r"^(boundaryField\s*\{)",
            r"\g<1>\n    inlet { type zeroGradient; }\n    outlet { type fixedValue; "
            "value uniform 0; }")

    dt = round2(min(COURANT * dx / v_t, tau_step() * tau))
    end_time = t_settle + (fall - x_settle) / v_t
    end_time = math.ceil(end_time / dt) * dt
    cells = 1
    for axis in (x_axis, y_axis, z_axis):
        cells *= sum(s[1] for s in axis)
    info = dict(re=re_target, dxd=dxd, dim=dim, width=width, option=option, d=d, dx=dx,
                v_sn=v_t, tau=tau, window=k * dx, cells=cells, dt=dt, end=end_time,
                start=start, radius=radius, u_in=u_in if drift > 0 else 0.0,
                depth=float("%.9e" % depth))
    with open(os.path.join(run, SETUP), "w") as f:
        json.dump(info, f, indent=1)
    print("%.6g %.10g" % (dt, end_time))


def mean_velocity(t, y, y_top, y_bottom):
    """The distance between two heights over the time the track takes to fall it."""
    t_top = np.interp(-y_top, -y, t)
    t_bottom = np.interp(-y_bottom, -y, t)
    return (y_top - y_bottom) / (t_bottom - t_top)


def row(run):
    info = json.load(open(os.path.join(run, SETUP)))
    t, x, u = foam.track(run)
    v_sn, u_in = info["v_sn"], info.get("u_in", 0.0)
    ok = bool(np.all(np.isfinite(u))) and len(t) > 3
    if ok and u_in > 0:
        # the sphere's frame: it starts up at u_in with the fluid and turns down within a
        # few tau; the fall is the track after its highest point, its velocity u_in more
        top = int(np.argmax(x[:, 1]))
        t, u = t[top:], u[top:] - np.array((0.0, u_in, 0.0))
        x_all, x = x, x[top:]
    else:
        x_all = x
    y = x[:, 1]
    y_end, window, dx = float(y[-1]), info["window"], info["dx"]
    in_window = y <= y_end + window
    if ok and y[0] - y_end > window + dx:
        v = mean_velocity(t, y, y_end + window, y_end) + u_in
        # the same window one cell earlier: whole cells both, so the swing cancels
        earlier = mean_velocity(t, y, y_end + window + dx, y_end + dx) + u_in
        uy = -u[in_window, 1]
        swing = (uy.max() - uy.min()) / v_sn
        drift = (v - earlier) / v_sn
        err = v / v_sn - 1.0
    else:
        ok, err, swing, drift = False, math.nan, math.nan, math.nan
    # across the column in the plane (x; and z in 3D), and off the mid-plane (z, 2D)
    offset = np.abs(x_all - np.array(info["start"])) / info["d"]
    two_d = info["dim"] == "2D"
    lateral = float(np.max(offset[:, 0] if two_d else offset[:, [0, 2]]))
    off_plane = float(np.max(offset[:, 2])) if two_d else 0.0
    # The volume check: the solid volume in the cells, sum (1 - eps) V over the last written
    # time (writePrecision 17, V from writeCellVolumes), against pi d^3 / 6; and the lowest
    # cell voidage (a single particle must leave every cell above minVoidage)
    vol_err, min_eps = math.nan, math.nan
    last = foam.times(run, has="V")
    if last:
        folder = os.path.join(run, last[-1][1])
        volumes = np.array(foam.internal_field(os.path.join(folder, "V"))[0])
        eps, uniform = foam.internal_field(os.path.join(folder, "voidage"))
        eps = np.array(eps) if eps is not None else np.full(volumes.shape, uniform)
        # the diameter as the solver read it (demProperties holds 10 digits)
        d_read = float(re.search(r"^\s*diameter\s+([^;\s]+);",
                                 foam.read_text(os.path.join(run, "constant", "demProperties")),
                                 re.M).group(1))
        # with the correction the fluid holds depth/d of a sphere thicker than a 2D mesh
        # (the depth as blockMesh wrote it)
        share = 1.0
        if info["dim"] == "2D" and "EsmailyHorwitz" in info["option"]:
            share = min(1.0, info["depth"] / d_read)
        solid = math.pi / 6.0 * d_read ** 3 * share
        vol_err = abs(float(np.sum((1.0 - eps) * volumes)) - solid) / solid
        min_eps = float(np.min(eps))
    clipped = 0
    log = os.path.join(run, "log.demPimpleFoam")
    if os.path.exists(log):
        text = open(log).read()
        clipped = text.count("voidage clipped at minVoidage")
        # the kernel radius the solver used (logged with the kernel on) against the one this
        # script planned the fall for
        used = re.search(r"^DEM: kernel radius R/d (\S+) to (\S+) over", text, re.M)
        planned = info["radius"] / info["d"]
        if "Wendland" in info["option"] and not used:
            print("cellSize.py: %s: no kernel radius in the solver's log" % run,
                  file=sys.stderr)
            ok = False
        elif used and any(abs(float(r) / planned - 1.0) > 1e-4 for r in used.groups()):
            print("cellSize.py: %s: the solver's kernel radius %s to %s d, planned %.6g d"
                  % ((run,) + used.groups() + (planned,)), file=sys.stderr)
            ok = False
    print("%s %s %g %g %.4e %.6e %+.4f %.4f %+.4f %.2e %.2e %d %.2e %.4f %d %d %s %s"
          % (os.path.basename(run), info["dim"], info["re"], info["dxd"], info["d"], v_sn,
             100 * err, 100 * swing, 100 * drift, lateral, off_plane, clipped, vol_err,
             min_eps, info["cells"],
             int(round(info["end"] / info["dt"])), "yes" if ok else "no",
             option_name(info["option"])))


# The columns of cellSize.dat (./cellSize writes the header)
COLUMNS = ("name dim Re dx/d d[m] v_SN[m/s] err[%] swing[%] drift[%] lateral[d] offPlane[d] "
           "clippedSteps volumeError minVoidage "
           "cells steps stable option wall[s] cpu[s]").split()


def report(dat, png):
    table = sweep.Table(dat)
    col = {name: i for i, name in enumerate(COLUMNS)}
    dim, option = table.names(col["dim"]), table.names(col["option"])
    re_, dxd = table.column(col["Re"]), table.column(col["dx/d"])
    err, swing, drift = table.column(col["err[%]"]), table.column(col["swing[%]"]), \
        table.column(col["drift[%]"])
    lateral, off_plane = table.column(col["lateral[d]"]), table.column(col["offPlane[d]"])
    wall = table.column(col["wall[s]"])
    ok = table.flag(col["stable"])
    res, dxs = sorted(set(re_)), sorted(set(dxd), reverse=True)
    groups = [(o, dm) for o in dict.fromkeys(option) for dm in dict.fromkeys(dim)]
    print("cellSize: terminal velocity error against Schiller-Naumann [%] "
          "(swing max-min over the window, % of v_SN, in brackets)")
    for o, dm in groups:
        print("  %s, option %s" % (dm, o))
        print("    %8s" % "dx/d" + "".join("%22s" % ("Re %g" % r) for r in res))
        for x in dxs:
            cells = []
            for r in res:
                i = [j for j in range(len(table)) if dim[j] == dm and option[j] == o
                     and re_[j] == r and dxd[j] == x]
                cells.append("%22s" % ("%+.2f (%.2f)" % (err[i[0]], swing[i[0]])
                                       if i and ok[i[0]] else ("unstable" if i else "-")))
            print("    %8g" % x + "".join(cells))
    worst = max(range(len(table)), key=lambda j: abs(drift[j]) if ok[j] else -1)
    print("cellSize: largest drift over the window %+.3f %% of v_SN (%s)"
          % (drift[worst], table.names()[worst]))
    two = [j for j in range(len(table)) if dim[j] == "2D"]
    if two:
        print("cellSize: 2D: largest distance off the mid-plane %.1e d, across the column "
              "%.1e d" % (max(off_plane[two]), max(lateral[two])))
    three = [j for j in range(len(table)) if dim[j] == "3D"]
    if three:
        print("cellSize: 3D: largest distance off the axis %.1e d" % max(lateral[three]))
    vol_err, min_eps = table.column(col["volumeError"]), table.column(col["minVoidage"])
    for j, name in enumerate(table.names()):
        print("cellSize: run %s: error %+.3f %% swing %.3f %% volume error %.1e "
              "lowest voidage %.4f" % (name, err[j], swing[j], vol_err[j], min_eps[j]))
    for o in dict.fromkeys(option):
        i = [j for j in range(len(table)) if option[j] == o]
        print("cellSize: volume check, option %s: largest |sum (1 - eps) V / V_p - 1| %.1e, "
              "lowest cell voidage %.4f" % (o, np.nanmax(vol_err[i]), np.nanmin(min_eps[i])))
    print("cellSize: %d runs, %d unstable; solver wall time %.0f s in all"
          % (len(table), int(np.sum(~ok)), np.nansum(wall)))

    plt = sweep.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11.5, 4.6))
    styles = {"3D": "-", "2D": "--"}
    for c, r in enumerate(res):
        for n, (o, dm) in enumerate(groups):
            i = sorted((j for j in range(len(table)) if dim[j] == dm and option[j] == o
                        and re_[j] == r and ok[j]), key=lambda j: dxd[j])
            if not i:
                continue
            label = "Re %g, %s%s" % (r, dm, "" if o == "none" else ", " + o)
            marker = "os^dv"[list(dict.fromkeys(option)).index(o) % 5]
            axes[0].plot(dxd[i], np.abs(err[i]), styles.get(dm, ":") + marker, color="C%d" % c,
                         mfc="none" if dm == "2D" else "C%d" % c, ms=5, label=label)
            axes[1].plot(dxd[i], np.maximum(swing[i], 1e-3), styles.get(dm, ":") + marker,
                         color="C%d" % c, mfc="none" if dm == "2D" else "C%d" % c, ms=5)
    lam = np.logspace(math.log10(0.5), math.log10(8.0), 50)
    axes[0].plot(lam, 75.0 / lam, ":", color="0.3", lw=1.2,
                 label="0.75 d/dx (Esmaily & Horwitz 2018, Stokes)")
    for ax in axes:
        for level, text in ((0.5, "0.5 % (target, dx/d >= 1)"), (2.0, "2 % (dx/d >= 0.5)")):
            sweep.tolerance(ax, level, 0.52, text)
        ax.axvline(1.0, color="0.7", lw=0.8)
    sweep.log_axes(axes[0], "cell size / particle diameter, dx/d", "|v / v_SN - 1| [%]",
                   legend="lower left", title="terminal velocity error (mean over the window)")
    handles, labels = axes[0].get_legend_handles_labels()
    legend_rows = math.ceil(len(handles) / 3) if len(handles) > 8 else 0
    if legend_rows:
        # many variants: the legend under both panels, where it hides no point
        axes[0].get_legend().remove()
        fig.set_size_inches(11.5, 4.6 + 0.13 * legend_rows)
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=6.5, frameon=False)
    axes[1].set_xscale("log")
    axes[1].set_yscale("log")
    axes[1].set_xlabel("cell size / particle diameter, dx/d")
    axes[1].set_ylabel("swing of v over the window [% of v_SN]")
    axes[1].set_title("swing as the sphere crosses cells", fontsize=9.5)
    axes[1].grid(True, which="both", alpha=0.3)
    fig.suptitle("settlingSphere/cellSize: glass in water, Schiller-Naumann drag, "
                 "pressure-gradient force; filled 3D, open 2D (one cell of depth dx)",
                 fontsize=10)
    if legend_rows:
        fig.tight_layout(rect=(0, 0.13 * legend_rows / (4.6 + 0.13 * legend_rows) + 0.02, 1, 1))
        fig.savefig(png, dpi=120)
        print("  plot: %s" % os.path.basename(png))
    else:
        sweep.save(fig, png)
    return ok


if __name__ == "__main__":
    a = sys.argv[1:]
    if a[:1] == ["--list"]:
        runs(a[1:])
    elif a[:1] == ["--setup"] and len(a) == 8:
        setup(a[1], float(a[2]), float(a[3]), a[4], float(a[5]), float(a[6]), a[7])
    elif a[:1] == ["--row"] and len(a) == 2:
        row(a[1])
    elif a[:1] == ["--report"] and len(a) == 3:
        sys.exit(0 if report(a[1], a[2]).all() else 1)
    else:
        sys.exit(__doc__)

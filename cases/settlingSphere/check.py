#!/usr/bin/env python3
"""Settling-sphere check (CFDEMcoupling settlingTestMPI, references.md section 9).

Reads the particle's velocity from the lagrangian output (<time>/lagrangian/dem/U, one
sphere, written every 0.005 s; postProcessing/dem/0/dem.dat has no velocity column) and
compares it with
  (a) the Schiller-Naumann terminal velocity with buoyancy: the final settling speed must
      lie within 2 % of it (exit status 1 otherwise);
  (b) the one-particle ODE dv/dt = (1 - rho_f/rho_p) g - 3/4 Cd(Re) rho_f |v| v / (rho_p d),
      Cd = 24/Re (1 + 0.15 Re^0.687), integrated with RK4 (step 1e-5 s = tau_p/1700): the largest
      deviation over the write times is printed.
Also checks the sphere never came within one diameter of the bottom wall, and writes
settlingVelocity.png when matplotlib is there.

Parameters come from the case: d from the lagrangian d, rho_p from the (single) material
in constant/demProperties, rho and nu from constant/transportProperties, g from constant/g.
numpy only (matplotlib optional).
"""
import os
import re
import sys

import numpy as np

case = os.path.dirname(os.path.abspath(__file__))
NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def body(path):
    """The text of an OpenFOAM file without comments and its FoamFile header."""
    with open(path) as f:
        text = f.read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r"FoamFile\s*\{[^}]*\}", " ", text, count=1)


def scalar_entry(path, keyword):
    """`keyword [dims] value;` or `keyword value;` (the first one in the file)."""
    m = re.search(r"\b%s\s+(?:\[[^\]]*\]\s*)?(%s)\s*;" % (keyword, NUMBER), body(path))
    if not m:
        sys.exit("check.py: no %s in %s" % (keyword, path))
    return float(m.group(1))


def lagrangian_list(path, width):
    """A lagrangian IOField: N(...) or N{value}; rows of `width` numbers."""
    text = body(path).strip()
    m = re.match(r"(\d+)\s*([({])", text)
    n = int(m.group(1))
    if m.group(2) == "{":
        values = [float(x) for x in re.findall(NUMBER, text[m.end():])][:width]
        return np.tile(values, (n, 1))
    values = [float(x) for x in re.findall(NUMBER, text[m.end():])]
    return np.array(values).reshape(n, -1)[:, :width]


def positions(path):
    """positions (v1706 format): n rows `(x y z) celli`."""
    text = body(path).strip()
    m = re.match(r"(\d+)\s*\(", text)
    rows = re.findall(r"\(\s*(%s)\s+(%s)\s+(%s)\s*\)" % (NUMBER, NUMBER, NUMBER),
                      text[m.end():])
    return np.array(rows, dtype=float)


# Parameters --------------------------------------------------------------------------
rho_f = scalar_entry(os.path.join(case, "constant", "transportProperties"), "rho")
nu = scalar_entry(os.path.join(case, "constant", "transportProperties"), "nu")
rho_p = scalar_entry(os.path.join(case, "constant", "demProperties"), "density")
gvec = np.array([float(x) for x in re.search(
    r"value\s*\(\s*(%s)\s+(%s)\s+(%s)\s*\)" % (NUMBER, NUMBER, NUMBER),
    body(os.path.join(case, "constant", "g"))).groups()])
g = np.linalg.norm(gvec)
down = gvec / g
mu = rho_f * nu

# Simulation: the write times with particles --------------------------------------------
times = []
for name in os.listdir(case):
    try:
        t = float(name)
    except ValueError:
        continue
    if os.path.isfile(os.path.join(case, name, "lagrangian", "dem", "U")):
        times.append((t, name))
times.sort()
if not times:
    sys.exit("check.py: no <time>/lagrangian/dem/U: run the case first")
t_sim = np.array([t for t, _ in times])
v_sim = np.array([lagrangian_list(os.path.join(case, n, "lagrangian", "dem", "U"), 3)[0]
                  for _, n in times]) @ down
d = lagrangian_list(os.path.join(case, times[-1][1], "lagrangian", "dem", "d"), 1)[0, 0]
heights = np.array([positions(os.path.join(case, n, "lagrangian", "dem", "positions"))[0]
                    for _, n in times]) @ (-down)


# References ----------------------------------------------------------------------------
def drag_rate(v):
    """3/4 Cd(Re) rho_f |v| / (rho_p d) = 18 mu (1 + 0.15 Re^0.687) / (rho_p d^2)."""
    re_p = rho_f * abs(v) * d / mu
    return 18.0 * mu * (1.0 + 0.15 * re_p ** 0.687) / (rho_p * d * d)


def rhs(v):
    return (1.0 - rho_f / rho_p) * g - drag_rate(v) * v


# Terminal velocity: rhs(v) = 0, by bisection between 0 and the Stokes value
v_stokes = (rho_p - rho_f) * g * d * d / (18.0 * mu)
lo, hi = 0.0, v_stokes
for _ in range(200):
    mid = 0.5 * (lo + hi)
    lo, hi = (mid, hi) if rhs(mid) > 0.0 else (lo, mid)
v_sn = 0.5 * (lo + hi)
re_sn = rho_f * v_sn * d / mu

# The ODE from rest, RK4 with h = 1e-5 s (tau_p / 1700), sampled at the write times
h = 1e-5
v_ode = np.empty_like(t_sim)
v, t, k = 0.0, 0.0, 0
for i, ts in enumerate(t_sim):
    n = int(round((ts - t) / h))
    for _ in range(n):
        a1 = rhs(v)
        a2 = rhs(v + 0.5 * h * a1)
        a3 = rhs(v + 0.5 * h * a2)
        a4 = rhs(v + h * a3)
        v += h * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0
    t += n * h
    v_ode[i] = v

# Report --------------------------------------------------------------------------------
final = v_sim[-1]
error_sn = (final - v_sn) / v_sn
deviation = np.abs(v_sim - v_ode)
worst = int(np.argmax(deviation))
tau_p = rho_p * d * d / (18.0 * mu)
print("settlingSphere: d = %g m, rho_p = %g, rho_f = %g kg/m3, nu = %g m2/s, g = %g m/s2"
      % (d, rho_p, rho_f, nu, g))
print("  Stokes terminal velocity      %.5f m/s (tau_p = %.4f s)" % (v_stokes, tau_p))
print("  Schiller-Naumann terminal     %.5f m/s (Re = %.4f)" % (v_sn, re_sn))
print("  simulated at t = %g s        %.5f m/s: %+.3f %% from Schiller-Naumann"
      % (t_sim[-1], final, 100.0 * error_sn))
print("  largest deviation from the ODE: %.2e m/s (%.3f %% of v_t) at t = %g s"
      % (deviation[worst], 100.0 * deviation[worst] / v_sn, t_sim[worst]))
print("  lowest centre height %.5f m (bottom wall at 0, diameter %g m)"
      % (heights.min(), d))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    tt = np.linspace(0.0, t_sim[-1], 400)
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(t_sim, v_sim, "o", ms=4, label="demPimpleFoam (lagrangian U)")
    ax.plot(np.concatenate([[0.0], t_sim]), np.concatenate([[0.0], v_ode]), "-",
            label="ODE, Schiller-Naumann + buoyancy (RK4)")
    ax.axhline(v_sn, ls="--", c="grey", label="terminal %.4f m/s" % v_sn)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("settling velocity [m/s]")
    ax.legend(loc="lower right")
    ax.set_title("settlingSphere: d = 0.1 mm, rho_p = 3000, rho_f = 10")
    fig.tight_layout()
    fig.savefig(os.path.join(case, "settlingVelocity.png"), dpi=120)
    print("  plot: settlingVelocity.png")
except ImportError:
    pass

ok = True
if abs(error_sn) > 0.02:
    print("FAIL: final velocity more than 2 % from the Schiller-Naumann terminal velocity")
    ok = False
if heights.min() < d:
    print("FAIL: the sphere reached the bottom wall; shorten endTime")
    ok = False
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)

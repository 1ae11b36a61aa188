#!/usr/bin/env python3
"""Bouncing-ball check (the seed's validation, section 3.1; references.md sections 0, 1).

Reads the bead's track (postProcessing/dem/<start>/track.dat, `output { track (0); }`:
one row a fluid step) and compares its height and velocity against time with
  (a) the ballistic reference: gravity only, impacts at y = r with v -> -e v;
  (b) the same with air: Schiller-Naumann drag and buoyancy, RK4 with a 1 us step,
      impacts at y = r with v -> -e v (the crossing interpolated within the step).
For each bounce it prints the impact time error (absolute, and as a fraction of the flight
that ends there: the flight's duration, impact to impact, against the reference's), the
rebound height error ((apex - apex_ref) / (apex_ref - r)) and the bounce's own restitution
sqrt((apex_k - r) / (apex_k-1 - r)) against e. It exits 1 if a bounce restitution is off e
by more than 1 %, a rebound height off (b) by more than 2 % or a flight (the time of the
impact that ends it) off (b) by more than 1 %, or if fewer than four rebounds were found.
The absolute impact times drift by the sum of the earlier flights' errors: printed only.

Events are taken from the samples with ballistic extrapolation (drag is negligible over
one fluid step), so they do not depend on the fluid step (1e-4 ... 1e-3 s): an impact is
the last sample falling above y = r extrapolated down to y = r (the moment of touch); an
apex is the highest sample extrapolated to v = 0.

Parameters come from the case: the particle's diameter, position and material (its density)
and the wallInteraction restitution from constant/demProperties, rho and nu from
constant/transportProperties, g from constant/g; the floor is the plane y = 0 (gravity -y).

    check.py [--case DIR] [--row] [--no-plot]
--row prints one line for ./sweep: bounces, worst |restitution error| % (vs e), worst
|height error| %, worst |flight error| %, stable (yes/no), worst |restitution error| % vs
(b)'s bounce restitution (which has the air's loss in it). numpy; matplotlib for
bouncingBall.png.
"""
import math
import os
import re
import sys

import numpy as np

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
args = sys.argv[1:]
case = os.path.dirname(os.path.abspath(__file__))
if "--case" in args:
    case = os.path.abspath(args[args.index("--case") + 1])
row_only = "--row" in args
plot = not row_only and "--no-plot" not in args


def body(path):
    """The text of an OpenFOAM file without comments and its FoamFile header."""
    with open(path) as f:
        text = f.read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r"FoamFile\s*\{[^}]*\}", " ", text, count=1)


def entry(text, keyword, where):
    m = re.search(r"\b%s\s+(?:\[[^\]]*\]\s*)?(%s)\s*;" % (keyword, NUMBER), text)
    if not m:
        sys.exit("check.py: no %s in %s" % (keyword, where))
    return float(m.group(1))


def vector(text, keyword, where):
    m = re.search(r"\b%s\s*\(\s*(%s)\s+(%s)\s+(%s)\s*\)" % ((keyword,) + (NUMBER,) * 3), text)
    if not m:
        sys.exit("check.py: no %s in %s" % (keyword, where))
    return np.array([float(x) for x in m.groups()])


# Parameters --------------------------------------------------------------------------
dem_path = os.path.join(case, "constant", "demProperties")
dem = body(dem_path)
particle = re.search(r"\bparticles\s*\(\s*\{([^}]*)\}", dem).group(1)
d = entry(particle, "diameter", "particles[0]")
x0 = vector(particle, "position", "particles[0]")
material = re.search(r"\bmaterial\s+(\w+)\s*;", particle).group(1)
materials = re.search(r"\bmaterials\s*\{(.*)\}\s*wallMaterial", dem, flags=re.S).group(1)
rho_p = entry(re.search(r"\b%s\s*\{([^}]*)\}" % material, materials).group(1), "density",
              "materials/" + material)
e = entry(re.search(r"\bwallInteraction\s*\{([^}]*)\}", dem).group(1), "restitution",
          "wallInteraction")
transport = os.path.join(case, "constant", "transportProperties")
rho_f = entry(body(transport), "rho", transport)
nu = entry(body(transport), "nu", transport)
gvec = vector(body(os.path.join(case, "constant", "g")), "value", "constant/g")
g = float(np.linalg.norm(gvec))
mu = rho_f * nu
r = 0.5 * d
h0 = float(x0[1])
g_eff = g * (1.0 - rho_f / rho_p)      # gravity with buoyancy

# Simulation ----------------------------------------------------------------------------
post = os.path.join(case, "postProcessing", "dem")
starts = sorted(os.listdir(post), key=float) if os.path.isdir(post) else []
track = os.path.join(post, starts[0], "track.dat") if starts else ""
if not os.path.isfile(track):
    sys.exit("check.py: no postProcessing/dem/<start>/track.dat: run the case first")
data = np.loadtxt(track, ndmin=2)
data = data[data[:, 1] == 0]
t_sim, y_sim, v_sim = data[:, 0], data[:, 3], data[:, 6]
finite = bool(np.all(np.isfinite(data)))


def touch(i):
    """Sample i falling above the floor, extrapolated to y = r: time, velocity."""
    y, v = y_sim[i], v_sim[i]
    tau = (v + math.sqrt(v * v + 2.0 * g_eff * max(y - r, 0.0))) / g_eff
    return t_sim[i] + tau, v - g_eff * tau


def lift_off(i):
    """Sample i rising above the floor, extrapolated back to y = r: time, velocity."""
    y, v = y_sim[i], v_sim[i]
    tau = (v - math.sqrt(v * v + 2.0 * g_eff * max(y - r, 0.0))) / g_eff
    return t_sim[i] + tau, v - g_eff * tau


impacts, impact_speeds, lifts, lift_speeds, apexes = [], [], [], [], []
turns = np.where((v_sim[:-1] < 0.0) & (v_sim[1:] >= 0.0))[0]
for j in turns:
    a = j
    while a > 0 and y_sim[a] < r:
        a -= 1
    b = j + 1
    while b < len(t_sim) - 1 and y_sim[b] < r:
        b += 1
    ti, vi = touch(a)
    tl, vl = lift_off(b)
    impacts.append(ti)
    impact_speeds.append(-vi)
    lifts.append(tl)
    lift_speeds.append(vl)
for k in range(len(turns)):
    # The apex between rebound k and the next impact (or the end of the record)
    lo = turns[k] + 1
    hi = turns[k + 1] if k + 1 < len(turns) else len(t_sim) - 1
    seg = np.arange(lo, hi + 1)
    top = seg[np.argmax(y_sim[seg])]
    if top == lo or top == hi:
        break                    # still rising at the end: no apex
    apexes.append(y_sim[top] + v_sim[top] ** 2 / (2.0 * g_eff))


# References ----------------------------------------------------------------------------
def reference_a(t_end):
    """Ballistic, gravity only: impact times, apexes; y(t), v(t) as functions."""
    v0 = math.sqrt(2.0 * g * (h0 - r))
    t_imp, apex, t = [], [], v0 / g
    k = 0
    while t < t_end + 0.05 and k < 100:   # the flights add up to a finite time
        t_imp.append(t)
        vk = e ** (k + 1) * v0
        apex.append(r + vk * vk / (2.0 * g))
        t += 2.0 * vk / g
        k += 1

    def state(ts):
        ts = np.asarray(ts, dtype=float)
        y, v = np.empty_like(ts), np.empty_like(ts)
        idx = np.searchsorted(t_imp, ts)
        for n, (tt, i) in enumerate(zip(ts, idx)):
            if i == 0:
                y[n], v[n] = h0 - 0.5 * g * tt * tt, -g * tt
            else:
                tau, vk = tt - t_imp[i - 1], e ** i * v0
                y[n], v[n] = r + vk * tau - 0.5 * g * tau * tau, vk - g * tau
        return y, v

    return t_imp, apex, state


def reference_b(t_end, h=1e-6, every=10):
    """Schiller-Naumann drag + buoyancy, RK4 with step h; impacts at y = r, v -> -e v.
    Returns impact times, apexes and samples (t, y, v) every `every` steps."""
    c_stokes = 18.0 * mu / (rho_p * d * d)
    re_per_v = rho_f * d / mu

    def accel(v):
        return -g_eff - c_stokes * (1.0 + 0.15 * (re_per_v * abs(v)) ** 0.687) * v

    y, v, t = h0, 0.0, 0.0
    t_imp, apex = [], []
    ts, ys, vs = [0.0], [y], [v]
    n = 0
    steps = int(t_end / h) + every
    while n < steps:
        y0, v0 = y, v
        k1v = accel(v)
        k2y, k2v = v + 0.5 * h * k1v, accel(v + 0.5 * h * k1v)
        k3y, k3v = v + 0.5 * h * k2v, accel(v + 0.5 * h * k2v)
        k4y, k4v = v + h * k3v, accel(v + h * k3v)
        y += h / 6.0 * (v + 2.0 * k2y + 2.0 * k3y + k4y)
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        n += 1
        t = n * h
        if v0 > 0.0 >= v:
            apex.append(max(y0, y))
        if y <= r and v < 0.0:
            s = (y0 - r) / (y0 - y)
            t_imp.append(t - h + s * h)
            v = -e * (v0 + s * (v - v0))
            y = r + v * (1.0 - s) * h
        if n % every == 0:
            ts.append(t)
            ys.append(y)
            vs.append(v)
    ts, ys, vs = np.array(ts), np.array(ys), np.array(vs)

    def state(tq):
        return np.interp(tq, ts, ys), np.interp(tq, ts, vs)

    return t_imp, apex, state


t_end = float(t_sim[-1])
imp_a, apex_a, state_a = reference_a(t_end)
imp_b, apex_b, state_b = reference_b(t_end)

# Per bounce ----------------------------------------------------------------------------
n_bounces = min(len(apexes), len(apex_b))
rows = []
for k in range(n_bounces):
    prev_sim = h0 if k == 0 else apexes[k - 1]
    prev_b = h0 if k == 0 else apex_b[k - 1]
    rest_sim = math.sqrt(max(apexes[k] - r, 0.0) / (prev_sim - r))
    rest_b = math.sqrt((apex_b[k] - r) / (prev_b - r))
    flight_b = imp_b[k] - (imp_b[k - 1] if k > 0 else 0.0)
    flight = impacts[k] - (impacts[k - 1] if k > 0 else 0.0)
    rows.append(dict(
        k=k + 1,
        t=impacts[k], t_b=imp_b[k],
        t_err=flight / flight_b - 1.0,
        e_v=lift_speeds[k] / impact_speeds[k],
        apex=apexes[k], apex_a=apex_a[k], apex_b=apex_b[k],
        h_err_a=(apexes[k] - apex_a[k]) / (apex_a[k] - r),
        h_err_b=(apexes[k] - apex_b[k]) / (apex_b[k] - r),
        rest=rest_sim, rest_b=rest_b, rest_err=rest_sim / e - 1.0,
    ))
# The impact that ends the last complete rebound
extra = None
if len(impacts) > n_bounces and len(imp_b) > n_bounces:
    k = n_bounces
    flight_b = imp_b[k] - imp_b[k - 1]
    flight = impacts[k] - impacts[k - 1]
    extra = dict(k=k + 1, t=impacts[k], t_b=imp_b[k], t_err=flight / flight_b - 1.0)

t_errs = [row["t_err"] for row in rows] + ([extra["t_err"]] if extra else [])
worst_rest = max(rows, key=lambda x: abs(x["rest_err"]))["rest_err"] if rows else float("nan")
worst_h = max(rows, key=lambda x: abs(x["h_err_b"]))["h_err_b"] if rows else float("nan")
worst_t = max(t_errs, key=abs) if t_errs else float("nan")
stable = (finite and n_bounces >= 4 and all(0.0 < row["rest"] < 1.0 for row in rows)
          and all(0.0 < row["e_v"] < 1.0 for row in rows))

if row_only:
    worst_rest_b = max((abs(row["rest"] / row["rest_b"] - 1.0) for row in rows),
                       default=float("nan"))
    print("%d %.4f %.4f %.4f %s %.4f" % (n_bounces, 100 * abs(worst_rest), 100 * abs(worst_h),
                                         100 * abs(worst_t), "yes" if stable else "no",
                                         100 * worst_rest_b))
    sys.exit(0)

# Height and velocity against time, away from the impacts (+-2 ms of either's)
y_a, v_a = state_a(t_sim)
y_b, v_b = state_b(t_sim)
near = np.zeros_like(t_sim, dtype=bool)
for ti in list(impacts) + list(imp_b):
    near |= np.abs(t_sim - ti) < 2e-3
away = ~near

print("bouncingBall: d = %g mm, rho_p = %g kg/m3, e = %g, air rho_f = %g kg/m3, nu = %g m2/s,"
      " g = %g m/s2, released at rest at y = %g mm (floor y = 0)"
      % (1e3 * d, rho_p, e, rho_f, nu, g, 1e3 * h0))
print("  references: (a) ballistic, e = %g; (b) + Schiller-Naumann drag + buoyancy (RK4, 1 us)"
      % e)
print("  %d samples, %g s; %d impacts, %d complete rebounds" % (len(t_sim), t_end,
                                                             len(impacts), n_bounces))
print("  bounce | impact t [s]: sim, (b), error [ms], flight error [%%] | apex [mm]: sim, (a), (b),"
      " error vs (a), (b) [%%] | restitution: apexes, velocities, (b); error vs %g [%%]" % e)
for row in rows:
    print("  %d | %.5f %.5f %+5.2f %+6.3f | %7.3f %7.3f %7.3f %+6.3f %+6.3f | %.5f %.5f %.5f %+6.3f"
          % (row["k"], row["t"], row["t_b"], 1e3 * (row["t"] - row["t_b"]), 100 * row["t_err"],
             1e3 * row["apex"],
             1e3 * row["apex_a"], 1e3 * row["apex_b"], 100 * row["h_err_a"],
             100 * row["h_err_b"], row["rest"], row["e_v"], row["rest_b"],
             100 * row["rest_err"]))
if extra:
    print("  %d | %.5f %.5f %+5.2f %+6.3f | (the record ends before its apex)"
          % (extra["k"], extra["t"], extra["t_b"], 1e3 * (extra["t"] - extra["t_b"]),
             100 * extra["t_err"]))
print("  worst bounce restitution error: %+.3f %% (vs e = %g, tolerance 1 %%)"
      % (100 * worst_rest, e))
print("  worst rebound height error: %+.3f %% (vs (b), tolerance 2 %%)" % (100 * worst_h))
print("  worst impact time error: %+.3f %% of its flight (flight duration vs (b), tolerance 1 %%)"
      % (100 * worst_t))
print("  against time, away from impacts (+-2 ms): largest |y - y_a| %.3f mm, |y - y_b| %.3f mm,"
      " |v - v_a| %.4f m/s, |v - v_b| %.4f m/s"
      % (1e3 * np.abs(y_sim - y_a)[away].max(), 1e3 * np.abs(y_sim - y_b)[away].max(),
         np.abs(v_sim - v_a)[away].max(), np.abs(v_sim - v_b)[away].max()))

if plot:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        tt = np.linspace(0.0, t_end, 4000)
        ya, va = state_a(tt)
        yb, vb = state_b(tt)
        fig, (ax1, ax2, ax3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True,
                                            gridspec_kw=dict(height_ratios=[3, 2, 2]))
        ax1.plot(t_sim, 1e3 * y_sim, "-", lw=2.2, color="C0", label="demPimpleFoam (track.dat)")
        ax1.plot(tt, 1e3 * ya, "--", lw=1, color="k", label="(a) ballistic, e = %g" % e)
        ax1.plot(tt, 1e3 * yb, ":", lw=1.4, color="C3", label="(b) + drag + buoyancy")
        ax1.set_ylabel("centre height y [mm]")
        ax1.legend(loc="upper right", fontsize=8)
        ax1.set_title("bouncingBall: 6 mm Teflon bead on glass in air, e = %g" % e,
                      fontsize=10)
        ax2.plot(t_sim, v_sim, "-", lw=2.2, color="C0", label="demPimpleFoam")
        ax2.plot(tt, va, "--", lw=1, color="k", label="(a)")
        ax2.plot(tt, vb, ":", lw=1.4, color="C3", label="(b)")
        ax2.set_ylabel("vertical velocity [m/s]")
        ax3.plot(t_sim, 1e3 * (y_sim - y_a), "--", lw=1, color="k", label="sim - (a)")
        ax3.plot(t_sim, 1e3 * (y_sim - y_b), "-", lw=1.2, color="C3", label="sim - (b)")
        ax3.set_ylabel("height difference [mm]")
        ax3.set_xlabel("t [s]")
        ax3.legend(loc="lower left", fontsize=8)
        for ax in (ax1, ax2, ax3):
            ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(case, "bouncingBall.png"), dpi=120)
        print("  plot: bouncingBall.png")
    except ImportError:
        pass

ok = True
if n_bounces < 4:
    print("FAIL: %d complete rebounds found, at least 4 expected" % n_bounces)
    ok = False
if not finite:
    print("FAIL: non-finite values in track.dat")
    ok = False
if any(abs(row["rest_err"]) > 0.01 for row in rows):
    print("FAIL: a bounce's restitution is more than 1 % off e")
    ok = False
if any(abs(row["h_err_b"]) > 0.02 for row in rows):
    print("FAIL: a rebound height is more than 2 % off reference (b)")
    ok = False
if any(abs(x) > 0.01 for x in t_errs):
    print("FAIL: a flight (impact to impact) is more than 1 % off reference (b)")
    ok = False
print("PASS" if ok else "FAIL")
sys.exit(0 if ok else 1)

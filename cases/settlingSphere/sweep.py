#!/usr/bin/python3
"""The figures and the plot of ./sweep (settlingSphere, fluid deltaT x couplingInterval).

    sweep.py --row RUN          one line: terminal error %, largest ODE deviation % of v_t,
                                stable (yes/no), shape error %, from
                                RUN/postProcessing/dem/0/track.dat
    sweep.py --plot DAT PNG     both errors against wall time, log axes, the Pareto front
                                (no other setting both faster and more accurate) of each
                                marked, the case's setting (1e-3, 1) labelled
terminal: v at the last DEM call (t = 0.2 s, 12 tau) against the Schiller-Naumann terminal
velocity; ODE: max |v - v_ODE| over every DEM call, v_ODE the one-particle ODE (RK4);
shape: max |v / v_end - v_ODE / v_ODE,end|, the transient with the terminal bias taken out.
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import settling  # noqa: E402


def row(run):
    sphere = settling.Sphere(run)
    t, x, u = settling.track(run)
    v = u @ sphere.down
    v_t = sphere.terminal()
    v_ode = sphere.ode(t)
    stable = bool(np.all(np.isfinite(v))) and len(t) > 2
    terminal = abs(v[-1] / v_t - 1.0)
    ode = float(np.max(np.abs(v - v_ode))) / v_t
    # v(t) scaled by its own end value against the ODE's: the transient without the bias
    shape = float(np.max(np.abs(v / v[-1] - v_ode / v_ode[-1])))
    print("%.4f %.4f %s %.4f" % (100 * terminal, 100 * ode, "yes" if stable else "no",
                                 100 * shape))


def pareto(cost, error):
    front = []
    for i in sorted(range(len(cost)), key=lambda i: (cost[i], error[i])):
        if math.isfinite(error[i]) and (not front or error[i] < error[front[-1]]):
            front.append(i)
    return front


def plot(dat, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [line.split() for line in open(dat) if line.strip() and not line.startswith("#")]
    name = [r[0] for r in rows]
    terminal = np.array([float(r[3]) for r in rows])
    ode = np.array([float(r[4]) for r in rows])
    wall = np.array([float(r[5]) for r in rows])
    ok = np.array([r[6] == "yes" for r in rows])
    shape = np.array([float(r[8]) for r in rows])
    cpu = np.array([float(r[9]) if len(r) > 9 else math.nan for r in rows])
    markers = {"1": "o", "2": "s", "5": "D"}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    panels = ((axes[0], [(terminal, "C2", "|v(0.2 s) / v_SN - 1|")], "terminal velocity"),
              (axes[1], [(ode, "C0", "largest |v - v_ODE| / v_t"),
                         (shape, "C1", "largest |v / v_end - v_ODE / v_ODE,end|")],
               "v(t) against the ODE"))
    for ax, series, title in panels:
        for values, color, what in series:
            for i in range(len(rows)):
                n = name[i].split(":")[1]
                ax.plot(wall[i], max(values[i], 1e-4), markers.get(n, "^"), ms=6,
                        mfc=color if ok[i] else "none", mec=color if ok[i] else "red")
            front = pareto(wall, np.where(ok, values, np.nan))
            ax.plot(wall[front], np.maximum(values[front], 1e-4), "-", color=color, lw=1.3,
                    label="%s (Pareto front)" % what)
            if values is shape:
                continue
            for i in range(len(rows)):
                bold = name[i] == "1e-3:1"
                ax.annotate(("case " if bold else "") + name[i].replace(":", ", "),
                            (wall[i], max(values[i], 1e-4)), textcoords="offset points",
                            xytext=(3, 5 if i % 2 else -9), fontsize=6.5,
                            fontweight="bold" if bold else "normal")
        if np.isfinite(cpu).any():
            first = series[0][0]
            ax.plot(cpu, np.maximum(first, 1e-4), "x", color="0.6", ms=4,
                    label="same, against CPU time")
        for n, m in markers.items():
            ax.plot([], [], m, color="0.4", mfc="none", label="couplingInterval %s" % n)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("demPimpleFoam wall time [s]   (labels: deltaT, couplingInterval)")
        ax.set_ylabel("error [%]")
        ax.set_title(title, fontsize=9.5)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    fig.suptitle("settlingSphere: fluid deltaT and couplingInterval (Re = 1.37, tau = 16.7 ms;"
                 " tolerance of the case 2 %)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--row":
        row(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "--plot":
        plot(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)

#!/usr/bin/python3
"""Plots sweep.dat (written by ./sweep): the larger of the two errors of each setting (below
U_mf vs Ergun, above U_mf vs the bed weight), and each of the two, against its wall time
(left) and against the DEM sub-steps it took (right), log axes, with the Pareto front of
the larger error (no other stable setting is both cheaper and more accurate) marked, the
case's setting (20 steps per contact, deltaT 5e-4) labelled and unstable or failed
settings as red crosses.
    plot_sweep.py sweep.dat sweep.png"""

import math
import os
import sys

import numpy as np

ROOT = os.environ.get("DEM_ROOT") or os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", "..")
sys.path.insert(0, os.path.join(ROOT, "etc", "python"))
from demcase import sweep  # noqa: E402

CASE = "20:5e-4"
TOLERANCE = 10.0    # %: check.py's below U_mf (the larger of its two)


def plot(dat, png):
    table = sweep.Table(dat)
    name = table.names()
    ergun, weight, worst, wall = table.column(1), table.column(2), table.column(3), table.column(4)
    ok = table.flag(5) & np.isfinite(worst)
    substeps, cpu = table.column(8), table.column(10)
    finite = worst[np.isfinite(worst)]
    top = 2.0 * max(finite.max() if finite.size else 1.0, TOLERANCE)
    floor = 0.5 * min(np.nanmin(np.concatenate([ergun, weight, [1.0]])), 1.0)
    floor = max(floor, 1e-2)

    plt = sweep.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, cost, label in ((axes[0], wall, "demPimpleFoam wall time [s]"),
                            (axes[1], substeps, "DEM sub-steps over the run")):
        stable = [i for i in range(len(name)) if ok[i]]
        front = sweep.pareto(cost, worst, ok)
        if cost is wall:
            ax.plot(cpu[stable], worst[stable], "s", mfc="none", color="0.65", ms=5,
                    label="larger error, against CPU time")
        ax.plot(cost[stable], worst[stable], "o", color="C0", label="larger of the two")
        ax.plot(cost[stable], np.maximum(ergun[stable], floor), "v", mfc="none", color="C2",
                label="below U_mf vs Ergun")
        ax.plot(cost[stable], np.maximum(weight[stable], floor), "^", mfc="none", color="C1",
                label="above U_mf vs bed weight")
        sweep.mark_front(ax, cost, worst, front, "Pareto front (larger error)")
        sweep.mark_targets(ax, name, cost, worst, table.column(6), ok)
        sweep.mark_unstable(ax, cost, worst, ok, top, "unstable / failed")
        for i in range(len(name)):
            if sweep.is_target(name[i]):
                continue
            y = worst[i] if ok[i] else top
            text = name[i].replace(":", ", ")
            if name[i] == CASE:
                ax.annotate("case: " + text, (cost[i], y), textcoords="offset points",
                            xytext=(12, -34), fontsize=8, fontweight="bold",
                            arrowprops=dict(arrowstyle="-", color="0.4"))
            else:
                ax.annotate(text, (cost[i], y), textcoords="offset points", xytext=(0, 9),
                            ha="center", fontsize=7.5)
        lo = np.nanmin(np.concatenate([cost, cpu])) if cost is wall else np.nanmin(cost)
        xs = np.sort(cost[np.isfinite(cost)])
        sweep.tolerance(ax, TOLERANCE, math.sqrt(xs[-1] * xs[-2]) if len(xs) > 1 else xs[-1],
                        "check.py tolerance %g %%" % TOLERANCE, va="top", ha="center")
        sweep.log_axes(ax, label, "|error| [%]", legend="lower right")
        ax.set_xlim(lo / 1.3, np.nanmax(cost) * 1.6)
        ax.set_ylim(floor / 1.5, top * 2.5)
    fig.suptitle("ergunBed (short variant): collisionResolutionSteps, fluid deltaT "
                 "(labels: steps, deltaT)%s" % ("" if not all(ok) else "; every setting stable"),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    sweep.main(__doc__, plot)

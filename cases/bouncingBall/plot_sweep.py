#!/usr/bin/python3
"""Plots sweep.dat (written by ./sweep): the worst rebound height error and the worst bounce
restitution error of each setting against its wall time (left) and against the DEM
sub-steps it took (right), log axes, with the Pareto front of the height error (no other
stable setting is both cheaper and more accurate) marked, the seed's setting (30 steps per
contact, deltaT 1e-4) labelled and unstable settings as red crosses. When every setting
has a release height (STEPS:DELTAT:Y0), the errors are plotted against the steps instead.
    plot_sweep.py sweep.dat sweep.png"""

import math
import os
import sys

import numpy as np

ROOT = os.environ.get("DEM_ROOT") or os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", "..")
sys.path.insert(0, os.path.join(ROOT, "etc", "python"))
from demcase import sweep  # noqa: E402

# check.py's limits
HEIGHT_TOL, REST_TOL = 1.25, 1.0


def phases(table, png):
    """Settings STEPS:DELTAT:Y0 (several release heights a setting): the worst errors of
    each run against collisionResolutionSteps, with the largest of each setting joined."""
    steps, rest, height, flight = table.column(5), table.column(10), table.column(2), table.column(7)
    plt = sweep.pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    levels = np.unique(steps)
    for values, marker, color, label in ((height, "o", "C0", "rebound height (worst of 4)"),
                                         (rest, "^", "C2", "bounce restitution vs (b)'s (worst of 4)"),
                                         (flight, "s", "C1", "flight duration (worst of 5)")):
        ax.plot(steps, np.maximum(values, 1e-3), marker, mfc="none", color=color, label=label)
        ax.plot(levels, [values[steps == n].max() for n in levels], "-", color=color, lw=1)
    sweep.tolerance(ax, HEIGHT_TOL, levels[0], " height tolerance %g %%" % HEIGHT_TOL)
    sweep.tolerance(ax, REST_TOL, levels[0], " restitution tolerance %g %%" % REST_TOL,
                    ls=":", color="0.6", va="top")
    sweep.log_axes(ax, "collisionResolutionSteps (%d release heights each; lines: the largest)"
                   % (len(table) // len(levels)), "|error| vs reference (b) [%]",
                   legend="lower left",
                   title="bouncingBall: error against resolution, contact onsets at random phases")
    ax.set_xticks(levels)
    ax.set_xticklabels(["%g" % n for n in levels])
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def plot(dat, png):
    table = sweep.Table(dat)
    name = table.names()
    if all(n.count(":") == 2 for n in name):
        return phases(table, png)
    rest, height, wall, ok = table.column(1), table.column(2), table.column(3), table.flag(4)
    substeps, cpu = table.column(8), table.column(11)
    finite = height[np.isfinite(height)]
    top = 2.0 * max(finite.max() if finite.size else 1.0, 2.0)

    plt = sweep.pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, cost, label in ((axes[0], wall, "demPimpleFoam wall time [s]"),
                            (axes[1], substeps, "DEM sub-steps over the run")):
        front = sweep.pareto(cost, height, ok)
        stable = [i for i in range(len(name)) if ok[i]]
        if cost is wall and np.isfinite(cpu).any():
            ax.plot(cpu, height, "s", mfc="none", color="0.65", ms=5,
                    label="height, against CPU time")
        ax.plot(cost[stable], height[stable], "o", color="C0", label="rebound height (worst)")
        ax.plot(cost[stable], np.maximum(rest[stable], 1e-3), "^", mfc="none", color="C2",
                label="bounce restitution (worst)")
        sweep.mark_front(ax, cost, height, front, "Pareto front (height)")
        sweep.mark_targets(ax, name, cost, height, table.column(5), ok)
        sweep.mark_unstable(ax, cost, height, ok, top)
        for i in range(len(name)):
            if sweep.is_target(name[i]):
                continue
            y = height[i] if math.isfinite(height[i]) else top
            text = name[i].replace(":", ", ")
            if name[i] == "30:1e-4":
                text = "seed: " + text
                ax.annotate(text, (cost[i], y), textcoords="offset points", xytext=(8, 10),
                            fontsize=8, fontweight="bold",
                            arrowprops=dict(arrowstyle="-", color="0.4"))
            else:
                ax.annotate(text, (cost[i], y), textcoords="offset points", xytext=(5, -10),
                            fontsize=7.5)
        sweep.tolerance(ax, HEIGHT_TOL, cost.min(), " height tolerance %g %%" % HEIGHT_TOL)
        sweep.tolerance(ax, REST_TOL, cost.min(), " restitution tolerance %g %%" % REST_TOL,
                        ls=":", color="0.6", va="top")
        sweep.log_axes(ax, label, "|error| vs reference [%]", legend="lower right")
        lo = np.nanmin(np.concatenate([cost, cpu])) if cost is wall else cost.min()
        ax.set_xlim(lo / 1.6, cost.max() * 2.5)
        ax.set_ylim(5e-3, top * 1.5)
    fig.suptitle("bouncingBall: collisionResolutionSteps, fluid deltaT (labels: steps, deltaT)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    sweep.main(__doc__, plot)

#!/usr/bin/python3
"""Plots sweep.dat (written by ./sweep): the worst rebound height error and the worst bounce
restitution error of each setting against its wall time (left) and against the DEM
sub-steps it took (right), log axes, with the Pareto front of the height error (no other
stable setting is both cheaper and more accurate) marked, the seed's setting (30 steps per
contact, deltaT 1e-4) labelled and unstable settings as red crosses. When every setting
has a release height (STEPS:DELTAT:Y0), the errors are plotted against the steps instead.
    plot_sweep.py sweep.dat sweep.png"""

import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def pareto(cost, error, ok):
    """Indices of the stable points that no other stable point beats in cost and error."""
    front = []
    for i in sorted((i for i in range(len(cost)) if ok[i]), key=lambda i: (cost[i], error[i])):
        if not front or error[i] < error[front[-1]]:
            front.append(i)
    return front


def phases(rows, png):
    """Settings STEPS:DELTAT:Y0 (several release heights a setting): the worst errors of
    each run against collisionResolutionSteps, with the largest of each setting joined."""
    steps = np.array([float(r[5]) for r in rows])
    rest = np.array([float(r[10]) for r in rows])
    height = np.array([float(r[2]) for r in rows])
    flight = np.array([float(r[7]) for r in rows])
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    levels = np.unique(steps)
    for values, marker, color, label in ((height, "o", "C0", "rebound height (worst of 4)"),
                                         (rest, "^", "C2", "bounce restitution vs (b)'s (worst of 4)"),
                                         (flight, "s", "C1", "flight duration (worst of 5)")):
        ax.plot(steps, np.maximum(values, 1e-3), marker, mfc="none", color=color, label=label)
        ax.plot(levels, [values[steps == n].max() for n in levels], "-", color=color, lw=1)
    ax.axhline(2.0, color="0.4", ls="--", lw=1)
    ax.axhline(1.0, color="0.6", ls=":", lw=1)
    ax.text(levels[0], 2.0, " height tolerance 2 %", va="bottom", fontsize=7.5, color="0.3")
    ax.text(levels[0], 1.0, " restitution, flight tolerance 1 %", va="bottom", fontsize=7.5,
            color="0.4")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(levels)
    ax.set_xticklabels(["%g" % n for n in levels])
    ax.set_xlabel("collisionResolutionSteps (%d release heights each; lines: the largest)"
                  % (len(rows) // len(levels)))
    ax.set_ylabel("|error| vs reference (b) [%]")
    ax.set_title("bouncingBall: error against resolution, contact onsets at random phases",
                 fontsize=9.5)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(png, dpi=120)


def main(dat, png):
    rows = [line.split() for line in open(dat) if line.strip() and not line.startswith("#")]
    if all(r[0].count(":") == 2 for r in rows):
        return phases(rows, png)
    name = [r[0] for r in rows]
    rest = np.array([float(r[1]) for r in rows])
    height = np.array([float(r[2]) for r in rows])
    wall = np.array([float(r[3]) for r in rows])
    ok = [r[4] == "yes" for r in rows]
    substeps = np.array([float(r[8]) for r in rows])
    cpu = np.array([float(r[11]) if len(r) > 11 else math.nan for r in rows])
    finite = height[np.isfinite(height)]
    top = 2.0 * max(finite.max() if finite.size else 1.0, 2.0)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, cost, label in ((axes[0], wall, "demPimpleFoam wall time [s]"),
                            (axes[1], substeps, "DEM sub-steps over the run")):
        front = pareto(cost, height, ok)
        stable = [i for i in range(len(rows)) if ok[i]]
        if cost is wall and np.isfinite(cpu).any():
            ax.plot(cpu, height, "s", mfc="none", color="0.65", ms=5,
                    label="height, against CPU time")
        ax.plot(cost[stable], height[stable], "o", color="C0", label="rebound height (worst)")
        ax.plot(cost[stable], np.maximum(rest[stable], 1e-3), "^", mfc="none", color="C2",
                label="bounce restitution (worst)")
        if front:
            ax.plot(cost[front], height[front], "-", color="C3", lw=1.5, zorder=1)
            ax.plot(cost[front], height[front], "o", mfc="none", mec="C3", ms=13, mew=1.5,
                    label="Pareto front (height)")
        bad = [i for i in range(len(rows)) if not ok[i]]
        if bad:
            y = [height[i] if math.isfinite(height[i]) else top for i in bad]
            ax.plot(cost[bad], y, "x", color="red", ms=10, mew=2, label="unstable")
        for i in range(len(rows)):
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
        ax.axhline(2.0, color="0.4", ls="--", lw=1)
        ax.axhline(1.0, color="0.6", ls=":", lw=1)
        ax.text(cost.min(), 2.0, " height tolerance 2 %", va="bottom", fontsize=7.5, color="0.3")
        ax.text(cost.min(), 1.0, " restitution tolerance 1 %", va="bottom", fontsize=7.5,
                color="0.4")
        ax.set_xscale("log")
        ax.set_yscale("log")
        lo = np.nanmin(np.concatenate([cost, cpu])) if cost is wall else cost.min()
        ax.set_xlim(lo / 1.6, cost.max() * 2.5)
        ax.set_ylim(5e-3, top * 1.5)
        ax.set_xlabel(label)
        ax.set_ylabel("|error| vs reference [%]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7.5, loc="lower right")
    fig.suptitle("bouncingBall: collisionResolutionSteps, fluid deltaT (labels: steps, deltaT)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

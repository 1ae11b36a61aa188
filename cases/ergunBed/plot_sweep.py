#!/usr/bin/python3
"""Plots sweep.dat (written by ./sweep): the larger of the two errors of each setting (below
U_mf vs Ergun, above U_mf vs the bed weight), and each of the two, against its wall time
(left) and against the DEM sub-steps it took (right), log axes, with the Pareto front of
the larger error (no other stable setting is both cheaper and more accurate) marked, the
case's setting (20 steps per contact, deltaT 5e-4) labelled and unstable or failed
settings as red crosses.
    plot_sweep.py sweep.dat sweep.png"""

import math
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

CASE = "20:5e-4"
TOLERANCE = 10.0


def pareto(cost, error, ok):
    """Indices of the stable points that no other stable point beats in cost and error."""
    front = []
    for i in sorted((i for i in range(len(cost)) if ok[i]), key=lambda i: (cost[i], error[i])):
        if not front or error[i] < error[front[-1]]:
            front.append(i)
    return front


def main(dat, png):
    rows = [line.split() for line in open(dat) if line.strip() and not line.startswith("#")]
    if not rows:
        sys.exit("plot_sweep.py: no rows in %s" % dat)
    name = [r[0] for r in rows]
    ergun = np.array([float(r[1]) for r in rows])
    weight = np.array([float(r[2]) for r in rows])
    worst = np.array([float(r[3]) for r in rows])
    wall = np.array([float(r[4]) for r in rows])
    ok = [r[5] == "yes" and math.isfinite(worst[i]) for i, r in enumerate(rows)]
    substeps = np.array([float(r[8]) for r in rows])
    cpu = np.array([float(r[10]) for r in rows])
    finite = worst[np.isfinite(worst)]
    top = 2.0 * max(finite.max() if finite.size else 1.0, TOLERANCE)
    floor = 0.5 * min(np.nanmin(np.concatenate([ergun, weight, [1.0]])), 1.0)
    floor = max(floor, 1e-2)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    for ax, cost, label in ((axes[0], wall, "demPimpleFoam wall time [s]"),
                            (axes[1], substeps, "DEM sub-steps over the run")):
        stable = [i for i in range(len(rows)) if ok[i]]
        front = pareto(cost, worst, ok)
        if cost is wall:
            ax.plot(cpu[stable], worst[stable], "s", mfc="none", color="0.65", ms=5,
                    label="larger error, against CPU time")
        ax.plot(cost[stable], worst[stable], "o", color="C0", label="larger of the two")
        ax.plot(cost[stable], np.maximum(ergun[stable], floor), "v", mfc="none", color="C2",
                label="below U_mf vs Ergun")
        ax.plot(cost[stable], np.maximum(weight[stable], floor), "^", mfc="none", color="C1",
                label="above U_mf vs bed weight")
        if front:
            ax.plot(cost[front], worst[front], "-", color="C3", lw=1.5, zorder=1)
            ax.plot(cost[front], worst[front], "o", mfc="none", mec="C3", ms=13, mew=1.5,
                    label="Pareto front (larger error)")
        bad = [i for i in range(len(rows)) if not ok[i]]
        if bad:
            y = [worst[i] if math.isfinite(worst[i]) else top for i in bad]
            ax.plot(cost[bad], y, "x", color="red", ms=10, mew=2, label="unstable / failed")
        for i in range(len(rows)):
            y = worst[i] if ok[i] else top
            text = name[i].replace(":", ", ")
            if name[i] == CASE:
                ax.annotate("case: " + text, (cost[i], y), textcoords="offset points",
                            xytext=(12, -34), fontsize=8, fontweight="bold",
                            arrowprops=dict(arrowstyle="-", color="0.4"))
            else:
                ax.annotate(text, (cost[i], y), textcoords="offset points", xytext=(0, 9),
                            ha="center", fontsize=7.5)
        ax.axhline(TOLERANCE, color="0.4", ls="--", lw=1)
        lo = np.nanmin(np.concatenate([cost, cpu])) if cost is wall else np.nanmin(cost)
        xs = np.sort(cost[np.isfinite(cost)])
        ax.text(math.sqrt(xs[-1] * xs[-2]) if len(xs) > 1 else xs[-1], TOLERANCE * 0.97,
                "check.py tolerance 10 %", va="top", ha="center", fontsize=7.5, color="0.3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(lo / 1.3, np.nanmax(cost) * 1.6)
        ax.set_ylim(floor / 1.5, top * 2.5)
        ax.set_xlabel(label)
        ax.set_ylabel("|error| [%]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7.5, loc="lower right")
    fig.suptitle("ergunBed (short variant): collisionResolutionSteps, fluid deltaT "
                 "(labels: steps, deltaT)%s" % ("" if not all(ok) else "; every setting stable"),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

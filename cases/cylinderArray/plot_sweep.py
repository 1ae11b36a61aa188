#!/usr/bin/python3
"""Plots sweep.dat (written by ./sweep): |error| of the pressure gradient against the
wall time of each mesh level, with the Pareto front (no other level is both faster and
more accurate) marked.    plot_sweep.py sweep.dat sweep.png"""

import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def pareto(times, errors):
    """Indices of the points that no other point beats in both time and error."""
    front = []
    for i in np.argsort(times, kind="stable"):
        if not front or errors[i] < errors[front[-1]]:
            front.append(int(i))
    return front


def extrapolate(cells, err_signed, min_cells=2048):
    """Error at infinite resolution from the fit e = e0 + a h + b h^2, h = cells^-1/2,
    over the levels with at least min_cells cells (None if fewer than four)."""
    keep = cells >= min_cells
    if keep.sum() < 4:
        return None
    h = cells[keep] ** -0.5
    a = np.vstack([np.ones_like(h), h, h**2]).T
    return float(np.linalg.lstsq(a, err_signed[keep], rcond=None)[0][0])


def main(dat, png):
    rows = [line.split() for line in open(dat) if line.strip() and not line.startswith("#")]
    level = [r[0] for r in rows]
    cells = np.array([int(r[1]) for r in rows])
    err_signed = np.array([float(r[5]) for r in rows])
    err = np.abs(err_signed)
    wall = np.array([float(r[7]) for r in rows])
    cpu = np.array([float(r[8]) for r in rows])

    front = pareto(wall, err)
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    ax.plot(cpu, err, "s", mfc="none", color="0.6", label="same, against CPU time")
    ax.plot(wall, err, "o", color="C0", label="mesh level (wall time)")
    ax.plot(wall[front], err[front], "-", color="C3", lw=1.5, zorder=1)
    ax.plot(wall[front], err[front], "o", mfc="none", mec="C3", ms=13, mew=1.5,
            label="Pareto front")
    for x, y, name, n, e in zip(wall, err, level, cells, err_signed):
        ax.annotate("%s\n%d" % (name, n), (x, y), textcoords="offset points",
                    xytext=(0, 7), ha="center", va="bottom", fontsize=7.5)
        ax.annotate("%+.2f %%" % e, (x, y), textcoords="offset points", xytext=(0, -8),
                    ha="center", va="top", fontsize=7.5)
    ax.axhline(2.0, color="0.4", ls="--", lw=1)
    ax.text(min(wall.min(), cpu.min()), 2.0, " tolerance 2 %", va="bottom", fontsize=8,
            color="0.3")
    e0 = extrapolate(cells, err_signed)
    if e0 is not None:
        print("plot_sweep.py: error extrapolated to infinite resolution (e0 + a h + b h^2,"
              " levels >= 2048 cells): %+.3f %%" % e0)
        ax.axhline(abs(e0), color="C2", ls=":", lw=1.2)
        ax.text(max(wall.max(), cpu.max()), abs(e0), "extrapolated to h -> 0: %+.2f %% " % e0,
                va="bottom", ha="right", fontsize=8, color="C2")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(min(err.min(), abs(e0) if e0 else 1.0) / 2, 5.0)
    ax.set_xlim(min(wall.min(), cpu.min()) / 1.5, max(wall.max(), cpu.max()) * 4)
    ax.set_xlabel("pimpleFoam run time [s]   (labels: level, cells, signed error)")
    ax.set_ylabel("|G / G_ref - 1| [%]")
    ax.set_title("Periodic square array, c = 0.0962: pressure gradient vs\n"
                 "Sangani & Acrivos (1982)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])

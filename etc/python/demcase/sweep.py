"""Sweep tables and plots: the cases' sweep scripts write one row a setting to a .dat file
(# comment lines, columns separated by blanks; "nan" and "yes"/"no" allowed), their
plot_sweep.py read it back, mark the Pareto front (no other stable setting both cheaper
and more accurate) and draw errors against cost on log axes.
"""
import math
import os
import sys

import numpy as np


class Table:
    """The rows of a sweep .dat file; column(i) as a numpy array."""

    def __init__(self, path):
        with open(path) as f:
            self.rows = [line.split() for line in f if line.strip() and not line.startswith("#")]
        if not self.rows:
            sys.exit("%s: no rows" % path)

    def __len__(self):
        return len(self.rows)

    def names(self, i=0):
        """Column i as strings (the setting's name by default)."""
        return [r[i] for r in self.rows]

    def column(self, i, missing=math.nan):
        """Column i as floats; `missing` where a row is shorter (an older file)."""
        return np.array([float(r[i]) if len(r) > i else missing for r in self.rows])

    def flag(self, i):
        """Column i == "yes", as a boolean array."""
        return np.array([len(r) > i and r[i] == "yes" for r in self.rows])


def pareto(cost, error, ok=None):
    """Indices of the Pareto front: the stable (ok, finite error) points that no other such
    point beats in both cost and error, in order of cost."""
    cost, error = np.asarray(cost, float), np.asarray(error, float)
    ok = np.ones(len(cost), bool) if ok is None else np.asarray(ok, bool)
    candidates = [i for i in range(len(cost)) if ok[i] and math.isfinite(error[i])]
    front = []
    for i in sorted(candidates, key=lambda i: (cost[i], error[i])):
        if not front or error[i] < error[front[-1]]:
            front.append(i)
    return front


def pyplot():
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path):
    """Writes the figure (120 dpi) and says so."""
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    print("  plot: %s" % os.path.basename(path))


def mark_front(ax, cost, error, front, label="Pareto front"):
    """The front as a line through its points, each circled."""
    if not front:
        return
    ax.plot(cost[front], error[front], "-", color="C3", lw=1.5, zorder=1)
    ax.plot(cost[front], error[front], "o", mfc="none", mec="C3", ms=13, mew=1.5, label=label)


def is_target(name):
    """A setting tTOL:DELTAT: restitutionTolerance TOL instead of a step count."""
    return name.startswith("t")


def mark_targets(ax, names, cost, error, steps, ok):
    """Stars at the error-target settings, labelled with the target and the steps a contact
    picked from it."""
    idx = [i for i, n in enumerate(names) if is_target(n) and ok[i]]
    if not idx:
        return
    ax.plot(cost[idx], error[idx], "*", color="C3", ms=12, label="restitutionTolerance (target)")
    for i in idx:
        tol, dt = names[i][1:].split(":")[:2]
        ax.annotate("target %s, %s (%g steps)" % (tol, dt, steps[i]), (cost[i], error[i]),
                    textcoords="offset points", xytext=(6, -12), fontsize=7.5, color="C3")


def mark_unstable(ax, cost, error, ok, top, label="unstable"):
    """Red crosses at the unstable settings (at `top` where their error is not finite)."""
    bad = [i for i in range(len(cost)) if not ok[i]]
    if bad:
        y = [error[i] if math.isfinite(error[i]) else top for i in bad]
        ax.plot(cost[bad], y, "x", color="red", ms=10, mew=2, label=label)


def tolerance(ax, value, x, text, ls="--", color="0.4", va="bottom", ha="left"):
    """A horizontal tolerance line with its label at x."""
    ax.axhline(value, color=color, ls=ls, lw=1)
    ax.text(x, value, text, va=va, ha=ha, fontsize=7.5, color=color)


def log_axes(ax, xlabel, ylabel, legend="upper right", title=None):
    """Log-log axes with labels, a grid and the legend."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=9.5)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7.5, loc=legend)


def main(doc, plot):
    """The command line of a plot_sweep.py: `plot_sweep.py DAT PNG` calls plot(DAT, PNG)."""
    if len(sys.argv) != 3:
        sys.exit(doc)
    plot(sys.argv[1], sys.argv[2])

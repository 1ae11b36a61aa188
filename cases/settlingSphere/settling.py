"""One sphere settling from rest: the references (Schiller-Naumann terminal velocity with
buoyancy, Stokes, the one-particle ODE) and the readers of a run (case parameters,
postProcessing/dem/<start>/track.dat). Used by regimes.py and sweep.py; numpy only.

The ODE is dv/dt = (1 - rho_f/rho_p) g - 18 mu (1 + 0.15 Re^0.687) v / (rho_p d^2),
Re = rho_f v d / mu (Cd = 24/Re (1 + 0.15 Re^0.687), the DEM's Schiller-Naumann below
Re = 1000), integrated with RK4.
"""
import os
import re

import numpy as np

NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def body(path):
    """The text of an OpenFOAM file without comments and its FoamFile header."""
    with open(path) as f:
        text = f.read()
    text = re.sub(r"/\*.*?\*/", " ", text, flags=re.S)
    text = re.sub(r"//[^\n]*", " ", text)
    return re.sub(r"FoamFile\s*\{[^}]*\}", " ", text, count=1)


def scalar_entry(text, keyword):
    """`keyword [dims] value;` or `keyword value;` (the first one in the text)."""
    m = re.search(r"\b%s\s+(?:\[[^\]]*\]\s*)?(%s)\s*;" % (keyword, NUMBER), text)
    if not m:
        raise ValueError("no %s" % keyword)
    return float(m.group(1))


class Sphere:
    """The parameters of a settling-sphere case: d, rho_p (the single material), rho_f,
    nu, g (magnitude) and the unit vector down."""

    def __init__(self, case):
        dem = body(os.path.join(case, "constant", "demProperties"))
        particle = re.search(r"\bparticles\s*\(\s*\{([^}]*)\}", dem).group(1)
        transport = body(os.path.join(case, "constant", "transportProperties"))
        self.d = scalar_entry(particle, "diameter")
        self.rho_p = scalar_entry(dem, "density")
        self.rho_f = scalar_entry(transport, "rho")
        self.nu = scalar_entry(transport, "nu")
        gvec = np.array([float(x) for x in re.search(
            r"value\s*\(\s*(%s)\s+(%s)\s+(%s)\s*\)" % (NUMBER, NUMBER, NUMBER),
            body(os.path.join(case, "constant", "g"))).groups()])
        self.g = float(np.linalg.norm(gvec))
        self.down = gvec / self.g
        self.mu = self.rho_f * self.nu

    def rhs(self, v):
        re_p = self.rho_f * abs(v) * self.d / self.mu
        rate = 18.0 * self.mu * (1.0 + 0.15 * re_p ** 0.687) / (self.rho_p * self.d ** 2)
        return (1.0 - self.rho_f / self.rho_p) * self.g - rate * v

    def stokes(self):
        """Stokes terminal velocity (rho_p - rho_f) g d^2 / (18 mu), m/s."""
        return (self.rho_p - self.rho_f) * self.g * self.d ** 2 / (18.0 * self.mu)

    def terminal(self):
        """Schiller-Naumann terminal velocity with buoyancy, m/s (bisection)."""
        lo, hi = 0.0, self.stokes()
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if self.rhs(mid) > 0.0 else (lo, mid)
        return 0.5 * (lo + hi)

    def reynolds(self, v):
        return self.rho_f * v * self.d / self.mu

    def tau(self):
        """Relaxation time at the terminal velocity, tau_p / (1 + 0.15 Re^0.687), s."""
        re_t = self.reynolds(self.terminal())
        return self.rho_p * self.d ** 2 / (18.0 * self.mu * (1.0 + 0.15 * re_t ** 0.687))

    def ode(self, times, steps_per_tau=2000):
        """v(t) from rest (RK4, step tau / steps_per_tau), at the sorted `times`."""
        h = self.tau() / steps_per_tau
        out = np.empty(len(times))
        v, t = 0.0, 0.0
        for i, ts in enumerate(times):
            n = int(round((ts - t) / h))
            hh = (ts - t) / n if n > 0 else 0.0
            for _ in range(n):
                a1 = self.rhs(v)
                a2 = self.rhs(v + 0.5 * hh * a1)
                a3 = self.rhs(v + 0.5 * hh * a2)
                a4 = self.rhs(v + hh * a3)
                v += hh * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0
            t = ts
            out[i] = v
        return out

    def time_to(self, fraction, steps_per_tau=2000):
        """Time and distance from rest until |v - v_t| < fraction v_t (RK4)."""
        vt, h = self.terminal(), self.tau() / steps_per_tau
        v = t = x = 0.0
        while abs(v - vt) > fraction * vt:
            a1 = self.rhs(v)
            a2 = self.rhs(v + 0.5 * h * a1)
            a3 = self.rhs(v + 0.5 * h * a2)
            a4 = self.rhs(v + h * a3)
            x += h * (v + h * (a1 + a2 + a3) / 6.0)
            v += h * (a1 + 2 * a2 + 2 * a3 + a4) / 6.0
            t += h
        return t, x


def track(case, particle=0):
    """Rows of postProcessing/dem/<first start>/track.dat for one particle: t, x (n x 3),
    U (n x 3)."""
    post = os.path.join(case, "postProcessing", "dem")
    start = sorted(os.listdir(post), key=float)[0]
    data = np.loadtxt(os.path.join(post, start, "track.dat"), ndmin=2)
    data = data[data[:, 1] == particle]
    return data[:, 0], data[:, 2:5], data[:, 5:8]

"""Phase portrait of exact orbits around the barrier of the sea (2006 HY51, sigma = 0.2).

    python docs/studies/portrait_figure.py OUT.png [SIGMA OMEGA_MIN OMEGA_MAX STARTS ORBITS]

STARTS exact orbits (fast engine, tol 1e-10) start on theta = 1.0 rad at spins spread
evenly over [OMEGA_MIN, OMEGA_MAX] n and run ORBITS orbits each; every aphelion state is
plotted as (theta* mod pi, omega) with theta* = theta + pi omega (the angle extrapolated
to pericentre, in which the resonances stand upright). Dots are coloured by the spin range
their orbit covered (wide: chaotic sea, narrow: invariant circles and islands). Defaults:
sigma 0.2, 1085..1125 n, 41 starts, 400 orbits.
"""

import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from spinmodel import fast  # noqa: E402


def main(out, sigma=0.2, wmin=1085.0, wmax=1125.0, starts=41, orbits=400):
    fig, ax = plt.subplots(figsize=(8, 6))
    for w0 in np.linspace(wmin, wmax, int(starts)):
        th, w, _ = fast.iterate(1.0, float(w0), 0.9684, float(sigma), int(orbits), tol=1e-10)
        ts = np.mod(th + math.pi * w, math.pi)
        span = w.max() - w.min()
        ax.scatter(ts, w, s=0.3, color="tab:red" if span > 0.5 else "tab:blue")
        print(f"start {w0:.2f} n: spin range {w.min():.3f}..{w.max():.3f} n", flush=True)
    ax.set_xlabel("theta* mod pi (rad)")
    ax.set_ylabel("aphelion spin omega (n)")
    ax.set_title(f"2006 HY51, sigma={sigma}: exact orbits ({orbits} each); red: range > 0.5 n")
    fig.savefig(out, dpi=110, bbox_inches="tight")


if __name__ == "__main__":
    a = sys.argv[1:]
    main(a[0], *(float(x) for x in a[1:]))

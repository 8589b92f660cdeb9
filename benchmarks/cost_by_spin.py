"""Cost of one exact orbit against spin, lanes and one-node engine side by side.

    python benchmarks/cost_by_spin.py [WALK.nc]

e = 0.9684, sigma = 0.2, tol 1e-10; for omega0 = -400 ... 1200 n in steps of 50 n maps 64
nodes (theta_j = 0.7 + pi j / 64) with `fast.map_nodes` (lanes) and with
``lanes=False`` (the one-node engine of `fast.iterate`), median of 5 interleaved calls,
and prints the time per orbit and the median Taylor steps.  With WALK.nc (a `spinmodel
walk --method exact` output) also the mean cost weighted by the spins that walk
visited (its decimated ``omega``), i.e. the orbits per second and core to expect from
such a walk.
"""

import sys
import time

import numpy as np

from spinmodel import fast

E, SIGMA = 0.9684, 0.2


def main(argv):
    th = 0.7 + np.pi * np.arange(64) / 64
    spins = np.arange(-400.0, 1201.0, 50.0)
    cost = []
    print(" omega0   lanes (steps)       one-node (steps)")
    for w0 in spins:
        w = np.full(64, w0)
        t = {True: [], False: []}
        steps = {}
        for lanes in (True, False):
            steps[lanes] = np.median(
                fast.map_nodes(th, w, E, SIGMA, lanes=lanes, return_steps=True)[3]
            )
        for _ in range(5):
            for lanes in (True, False):
                t0 = time.perf_counter()
                fast.map_nodes(th, w, E, SIGMA, lanes=lanes)
                t[lanes].append((time.perf_counter() - t0) / 64)
        c = {k: 1e3 * float(np.median(v)) for k, v in t.items()}
        cost.append(c[True])
        lanes_col = f"{c[True]:.4f} ms ({steps[True]:.0f})"
        print(f"{w0:7.0f}  {lanes_col}   {c[False]:.4f} ms ({steps[False]:.0f})")
    if argv:
        import xarray as xr

        om = xr.open_dataset(argv[0]).omega.values.ravel()
        om = om[np.isfinite(om)]
        edges = np.append(spins - 25.0, spins[-1] + 25.0)
        h, _ = np.histogram(np.clip(om, edges[0], edges[-1] - 1e-9), bins=edges)
        mean = float((h / h.sum() * np.array(cost)).sum())
        print(f"walk-weighted cost {mean:.4f} ms per orbit: {1e3 / mean:.0f} orbits/s per core")


if __name__ == "__main__":
    main(sys.argv[1:])

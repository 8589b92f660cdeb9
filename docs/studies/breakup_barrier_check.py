"""Direct exact orbits against the K_eff barrier: do sea orbits stay below, orbits above stay up?

Run: python docs/studies/breakup_barrier_check.py [E SIGMA [ORBITS]]  (default 0.9 0.4 5000)
For starts at omega0 = f * omega_b (f = 0.9, 1.0, 1.05, 1.1) and 4 aphelion angles each,
iterates the exact map (spinmodel.fast.iterate) and prints the largest and smallest spin
reached, in units of the barrier omega_b (K_eff = 0.9716).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from spinmodel import breakup, fast


def main() -> None:
    e = float(sys.argv[1]) if len(sys.argv) > 1 else 0.9
    sigma = float(sys.argv[2]) if len(sys.argv) > 2 else 0.4
    orbits = int(sys.argv[3]) if len(sys.argv) > 3 else 5000
    br = breakup.barrier(e, sigma)
    wb = br.omega_upper
    print(
        f"e={e} sigma={sigma}: omega_b = {wb:.4f} n (x_b = {br.x_upper:.4f}), "
        f"{orbits} orbits per chain",
        flush=True,
    )
    for f in (0.9, 1.0, 1.05, 1.1):
        for th in np.linspace(0.0, math.pi, 4, endpoint=False):
            _, w, st = fast.iterate(th, f * wb, e, sigma, orbits, record_every=1)
            print(
                f"start {f:.2f} omega_b theta {th:.3f}: max {w.max() / wb:.4f}, "
                f"min {w.min() / wb:.4f} omega_b, status {st}",
                flush=True,
            )


if __name__ == "__main__":
    main()

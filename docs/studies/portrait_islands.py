# ruff: noqa: E501, B905
"""Symmetric periodic orbits of periods 1..K and their island areas in a spin band.

    python docs/studies/portrait_islands.py SIGMA OMEGA_MIN OMEGA_MAX K

K: the largest period (periods 1..K), or KMIN:KMAX for periods KMIN..KMAX only.

2006 HY51; finite-difference Jacobians (fast engine tol 1e-12); island areas from
`islands.island_area` (200 cycles, 6 bisections).
"""

import math
import sys
import time

from spinmodel import SpinModel
from spinmodel.portrait import islands as I

sig = float(sys.argv[1])
lo = float(sys.argv[2])
hi = float(sys.argv[3])
K_MIN, _, K_MAX = sys.argv[4].rpartition(":")
K_MIN, K_MAX = int(K_MIN or 1), int(K_MAX)
m = SpinModel(0.9684, sig)
pm = I.spin_map(m, jacobian="fd")
t = time.time()
for k in range(K_MIN, K_MAX + 1):
    for o in I.symmetric_orbits(pm, lo, hi, k):
        a = hw = math.nan
        if o.stability.kind == "elliptic":
            a, hw = I.island_area(pm, o, cycles=200, bisections=6)
        print(
            f"k={k} theta={o.points[0][0]:.4f} omega={o.points[0][1]:.5f} m={o.winding} tr={o.stability.trace:+.4f} R={o.residue:+.4f} {o.stability.kind}{' refl' if o.stability.reflection else ''} area={a:.4g} halfwidth={hw:.4g} pts={[round(p[1], 4) for p in o.points]} [{time.time() - t:.0f}s]",
            flush=True,
        )

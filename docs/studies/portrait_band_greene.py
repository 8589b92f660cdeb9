"""Greene's residue test of single half-integer bands to a chosen period (no bisection).

    python docs/studies/portrait_band_greene.py SIGMA QMAX OMEGA [OMEGA ...]

2006 HY51 (e = 0.9684).  For each OMEGA (units n) the band between the resonances
floor(2 OMEGA)/2 and that + 1/2 is tested with `spinmodel.portrait.islands.band_circles`
(both noble rotation numbers, convergent periods 3..QMAX, compiled engine, finite-difference
Jacobians): one line per noble with the residue of every convergent, the verdict, and the
spin range of the longest orbit found.  `find_barrier` bisects with the same test but
assumes the verdicts are monotonic in spin; this script tests the bands one by one, so a
circle that exists below a broken one shows up.
"""

import math
import sys
import time

from spinmodel import SpinModel
from spinmodel.portrait import islands as I

sig = float(sys.argv[1])
qmax = int(sys.argv[2])
pm = I.spin_map(SpinModel(0.9684, sig), jacobian="fd")
t0 = time.time()
for w in (float(a) for a in sys.argv[3:]):
    m = int(math.floor(2 * w))
    bt = I.band_circles(pm, m, qmax=qmax)
    for t in bt.tests:
        lo, hi = bt.omega_range(t)
        res = ", ".join(f"{q}:{r:+.4f}" for q, r in zip(t.q, t.residue, strict=True))
        print(
            f"[{time.time() - t0:5.0f}s] sigma {sig} band {m / 2:g}-{(m + 1) / 2:g} n "
            f"nu={t.nu:.4f} {t.verdict:9s} spin {lo:.3f}-{hi:.3f} n  R(q) = {res}",
            flush=True,
        )

"""Greene's residue test of single half-integer bands to a chosen period (no bisection).

    python docs/studies/portrait_band_greene.py SIGMA QMAX OMEGA [OMEGA ...]

2006 HY51 (e = 0.9684).  For each OMEGA (units n) the band between the resonances
floor(2 OMEGA)/2 and that + 1/2 is tested with `spinmodel.portrait.islands.band_circles`
(both noble rotation numbers, convergent periods 3..QMAX, compiled engine, finite-difference
Jacobians): one line per noble with the residue of every convergent, the verdict, and the
spin range of the longest orbit found.  `find_barrier` bisects with the same test but
assumes the verdicts are monotonic in spin; this script tests the bands one by one, so a
circle that exists below a broken one shows up.  The last line, ``BARRIER sigma omega err
omega_low omega_high``, is `find_barrier`'s rule applied to the bands given: the lowest band
with an existing noble circle that lies above a band without one; omega_high is the lowest
spin on that circle's longest orbit, omega_low the highest spin on the orbits of the band
just below it (given in the list), omega their midpoint and err half their distance.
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
tested = {}
for w in (float(a) for a in sys.argv[3:]):
    m = int(math.floor(2 * w))
    bt = I.band_circles(pm, m, qmax=qmax)
    tested[m] = bt
    for t in bt.tests:
        lo, hi = bt.omega_range(t)
        res = ", ".join(f"{q}:{r:+.4f}" for q, r in zip(t.q, t.residue, strict=True))
        print(
            f"[{time.time() - t0:5.0f}s] sigma {sig} band {m / 2:g}-{(m + 1) / 2:g} n "
            f"nu={t.nu:.4f} {t.verdict:9s} spin {lo:.3f}-{hi:.3f} n  R(q) = {res}",
            flush=True,
        )

ms = sorted(tested)
for below, top in zip(ms[:-1], ms[1:], strict=True):
    if tested[top].exists and not tested[below].exists and top == below + 1:
        w_high = min(tested[top].omega_range(t)[0] for t in tested[top].tests if t.exists)
        highs = [tested[below].omega_range(t)[1] for t in tested[below].tests]
        w_low = max(h for h in highs if math.isfinite(h))
        print(
            f"BARRIER {sig} {(w_low + w_high) / 2:.4f} {(w_high - w_low) / 2:.4f} "
            f"{w_low:.4f} {w_high:.4f}",
            flush=True,
        )
        break
else:
    print("BARRIER not bracketed by two adjacent bands of the list", flush=True)

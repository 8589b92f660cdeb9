"""Barrier of the sea by bisection over half-integer spin bands (Greene residue test).

    python docs/studies/portrait_barrier.py SIGMA OMEGA_LOW OMEGA_HIGH QMAX

2006 HY51 (e = 0.9684). OMEGA_LOW: spin in the sea, OMEGA_HIGH: spin where circles exist;
`spinmodel.portrait.portrait.find_barrier` with convergent periods up to QMAX.
"""

import sys
import time

from spinmodel import SpinModel
from spinmodel.portrait.portrait import find_barrier

sig = float(sys.argv[1])
lo = float(sys.argv[2])
hi = float(sys.argv[3])
q = int(sys.argv[4])
t = time.time()
b = find_barrier(
    SpinModel(0.9684, sig),
    lo,
    hi,
    qmax=q,
    progress=lambda s: print(f"[{time.time() - t:.0f}s]", s, flush=True),
)
print("BARRIER", sig, b.omega, b.err, b.omega_low, b.omega_high, flush=True)
for bt in b.bands:
    for tt in bt.tests:
        print(
            "band",
            bt.m / 2,
            tt.nu,
            tt.q,
            [round(r, 4) for r in tt.residue],
            tt.verdict,
            bt.omega_range(tt),
            flush=True,
        )

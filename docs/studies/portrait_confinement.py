"""Confinement of exact orbits: spin range of 3000-orbit runs from theta = 1.0 rad.

    python docs/studies/portrait_confinement.py SIGMA OMEGA_FROM OMEGA_TO OMEGA_STEP

Starts at omega = w + 0.25 n (midway between period-1 resonances) for w in
arange(OMEGA_FROM, OMEGA_TO, OMEGA_STEP); fast engine, tol 1e-10; prints the range.
"""

import sys

import numpy as np

from spinmodel import fast

sig = float(sys.argv[1])
e = 0.9684
for w0 in np.arange(float(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])):
    th, w, s = fast.iterate(1.0, w0 + 0.25, e, sig, 3000, tol=1e-10)
    print(
        f"{w0 + 0.25}: range {w.min():.4f} {w.max():.4f} width {w.max() - w.min():.4f}", flush=True
    )

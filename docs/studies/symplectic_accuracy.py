"""One-orbit accuracy of a symplectic surrogate against the exact map, by spin band (issue 8).

    python docs/studies/symplectic_accuracy.py SYMPLECTIC.nc [POINTS]

POINTS (default 6000) random aphelion states (seed 1), theta uniform in [0, 2 pi), omega
uniform over the surrogate's valid band less 2 n at each end, mapped by the exact engine
(`spinmodel.fast.map_nodes`, tol 1e-10), the symplectic surrogate and the bicubic theta-star
surrogate of the bundled store; per band: failed symplectic steps (the image leaves the
band), max and 99th percentile of |omega' error| (n) for both, and max |theta' error|
modulo pi (rad).
"""

import math
import sys

import numpy as np

from spinmodel import fast
from spinmodel.area import theta_star_step
from spinmodel.bundled import bundled_path
from spinmodel.surrogate import Surrogate
from spinmodel.symplectic import SymplecticSurrogate, open_symplectic

sym = SymplecticSurrogate(open_symplectic(sys.argv[1]))
ts = Surrogate(bundled_path("2006 HY51", 0.2, "theta-star"))
rng = np.random.default_rng(1)
n = int(sys.argv[2]) if len(sys.argv) > 2 else 6000
th = rng.uniform(0, 2 * math.pi, n)
w = rng.uniform(sym.omega_min + 2, sym.omega_max - 2, n)
te, we, _ = fast.map_nodes(th, w, 0.9684, 0.2)
ts_, ws, ok = sym.step(th, w, raise_outside=False)
tb, wb = theta_star_step(ts, th, w)


def wrap(x):
    return np.abs((x + math.pi / 2) % math.pi - math.pi / 2)


edges = [265, 350, 450, 550, 650, 800, 1000, 1300, 1600]
print(
    f"{'band':>10} {'fail':>5} {'sym max':>9} {'sym p99':>9} {'ts max':>9} {'ts p99':>9}"
    f" {'sym th max':>10} {'ts th max':>10}"
)
for lo, hi in zip(edges[:-1], edges[1:], strict=True):
    s = (w >= lo) & (w < hi)
    if not s.any():
        continue
    es = np.abs(ws - we)[s & ok]
    eb = np.abs(wb - we)[s]
    print(
        f"{lo:>5}-{hi:<4} {(~ok[s]).sum():5d} {es.max():9.2e} {np.percentile(es, 99):9.2e}"
        f" {eb.max():9.2e} {np.percentile(eb, 99):9.2e}"
        f" {wrap(ts_ - te)[s & ok].max():10.2e} {wrap(tb - te)[s].max():10.2e}"
    )

"""How much the far field's beyond-second-order estimate overstates the true error.

    python benchmarks/probe_e2.py [SIGMA ...]          (default 0.2; ~1 min per sigma)

The far-field arcs (spinmodel/engine/farfield.py) hold the omega terms neglected beyond
second order to E2_FACTOR |a b| r (E2_FACTOR = 4; `_est_ok`).  For e = 0.8, 0.9, 0.9684,
0.99, 0.995 (at sigma != 0.2: 0.9, 0.9684, 0.99), omega = -300, 100, 200, 500, 1000, 3000,
10000 n and E_c = 0.05-2.5 it transforms 8 states through the far field, incoming
(aphelion -> -E_c) and outgoing (E_c -> aphelion), compares omega with a Taylor
integration of the same arc at tol 1e-15 (order 30), and prints the largest and median
ratio true error / estimate over the cases where that estimate dominates the error budget
(more than 10x the first omitted series term, above 1e-3 tol max(1, |omega|)).
"""

import math
import sys

import numpy as np

from spinmodel.engine.farfield import E2_FACTOR, _from_mean, _jet, _secular, _to_mean
from spinmodel.engine.taylor import order_for, shift, taylor_arc

TOL = 1e-10
SPINS = (100.0, 200.0, 500.0, 1000.0, 3000.0, 10000.0, -300.0)
PI = math.pi


def ratios(e, sig, incoming):
    sqe = math.sqrt(1 - e * e)
    rows = []
    for w in SPINS:
        for Ec in np.linspace(0.05, 2.5, 50):
            errs = []
            for th in 0.1 + PI * np.arange(8) / 8:
                th0, _ = shift(th)
                if incoming:
                    tb, wb, ewa, eta, aba, ra = _to_mean(-PI, th0, w, e, sig, sqe, TOL)
                    tbc = tb + wb * ((-Ec + e * math.sin(Ec)) + PI) - _secular(Ec, wb, e, sig, sqe)
                    _, w1, ew, _, ab, r = _from_mean(-Ec, tbc, wb, e, sig, sqe, TOL)
                    r_end = ra
                    E0, E1 = -PI, -Ec
                else:
                    tb, wb, ew, _, ab, r = _to_mean(Ec, th0, w, e, sig, sqe, TOL)
                    _, _, ewa, _, aba, ra = _jet(PI, wb, e, sig, sqe)
                    tbp = tb + wb * (PI - (Ec - e * math.sin(Ec))) - _secular(Ec, wb, e, sig, sqe)
                    _, w1, *_ = _from_mean(PI, tbp, wb, e, sig, sqe, TOL)
                    r_end = ra
                    E0, E1 = Ec, PI
                if r > 0.2 or r_end > 0.2:
                    break
                _, _, w_ref, _, _ = taylor_arc(
                    E0, E1, th0, w, e, sig, sqe, 1e-15, order_for(1e-15), math.inf, 10**7, 0
                )
                errs.append(abs(w1 - w_ref))
            else:
                e2 = E2_FACTOR * (abs(ab) * r + abs(aba) * ra)
                if e2 > 10 * (ew + ewa) and 1e-3 * TOL * max(1, abs(w)) < e2 < 1e-3:
                    rows.append((max(errs) / e2, w, Ec))
    return rows


def main(argv):
    for sig in [float(a) for a in argv] or [0.2]:
        es = (0.8, 0.9, 0.9684, 0.99, 0.995) if sig == 0.2 else (0.9, 0.9684, 0.99)
        for e in es:
            for incoming in (True, False):
                rows = ratios(e, sig, incoming)
                rr = np.array([x[0] for x in rows])
                worst = max(rows)
                print(
                    f"sigma {sig} e {e} {'incoming' if incoming else 'outgoing'}: {len(rows)} "
                    f"cases, true / estimate max {rr.max():.3f} (omega {worst[1]:g} n, E_c "
                    f"{worst[2]:.2f}), median {np.median(rr):.3f}"
                )


if __name__ == "__main__":
    main(sys.argv[1:])

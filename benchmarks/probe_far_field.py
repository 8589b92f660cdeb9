"""Which error term of the far-field expansion sets the near-field boundary E_c.

    python benchmarks/probe_far_field.py [OMEGA ...]       (default 200 1000 5000)

For e = 0.9684, sigma = 0.2, tol = 1e-10 (the engine's defaults for 2006 HY51) and each
spin OMEGA (units n), prints for every candidate E_c the incoming-arc terms that
`spinmodel.engine.farfield._est_ok` compares with its limits: the first omitted term of
the integration-by-parts series in omega (ibp_w), the neglected beyond-second-order omega
term 4 |a b| r (e2), their limit min(tol max(1, omega), tol / t(E_c)), and the spin phase
2 int (omega q - sqrt(1 - e^2)/q) dE that the near-field Taylor integration must turn
between -E_c and E_c.  The last line per spin names the smallest E_c at which each term
alone would pass: the near field ends where the *last* of them passes, so the gap
between the two says what a higher-order expansion in that term would buy.
"""

import math
import sys

import numpy as np

from spinmodel.engine.farfield import _jet

E_, SIGMA, TOL = 0.9684, 0.2, 1e-10


def phase(Ec, w, e=E_):
    sqe = math.sqrt(1 - e * e)
    q_int = 2 * (Ec - e * math.sin(Ec))  # int_{-Ec}^{Ec} q dE
    f_int = 2 * 2 * math.atan(math.sqrt((1 + e) / (1 - e)) * math.tan(Ec / 2))  # f(Ec)-f(-Ec)
    return abs(2 * w * q_int - 2 * f_int) if sqe else 0.0


def main(argv):
    spins = [float(a) for a in argv] or [200.0, 1000.0, 5000.0]
    sqe = math.sqrt(1 - E_ * E_)
    grid = np.linspace(0.1, 2.0, 191)
    for w in spins:
        first = {}
        print(f"omega = {w:g} n")
        for Ec in grid:
            _cw, _ct, ew, _et, ab, r = _jet(Ec, w, E_, SIGMA, sqe)
            e2 = 4 * abs(ab) * r
            lim = min(TOL * max(1.0, w), TOL / (Ec - E_ * math.sin(Ec)))
            for name, val in (("ibp_w", ew), ("e2", e2)):
                if val <= lim and name not in first:
                    first[name] = Ec
            if round(Ec * 100) % 10 == 0:
                print(
                    f"  E_c {Ec:.2f}: r {r:.3g}  ibp_w {ew:.2e}  e2 {e2:.2e}  limit {lim:.1e}"
                    f"  near-field phase {phase(Ec, w):.0f} rad"
                )
        ew_c, e2_c = first.get("ibp_w", math.nan), first.get("e2", math.nan)
        print(
            f"  passes alone from E_c = {ew_c:.2f} (ibp_w, phase {phase(ew_c, w):.0f} rad) and "
            f"{e2_c:.2f} (e2, phase {phase(e2_c, w):.0f} rad)"
        )


if __name__ == "__main__":
    main(sys.argv[1:])

"""Greene's residue criterion on the standard map (independent check: K_c = 0.971635...)."""

import math

import numpy as np
import pytest

from spinmodel.portrait import greene as G
from spinmodel.portrait.periodic import find_symmetric_orbits, standard_map

#: Greene (1979), MacKay (1983): the golden circle of x' = x + y', y' = y + K sin x breaks at
K_C = 0.971635406


def test_noble_numbers_and_convergents():
    assert G.noble([0]) == pytest.approx((math.sqrt(5) - 1) / 2, abs=1e-15)
    assert G.noble([0, 2]) == pytest.approx(1 - (math.sqrt(5) - 1) / 2, abs=1e-15)
    qs = [f.denominator for f in G.convergents(G.GOLDEN, 233, head=[0])]
    assert qs[-6:] == [21, 34, 55, 89, 144, 233]
    # Floating-point continued fraction of a rational.
    assert G.continued_fraction(0.4375) == [0, 2, 3, 2]


@pytest.mark.slow
def test_golden_circle_critical_K():
    # K at which the positive residue of F_{n-1}/F_n reaches 1/4, for growing F_n:
    # the sequence must converge to K_c from above (Greene's picture).
    ks = [G.critical_standard_map_K(q, lo=0.96, hi=0.99, xtol=2e-6) for q in (13, 34, 89)]
    assert ks[0] > ks[1] > ks[2]
    assert abs(ks[-1] - K_C) < 2e-4
    assert abs(ks[-1] - 0.97164) < 2e-3


def _golden_residues(K, qmax=89):
    pm = standard_map(K)

    def find(q, p):
        y0 = 2 * math.pi * p / q
        return find_symmetric_orbits(
            pm,
            lambda y: np.column_stack([np.full_like(y, math.pi), y]),
            np.linspace(y0 - 1.5, y0 + 1.5, 3001),
            q,
            winding=p,
        )

    return G.residue_sequence(find, G.GOLDEN, qmax, head=[0], qmin=5)


def test_verdict_either_side_of_K_c():
    below = _golden_residues(0.93)
    above = _golden_residues(1.02)
    assert below.verdict == "exists", below.residue
    assert above.verdict == "broken", above.residue
    assert below.residue[-1] < 0.05
    assert above.residue[-1] > 1.0


def test_circle_verdict_rules():
    assert G.circle_verdict([0.2, 0.1, 0.05]) == "exists"
    assert G.circle_verdict([0.3, 0.5, 2.0]) == "broken"
    assert G.circle_verdict([0.24, 0.26, 0.25]) == "undecided"
    assert G.circle_verdict([0.1]) == "undecided"

"""The period-1 line scan near the period doubling at 963 n (issue 17: it missed 962.9998 n).

On the line theta = 0 the symmetric residual of period 1 has three roots within 0.03 n of
963 n (962.9998 n is the one that closes; the pair beside it does not), so the default
bracketing grid (1/40 n) saw no sign change there. The scan is checked against the
spin-specific Newton finder of `spinmodel.resonance` (CasADi CVODES with sensitivities),
which does not use the line scan.
"""

import math

import pytest

from spinmodel import SpinModel
from spinmodel import resonance as res
from spinmodel.portrait import islands as I


@pytest.fixture(scope="module")
def orbits():
    pm = I.spin_map(SpinModel(0.9684, 0.2), jacobian="fd")
    return I.symmetric_orbits(pm, 962.8, 963.3, 1)


@pytest.mark.slow
def test_scan_finds_both_restoring_points_at_the_period_doubling(orbits):
    got = sorted((round(o.points[0][0], 6), o.points[0][1]) for o in orbits)
    assert [t for t, _ in got] == [0.0, round(math.pi / 2, 6)]
    hy51 = SpinModel(0.9684, 0.2)
    for (theta, omega), o in zip(got, sorted(orbits, key=lambda o: o.points[0][0]), strict=True):
        fp = res.find_fixed_point(hy51, theta, omega, island=False)
        assert fp.omega == pytest.approx(omega, abs=1e-6)
        # both are past the period doubling: |tr| > 2 (reflection hyperbolic or hyperbolic)
        assert abs(fp.stability.trace) > 2 and abs(o.stability.trace) > 2

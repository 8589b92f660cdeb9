"""The YORP torque (issue 30, first part): closed-form limits, area preservation, units.

Checked against what the code does not contain: the sigma = 0 orbit in closed form (the
drift 2 pi Y / sqrt(1 - e^2) and the angle pi times it), the divergence-free flow (det J =
1), the gravity-only map at Y = 0, hand-computed conversions of a published detection.
"""

import math

import numpy as np
import pytest

from spinmodel import AphelionMap, SpinModel, bodies, yorp
from spinmodel.errors import ParameterError


@pytest.mark.parametrize("backend", ["cvodes", "idas"])
@pytest.mark.parametrize(("e", "y"), [(0.5, 1e-3), (0.9684, -2e-4)])
def test_sigma_zero_is_the_closed_form_drift(backend, e, y):
    m = yorp.YorpMap(e, 0.0, y, backend=backend)
    t1, w1 = m(0.3, 200.0)
    drift = 2 * math.pi * y / math.sqrt(1 - e * e)  # <(a/r)^2> = (1 - e^2)^(-1/2)
    assert w1 - 200.0 == pytest.approx(drift, rel=1e-8)
    # theta: Y int (pi - t)(a/r)^2 dt over the orbit, the odd part vanishing
    assert t1 - 0.3 - 2 * math.pi * 200.0 == pytest.approx(math.pi * drift, rel=1e-7)
    # and d omega'/dY from CasADi's sensitivities is the drift per unit Y
    if backend == "cvodes":
        jp = m.parameter_jacobian(0.3, 200.0)
        assert jp[1, 2] == pytest.approx(2 * math.pi / math.sqrt(1 - e * e), rel=1e-8)


@pytest.mark.parametrize("backend", ["cvodes", pytest.param("idas", marks=pytest.mark.slow)])
def test_the_map_with_yorp_stays_area_preserving(backend):
    """The rotation-averaged torque does not depend on omega: zero divergence, det J = 1
    (the circles break by the map's flux, not by contraction: spinmodel/yorp.py)."""
    m = yorp.YorpMap(0.9684, 0.2, 1e-3, backend=backend)
    for theta, omega in ((0.3, 200.0), (1.7, 613.0)):
        assert np.linalg.det(m.jacobian(theta, omega)) == pytest.approx(1.0, abs=1e-7)


def test_zero_torque_is_the_gravity_only_map():
    m = yorp.YorpMap(0.9684, 0.2, 0.0)
    ref = AphelionMap(SpinModel(0.9684, 0.2))
    for theta, omega in ((0.3, 200.0), (2.2, 966.5)):
        t, w = m(theta, omega)
        tr, wr = ref(theta, omega)
        assert w == pytest.approx(float(wr), abs=1e-9 * omega) and t == pytest.approx(float(tr))


def test_itokawa_by_hand():
    """Lowry et al. 2014: 3.54e-8 rad/day^2 for R = 165 m, rho = 1900, a = 1.324 au,
    e = 0.280; C = rate 2 pi rho R^2 a^2 sqrt(1 - e^2) / G1, G1 = L_sun / (4 pi c)."""
    (ito,) = [d for d in yorp.detections() if "Itokawa" in d.name]
    g1 = 3.828e26 / (4 * math.pi * 299792458.0)
    rate_s2 = 3.54e-8 / 86400.0**2
    a = 1.324 * 1.495978707e11
    by_hand = rate_s2 * 2 * math.pi * 1900 * 165.0**2 * a * a * math.sqrt(1 - 0.28**2) / g1
    assert ito.coefficient == pytest.approx(by_hand, rel=1e-12)
    assert 5e-4 < by_hand < 6e-4


def test_every_detection_round_trips_through_every_unit():
    found = yorp.detections()
    assert len(found) >= 7 and all(d.source for d in found)
    for d in found:
        rate = d.rate_rad_per_day2
        back = yorp.rate_from_coefficient(d.coefficient, d.radius_m, d.density_kg_m3, d.a_au, d.e)
        assert back == pytest.approx(rate, rel=1e-12)
        for unit in yorp.RATE_UNITS:
            x = yorp.from_rad_per_day2(rate, unit)
            assert yorp.to_rad_per_day2(x, unit) == pytest.approx(rate, rel=1e-14)
        n = 2 * math.pi / (365.25 * d.a_au**1.5)  # Kepler, rad/day
        y = yorp.dimensionless(rate, n, d.e)
        assert yorp.rate_from_dimensionless(y, n, d.e) == pytest.approx(rate, rel=1e-14)
    assert yorp.to_rad_per_day2(1.0, "deg/day2") == pytest.approx(math.pi / 180)
    with pytest.raises(ParameterError, match="accepted: rad/day2"):
        yorp.to_rad_per_day2(1.0, "rad/min2")


def test_hy51_transit_is_the_gap_over_the_drift():
    b = bodies.get("2006 HY51")
    t = yorp.transit(b, 0.2, 0.01, 609.0, 1211.0)
    w_f = math.sqrt(4 * math.pi * 6.6743e-11 * 1211.0 / 3) * 86400 / b.n_rad_per_day
    assert t.omega_fission == pytest.approx(w_f, rel=1e-12) and 12000 < w_f < 12400
    assert t.orbits == pytest.approx((w_f - t.omega_edge) / t.drift, rel=1e-12)
    assert t.valid and 1e6 < t.years < 3e6
    c10 = yorp.threshold_coefficient(b, 0.2, 609.0, 1211.0, 1e7)
    assert yorp.transit(b, 0.2, c10, 609.0, 1211.0).years == pytest.approx(1e7, rel=1e-12)
    assert not yorp.transit(b, 0.2, -0.01, 609.0, 1211.0).valid


def test_slow_rotation_is_refused():
    with pytest.raises(ParameterError, match="rotation-averaged YORP torque is not valid"):
        yorp.check_averaging(100.0, 0.9684)  # f'_peri = 250 n
    yorp.check_averaging(300.0, 0.9684)

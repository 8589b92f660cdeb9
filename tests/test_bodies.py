import math

import pytest

from spinmodel import bodies
from spinmodel.errors import ParameterError, UnknownBodyError


def test_catalogue_holds_the_papers_eight_bodies():
    assert len(bodies.CATALOGUE) == 8
    for name in ["2006 HY51", "2011 KE", "2008 HW1", "2012 US68", "2002 PD43", "2008 HE",
                 "2005 HC4", "C/1963 R1 (Pereyra)"]:
        assert bodies.get(name).source


def test_hy51_mean_motion_matches_paper_table2():
    b = bodies.get("2006 HY51")
    # Table 2 quotes n = 0.00413 rad/d; the notebook uses 2 pi / (4.17 * 365.25) = 0.0041253.
    assert b.n_rad_per_day == pytest.approx(0.00413, abs=5e-6)
    assert b.n_rad_per_day == pytest.approx(0.0041253, rel=1e-4)
    assert b.sigma == 0.2 and b.e == 0.9684


def test_perihelion_consistent_with_a_and_e_in_table1():
    # Table 1 lists a, e and r_min independently: check q = a (1 - e) to the quoted digits.
    for name in ["2006 HY51", "2011 KE", "2008 HW1", "2012 US68", "2002 PD43", "2008 HE", "2005 HC4"]:
        b = bodies.get(name)
        assert b.a_au * (1 - b.e) == pytest.approx(b.q_au, abs=1.5e-3), name


def test_fission_threshold_three_hours_in_units_of_n():
    b = bodies.get("2006 HY51")
    assert b.fission_omega == pytest.approx((2 * math.pi / (3 / 24)) / b.n_rad_per_day)
    assert b.with_fission_period(6.0).fission_omega == pytest.approx(b.fission_omega / 2)


def test_fission_from_density_is_the_rubble_pile_spin_barrier():
    # rho = 2000 kg/m^3 gives the well-known ~2.3 h barrier of rubble piles.
    b = bodies.get("2006 HY51").with_fission_density(2000.0)
    assert b.fission_period_hours == pytest.approx(2.33, abs=0.01)


def test_pereyra_eccentricity_derived_from_period_and_perihelion():
    b = bodies.get("C/1963 R1 (Pereyra)")
    assert b.a_au == pytest.approx(903 ** (2 / 3))
    assert b.e == pytest.approx(1 - 0.005 / 903 ** (2 / 3))


def test_lookup_is_forgiving_on_case_spaces_and_number():
    assert bodies.get(" 2006  hy51 ").name == "2006 HY51"
    assert bodies.get("394130").name == "2006 HY51"


def test_unknown_body_lists_known_names():
    with pytest.raises(UnknownBodyError, match="known bodies: '2006 HY51'"):
        bodies.get("Ceres")


def test_resolve_rules():
    b, e, s = bodies.resolve()
    assert (b.name, e, s) == ("2006 HY51", 0.9684, 0.2)
    b, e, s = bodies.resolve(body="2006 HY51", sigma=0.4)
    assert (e, s, b.sigma) == (0.9684, 0.4, 0.4)
    b, e, s = bodies.resolve(e=0.99, sigma=0.1)
    assert b is None and (e, s) == (0.99, 0.1)
    with pytest.raises(ParameterError, match="has no assumed sigma"):
        bodies.resolve(body="2011 KE")
    with pytest.raises(ParameterError, match="sigma=1.5"):
        bodies.resolve(sigma=1.5)

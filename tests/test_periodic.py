"""Generic periodic-orbit finder: standard map closed forms, symmetric vs 2-D Newton, and
the aphelion map on every exact backend (fast, CVODES, IDAS) cross-checked."""

import math

import numpy as np
import pytest

from spinmodel import SpinModel
from spinmodel.portrait import islands as I
from spinmodel.portrait import periodic as P

K = 0.7


def _line(xs):
    return lambda y: np.column_stack([np.full_like(y, xs), y])


def test_standard_map_fixed_points_closed_form():
    pm = P.standard_map(K)
    grid = np.linspace(-1.0, 1.0, 201)
    (h,) = P.find_symmetric_orbits(pm, _line(0.0), grid, 1)
    (e,) = P.find_symmetric_orbits(pm, _line(math.pi), grid, 1)
    assert h.x == pytest.approx((0.0, 0.0), abs=1e-12)
    assert e.x == pytest.approx((math.pi, 0.0), abs=1e-12)
    assert h.stability.trace == pytest.approx(2 + K, abs=1e-12)
    assert e.stability.trace == pytest.approx(2 - K, abs=1e-12)
    assert h.stability.kind == "hyperbolic" and e.stability.kind == "elliptic"
    assert e.residue == pytest.approx(K / 4, abs=1e-12)
    assert e.stability.rotation_number == pytest.approx(math.acos(1 - K / 2) / (2 * math.pi))


def test_standard_map_period_two_closed_form():
    pm = P.standard_map(K)
    orbs = P.find_symmetric_orbits(pm, _line(0.0), np.linspace(2.0, 4.0, 401), 2)
    assert len(orbs) == 1
    o = orbs[0]
    assert o.winding == 1 and o.rotation_number == 0.5
    assert sorted(p[0] for p in o.points) == pytest.approx([0.0, math.pi], abs=1e-12)
    assert o.points[0][1] == pytest.approx(math.pi, abs=1e-12)
    assert o.stability.trace == pytest.approx(2 - K**2, abs=1e-12)


def test_symmetric_orbits_against_two_dimensional_newton():
    pm = P.standard_map(0.9)
    for xs in (0.0, math.pi):
        orbs = P.find_symmetric_orbits(pm, _line(xs), np.linspace(0, 2 * math.pi, 4001), 5)
        assert {o.winding for o in orbs} == {1, 2, 3, 4}
        for o in orbs:
            guess = np.asarray(o.x) + np.array([0.01, -0.008])
            n = P.refine_orbit(pm, guess, 5, winding=o.winding, tol=1e-13)
            assert n.same_as(o, 2 * math.pi, tol=1e-9)
            assert n.stability.trace == pytest.approx(o.stability.trace, rel=1e-8, abs=1e-9)
            # det M = 1 (area preservation) and closure
            assert n.stability.determinant == pytest.approx(1.0, abs=1e-12)
            assert n.residual < 1e-12


def test_asymmetric_newton_fails_loudly():
    pm = P.standard_map(0.9)
    with pytest.raises(P.PeriodicOrbitError):
        P.refine_orbit(pm, (1.0, 1.0), 3, max_iter=0)


def test_classify_kinds():
    assert P.classify([[2.0, 1.0], [1.0, 1.0]]).kind == "hyperbolic"
    s = P.classify([[-0.5, 1.0], [-0.75, -0.5]])
    assert s.kind == "elliptic" and not s.reflection
    assert s.rotation_number == pytest.approx(1 / 3)
    r = P.classify([[-3.0, 0.0], [0.0, -1 / 3]])
    assert r.kind == "hyperbolic" and r.reflection
    assert r.residue == pytest.approx((2 + 3 + 1 / 3) / 4)


@pytest.fixture(scope="module")
def low_spin_point():
    """A symmetric period-1 point of the aphelion map at ~10 n (fast engine)."""
    model = SpinModel(0.9684, 0.2)
    orbs = I.symmetric_orbits(model, 10.2, 10.8, 1, step=0.01, jacobian="variational")
    return model, orbs


def test_spin_map_backends_agree(low_spin_point):
    model, orbs = low_spin_point
    assert len(orbs) >= 2
    for o in orbs[:2]:
        ref = o.stability.trace
        for backend in ("cvodes", "idas"):
            pm = I.spin_map(model, backend)
            n = P.refine_orbit(pm, o.x, 1, winding=o.winding, tol=1e-8)
            assert abs(n.x[0] - o.x[0]) < 1e-7 and abs(n.x[1] - o.x[1]) < 1e-7, backend
            assert n.stability.trace == pytest.approx(ref, rel=1e-5, abs=1e-5), backend
            assert n.stability.determinant == pytest.approx(1.0, abs=1e-6), backend


def test_spin_map_fd_jacobian_matches_variational(low_spin_point):
    model, orbs = low_spin_point
    X = np.array([o.x for o in orbs])
    _, Jv = I.spin_map(model, jacobian="variational").step(X)
    _, Jf = I.spin_map(model, jacobian="fd").step(X)
    assert np.max(np.abs(Jv - Jf)) < 1e-4 * max(1.0, np.max(np.abs(Jv)))

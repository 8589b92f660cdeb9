"""Generic periodic-orbit finder: standard map closed forms (on Fix(I0), on Fix(I1) and
asymmetric), symmetric vs 2-D Newton, and the aphelion map on every exact backend (fast,
CVODES, IDAS) cross-checked."""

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


def _bisect(f, a, b, n=200):
    """Plain bisection (independent of the module's root finders)."""
    fa = f(a)
    for _ in range(n):
        c = 0.5 * (a + b)
        if (f(c) > 0) == (fa > 0):
            a, fa = c, f(c)
        else:
            b = c
    return 0.5 * (a + b)


def _has(orbs, x, L=2 * math.pi, tol=1e-9):
    """Some orbit in orbs has the point x (angle modulo L)."""
    for o in orbs:
        p = np.asarray(o.points)
        d0 = np.abs((p[:, 0] - x[0] + L / 2) % L - L / 2)
        if np.any((d0 < tol) & (np.abs(p[:, 1] - x[1]) < tol)):
            return o
    return None


def _closes(pm, o, tol):
    """|Phi^k(x_0) - x_0 - (m L, 0)| recomputed here with pm.advance."""
    X = np.asarray([o.points[0]], dtype=float)
    Y = X.copy()
    for _ in range(o.period):
        Y = pm.advance(Y)
    g = Y[0] - X[0] - np.array([o.winding * pm.angle_period, 0.0])
    return np.max(np.abs(g)) < tol


def test_second_symmetry_line_of_the_standard_map_closed_form():
    # x' = x + y', y' = y + K sin x with I0(x, y) = (-x, y + K sin x): I1 = Phi I0 is
    # (x, y) -> (y - x, y), so Fix(I1) = {x = y/2} and {x = y/2 + pi} (mod 2 pi)
    pm = P.standard_map(K)
    curves = P.trace_fix_curve(pm, -4.0, 4.0, step=0.05)
    assert len(curves) == 2
    for c in curves:
        for X in (c.nodes, c(np.linspace(0, c.nodes.shape[0] - 1, 777))):
            r = np.mod(X[:, 0] - X[:, 1] / 2 + 1, math.pi) - 1
            assert np.max(np.abs(r)) < 1e-10
        assert c.nodes[:, 1].min() <= -4.0 and c.nodes[:, 1].max() > 4.0
    offsets = sorted(float(np.mod(c.nodes[0, 0] - c.nodes[0, 1] / 2, 2 * math.pi)) for c in curves)
    assert offsets == pytest.approx([0.0, math.pi], abs=1e-10) or offsets == pytest.approx(
        [math.pi, 2 * math.pi], abs=1e-10
    )


def test_period_two_on_the_second_family_closed_form():
    # Period 2, winding 1 (Lagrangian x_{n+1} - 2 x_n + x_{n-1} = K sin x_n): x_1 = 3pi/2 + v,
    # x_0 = pi/2 - v with 4 v = K cos v; on Fix(I1): y_0 = pi - 2 v = 2 x_0. The monodromy of
    # J(x) = [[1 + c, 1], [c, 1]], c = K cos x, gives tr = 2 + 4 c + c^2 with c = K sin v.
    pm = P.standard_map(K)
    v = _bisect(lambda t: 4 * t - K * math.cos(t), 0.0, 1.0)
    found = []
    for c in P.trace_fix_curve(pm, 0.0, 2 * math.pi, step=0.05):
        found += P.find_symmetric_orbits(pm, c, c.s_grid, 2, family=1, winding=1)
    o = _has(found, (math.pi / 2 - v, math.pi - 2 * v))
    assert o is not None and o.symmetry == "I1"
    assert _has([o], (3 * math.pi / 2 + v, math.pi + 2 * v)) is o
    cv = K * math.sin(v)
    assert o.stability.trace == pytest.approx(2 + 4 * cv + cv**2, abs=1e-10)
    assert P.orbit_symmetry(pm, o) == "I1" and _closes(pm, o, 1e-9)
    # the lines x = 0, pi (Fix(I0)) do not carry it
    on_i0 = P.find_symmetric_orbits(pm, _line(0.0), np.linspace(0, 2 * math.pi, 801), 2)
    on_i0 += P.find_symmetric_orbits(pm, _line(math.pi), np.linspace(0, 2 * math.pi, 801), 2)
    assert _has(on_i0, (math.pi / 2 - v, math.pi - 2 * v)) is None
    assert all(q.symmetry == "I0" for q in on_i0)


#: Past the pitchfork at K = 2 pi of the winding-0 period-2 orbit on Fix(I1).
K_ASYM = 6.4


def test_asymmetric_period_two_orbits_of_the_standard_map_closed_form():
    # Winding 0, period 2: sin x_1 = -sin x_0, so x_1 = x_0 + pi or x_1 = 2 pi - x_0.
    # (a) x_1 = x_0 + pi: sin x_0 = 2 pi/K, y_0 = -pi, y_1 = pi; for K > 2 pi the two orbits
    #     x_0 = a = arcsin(2 pi/K) and pi - a are asymmetric, each the I0 image of the other,
    #     with c_1 = -c_0 = -K cos a: tr = 2 - K^2 cos^2 a = 2 - (K^2 - 4 pi^2) (elliptic for
    #     2 pi < K < (4 pi^2 + 4)^(1/2) = 6.594).
    # (b) x_1 = 2 pi - x_0 = pi + u: 4 u = K sin u, y_0 = -2 u: symmetric on Fix(I1),
    #     tr = 2 + 4 c + c^2 with c = -K cos u (hyperbolic past the pitchfork).
    # These are all the minimal period-2 orbits of winding 0.
    Kv = K_ASYM
    pm = P.standard_map(Kv)
    orbs = P.find_orbits_in_box(pm, 2, (0.0, 2 * math.pi), (-4.0, 4.0), (128, 128))
    assert orbs
    for o in orbs:
        assert _closes(pm, o, 1e-9)
        assert o.symmetry == P.orbit_symmetry(pm, o)
        assert o.symmetric == (o.symmetry != "asymmetric")
    zero = [o for o in orbs if o.winding == 0]
    assert len(zero) == 3
    a = math.asin(2 * math.pi / Kv)
    asym = []
    for x0 in (a, math.pi - a):
        o = _has(zero, (x0, -math.pi))
        assert o is not None and o.symmetry == "asymmetric" and not o.symmetric
        assert _has([o], (x0 + math.pi, math.pi)) is o
        assert o.stability.trace == pytest.approx(2 - (Kv**2 - 4 * math.pi**2), abs=1e-9)
        assert o.stability.kind == "elliptic"
        asym.append(o)
    # partners: the I0 image of each is the other, found by the scan independently
    for o, other in ((asym[0], asym[1]), (asym[1], asym[0])):
        R = pm.reversor(np.asarray(o.points))
        assert all(_has([other], r) is other for r in R)
        assert P.partner_orbit(pm, o).same_as(other, 2 * math.pi, tol=1e-9)
    u = _bisect(lambda t: 4 * t - Kv * math.sin(t), 1.0, 3.0)
    s = _has(zero, (math.pi - u, -2 * u))
    assert s is not None and s.symmetry == "I1" and s.stability.kind == "hyperbolic"
    c = -Kv * math.cos(u)
    assert s.stability.trace == pytest.approx(2 + 4 * c + c**2, abs=1e-9)
    # the Fix(I1) search finds the symmetric one and only it
    found = []
    for cv in P.trace_fix_curve(pm, -4.0, 4.0, step=0.05):
        found += P.find_symmetric_orbits(pm, cv, cv.s_grid, 2, family=1, winding=0)
    assert found and all(o.same_as(s, 2 * math.pi, tol=1e-9) for o in found)


def test_box_scan_finds_no_asymmetric_orbit_below_the_pitchfork():
    # K < 2 pi: arcsin(2 pi/K) does not exist, so winding-0 period-2 orbits are only (b)
    Kv = 5.5
    pm = P.standard_map(Kv)
    orbs = P.find_orbits_in_box(pm, 2, (0.0, 2 * math.pi), (-4.0, 4.0), (128, 128), winding=0)
    u = _bisect(lambda t: 4 * t - Kv * math.sin(t), 1.0, 3.0)
    assert len(orbs) == 1 and orbs[0].symmetry == "I1"
    assert _has(orbs, (math.pi - u, -2 * u)) is not None
    c = -Kv * math.cos(u)
    assert orbs[0].stability.trace == pytest.approx(2 + 4 * c + c**2, abs=1e-9)


def test_box_scan_with_partners_completes_a_half_box():
    # a box holding theta in [0, pi/2] (+ margin) sees one member of the pair (x_0 = a or
    # its second point); partners=True adds the I0 image, which must close
    pm = P.standard_map(K_ASYM)
    a = math.asin(2 * math.pi / K_ASYM)
    orbs = P.find_orbits_in_box(
        pm, 2, (a - 0.1, a + 0.1), (-3.3, -3.0), (24, 24), winding=0, partners=True
    )
    assert len(orbs) == 2 and {o.symmetry for o in orbs} == {"asymmetric"}
    assert _has(orbs, (a, -math.pi)) is not None
    assert _has(orbs, (math.pi - a, -math.pi)) is not None
    assert all(_closes(pm, o, 1e-9) for o in orbs)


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


@pytest.mark.slow
def test_spin_map_orbits_off_the_lines_near_912_75n():
    # Below 913 n the symmetric period-2 chain around each restoring point is hyperbolic
    # (docs/portrait.md, "Islands"); the scan finds the orbits beside it.
    model = SpinModel(0.9684, 0.2)
    pm = I.spin_map(model, jacobian="variational")
    box = I.box_orbits(pm, 912.6, 912.9, 2)
    L = math.pi
    for o in box:
        assert _closes(pm, o, 1e-7), o
    asym = [o for o in box if o.symmetry == "asymmetric"]
    assert len(asym) >= 2
    for o in asym:
        R = pm.reversor(np.asarray(o.points))
        partners = [q for q in asym if all(_has([q], r, L=L, tol=1e-6) is q for r in R)]
        assert len(partners) == 1 and partners[0] is not o
    # Fix(Phi R) traced where the map has no twist: its nodes are fixed by I1 = Phi R
    (curve, *_) = P.trace_fix_curve(pm, 912.6, 912.9, step=1 / 24)
    X = curve.nodes
    Y = pm.advance(pm.reversor(X))
    assert np.max(np.abs(np.mod(Y[:, 0] - X[:, 0] + L / 2, L) - L / 2)) < 1e-7
    assert np.max(np.abs(Y[:, 1] - X[:, 1])) < 1e-7
    # the line search on Fix(Phi R) and the box scan agree on the orbits symmetric about
    # pericentre, which the lines theta = 0, pi/2 do not carry
    peri = I.pericentre_orbits(pm, 912.6, 912.9, 2)
    assert peri and all(o.symmetry == "I1" for o in peri)
    for o in peri:
        assert any(o.same_as(q, L, tol=1e-6) for q in box if q.symmetry == "I1")
    lines = I.symmetric_orbits(pm, 912.5, 913.0, 2)
    assert not any(o.same_as(q, L, tol=1e-6) for o in peri + asym for q in lines)
    # an elliptic asymmetric orbit is one of the CasADi CVODES map too (independent integrator)
    o = next(q for q in asym if q.stability.kind == "elliptic")
    c = I.refine_spin_orbit(model, o.x, 2, winding=o.winding, backend="cvodes", tol=1e-8)
    assert c.same_as(o, L, tol=1e-6)
    assert c.stability.kind == "elliptic"
    assert c.stability.trace == pytest.approx(o.stability.trace, abs=1e-4)


def test_the_one_bracketing_solver_finds_closed_form_roots_with_both_rules():
    """spinmodel.roots.illinois (the periodic-orbit finder's and the resonance scans' rule):
    roots of x^3 - c and of cos x in their brackets, against the closed forms."""
    from spinmodel.roots import illinois

    c = np.array([2.0, 3.0, 10.0])
    a, b = np.zeros(3), np.full(3, 3.0)
    for rule in ("newest", "ordered"):
        r = illinois(lambda x: x**3 - c, a, b, -c, 27.0 - c, rule=rule, xtol=1e-15)
        assert np.allclose(r, np.cbrt(c), rtol=0, atol=1e-13)
        r = illinois(
            np.cos, [1.0, 4.0], [2.0, 5.0], np.cos([1.0, 4.0]), np.cos([2.0, 5.0]), rule=rule
        )
        assert np.allclose(r, [np.pi / 2, 3 * np.pi / 2], rtol=0, atol=1e-13)
    with pytest.raises(ValueError, match="rule='other' is unknown"):
        illinois(np.cos, [1.0], [2.0], [0.5], [-0.4], rule="other")

"""Chaos maps and traces through the SpinMap protocol, and the one periodic-point family
(issue 27).

Each tool is checked twice: through a SpinMap of the exact map against today's call (the
same backend: bit for bit), and through a map that is not the spin model's (the standard
map, a toy 3D map) against a direct iteration of that map that the tool does not run.
"""

import math
import warnings

import casadi as ca
import numpy as np
import pytest

from spinmodel import SpinModel
from spinmodel import resonance as res
from spinmodel.aphelion import AphelionMap, run_trace
from spinmodel.errors import ParameterError
from spinmodel.exact import ExactMap
from spinmodel.portrait.chaos import chaos_map, line_fractions
from spinmodel.portrait.periodic import PeriodicOrbit, classify, refine_orbit, standard_map
from spinmodel.resonances import Resonance
from spinmodel.spin3d import AphelionMap3D, SpinModel3D, run_trace3d
from spinmodel.spin3d.trace3d import TraceMap3D

HY51 = SpinModel(0.9684, 0.2)


def same(a, b) -> bool:
    """Every variable and coordinate of two datasets equal bit for bit (NaN equal)."""
    assert set(a.variables) == set(b.variables)
    for v in a.variables:
        x, y = a[v].values, b[v].values
        ok = np.array_equal(x, y, equal_nan=x.dtype.kind in "fc") and x.dtype == y.dtype
        assert ok, v
    return True


# ---------------------------------------------------------------- chaos maps
def test_chaos_map_of_an_exact_map_equals_the_e_sigma_form_bit_for_bit():
    # The (e, sigma) form runs the engine with its own status (EngineMap.call_status);
    # the ExactMap has its own call_status on the engine (the same map_nodes call).
    args = (400.0, 403.0, 4, 6, 40)
    a = chaos_map(0.9684, 0.2, *args, tol=1e-10)
    b = chaos_map(ExactMap(HY51, "engine", tol=1e-10), *args)
    assert same(a, b)
    assert (b.attrs["e"], b.attrs["sigma"]) == (0.9684, 0.2)
    assert b.attrs["integrator"] == "fast tol=1e-10" and a.attrs["tol"] == 1e-10
    w = [400.0, 963.0]
    f = line_fractions(0.9684, 0.2, w, 6, 40)
    g = line_fractions(ExactMap(HY51, "engine", tol=1e-10), w, 6, 40)
    assert np.array_equal(f, g)


def _tangent_megno(K, x, y, phi, n):
    """<Y> of the standard map from its exact tangent map (not the two-trajectory estimate
    the chaos map uses), the reference orbit reduced modulo 2 pi as megno reduces it."""
    u = np.stack([np.cos(phi), np.sin(phi)])
    s_w = np.zeros(x.size)
    s_y = np.zeros(x.size)
    for k in range(1, n + 1):
        c = K * np.cos(x)
        v = np.stack([(1 + c) * u[0] + u[1], c * u[0] + u[1]])  # J u, J = [[1+c, 1], [c, 1]]
        g = np.hypot(v[0], v[1])
        u = v / g
        s_w += k * np.log(g)
        s_y += 2 * s_w / k
        y = y + K * np.sin(x)
        x = x + y
        x = x - 2 * math.pi * np.floor(x / (2 * math.pi))
    return s_y / n


@pytest.mark.parametrize("K", [0.6, 1.5])
def test_chaos_map_of_the_standard_map_matches_its_tangent_map(K):
    n_omega, n_theta, orbits, seed = 5, 7, 150, 3
    ds = chaos_map(
        standard_map(K), 0.1, 6.0, n_omega, n_theta, orbits, d0=1e-7, seed=seed,
        stop_above=None, rows_per_chunk=n_omega,
    )  # fmt: skip
    theta = (np.arange(n_theta) + 0.5) * 2 * math.pi / n_theta  # the map's angle period
    assert np.array_equal(ds.theta.values, theta)
    tt, ww = np.meshgrid(theta, np.linspace(0.1, 6.0, n_omega))
    # one chunk of 5 lines: its tangent directions are default_rng(seed)'s
    phi = np.random.default_rng(seed).uniform(0.0, 2.0 * math.pi, tt.size)
    ref = _tangent_megno(K, tt.ravel(), ww.ravel(), phi, orbits).reshape(tt.shape)
    # the two-trajectory difference quotient errs by ~eps |x| / d0 + d0 K per orbit; on the
    # regular orbits the tangent's direction keeps these errors (nothing contracts it), so
    # after 150 orbits <Y> differs by up to 2.4e-4 (measured; 4.5e-4 at d0 = 1e-8); 1e-3 is
    # far below the gap (2.5) between a regular <Y> (<= 2.5) and the threshold 5
    assert np.allclose(ds.megno.values, ref, rtol=0.0, atol=1e-3)
    assert "e" not in ds.attrs and ds.attrs["map"] == f"standard map K={K:g}"
    assert ds.omega.attrs.get("spinmodel_units") is None  # not a spin in n
    if K == 1.5:  # beyond K ~ 0.97 most of the cylinder is chaotic; some cells regular
        assert 0 < int(ds.chaotic.sum()) < ds.chaotic.size


def test_chaos_map_refuses_what_is_not_a_map():
    with pytest.raises(ParameterError, match="e="):
        chaos_map("standard", 0.2, 400.0, 401.0, 2, 2, 3)
    with pytest.raises(ParameterError, match="omega_max"):
        chaos_map(m=standard_map(1.0), omega_min=1.0, omega_max=0.0, n_omega=2, n_theta=2, orbits=2)


# ---------------------------------------------------------------- planar traces
@pytest.mark.parametrize(
    ("backend", "omega0", "orbits", "every"), [("fast", 200.0, 300, 70), ("cvodes", 20.0, 4, 3)]
)
def test_run_trace_of_an_exact_map_equals_the_aphelion_map_bit_for_bit(
    tmp_path, backend, omega0, orbits, every
):
    a = run_trace(
        AphelionMap(HY51, backend), 0.3, omega0, orbits, output=tmp_path / "a.nc",
        checkpoint_every=every,
    )  # fmt: skip
    b = run_trace(
        ExactMap(HY51, {"fast": "engine"}.get(backend, backend)), 0.3, omega0, orbits,
        output=tmp_path / "b.nc",
        checkpoint_every=every,
    )  # fmt: skip
    assert same(a, b)
    keys = ("e", "sigma", "integrator", "kind")
    assert {k: a.attrs[k] for k in keys} == {k: b.attrs[k] for k in keys}


def test_run_trace_of_the_standard_map_is_its_iteration(tmp_path):
    m = standard_map(0.9)
    ds = run_trace(m, 1.0, 0.5, 60, checkpoint_every=7, output=tmp_path / "s.nc")
    X = np.array([[1.0, 0.5]])
    ref = [X[0]]
    for _ in range(60):
        y = X[:, 1] + 0.9 * np.sin(X[:, 0])
        X = np.column_stack([X[:, 0] + y, y])
        ref.append(X[0])
    ref = np.array(ref)
    # the angle is reduced modulo 2 pi at each segment's end and the turns added back
    # (rounding of a few 1e-13 rad at |theta| ~ 60); the spin is not touched by reductions
    assert np.max(np.abs(ds.theta.values - ref[:, 0])) < 1e-11
    assert np.max(np.abs(ds.omega.values - ref[:, 1])) < 1e-12
    assert ds.attrs["integrator"] == "standard map K=0.9" and "e" not in ds.attrs


def test_run_trace_refuses_what_is_not_a_map():
    with pytest.raises(ParameterError, match="neither an AphelionMap nor a SpinMap"):
        run_trace(object(), 0.3, 20.0, 2)


@pytest.fixture(scope="module")
def theta_star():
    from spinmodel import surrogates
    from spinmodel.bundled import bundled_path

    return surrogates.load(bundled_path("2006 HY51", 0.2, "theta-star"))


def test_a_surrogate_map_goes_through_traces_and_chaos_maps(theta_star, tmp_path):
    # the theta-star store's map (a SpinMap by as_spin_map) against its own update, called
    # directly: a trace inside the paper's island (regular: rounding does not grow) ...
    m = theta_star.spin_map()
    ds = run_trace(m, res.PAPER_THETA0, res.PAPER_OMEGA0, 40, checkpoint_every=15,
                   output=tmp_path / "s.nc")  # fmt: skip
    th, w = [res.PAPER_THETA0], [res.PAPER_OMEGA0]
    for _ in range(40):
        t1, w1 = theta_star.update(np.array(th[-1:]), np.array(w[-1:]))
        th.append(float(t1[0]))
        w.append(float(w1[0]))
    # theta grows to 2.4e5 rad and is reduced modulo pi at each segment's end (the direct
    # loop keeps it lifted): measured differences 1.7e-10 rad and 3.1e-10 n
    assert np.allclose(ds.theta.values, th, rtol=0.0, atol=1e-8)
    assert np.allclose(ds.omega.values, w, rtol=0.0, atol=1e-9)
    assert 966.48 < ds.omega.values.min() and ds.omega.values.max() < 966.52  # in the island
    assert ds.attrs["integrator"] == "theta-star surrogate"
    # ... and a chaos map against megno on the update itself (one chunk, the same seed)
    from spinmodel.portrait.chaos import megno

    cm = chaos_map(m, 950.0, 951.0, 2, 4, 30, rows_per_chunk=2, stop_above=None)
    tt, ww = np.meshgrid(cm.theta.values, cm.omega.values)

    def step(x, y):
        t1, w1 = theta_star.update(x, y)
        return t1, w1, np.where(np.isfinite(t1) & np.isfinite(w1), 0, 1)

    ref = megno(step, tt.ravel(), ww.ravel(), 30, d0=1e-6, period_x=math.pi, seed=0)
    assert np.array_equal(cm.megno.values.ravel(), ref["megno"], equal_nan=True)


# ---------------------------------------------------------------- 3D traces
def test_run_trace3d_of_an_aphelion_map3d_equals_the_model_form(tmp_path):
    model = SpinModel3D(0.9684, 0.2, 0.5)
    kw = {"obliquity_deg": 10.0, "record_every": 2, "checkpoint_every": 4}
    a = run_trace3d(model, 0.3, 20.0, 12, output=tmp_path / "a.nc", **kw)
    b = run_trace3d(AphelionMap3D(model, "fast"), 0.3, 20.0, 12, output=tmp_path / "b.nc", **kw)
    assert same(a, b)
    with pytest.raises(ParameterError, match="backend='cvodes' with a 3D map"):
        run_trace3d(AphelionMap3D(model, "fast"), 0.3, 20.0, 2, backend="cvodes")
    with pytest.raises(ParameterError, match="neither a SpinModel3D nor a 3D map"):
        run_trace3d(HY51, 0.3, 20.0, 2)


class PhaseMap3D:
    """A toy 3D map (not the rigid body): phi advances by 2 pi NU per orbit, the rest of the
    state stays; phi reduced to [0, 2 pi) with the turns counted, as AphelionMap3D does."""

    NU = 0.37

    def __init__(self, model):
        self.model = model

    def describe(self):
        return f"phase map nu={self.NU}"

    def yorp_attrs(self):
        return {}

    def check_start(self, x):
        pass

    def iterate(self, x, orbits, record_every=1):
        states, turns, t = [np.array(x, float)], [0.0], 0.0
        y = np.array(x, float)
        for k in range(1, orbits + 1):
            p = y[0] + 2 * math.pi * self.NU
            t += math.floor(p / (2 * math.pi))
            y[0] = p - 2 * math.pi * math.floor(p / (2 * math.pi))
            if k % record_every == 0:
                states.append(y.copy())
                turns.append(t)
        n = len(states)
        info = {
            "turns": np.array(turns),
            "quat_drift": np.zeros(n),
            "orbit": np.arange(n) * record_every,
        }
        return np.array(states), info


def test_run_trace3d_of_a_toy_map_is_its_direct_iteration(tmp_path):
    toy = PhaseMap3D(SpinModel3D(0.9684, 0.2, 0.5))
    assert isinstance(toy, TraceMap3D)
    ds = run_trace3d(
        toy, 0.3, 20.0, 20, record_every=2, checkpoint_every=6, output=tmp_path / "t.nc"
    )
    x0 = toy.model.state(0.3, 20.0)
    states, info = toy.iterate(x0, 20, record_every=2)  # one call, no pieces
    assert np.array_equal(ds.state.values, states)
    assert np.array_equal(ds.turns.values, info["turns"]) and list(ds.orbit.values) == list(
        range(0, 21, 2)
    )
    # closed form of the toy: phi_k + 2 pi turns_k = phi_0 + 2 pi nu k
    lifted = ds.state.values[:, 0] + 2 * math.pi * ds.turns.values
    assert np.allclose(lifted, x0[0] + 2 * math.pi * PhaseMap3D.NU * ds.orbit.values, atol=1e-12)
    assert ds.attrs["integrator"] == "phase map nu=0.37"


# ---------------------------------------------------------------- one periodic-point family
def _casadi_standard_map():
    z = ca.SX.sym("z", 2)
    K = ca.SX.sym("K")
    p1 = z[1] + K * ca.sin(z[0])
    return ca.Function("standard_map", [z, K], [ca.vertcat(z[0] + p1, p1)], ["x", "K"], ["y"])


def test_casadi_newton_returns_a_periodic_orbit_that_the_portrait_newton_confirms():
    # a period-2 orbit of the standard map at K = 1: CasADi's Newton on the CasADi Function
    # against portrait.periodic.refine_orbit's own Newton on the numpy map (independent code)
    K, L = 1.0, 2 * math.pi
    o = res.solve_periodic_point(
        _casadi_standard_map(), (math.pi - 0.1, math.pi), period=2, shift=(L, 0.0),
        params=(K,), angle_period=L, abstol=1e-13,
    )  # fmt: skip
    assert isinstance(o, PeriodicOrbit) and o.period == 2 and o.winding == 1
    assert len(o.points) == 2 and 0.0 <= o.points[1][0] < L
    ref = refine_orbit(standard_map(K), o.x, 2, tol=1e-12)
    assert ref.same_as(o, L, tol=1e-9)
    assert o.stability.trace == pytest.approx(ref.stability.trace, abs=1e-9)
    assert o.kind == ref.kind and o.x == o.points[0]


def test_resonance_is_a_periodic_orbit_with_the_old_names():
    st = classify([[-0.9, 0.2], [-0.95, -0.9]])
    r = Resonance.from_point(
        4.7, 966.5, 1, 1933, 5e-10, 3, ((-0.9, 0.2), (-0.95, -0.9)), st, Omega=0.3, island=0.17
    )
    assert isinstance(r, PeriodicOrbit)
    assert (r.theta, r.omega, r.half_turns, r.winding, r.period) == (4.7, 966.5, 1933, 1933, 1)
    assert r.points == ((4.7, 966.5),) and r.x == (4.7, 966.5)
    assert r.restoring and r.paper_criterion and r.kind == st.kind == "elliptic"
    assert (r.iterations, r.Omega, r.island, r.method) == (3, 0.3, 0.17, "casadi")


def test_old_names_are_deprecated_aliases_that_still_work():
    st = classify([[1.0, 0.1], [0.0, 1.0]])
    with pytest.warns(DeprecationWarning, match="FixedPoint is deprecated"):
        fp = res.FixedPoint(
            theta=1.0, omega=2.0, period=1, half_turns=4, residual=0.0, iterations=0,
            monodromy=((1.0, 0.1), (0.0, 1.0)), stability=st, method="fast",
        )  # fmt: skip
    assert type(fp) is Resonance and isinstance(fp, res.FixedPoint)
    assert (fp.theta, fp.omega, fp.half_turns, fp.method) == (1.0, 2.0, 4, "fast")
    with pytest.warns(DeprecationWarning, match="PeriodicPoint is deprecated"):
        pp = res.PeriodicPoint((0.5, 0.25), ((1.0, 0.0), (0.0, 1.0)), 1e-12, 2, st)
    assert type(pp) is PeriodicOrbit and pp.x == (0.5, 0.25) and pp.iterations == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # results of the finders and isinstance: no warning
        o = res.solve_periodic_point(_casadi_standard_map(), (3.0, 0.1), params=(1.2,))
        assert isinstance(o, res.PeriodicPoint) and not isinstance(o, res.FixedPoint)
    assert res.FixedPointError is res.PeriodicOrbitError

"""Validation of the exact CasADi map: independent integrator, symmetries, paper Fig. 3."""

import casadi as ca
import numpy as np
import pytest

from spinmodel import AphelionMap, IntegratorSettings, SpinModel
from spinmodel.errors import IntegrationError, ParameterError
from spinmodel.model import symbols

from ..conftest import HY51_E, HY51_SIGMA, dop853_reference

OMEGAS = [-300.0, 20.0, 200.0, 1000.0, 5000.0]
ECCS = [0.9, 0.9684, 0.99]


def scale(omega):
    return max(1.0, abs(omega))


@pytest.mark.slow
@pytest.mark.parametrize("e", ECCS)
@pytest.mark.parametrize("omega", OMEGAS)
def test_cvodes_and_idas_agree_to_1e8_relative(e, omega):
    model = SpinModel(e, HY51_SIGMA)
    t_c, w_c = AphelionMap(model, "cvodes")(0.3, omega)
    t_i, w_i = AphelionMap(model, "idas")(0.3, omega)
    assert abs(w_c - w_i) <= 1e-8 * scale(w_c)
    assert abs(t_c - t_i) <= 1e-8 * scale(t_c)


@pytest.mark.parametrize(
    ("e", "omega"),
    [
        (0.9684, -300.0),
        (0.9684, 20.0),
        (0.9684, 200.0),
        (0.9684, 1000.0),
        (0.9, 200.0),
        (0.99, 20.0),
        (0.99, 200.0),
    ],
)
def test_cvodes_and_idas_agree_with_scipy_dop853(e, omega):
    model = SpinModel(e, HY51_SIGMA)
    t_ref, w_ref = dop853_reference(0.3, omega, e, HY51_SIGMA)
    for backend in ("cvodes", "idas"):
        t1, w1 = AphelionMap(model, backend)(0.3, omega)
        assert abs(w1 - w_ref) <= 1e-8 * scale(w_ref), backend
        assert abs(t1 - t_ref) <= 1e-8 * scale(t_ref), backend


# det J = 1 is limited by rounding at ||J||^2 * eps: these nodes have ||J|| < 2e3.
@pytest.mark.parametrize(
    ("e", "omega", "theta"),
    [
        (0.9684, 20.0, 0.3),
        (0.9684, 200.0, 0.3),
        (0.9684, 1000.0, 1.1),
        (0.9, -300.0, 2.0),
        (0.99, 200.0, 0.3),
        (0.99, 20.0, 2.5),
    ],
)
def test_map_is_area_preserving(e, omega, theta):
    J = AphelionMap(SpinModel(e, HY51_SIGMA)).jacobian(theta, omega)
    assert abs(np.linalg.det(J) - 1.0) < 1e-8


def test_jacobian_matches_finite_differences(hy51):
    amap = AphelionMap(hy51)
    J = amap.jacobian(0.7, 50.0)
    h = 1e-5
    for j, (dt, dw) in enumerate([(h, 0.0), (0.0, h)]):
        plus = np.array(amap(0.7 + dt, 50.0 + dw))
        minus = np.array(amap(0.7 - dt, 50.0 - dw))
        np.testing.assert_allclose(J[:, j], (plus - minus) / (2 * h), rtol=1e-5)


def test_idas_jacobian_matches_cvodes_and_preserves_area(hy51):
    J_c = AphelionMap(hy51, "cvodes").jacobian(0.7, 50.0)
    J_i = AphelionMap(hy51, "idas").jacobian(0.7, 50.0)
    np.testing.assert_allclose(J_i, J_c, rtol=1e-6, atol=1e-8)
    assert abs(np.linalg.det(J_i) - 1.0) < 1e-8


def test_parameter_jacobian_matches_finite_differences():
    theta, omega = 0.7, 50.0
    Jp = AphelionMap(SpinModel(HY51_E, HY51_SIGMA)).parameter_jacobian(theta, omega)
    for j, (de, ds) in enumerate([(1e-7, 0.0), (0.0, 1e-6)]):
        plus = np.array(AphelionMap(SpinModel(HY51_E + de, HY51_SIGMA + ds))(theta, omega))
        minus = np.array(AphelionMap(SpinModel(HY51_E - de, HY51_SIGMA - ds))(theta, omega))
        np.testing.assert_allclose(Jp[:, j], (plus - minus) / (2 * (de + ds)), rtol=1e-4)


@pytest.mark.parametrize("e", ECCS)
@pytest.mark.parametrize("omega", [-300.0, 20.0, 200.0, 1000.0])
def test_half_turn_symmetry(e, omega):
    amap = AphelionMap(SpinModel(e, HY51_SIGMA))
    t1, w1 = amap(0.3, omega)
    t2, w2 = amap(0.3 + np.pi, omega)
    assert abs(w2 - w1) <= 1e-8 * scale(omega)
    assert abs((t2 - t1) - np.pi) <= 1e-8 * scale(omega)


@pytest.mark.parametrize("e", ECCS)
@pytest.mark.parametrize("omega", [-300.0, 20.0, 200.0, 1000.0])
def test_time_reversal_returns_the_reflected_start(e, omega):
    amap = AphelionMap(SpinModel(e, HY51_SIGMA))
    t1, w1 = amap(0.3, omega)
    t_back, w_back = amap(-t1, w1)
    assert abs(w_back - omega) <= 1e-8 * scale(omega)
    assert abs(t_back + 0.3) <= 1e-8 * scale(omega)


def test_fig3_d_omega_at_200n_is_constant_plus_sin2theta_plus_sin4theta(hy51):
    """Paper section 4, Fig. 3: smooth, dominated by sin 2theta, sin 4theta and a constant."""
    n = 32
    theta = np.arange(n) * np.pi / n
    _, w1 = AphelionMap(hy51)(theta, 200.0)
    d = w1 - 200.0
    coef = np.fft.rfft(d) / n
    const = coef[0].real
    sin_amp = -2 * coef.imag  # d = c0 + sum a_k cos 2k theta + b_k sin 2k theta, b_k = -2 Im c_k
    cos_amp = 2 * coef.real
    total_var = np.sum(np.abs(coef[1:]) ** 2)
    dominant = (sin_amp[1] ** 2 + sin_amp[2] ** 2) / 4
    assert dominant / total_var > 0.97
    assert abs(sin_amp[1]) > 3 * abs(sin_amp[2]) > 3 * abs(sin_amp[3])
    assert abs(cos_amp[1]) < 0.1 * abs(sin_amp[1])
    assert abs(const) > 0.05 * abs(sin_amp[1])  # a real constant term, not rounding
    # smooth: harmonics fall off geometrically
    amps = np.abs(coef[1:9])
    assert np.all(amps[2:] < amps[1:-1])


def test_dense_output_ends_at_the_map_and_kicks_at_pericentre(hy51):
    amap = AphelionMap(hy51)
    ds = amap.dense(0.3, 200.0, points=801)
    t1, w1 = amap(0.3, 200.0)
    assert ds.omega.values[-1] == pytest.approx(w1, abs=1e-7)
    jump = np.abs(np.diff(ds.omega.values))
    assert abs(ds.E.values[np.argmax(jump)]) < 0.1
    assert ds.omega.attrs["units"] == "1" and ds.omega.attrs["spinmodel_units"] == "n"


def test_trace_dataset_layout(hy51):
    ds = AphelionMap(hy51).trace(0.0, 200.0, 3, body="2006 HY51")
    assert list(ds.orbit.values) == [0, 1, 2, 3]
    assert ds.theta.attrs["units"] == "rad" and ds.omega.attrs["spinmodel_units"] == "n"
    assert ds.attrs["e"] == HY51_E and ds.attrs["sigma"] == HY51_SIGMA
    assert ds.attrs["body"] == "2006 HY51"
    np.testing.assert_allclose(ds.d_omega.values[1:], np.diff(ds.omega.values))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"e": 1.0, "sigma": 0.2}, "e=1.0"),
        ({"e": 0.0, "sigma": 0.2}, "e=0.0"),
        ({"e": 0.9, "sigma": 0.0}, "sigma=0.0"),
        ({"e": 0.9, "sigma": 1.2}, "sigma=1.2"),
        ({"e": float("inf"), "sigma": 0.2}, "not finite"),
        ({"e": "abc", "sigma": 0.2}, "not a number"),
    ],
)
def test_bad_model_parameters(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        SpinModel(**kwargs)


def test_bad_state_and_orbit_count(hy51):
    amap = AphelionMap(hy51)
    with pytest.raises(ParameterError, match="omega=nan"):
        amap(0.0, float("nan"))
    with pytest.raises(ParameterError, match="orbits=0"):
        amap.iterate(0.0, 20.0, 0)
    with pytest.raises(ParameterError, match="integrator='rk4'"):
        AphelionMap(hy51, "rk4")


def test_integrator_failure_is_reported_with_the_node(hy51):
    tiny = IntegratorSettings(max_num_steps=50)
    with pytest.raises(IntegrationError, match="omega=1000.0"):
        AphelionMap(hy51, "cvodes", tiny)(0.0, 1000.0)


def test_long_trace_resumes_after_interruption_bit_for_bit(tmp_path, hy51):
    from spinmodel.aphelion import run_trace

    amap = AphelionMap(hy51, "fast")
    full = run_trace(amap, 0.2, 300.0, 2000, output=tmp_path / "full.nc", checkpoint_every=300)
    calls = []

    def interrupt(n):
        calls.append(n)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_trace(
            amap,
            0.2,
            300.0,
            2000,
            output=tmp_path / "t.nc",
            checkpoint_every=300,
            progress=interrupt,
        )
    assert not (tmp_path / "t.nc").exists()
    starts = []
    again = run_trace(
        amap,
        0.2,
        300.0,
        2000,
        output=tmp_path / "t.nc",
        checkpoint_every=300,
        on_start=lambda total, done: starts.append(done),
    )
    assert starts == [900]
    assert np.array_equal(full.omega.values, again.omega.values)
    assert np.array_equal(full.theta.values, again.theta.values)
    assert full.sizes["orbit"] == 2001


def test_the_time_equations_are_hamiltonian():
    """ode_t = (dH/domega, -dH/dtheta) for H = omega^2/2 - (3/4) sigma (a/r)^3 cos 2(theta - f):
    the symbolic model's two statements of the physics agree (checked at random states)."""
    s = symbols()
    dH = ca.jacobian(s.hamiltonian, s.x)
    resid = ca.Function("r", [s.E, s.x, s.p], [s.ode_t - ca.vertcat(dH[1], -dH[0])])
    rng = np.random.default_rng(0)
    for _ in range(20):
        E, th, w = rng.uniform(-np.pi, np.pi), rng.uniform(0, np.pi), rng.uniform(-50, 500)
        r = np.asarray(resid(E, [th, w], [0.9684, 0.2])).ravel()
        assert np.max(np.abs(r)) < 1e-12 * max(1.0, abs(w))


# ----------------------------------------------------------------------------- issue 27
def test_exact_map_is_a_spin_map_with_the_aphelion_maps_bits():
    """ExactMap (SpinMap form) on the engine and on CVODES gives AphelionMap's bits."""
    from spinmodel.exact import ExactMap
    from spinmodel.model import SpinModel
    from spinmodel.portrait.periodic import standard_map
    from spinmodel.spinmap import SpinMap, UpdateMap

    model = SpinModel(0.9684, 0.2)
    X = np.array([[0.3, 200.0], [1.1, 520.0], [2.9, 37.5]])
    for name, old in (("engine", "fast"), ("cvodes", "cvodes")):
        m = ExactMap(model, name)
        assert isinstance(m, SpinMap)
        t1, w1 = AphelionMap(model, backend=old)(X[:, 0], X[:, 1])
        assert np.array_equal(m(X), np.column_stack([t1, w1]))
        assert m(X[0]).shape == (2,) and m(X.reshape(3, 1, 2)).shape == (3, 1, 2)
    amap = AphelionMap(model, backend="fast")
    th, om = amap.iterate(0.3, 900.0, 50)
    assert np.array_equal(ExactMap(model).iterate([0.3, 900.0], 50), np.column_stack([th, om]))
    assert isinstance(standard_map(0.9), SpinMap)
    assert isinstance(UpdateMap(lambda t, w: (t + w, w)), SpinMap)


def test_a_parameter_jacobian_leaves_the_backend_alone():
    """The former AphelionMap overwrote self.backend during a Jacobian (not re-entrant)."""
    from spinmodel.model import SpinModel

    amap = AphelionMap(SpinModel(0.9684, 0.2), backend="fast")
    impl = amap.impl
    Jp = amap.parameter_jacobian(0.3, 200.0)
    assert Jp.shape == (2, 2) and np.all(np.isfinite(Jp))
    assert amap.backend == "engine" and amap.impl is impl and amap.describe() == "fast tol=1e-10"


def test_a_new_backend_needs_only_its_module_and_a_registry_line(monkeypatch):
    """tests/plugin_kind.py's ScipyDOP853 (an independent integrator) registered by one line
    runs through ExactMap, AphelionMap and the periodic-orbit finder, and agrees with the
    engine to the engine's accuracy requirement (tests/exact/test_fast.py)."""
    from spinmodel.exact import ExactMap
    from spinmodel.model import SpinModel
    from spinmodel.portrait import islands
    from spinmodel.registry import EXACT_BACKENDS, register_backend

    monkeypatch.setitem(EXACT_BACKENDS, "scipy-dop853", "tests.plugin_kind:ScipyDOP853")
    register_backend("scipy-dop853", "tests.plugin_kind:ScipyDOP853")  # the one line
    model = SpinModel(0.9684, 0.2)
    X = np.array([[0.3, 20.0], [1.2, 200.0]])
    new, engine = ExactMap(model, "scipy-dop853")(X), ExactMap(model, "engine")(X)
    assert np.all(np.abs(new[:, 1] - engine[:, 1]) <= 1e-9 * np.maximum(1.0, np.abs(X[:, 1])))
    assert np.all(np.abs(new[:, 0] - engine[:, 0]) <= 1e-6)
    t1, w1 = AphelionMap(model, backend="scipy-dop853")(X[:, 0], X[:, 1])
    assert np.array_equal(np.column_stack([t1, w1]), new)
    J = ExactMap(model, "scipy-dop853").jacobian(X[0])  # central differences of the map
    assert abs(np.linalg.det(J) - 1.0) < 1e-5  # area preserving, as the exact map is
    # the portrait tools take it as any SpinMap: the period-1 orbits near 2 n (the 4:1
    # resonance, one on each symmetry line) are the engine's to 1e-10 n
    found = islands.symmetric_orbits(ExactMap(model, "scipy-dop853"), 1.9, 2.1, period=1)
    ref = islands.symmetric_orbits(ExactMap(model, "engine"), 1.9, 2.1, period=1)
    assert len(found) == len(ref) == 2
    for a, b in zip(found, ref, strict=True):
        assert a.points[0][0] == b.points[0][0] and abs(a.points[0][1] - b.points[0][1]) < 1e-10
        assert abs(a.residue - b.residue) < 1e-6 * abs(b.residue)

"""The 3D rigid-body model (issue 16): planar limit, torque-free limit, independent integrator."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation
from scipy.special import ellipj, ellipk

from spinmodel import AphelionMap, SpinModel, fast
from spinmodel.errors import ParameterError
from spinmodel.spin3d import AphelionMap3D, SpinModel3D, derived, run_trace3d
from spinmodel.spin3d import fast as f3
from spinmodel.spin3d import model as m3
from spinmodel.spin3d.aphelion import angular_momentum, rotational_energy

SIGMA = 0.2
RHO = 0.6  # homogeneous ellipsoid a:b:c = 1 : 0.816 : 0.5 (see docs/spin3d.md)


def scale(omega):
    return max(1.0, abs(omega))


def planar_reference(theta, omega, e):
    th, w, _ = fast.map_nodes(theta, omega, e, SIGMA, tol=1e-12)
    return float(th[0]), float(w[0])


def attitude(x):
    """Body -> inertial matrix R = Q(q) Rz(phi) of a 3D state (via scipy's Rotation)."""
    q = np.asarray(x[1:5]) / np.linalg.norm(x[1:5])
    Q = Rotation.from_quat([q[1], q[2], q[3], q[0]]).as_matrix()
    return Q @ Rotation.from_euler("z", x[0]).as_matrix()


# ------------------------------------------------------------------ the model itself
def test_compiled_rhs_matches_the_casadi_model():
    rng = np.random.default_rng(1)
    for _ in range(20):
        e = rng.uniform(0.1, 0.99)
        sigma = rng.uniform(0.0, 0.5)
        rho = rng.uniform(sigma, 1.0)
        kappa = rng.uniform(0, 2)
        x = np.concatenate(
            [[rng.uniform(-50, 50)], rng.normal(size=4), rng.normal(scale=30, size=3)]
        )
        ecc = rng.uniform(-math.pi, math.pi)
        out = np.empty(8)
        f3._rhs(
            ecc,
            x,
            e,
            math.sqrt(1 - e * e),
            (rho - sigma) / (1 - rho * sigma),
            rho,
            sigma,
            kappa,
            out,
        )
        ref = SpinModel3D(e, sigma, rho, kappa).rhs(ecc, x)
        np.testing.assert_allclose(out, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    assert f3.BAUMGARTE == m3.BAUMGARTE


def test_moment_ratios_round_trip_and_bad_values():
    a, b, c = m3.moments(0.2, 0.6)
    assert a <= b <= c == 1.0
    np.testing.assert_allclose(m3.ratios_from_moments(a, b, c), (0.2, 0.6), rtol=1e-14)
    np.testing.assert_allclose(m3.ratios_from_moments(0.5, 0.6, 1.0), (0.1, 0.5 / 0.6))
    with pytest.raises(ParameterError, match="rho=0.1 is below sigma"):
        SpinModel3D(0.9, 0.2, 0.1)
    with pytest.raises(ParameterError, match="rho=1.5 is out of range"):
        SpinModel3D(0.9, 0.2, 1.5)


# ------------------------------------------------------------------ planar limit
# CVODES at a few nodes (one at e = 0.99, 5000 n), the fast engine at all nodes; each is held
# against the planar map (the planar fast engine at tol 1e-12, and planar CVODES at one node).
CVODES_NODES = [(0.9684, -300.0), (0.99, 20.0), (0.9, 1000.0), (0.99, 5000.0)]
FAST_NODES = [(e, w) for e in (0.9, 0.9684, 0.99) for w in (-300.0, 20.0, 200.0, 1000.0, 5000.0)]


@pytest.mark.parametrize(("e", "omega"), CVODES_NODES)
def test_planar_limit_cvodes(e, omega):
    model = SpinModel3D(e, SIGMA, RHO)
    amap = AphelionMap3D(model, "cvodes")
    x1 = amap(model.state(0.3, omega))
    th, w = amap.planar(x1)
    t_ref, w_ref = planar_reference(0.3, omega, e)
    assert abs(w - w_ref) <= 1e-9 * scale(omega)
    assert abs(th - t_ref) <= 1e-9 * scale(omega)
    np.testing.assert_allclose(x1[1:7], [1, 0, 0, 0, 0, 0], rtol=0, atol=1e-15)  # stays planar


def test_planar_limit_cvodes_against_planar_cvodes():
    model = SpinModel3D(0.9684, SIGMA, RHO)
    amap = AphelionMap3D(model, "cvodes")
    th, w = amap.planar(amap(model.state(1.1, 200.0)))
    t_ref, w_ref = AphelionMap(SpinModel(0.9684, SIGMA))(1.1, 200.0)
    assert abs(w - w_ref) <= 1e-9 * 200
    assert abs(th - t_ref) <= 1e-9 * 200


def test_planar_limit_fast_engine():
    for e in (0.9, 0.9684, 0.99):
        model = SpinModel3D(e, SIGMA, RHO)
        ws = [w for ee, w in FAST_NODES if ee == e]
        xs = np.array([model.state(0.3, w) for w in ws])
        x1, _ = f3.map_nodes(xs, *model.p)
        th, w1 = AphelionMap3D(model, "fast").planar(x1)
        for i, w in enumerate(ws):
            t_ref, w_ref = planar_reference(0.3, w, e)
            assert abs(w1[i] - w_ref) <= 1e-9 * scale(w), (e, w)
            assert abs(th[i] - t_ref) <= 1e-9 * scale(w), (e, w)


def test_planar_limit_upside_down_body():
    """Obliquity 180 deg: C along -z. The inertial angle is -phi and the rate -omega_z, so
    the torque passes through the quaternion (u = Rz(-phi) Q^T r) with a non-trivial Q."""
    e, omega = 0.9684, 200.0
    model = SpinModel3D(e, SIGMA, RHO)
    x0 = model.state(0.3, omega, obliquity=math.pi)
    x1, _ = f3.map_nodes(x0, *model.p)
    t_ref, w_ref = planar_reference(-0.3, -omega, e)
    assert abs(-x1[0, 0] - t_ref) <= 1e-9 * omega
    assert abs(-x1[0, 7] - w_ref) <= 1e-9 * omega
    d = derived(x1[0], SIGMA, RHO)
    assert abs(d["omega"] - w_ref) <= 1e-9 * omega
    assert abs(math.degrees(d["obliquity"]) - 180) < 1e-6


# ------------------------------------------------------------------ torque-free limit
def test_free_precession_matches_jacobi_elliptic_functions():
    """kappa = 0: Euler's equations of the CasADi model against the closed form (Landau &
    Lifshitz 37), over one period of the body-frame rates, on the CVODES output grid."""
    e = 0.5
    model = SpinModel3D(e, SIGMA, RHO, kappa=0.0)
    A, B, C = model.moments
    w10, w30 = 2.0, 5.0
    M2 = (A * w10) ** 2 + (C * w30) ** 2
    E2 = A * w10**2 + C * w30**2
    assert M2 > E2 * B  # rotation about C
    rate = math.sqrt((C - B) * (M2 - E2 * A) / (A * B * C))
    k2 = (B - A) * (E2 * C - M2) / ((C - B) * (M2 - E2 * A))
    period = 4 * ellipk(k2) / rate
    grid = np.linspace(-math.pi, math.pi, 401)[1:]
    F = m3.integrator(m3.DEFAULT_CVODES_3D, tuple(grid.tolist()))
    x0 = np.array([0.0, 1.0, 0.0, 0.0, 0.0, w10, 0.0, w30])
    xf = np.asarray(F(x0=x0, p=model.p)["xf"])
    t = grid - e * np.sin(grid) + math.pi  # time since aphelion
    assert t[-1] > period
    sel = t <= period
    sn, cn, dn, _ = ellipj(rate * t[sel], k2)
    w1 = math.sqrt((E2 * C - M2) / (A * (C - A))) * cn
    w2 = math.sqrt((E2 * C - M2) / (B * (C - B))) * sn
    w3 = math.sqrt((M2 - E2 * A) / (C * (C - A))) * dn
    np.testing.assert_allclose(xf[5, sel], w1, atol=1e-9)
    np.testing.assert_allclose(xf[6, sel], w2, atol=1e-9)
    np.testing.assert_allclose(xf[7, sel], w3, atol=1e-9)


def test_torque_free_conserves_angular_momentum_and_energy_over_1e4_orbits():
    model = SpinModel3D(0.9684, SIGMA, RHO, kappa=0.0)
    x0 = model.state(
        0.4, 3.0, obliquity=math.radians(25), wobble=math.radians(20), wobble_phase=0.7
    )
    hist, info = f3.iterate(x0, *model.p, n_orbits=10_000, tol=1e-10, record_every=100)
    L = angular_momentum(hist, SIGMA, RHO, info["turns"])
    T = rotational_energy(hist, SIGMA, RHO)
    dL = np.linalg.norm(L - L[0], axis=-1).max() / np.linalg.norm(L[0])
    dT = np.abs(T / T[0] - 1).max()
    # measured (tol 1e-10, 5e5 steps): dL 3.5e-11, dT 9.9e-11, |q| - 1 at most 1.5e-13
    assert dL < 1e-9
    assert dT < 1e-9
    assert np.abs(info["quat_drift"]).max() < 1e-11


# ------------------------------------------------------------------ independent check
def reference_rotation_matrix(x0, e, sigma, rho):
    """scipy DOP853 on R (9) and w (3) in eccentric anomaly: dR/dt = R [w]x,
    I dw/dt = (I w) x w + 3 (a/r)^3 u x (I u), u = R^T (cos f, sin f, 0), f from arctan2,
    d/dE = (1 - e cos E) d/dt. Shares no code with the package."""
    A = (1 - rho * sigma) / (1 + rho)
    B = (1 + sigma) / (1 + rho)
    inertia = np.array([A, B, 1.0])
    s1 = math.sqrt(1 - e * e)

    def rhs(ecc, y):
        R = y[:9].reshape(3, 3)
        w = y[9:]
        q = 1 - e * math.cos(ecc)
        f = math.atan2(s1 * math.sin(ecc), math.cos(ecc) - e)
        u = R.T @ np.array([math.cos(f), math.sin(f), 0.0])
        W = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        torque = 3 / q**3 * np.cross(u, inertia * u)
        dw = (np.cross(inertia * w, w) + torque) / inertia
        return q * np.concatenate([(R @ W).ravel(), dw])

    y0 = np.concatenate([attitude(x0).ravel(), x0[5:]])
    sol = solve_ivp(rhs, (-math.pi, math.pi), y0, method="DOP853", rtol=1e-13, atol=1e-13)
    assert sol.success
    return sol.y[:9, -1].reshape(3, 3), sol.y[9:, -1]


def test_one_orbit_agrees_with_scipy_in_rotation_matrix_form_at_high_e():
    e = 0.9684
    model = SpinModel3D(e, SIGMA, RHO)
    x0 = model.state(0.3, 12.0, obliquity=math.radians(20), node=0.4, wobble=math.radians(5))
    R_ref, w_ref = reference_rotation_matrix(x0, e, SIGMA, RHO)
    for backend in ("cvodes", "fast"):
        x1 = AphelionMap3D(model, backend)(x0)
        np.testing.assert_allclose(attitude(x1), R_ref, atol=1e-8, err_msg=backend)
        np.testing.assert_allclose(x1[5:], w_ref, atol=1e-8 * np.abs(w_ref).max(), err_msg=backend)
    # the pericentre passage moved the spin out of the body's C axis and tilted it
    assert abs(w_ref[0]) + abs(w_ref[1]) > 0.05


def test_backends_agree_at_nonzero_obliquity():
    model = SpinModel3D(0.9684, SIGMA, RHO)
    x0 = model.state(1.0, 200.0, obliquity=math.radians(10), wobble=math.radians(2))
    x_c = AphelionMap3D(model, "cvodes")(x0)
    x_i = AphelionMap3D(model, "idas")(x0)
    x_f = AphelionMap3D(model, "fast")(x0)
    for other in (x_i, x_f):
        np.testing.assert_allclose(attitude(other), attitude(x_c), atol=2e-7)
        np.testing.assert_allclose(other[5:], x_c[5:], atol=1e-9 * 200)


@pytest.mark.slow
def test_jacobian_matches_finite_differences():
    model = SpinModel3D(0.9684, SIGMA, RHO)
    amap = AphelionMap3D(model, "cvodes")
    x0 = model.state(0.7, 20.0, obliquity=math.radians(15), wobble=math.radians(3))
    J = amap.jacobian(x0)
    h = 1e-6
    for j in (0, 2, 5, 7):
        d = np.zeros(8)
        d[j] = h
        fd = (amap(x0 + d) - amap(x0 - d)) / (2 * h)
        np.testing.assert_allclose(J[:, j], fd, rtol=1e-5, atol=1e-5 * np.abs(J).max())
    # IDAS sensitivities (the time DAE with Kepler's equation) give the same Jacobian
    J_idas = AphelionMap3D(model, "idas").jacobian(x0)
    np.testing.assert_allclose(J_idas, J, rtol=0, atol=1e-7 * np.abs(J).max())


def test_trace_dataset_has_the_planar_variables():
    model = SpinModel3D(0.9684, SIGMA, RHO)
    ds = run_trace3d(model, 0.3, 200.0, 5, obliquity_deg=5.0)
    for name in ("theta", "omega", "obliquity", "obliquity_c", "nutation", "state", "turns"):
        assert name in ds and "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds.sizes["orbit"] == 6
    assert abs(math.degrees(float(ds.obliquity[0])) - 5.0) < 1e-9
    # a trace continued from its last state equals one longer trace (phi reduction exact)
    amap = AphelionMap3D(model, "fast")
    full, info = amap.iterate(ds.state.values[0], 5)
    np.testing.assert_allclose(full[-1], ds.state.values[-1], rtol=0, atol=1e-12)


# ------------------------------------------------------------------ command line
def test_cli_trace_model_3d(tmp_path):
    import xarray as xr
    from click.testing import CliRunner
    from spinmodel.cli.main import cli

    out = tmp_path / "t3.nc"
    args = [
        "trace",
        "--model",
        "3d",
        "--obliquity",
        "10",
        "--orbits",
        "2",
        "--omega0",
        "50",
        "--integrator",
        "fast",
        "-o",
        str(out),
    ]
    res = CliRunner().invoke(cli, args)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["orbit"] == 3
        for name in ("theta", "omega", "obliquity", "nutation", "state"):
            assert name in ds
        assert ds.attrs["model"] == "3d" and ds.attrs["rho"] == 0.6
        assert abs(math.degrees(float(ds.obliquity[0])) - 10.0) < 1e-9
    bad = tmp_path / "bad.nc"
    for extra, text in ((["--rho", "0.1"], "rho=0.1"), (["--obliquity", "200"], "obliquity=200")):
        res = CliRunner().invoke(
            cli, ["trace", "--model", "3d", *extra, "--orbits", "1", "-o", str(bad)]
        )
        assert res.exit_code == 2, res.output
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and text in lines[0], res.output
        assert not bad.exists()
    res = CliRunner().invoke(cli, ["trace", "--obliquity", "10", "--orbits", "1", "-o", str(bad)])
    assert res.exit_code == 2 and "--model 3d" in res.output, res.output

"""Resonances of the exact map: the finder on a map with known answers, then the paper's case."""

import math

import casadi as ca
import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.resonance_cmd import resonance_cmd

from spinmodel import resonance as res
from spinmodel.errors import ParameterError, SpinModelError

PAPER = (res.PAPER_THETA0, res.PAPER_OMEGA0)


# ---------------------------------------------------------------- Chirikov standard map
def standard_map() -> ca.Function:
    """p' = p + K sin x, x' = x + p' as a CasADi Function step(x, K) (Chirikov 1979)."""
    z = ca.SX.sym("z", 2)
    K = ca.SX.sym("K")
    p1 = z[1] + K * ca.sin(z[0])
    return ca.Function("standard_map", [z, K], [ca.vertcat(z[0] + p1, p1)], ["x", "K"], ["y"])


STD = standard_map()


@pytest.mark.parametrize("K", [0.5, 1.2, 3.5])
def test_standard_map_fixed_points_and_traces(K):
    """(0, 0) is hyperbolic with trace 2 + K, (pi, 0) elliptic with trace 2 - K for 0 < K < 4."""
    hyp = res.solve_periodic_point(STD, (0.2, 0.1), params=(K,), abstol=1e-12)
    ell = res.solve_periodic_point(STD, (2.9, -0.1), params=(K,), abstol=1e-12)
    np.testing.assert_allclose(hyp.x, (0.0, 0.0), atol=1e-10)
    np.testing.assert_allclose(ell.x, (math.pi, 0.0), atol=1e-10)
    assert hyp.stability.kind == "hyperbolic" and ell.stability.kind == "elliptic"
    assert hyp.stability.trace == pytest.approx(2 + K, abs=1e-10)
    assert ell.stability.trace == pytest.approx(2 - K, abs=1e-10)
    assert ell.stability.residue == pytest.approx(K / 4, abs=1e-10)
    assert ell.stability.rotation_number == pytest.approx(
        math.acos(1 - K / 2) / (2 * math.pi), abs=1e-10
    )
    assert abs(ell.stability.eigenvalues[0]) == pytest.approx(1.0, abs=1e-10)
    lam = (2 + K + math.sqrt((2 + K) ** 2 - 4)) / 2
    assert hyp.stability.eigenvalues[0].real == pytest.approx(lam, rel=1e-10)
    for pp in (hyp, ell):
        assert pp.stability.determinant == pytest.approx(1.0, abs=1e-12)
        assert pp.residual < 1e-12 and pp.iterations <= 8


@pytest.mark.parametrize(("K", "kind"), [(1.5, "elliptic"), (2.5, "hyperbolic")])
def test_standard_map_period_two_orbit(K, kind):
    """The orbit (0, pi) -> (pi, pi) -> (2 pi, pi) has trace 2 - K^2 over its two steps."""
    pp = res.solve_periodic_point(
        STD, (0.1, 3.0), period=2, shift=(2 * math.pi, 0.0), params=(K,), abstol=1e-12
    )
    np.testing.assert_allclose(pp.x, (0.0, math.pi), atol=1e-10)
    assert pp.stability.trace == pytest.approx(2 - K * K, abs=1e-10)
    assert pp.stability.kind == kind


def test_standard_map_hyperbolic_escape_rate():
    """Nearby starts leave a hyperbolic point at the rate of its unstable eigenvalue."""
    K = 1.2
    pp = res.solve_periodic_point(STD, (0.1, 0.1), params=(K,), abstol=1e-13)
    lam = pp.stability.multiplier
    a = np.array(pp.x)
    b = a + np.array([1e-11, -3e-11])
    sep = []
    for _ in range(8):
        a = np.asarray(STD(a, K)).ravel()
        b = np.asarray(STD(b, K)).ravel()
        sep.append(np.linalg.norm(b - a))
    rate = (sep[-1] / sep[3]) ** (1 / 4)
    assert rate == pytest.approx(lam, rel=1e-3)


def test_classify_parabolic_and_hyperbolic_reflection():
    assert res.classify([[1.0, 1.0], [0.0, 1.0]]).kind == "parabolic"
    st = res.classify([[-3.0, 1.0], [-1.0, 0.0]])  # trace -3, det 1
    assert st.kind == "hyperbolic" and st.residue == pytest.approx(1.25)
    assert math.isnan(st.rotation_number)
    with pytest.raises(ParameterError, match="2x2"):
        res.classify([[1.0, np.nan], [0.0, 1.0]])


def test_no_convergence_reports_last_residual():
    z = ca.SX.sym("z", 2)
    # G = (x^2 + 1, y) has no real root: Newton wanders (x -> (x - 1/x)/2) for ever.
    drift = ca.Function("drift", [z], [z + ca.vertcat(z[0] ** 2 + 1.0, z[1])])
    with pytest.raises(res.FixedPointError, match="last residual") as info:
        res.solve_periodic_point(drift, (0.5, 0.2), max_iter=5)
    assert info.value.residual >= 1.0
    assert isinstance(info.value, SpinModelError)


# ---------------------------------------------------------------- the paper's resonance
@pytest.fixture(scope="module")
def paper_point(hy51):
    return res.find_fixed_point(hy51, *PAPER)


@pytest.mark.slow
def test_paper_endpoint_converges_to_elliptic_fixed_point(paper_point):
    """Sec. "Spin-orbit resonances": the Fig. 6 start sits near a stable resonance at ~966.5 n,
    aphelion angle a multiple of pi/2."""
    fp = paper_point
    assert fp.residual < res.DEFAULT_ABSTOL  # above the ~1e-9 integration noise floor
    assert fp.iterations <= 6
    assert fp.period == 1 and fp.half_turns == 1933
    assert fp.theta == pytest.approx(1.5 * math.pi, abs=1e-6)
    assert fp.omega == pytest.approx(966.49979, abs=1e-4)
    assert fp.kind == "elliptic"
    assert fp.stability.determinant == pytest.approx(1.0, abs=1e-8)
    ev = fp.stability.eigenvalues
    assert ev[0] == pytest.approx(ev[1].conjugate()) and abs(ev[0]) == pytest.approx(1, abs=1e-8)
    assert 0 < fp.stability.residue < 1
    assert fp.Omega < 1 / math.pi and fp.paper_criterion
    assert 0.05 < fp.island < res.ISLAND_BAND


def test_paper_monodromy_matches_fast_variational_equations(hy51, paper_point):
    """CasADi/CVODES sensitivities against the compiled engine's variational equations."""
    fast = pytest.importorskip("spinmodel.fast")
    jac = fast.map_nodes_jacobian(
        [paper_point.theta], [paper_point.omega], hy51.e, hy51.sigma, tol=1e-12
    )[2][0]
    np.testing.assert_allclose(paper_point.monodromy, jac, atol=2e-5)


def test_paper_orbit_circulates_inside_island_fast(hy51, paper_point):
    ds = res.verify_orbit(hy51, *PAPER, 400, fixed_point=paper_point, backend="fast")
    a = ds.attrs
    assert a["inside_island"] == 1
    assert a["omega_max"] - a["omega_min"] < 2 * paper_point.island
    assert a["mean_rotation"] == pytest.approx(paper_point.stability.rotation_number, abs=0.01)
    assert ds.d_omega.attrs["spinmodel_units"] == "n" and ds.sizes["orbit"] == 401


@pytest.mark.slow
def test_paper_fig6_400_exact_orbits_stay_in_island(hy51, paper_point):
    """Fig. 6: 400 exact orbits from the endpoint stay in a narrow band.

    The 400 orbits run on the compiled engine (2.6 s; on CVODES they took 180 s of the CI
    budget); CVODES itself follows the same orbit for its first 20 orbits to 1e-6 n (the
    two integrators' tolerances), so the verdict does not rest on one integrator."""
    ds = res.verify_orbit(hy51, *PAPER, 400, fixed_point=paper_point, backend="fast")
    assert ds.attrs["inside_island"] == 1
    assert np.abs(ds.d_omega).max() < paper_point.island
    assert ds.attrs["circulations"] > 100
    cv = res.verify_orbit(hy51, *PAPER, 20, fixed_point=paper_point, backend="cvodes")
    np.testing.assert_allclose(cv.omega.values, ds.omega.values[:21], rtol=0, atol=1e-6)


def test_hyperbolic_partner_escape_rate(hy51):
    """The theta = 0 point of the same m is hyperbolic; offsets grow like its eigenvalue."""
    fp = res.find_fixed_point(hy51, 0.0, 966.5003, island=False)
    assert fp.kind == "hyperbolic" and fp.half_turns == 1933
    lam = fp.stability.multiplier
    assert lam > 4
    fast = pytest.importorskip("spinmodel.fast")
    th = np.array([fp.theta, fp.theta])
    w = np.array([fp.omega, fp.omega + 1e-8])
    sep = []
    for _ in range(5):
        th, w, _ = fast.map_nodes(th, w, hy51.e, hy51.sigma, tol=1e-12)
        sep.append(math.hypot(th[1] - th[0], w[1] - w[0]))
    assert (sep[4] / sep[1]) ** (1 / 3) == pytest.approx(lam, rel=0.03)


def test_scan_small_band_finds_both_partners(hy51, tmp_path):
    pts = res.scan_fixed_points(hy51, 966.3, 966.7, refine="casadi", island=False)
    assert [p.kind for p in pts] == ["elliptic", "hyperbolic"]
    assert all(p.method == "casadi" and p.residual < res.DEFAULT_ABSTOL for p in pts)
    assert pts[0].theta == pytest.approx(math.pi / 2) and pts[1].theta == 0.0
    assert pts[0].restoring and not pts[1].restoring
    assert res.criterion_agreement(pts) == (1, 1)
    ds = res.fixed_points_dataset(pts, hy51, body="2006 HY51")
    from spinmodel.io import write_netcdf_atomic

    write_netcdf_atomic(ds, tmp_path / "s.nc")
    with xr.open_dataset(tmp_path / "s.nc") as back:
        assert list(back.stability.values) == ["elliptic", "hyperbolic"]
        assert back.eigenvalue_imag.dims == ("point", "eig")
        assert bool(back.paper_criterion[0]) and back.omega.attrs["spinmodel_units"] == "n"
        # the paper's Omega, renamed: no two names may differ only in case (CF 2.3)
        assert "update_amplitude" in back and "Omega" not in back
        assert back.attrs["sigma"] == 0.2 and back.attrs["body"] == "2006 HY51"


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    ("kwargs", "text"),
    [
        ({"period": 0}, "period=0"),
        ({"period": 13}, "period=13"),
        ({"omega0": math.nan}, "omega0=nan"),
        ({"omega0": 1e6}, "omega0=1000000.0"),
        ({"half_turns": 100}, "half_turns=100"),
    ],
)
def test_bad_guesses_raise_parameter_error(hy51, kwargs, text):
    args = {"theta0": PAPER[0], "omega0": PAPER[1], **kwargs}
    with pytest.raises(ParameterError, match=text):
        res.find_fixed_point(hy51, **args)


def test_scan_bad_band(hy51):
    with pytest.raises(ParameterError, match="omega_max"):
        res.scan_fixed_points(hy51, 970.0, 960.0)
    with pytest.raises(ParameterError, match="refine"):
        res.scan_fixed_points(hy51, 960.0, 961.0, refine="rk4")


# ---------------------------------------------------------------- CLI
def run(*args):
    return CliRunner().invoke(resonance_cmd, list(args))


def _one_line_error(result, text):
    assert result.exit_code == 2, result.output
    lines = [ln for ln in result.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and text in lines[0], result.output
    assert "Traceback" not in result.output


def test_cli_bad_input_one_line(tmp_path):
    out = tmp_path / "f.nc"
    _one_line_error(run("find", "--period", "0", "-o", str(out)), "period=0")
    _one_line_error(run("find", "--omega0", "1e6", "-o", str(out)), "omega0")
    _one_line_error(
        run("scan", "--omega-min", "970", "--omega-max", "960", "-o", str(out)), "omega_max"
    )
    _one_line_error(
        run("find", "--abstol", "1e-16", "--max-iter", "2", "-o", str(out)), "last residual"
    )
    assert not out.exists()


@pytest.mark.slow
def test_cli_find_from_walk(tmp_path):
    walk = xr.Dataset(
        {
            "theta_final": ("chain", [PAPER[0], 1.0, 0.3]),
            "omega_final": ("chain", [PAPER[1], 400.0, 12.0]),
            "captured": ("chain", [True, False, False]),
        },
        attrs={"kind": "walk", "e": 0.9684, "sigma": 0.2},
    )
    walk.to_netcdf(tmp_path / "walk.nc")
    out = tmp_path / "f.nc"
    result = run(
        "find", "--from-walk", str(tmp_path / "walk.nc"), "--island-orbits", "20", "-o", str(out)
    )
    assert result.exit_code == 0, result.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["point"] == 1 and int(ds.chain[0]) == 0
        assert ds.stability.values[0] == "elliptic"
    walk["captured"][:] = False
    walk.to_netcdf(tmp_path / "none.nc")
    _one_line_error(
        run("find", "--from-walk", str(tmp_path / "none.nc"), "-o", str(tmp_path / "f2.nc")),
        "no captured",
    )


@pytest.mark.slow
def test_cli_verify_default_is_paper_fig6(tmp_path):
    out = tmp_path / "v.nc"
    result = run("verify", "--integrator", "fast", "-o", str(out))
    assert result.exit_code == 0, result.output
    assert "inside the island" in result.output
    with xr.open_dataset(out) as ds:
        assert ds.sizes["orbit"] == 401 and ds.attrs["theta0"] == PAPER[0]


def test_model_is_spinmodel():
    with pytest.raises(ParameterError, match="SpinModel"):
        res.find_fixed_point("HY51")


def test_find_on_idas_matches_cvodes_and_fast_at_the_12_9n_island(hy51):
    # The low-spin island of the theta-star captures: the same elliptic point from the
    # CVODES and the IDAS sensitivities (Newton + monodromy) and from the fast engine scan.
    from spinmodel.portrait.islands import symmetric_orbits
    from spinmodel.settings import default_settings

    pts = {
        m: res.find_fixed_point(
            hy51, 1.5708, 12.92, settings=default_settings(m), amplitude=False, island=False
        )
        for m in ("cvodes", "idas")
    }
    (fast,) = [
        o
        for o in symmetric_orbits(hy51, 12.8, 13.0, 1, lines=(math.pi / 2,), jacobian="variational")
        if o.stability.kind == "elliptic"
    ]
    for fp in pts.values():
        assert fp.kind == "elliptic"
        assert fp.theta == pytest.approx(math.pi / 2, abs=1e-7)
        assert fp.omega == pytest.approx(fast.x[1], abs=1e-7)
        assert fp.stability.trace == pytest.approx(fast.stability.trace, abs=1e-5)
    assert pts["idas"].omega == pytest.approx(pts["cvodes"].omega, abs=1e-9)
    # The paper's criterion says unstable here: Omega is far above n/pi (low-spin failure
    # of the standard-map reduction; docs/resonance.md).
    assert res.update_amplitude(hy51, math.pi / 2, fast.x[1]) > 1.0

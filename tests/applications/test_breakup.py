"""Break-up boundary and time to fission (issue 14): kicks, barrier, q_max, diffusion, engine."""

import math

import numpy as np
import pytest
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import bodies, breakup, fast
from spinmodel.breakup.atlas import build_atlas
from spinmodel.breakup.fission import diffusion_survival, diffusion_time_from_stats
from spinmodel.breakup.kick import parabolic_amplitude_asymptotic, parabolic_integral
from spinmodel.errors import ParameterError

HY51_RATE = math.sqrt(1.9684 / 0.0316**3)


# ---------------------------------------------------------------- kicks
@pytest.mark.parametrize("x", [0.7, 1.5, 2.5])
def test_parabolic_integral_on_the_real_line_equals_the_shifted_contour(x):
    # independent quadrature on Im D = 0 (slowly decaying, 1/D^4) against the shifted path
    u = np.linspace(-400, 400, 2_000_001)
    f = np.exp(4j * x * (u + u**3 / 3)) / (1 + 1j * u) ** 4
    direct = np.trapezoid(f, u)
    assert abs(parabolic_integral(x) - direct) < 1e-6 * max(1.0, abs(direct)) + 1e-7


def test_parabolic_amplitude_tends_to_its_saddle_point_asymptote():
    r8 = breakup.parabolic_amplitude(8.0)[0] / parabolic_amplitude_asymptotic(8.0)
    r32 = breakup.parabolic_amplitude(32.0)[0] / parabolic_amplitude_asymptotic(32.0)
    assert abs(1 - r32) < abs(1 - r8) < 0.12
    assert abs(1 - r32) < 0.05


def test_exact_kick_amplitude_follows_the_parabolic_limit_and_is_linear_in_sigma():
    w = np.array([800.0, 1000.0, 1200.0])
    k2 = breakup.kick_statistics(0.9684, 0.2, w, n_theta=16)
    k4 = breakup.kick_statistics(0.9684, 0.4, w, n_theta=16)
    pred = 0.2 * HY51_RATE * breakup.parabolic_amplitude(w / HY51_RATE)
    np.testing.assert_allclose(k2.amplitude, pred, rtol=0.06)
    np.testing.assert_allclose(k4.amplitude / k2.amplitude, 2.0, rtol=0.01)
    # higher harmonics and drift are small against the first harmonic near the barrier
    assert np.all(k2.harmonics[:, 1] < 1e-3 * k2.amplitude)
    assert np.all(np.abs(k2.mean) < 0.01 * k2.amplitude)


# ---------------------------------------------------------------- barrier, q_max
@pytest.fixture(scope="module")
def hy51_barrier():
    return breakup.barrier(0.9684, 0.2, n_scan=16, n_retro=6, n_theta=16)


def test_hy51_barrier_lies_above_the_papers_highest_spins(hy51_barrier):
    # MGV20: highest spin in 5e8 orbits 994 n; resonances (stable where the kick amplitude
    # is below n / pi, i.e. K_eff < 4) from ~960 n. The barrier (K_eff = 0.97) is above both.
    b = hy51_barrier
    assert 994.0 < b.omega_upper < 1300.0
    p = b.profile
    sel = p.omega > 500
    w4 = np.interp(-math.log(4.0), -np.log(p.k_eff[sel]), p.omega[sel])
    assert w4 == pytest.approx(960.0, rel=0.05)
    xp = breakup.barrier_parabolic(0.2, b.rate)
    assert b.x_upper == pytest.approx(xp, rel=0.02)
    assert -500 < b.omega_lower < -100


def test_q_max_is_where_the_fission_spin_meets_the_barrier():
    e, wb = 0.99, 3000.0
    for host in (1.0, 0.6):
        q = breakup.q_max(e, wb, host, 3.0)
        body = bodies.from_orbit(q_au=q, e=e, host_mass_msun=host)  # Kepler via the period
        assert body.fission_omega == pytest.approx(wb, rel=1e-6)
    # scaling: M^(1/3), P_fission^(2/3)
    assert breakup.q_max(e, wb, 0.6) / breakup.q_max(e, wb, 1.0) == pytest.approx(0.6 ** (1 / 3))
    assert breakup.q_max(e, wb, 1.0, 6.0) / breakup.q_max(e, wb, 1.0, 3.0) == pytest.approx(
        2 ** (2 / 3)
    )


def test_hy51_verdict_no_breakup():
    v = breakup.verdict(bodies.get("2006 HY51"), n_scan=12, n_retro=6, n_theta=16)
    assert not v.possible and v.margin > 5
    assert "no break-up" in v.summary()


# ---------------------------------------------------------------- diffusion
def test_diffusion_first_passage_closed_form_and_eigenmodes():
    w = np.linspace(-10, 50, 61)
    d = np.full(w.size, 4.0)
    t = diffusion_time_from_stats(w, d, np.zeros(w.size), 0.0, 40.0, -10.0)
    assert t.mean == pytest.approx((50**2 - 10**2) / 4.0, rel=1e-6)
    assert t.mean_drift == pytest.approx(t.mean, rel=1e-6)
    d2 = 4.0 * np.exp(-w / 15)
    t2 = diffusion_time_from_stats(w, d2, np.gradient(d2, w) / 2, 0.0, 40.0, -10.0)
    s2 = diffusion_survival(w, d2, 0.0, 40.0, -10.0)
    assert s2.mean == pytest.approx(t2.mean, rel=2e-3)
    second = float(np.sum(2 * s2.weights / s2.rates**2))
    assert math.sqrt(second - s2.mean**2) == pytest.approx(t2.std, rel=5e-3)
    assert s2.survival(0.0)[0] == pytest.approx(1.0, abs=1e-6)
    assert 0 < s2.quantile(0.5) < s2.mean
    # fission counts |omega|: both ends absorbing, Brownian motion from the centre of (-L, L)
    wb = np.linspace(-40, 40, 81)
    tb = diffusion_time_from_stats(
        wb, np.full(81, 4.0), 0 * wb, 0.0, 40.0, -40.0, lower_absorbing=True
    )
    assert tb.mean == pytest.approx(40**2 / 4.0, rel=1e-6)
    assert tb.std == pytest.approx(math.sqrt(2 / 3) * 40**2 / 4.0, rel=1e-4)


def test_walk_times_count_retrograde_fission():
    # a chain started retrograde beyond the fission spin stops at once: |omega| counts
    wt = breakup.walk_times(0.9, 0.4, 5.0, omega0=-30.0, n_chains=2, n_max=5)
    assert np.all(wt.times == 1)


# ---------------------------------------------------------------- engine at e -> 1
def _heyoka_map(e, sigma, theta, omega):
    import heyoka as hy  # in the test extra: a missing heyoka is a failure, not a skip

    u, v = hy.make_vars("u", "v")
    ecc = hy.time
    s2 = hy.sin(ecc / 2.0) ** 2  # q and cos E - e without cancellation near pericentre
    q = (1.0 - e) + 2.0 * e * s2
    cf = ((1.0 - e) - 2.0 * s2) / q
    sf = math.sqrt((1.0 - e) * (1.0 + e)) * hy.sin(ecc) / q
    ph = 2.0 * (theta + omega * (ecc - e * hy.sin(ecc) + math.pi) + u)
    torque = hy.sin(ph) * (cf * cf - sf * sf) - hy.cos(ph) * (2.0 * sf * cf)
    ta = hy.taylor_adaptive(
        [(u, v * q), (v, -1.5 * sigma * torque / (q * q))],
        [0.0, 0.0],
        time=-math.pi,
        tol=1e-15,
        compact_mode=True,
    )
    ta.propagate_until(math.pi)
    return theta + 2 * math.pi * omega + ta.state[0], omega + ta.state[1]


@pytest.mark.parametrize(
    ("e", "omega", "theta"),
    [
        (0.999, 1000.0, 0.3),
        (0.999, 10000.0, 1.9),
        (0.9999, 1000.0, 0.3),
        (0.9999, 10000.0, 0.3),
        pytest.param(
            0.9999,
            300.0,
            0.3,
            marks=pytest.mark.xfail(
                strict=True,
                reason="engine 9de829e measured 2.1e-9 |omega| and 1.9e-6 rad against this "
                "reference (issue 14 report): above the 1e-9 / 1e-6 requirement at "
                "e = 0.9999, omega = 300 n",
            ),
        ),
    ],
)
def test_engine_meets_requirement_near_parabolic_against_heyoka(e, omega, theta):
    th_ref, w_ref = _heyoka_map(e, 0.2, theta, omega)
    th, w, _ = fast.map_nodes([theta], [omega], e, 0.2)
    assert abs(w[0] - w_ref) <= 1e-9 * omega
    assert abs(th[0] - th_ref) <= 1e-6 * max(1.0, omega / 2000.0)


# ---------------------------------------------------------------- atlas and CLI
def test_tiny_atlas_dataset_describes_itself():
    ds = build_atlas([0.9], [0.4], n_scan=8, n_theta=8, q_values=[0.005, 0.5])
    assert ds.q_max.attrs["units"] == "au" and ds.fission_time.attrs["units"] == "yr"
    hosts = list(ds.host_name.values)
    assert set(hosts) == {"sun", "white-dwarf"}
    sun, wd = hosts.index("sun"), hosts.index("white-dwarf")
    assert float(ds.q_max.isel(host=wd).item() / ds.q_max.isel(host=sun).item()) == (
        pytest.approx(0.6 ** (1 / 3))
    )
    ft = ds.fission_time.isel(host=sun).values.ravel()
    assert np.isnan(ft[1]) and (np.isnan(ft[0]) or ft[0] > 0)
    for v in ds.data_vars.values():
        assert "units" in v.attrs and "long_name" in v.attrs
    assert ds.attrs["kind"] == "breakup-atlas"
    from spinmodel.breakup.figure import plot_atlas

    fig = plot_atlas(ds, sigma=0.4)
    assert len(fig.axes) == 4  # three panels and the colour bar
    with pytest.raises(ParameterError, match="host='moon' is not in the atlas"):
        plot_atlas(ds, host="moon")
    with pytest.raises(ParameterError, match="lacks q_max"):
        plot_atlas(ds.drop_vars("q_max"))


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--a", "1", "--q", "2"], "q=2.0 au is not below a=1.0 au"),
        (["--a", "1", "--e", "1.2"], "e=1.2 is out of range"),
        (["--a", "1", "--e", "0.9", "--host-mass", "-2"], "host_mass_msun=-2.0 is out of range"),
        (["--a", "1", "--e", "0.9", "--q", "0.5"], "contradicts"),
        (["--body", "2006 HY51", "--a", "2"], "not both"),
        (["--a", "1", "--e", "0.9", "--fission-hours", "3", "--density", "2000"], "one"),
        ([], "needs --output"),
    ],
)
def test_cli_bad_body_descriptions_are_one_line_errors(args, fragment):
    res = CliRunner().invoke(cli, ["breakup", *args])
    assert res.exit_code == 2, res.output
    assert fragment in res.output and res.output.count("\n") == 1


def test_cli_refuses_existing_output(tmp_path):
    out = tmp_path / "atlas.nc"
    out.write_text("keep")
    res = CliRunner().invoke(cli, ["breakup", "--sigma", "0.2", "-o", str(out)])
    assert res.exit_code == 2 and "exists" in res.output
    assert out.read_text() == "keep"


def test_body_options_reject_bad_orbit_in_library_too():
    with pytest.raises(ParameterError, match="under-determined"):
        bodies.body_from(None, a_au=1.0)


# ---------------------------------------------------------------- two methods for fission times
@pytest.mark.slow
def test_fission_time_theta_star_walks_agree_with_exact_walks_and_the_test_has_power(tmp_path):
    # e = 0.9, sigma = 0.4, started at 20 n above the slow layer, fission at 69.52 n (0.4 x
    # the barrier 173.8 n; docs/breakup.md section 4). Method 1: exact walks (fast.iterate).
    # Method 2: walks on a theta-star store built here from the exact map at nodes only
    # (0.25 n x 33 angles; a 0.5 n x 17 store is ~15 % slow in the tail, pooled KS p = 0.015:
    # docs/studies/breakup_store_resolution.py), which keep the phase correlations. Their first-
    # passage distributions must agree: two-sample KS, and at each quartile of the pooled
    # sample a two-sample (Fisher) test of the fractions below it, Bonferroni over the three.
    # Both samples are random, so both enter the quartile test (150 exact chains and the
    # surrogate quartile taken as exact, as before, flipped the median check when the store
    # moved at rounding level: the surrogate walks are chaotic). Power: the same KS test
    # rejects the Fokker-Planck distribution (reflecting at 0, D from the store's exact
    # nodes), which section 4 finds ~35 % too fast.
    from scipy.stats import fisher_exact, ks_2samp, kstest

    from spinmodel.executor import SerialExecutor
    from spinmodel.grid import GridBuild, GridSpec
    from spinmodel.surrogate import Surrogate
    from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble

    e, sigma, w0, wf, cap = 0.9, 0.4, 20.0, 69.52, 2000
    spec = GridSpec(
        kind="theta-star",
        e=e,
        sigma=sigma,
        omega_min=-45.0,
        omega_max=72.0,
        omega_step=0.25,
        theta_points=33,
    )
    store = GridBuild(spec, tmp_path / "ts.nc", block_rows=64).run(SerialExecutor())
    walk = WalkSpec(
        method="theta-star",
        e=e,
        sigma=sigma,
        chains=1000,
        orbits=cap,
        seed=3,
        record_every=cap,
        omega0_min=w0,
        omega0_max=w0,
        threshold=1e9,
        fission_omega=wf,
        detector=CaptureDetector(n_stuck=cap + 1),
    )
    fo = run_ensemble(walk, Surrogate(store)).fission_orbit.values.astype(float)
    ts = np.where(fo >= 0, fo, np.inf)
    ex = breakup.walk_times(e, sigma, wf, omega0=w0, n_chains=1000, n_max=cap, seed=5).times
    assert np.mean(np.isfinite(ts)) > 0.99 and np.mean(np.isfinite(ex)) > 0.98
    assert ks_2samp(ts, ex).pvalue > 0.01
    pooled = np.concatenate([ts, ex])
    for q in (0.25, 0.5, 0.75):
        m = np.quantile(pooled[np.isfinite(pooled)], q)
        a, b = int(np.sum(ts <= m)), int(np.sum(ex <= m))
        table = [[a, ts.size - a], [b, ex.size - b]]
        assert fisher_exact(table).pvalue > 0.01 / 3, (q, m, table)
    # power: the diffusion from the same exact kicks is rejected by the same data
    w = store.omega.values
    msq = np.mean(store.d_omega.values[:, :-1] ** 2, axis=1)
    fp = diffusion_survival(w, msq, w0, wf, 0.0)
    assert kstest(ex, lambda t: 1.0 - fp.survival(t)).pvalue < 1e-3


def test_a_body_with_no_prograde_sea_has_an_infinite_margin_not_a_zero_division():
    """Nereid (e = 0.75, sigma 0.05): the sea has no prograde reach (omega_b+ = 0), so the
    fission spin is infinitely far beyond it; `margin` divided by zero before."""
    from spinmodel.breakup.boundary import verdict

    bd = verdict(bodies.get("Nereid"), sigma=0.05)
    assert bd.barrier.omega_upper <= 0 and not bd.possible
    assert bd.margin == math.inf
    assert "no break-up" in bd.summary()

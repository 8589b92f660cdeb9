"""The surrogate walks with the YORP torque (issue 30): the per-orbit increment
(`spinmodel.walks.torque`) inside the kinds' kernels. Zero torque is today's kernel bit
for bit; at sigma ~ 0 the walks drift at the closed-form rate v = 2 pi Y / sqrt(1 - e^2)
per orbit (and the theta-star angle advances by the closed form's pi v beyond the free
rotation), both signs; marked slow, surrogate + increment walks against exact walks with
the torque in the exaggerated case of docs/yorp.md."""

import math

import numpy as np
import pytest

from spinmodel import yorp
from spinmodel.executor import SerialExecutor
from spinmodel.grid import GridBuild, GridSpec
from spinmodel.surrogates import kind_class, load
from spinmodel.walk import CaptureDetector, WalkSpec, run_ensemble
from spinmodel.walks import torque
from spinmodel.walks.chains import walk_chunk

E = 0.9


def _store(tmp_path_factory, kind, sigma, lo, hi, step, points):
    path = tmp_path_factory.mktemp("stores") / f"{kind}_{sigma:g}.nc"
    spec = GridSpec(kind=kind, e=E, sigma=sigma, omega_min=lo, omega_max=hi,
                    omega_step=step, theta_points=points)  # fmt: skip
    GridBuild(spec, path, block_rows=64).run(SerialExecutor())
    return load(path)


@pytest.fixture(scope="module")
def free_stores(tmp_path_factory):
    """Stores of both grid kinds at sigma 1e-9 (gravity off to 1e-9) over 250-450 n."""
    return {
        k: _store(tmp_path_factory, k, 1e-9, 250.0, 450.0, 1.0, 9)
        for k in ("theta-star", "random-theta")
    }


def _spec(kind, sigma, y, **kw):
    base = dict(method=kind, e=E, sigma=sigma, chains=4, orbits=50, record_every=1,
                omega0_min=300.0, omega0_max=400.0, seed=5, capture="off")  # fmt: skip
    return WalkSpec(**(base | kw), yorp=y)


@pytest.mark.parametrize("kind", ["theta-star", "random-theta"])
def test_zero_increment_torque_kernel_is_the_walk_kernel_bit_for_bit(kind, tmp_path_factory):
    """The torque kernel with four zero increments (another compiled function, the torque
    branch not taken) gives the walk kernel's chains bit for bit, at sigma 0.2 in the sea
    where any difference would grow by orders of magnitude within a few orbits."""
    sur = _store(tmp_path_factory, kind, 0.2, -35.0, 205.0, 0.5, 11)
    spec = _spec(kind, 0.2, 0.0, omega0_min=20.0, omega0_max=150.0, orbits=400, chains=6)
    tables = sur.kernel_tables()
    chains = np.arange(spec.chains, dtype=np.int64)
    want = walk_chunk(spec, tables, chains)
    # the same chunk through the torque kernel with zero increments
    cls = kind_class(kind)
    pf, pi_ = spec.params()
    from spinmodel.walkkernel import ChainOutputs

    o = ChainOutputs.allocate(spec.chains, spec.n_records, spec.n_bins)
    kernel = torque.torque_kernel(cls)
    kernel(*tables, 0.0, 0.0, 0.0, 0.0, chains, np.uint64(spec.seed), spec.orbits,
           spec.omega0_min, spec.omega0_max, spec.given_starts(chains), pf, pi_,
           o.f, o.i, o.rec, o.hist)  # fmt: skip
    assert np.array_equal(o.rec, want["rec"], equal_nan=True)
    assert np.array_equal(o.hist, want["hist"])
    assert np.array_equal(o.floats["theta_final"], want["theta_final"])
    # and the walks do move through the sea (the comparison is not of constant chains)
    assert np.nanstd(want["rec"][:, -1]) > 1.0


@pytest.mark.parametrize("kind", ["theta-star", "random-theta"])
@pytest.mark.parametrize("y", [0.01, -0.01])
def test_the_increment_drifts_at_the_closed_form_rate_without_gravity(free_stores, kind, y):
    """sigma 1e-9: omega gains v = 2 pi Y / sqrt(1 - e^2) per orbit (`yorp.drift_per_orbit`,
    from <(a/r)^2> = (1 - e^2)^-1/2, not from the increment's quadrature); on the
    theta-star map the angle gains 2 pi omega + pi v per orbit (`yorp.theta_shift_per_orbit`),
    so after n orbits theta_n = theta_0 + 2 pi (n omega_0 + v n (n - 1) / 2) + n pi v."""
    sur = free_stores[kind]
    n = 50
    ds = run_ensemble(_spec(kind, 1e-9, y, orbits=n), sur)
    v = yorp.drift_per_orbit(y, E)
    w0 = ds.omega_start.values
    assert np.all(ds.orbits_run.values == n)
    np.testing.assert_allclose(ds.omega_final.values - w0, n * v, rtol=1e-6)
    np.testing.assert_allclose(np.diff(ds.omega.values, axis=1), v, rtol=1e-5)
    assert math.copysign(1.0, v) == math.copysign(1.0, y)
    if kind == "theta-star":
        th = ds.theta_start.values + 2 * math.pi * (n * w0 + v * n * (n - 1) / 2)
        th += n * yorp.theta_shift_per_orbit(y, E)
        d = np.angle(np.exp(1j * (ds.theta_final.values - th)))
        assert np.abs(d).max() < 1e-5, d
    assert ds.attrs["yorp_y_n2"] == y
    assert ds.attrs["yorp_increment_pre_omega_n"] == pytest.approx(v / 2, rel=1e-12)
    if kind == "random-theta":  # the redrawn angle takes no angle increment
        assert ds.attrs["yorp_increment_pre_theta_rad"] == 0.0


def test_one_orbit_of_the_increment_sums_to_the_closed_form(free_stores):
    """`torque.one_orbit` on the sigma ~ 0 theta-star store: (theta + 2 pi omega + pi v,
    omega + v)."""
    sur = free_stores["theta-star"]
    th, om = np.array([0.3, 1.7, 2.9]), np.array([301.2, 355.5, 399.9])
    y = 0.02
    t1, w1 = torque.one_orbit(sur, y, th, om)
    v = yorp.drift_per_orbit(y, E)
    np.testing.assert_allclose(w1, om + v, rtol=0, atol=1e-8)
    np.testing.assert_allclose(t1, th + 2 * math.pi * om + math.pi * v, rtol=0, atol=1e-7)


def _median_interval(t):
    from scipy.stats import binom

    ts, n = np.sort(t), t.size
    lo, hi = int(binom.ppf(0.025, n, 0.5)), int(binom.ppf(0.975, n, 0.5))
    return float(np.median(ts)), float(ts[max(lo - 1, 0)]), float(ts[min(hi, n - 1)])


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["theta-star", "random-theta"])
def test_surrogate_walks_with_the_increment_agree_with_exact_walks(kind, tmp_path_factory):
    """The spin-up case of docs/yorp.md (e 0.9, sigma 0.2, Y = +0.069, fission at 200 n,
    starts uniform over the prograde sea): surrogate + increment walks (a 0.25 n store)
    against the exact walks with the torque (`yorp_fission.yorp_walk_times`, the compiled
    engine's yorp=): the medians' 95 % intervals overlap (100 chains each)."""
    from spinmodel.breakup import yorp_fission as yf
    from spinmodel.breakup.start import Start

    br, _ = yf.sea(E, 0.2)
    sur = _store(tmp_path_factory, kind, 0.2, -35.0, 205.0, 0.25, 31)
    n, y = 100, 0.069
    spec = WalkSpec(method=kind, e=E, sigma=0.2, chains=n, orbits=1500, record_every=1500,
                    omega0_min=0.0, omega0_max=float(br.omega_upper), seed=9,
                    fission_omega=200.0, threshold=1e9, capture="off", yorp=y,
                    detector=CaptureDetector(n_stuck=10**6))  # fmt: skip
    ds = run_ensemble(spec, sur)
    t_sur = ds.fission_orbit.values.astype(float)
    assert np.all(t_sur > 0), np.unique(ds.stop_reason.values)
    exact = yf.yorp_walk_times("exact", E, 0.2, y, 200.0, Start("sea", 0.0, br.omega_upper),
                               n_chains=n, n_max=1500, seed=4, engine="fast")  # fmt: skip
    assert np.all(np.isfinite(exact.times))
    m1, lo1, hi1 = _median_interval(t_sur)
    m2, lo2, hi2 = _median_interval(exact.times)
    assert lo1 <= hi2 and lo2 <= hi1, ((m1, lo1, hi1), (m2, lo2, hi2))

"""`spinmodel walk` with the YORP torque (issue 30 item 1): the exact method on the compiled
engine's torque, zero torque bit for bit, the closed-form drift at (nearly) sigma = 0, the
torque's parameters in the dataset, and the refusals (one line, exit code 2, nothing
written)."""

import math

import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from spinmodel.cli.main import cli

from spinmodel import fast, yorp
from spinmodel.errors import ParameterError
from spinmodel.walk import WalkSpec, run_ensemble
from spinmodel.walks.dataset import spec_from_walk

HY51 = ("--body", "2006 HY51")


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def _equal_datasets(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name


@pytest.mark.parametrize(
    "method",
    [
        ("--method", "exact", "--orbits", "60"),
        ("--orbits", "2000"),
        ("--method", "theta-star", "--orbits", "2000"),
        ("--method", "symplectic", "--orbits", "2000"),
    ],
)
def test_zero_torque_walk_is_todays_bit_for_bit(tmp_path, method):
    """--yorp 0 (exact method, the default random-theta surrogate, theta-star, symplectic)
    against no option: every variable identical."""
    common = ("walk", *HY51, *method, "--chains", "3", "--workers", "1", "--seed", "4")
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    ra = run(*common, "-o", a)
    assert ra.exit_code == 0, ra.output
    rb = run(*common, "--yorp", "0", "-o", b)
    assert rb.exit_code == 0, rb.output
    with xr.open_dataset(a) as x, xr.open_dataset(b) as y:
        _equal_datasets(x, y)
        assert "yorp_y_n2" not in x.attrs and y.attrs["yorp_coefficient"] == 0.0


def test_exact_walk_with_the_torque_follows_the_engine_and_records_it(tmp_path):
    """`walk --method exact --yorp C`: each chain is the scalar engine's `fast.iterate`
    with the same torque (another driver of the same map), over 2 orbits before the sea's
    chaos (x300 an orbit here) grows their roundoff difference, as tests/walks/test_walk.py
    compares them without a torque; the spins differ from the zero-torque map's; the
    dataset carries the torque (Radiation.attrs) and reproduces its spec."""
    out = tmp_path / "w.nc"
    args = ("walk", *HY51, "--method", "exact", "--chains", "2", "--orbits", "40",
            "--record-every", "1", "--workers", "1", "--yorp", "0.5")  # fmt: skip
    res = run(*args, "-o", out)
    assert res.exit_code == 0, res.output
    with xr.open_dataset(out) as ds:
        ds.load()
    y = ds.attrs["yorp_y_n2"]
    assert ds.attrs["yorp_coefficient"] == 0.5 and ds.attrs["yorp_given"] == "coefficient"
    assert "yorp_averaging" in ds.attrs and "yorp_normalisation" in ds.attrs
    spec = spec_from_walk(ds)
    assert spec.yorp == y
    e, sigma = float(ds.attrs["e"]), float(ds.attrs["sigma"])
    for c in range(2):
        th0, w0 = float(ds.theta_start[c]), float(ds.omega_start[c])
        _, om, status, _ = fast.iterate(th0, w0, e, sigma, 2, yorp=y, yorp_check=False,
                                        full_output=True)  # fmt: skip
        assert status == fast.STATUS_OK
        assert np.abs(ds.omega.values[c, :3] - om).max() < 1e-6
        free = fast.iterate(th0, w0, e, sigma, 2)[1]
        assert np.abs(ds.omega.values[c, :3] - free).max() > 1e-2  # the torque acts
    # rerunning the recorded spec gives the same chains
    again = run_ensemble(spec, None)
    assert np.array_equal(again.omega.values, ds.omega.values)


@pytest.mark.parametrize("method", ["random-theta", "theta-star", "symplectic"])
def test_surrogate_walk_with_the_torque_runs_and_records_it(tmp_path, method):
    """`walk --method KIND --yorp C` on the bundled store: the dataset records the torque and
    the increment (its spin parts sum to the drift per orbit the dataset states), the spec
    read back from the file reproduces the chains, and the torque moves the spin (the
    chains differ from the zero-torque walk's)."""
    out, free = tmp_path / "w.nc", tmp_path / "f.nc"
    args = ("walk", *HY51, "--method", method, "--chains", "2", "--orbits", "300",
            "--record-every", "1", "--workers", "1", "--seed", "2")  # fmt: skip
    res = run(*args, "--yorp", "0.5", "-o", out)
    assert res.exit_code == 0, res.output
    assert "with the YORP torque" in res.output
    assert run(*args, "-o", free).exit_code == 0
    with xr.open_dataset(out) as ds, xr.open_dataset(free) as f0:
        ds.load()
        f0.load()
    a = ds.attrs
    assert a["yorp_coefficient"] == 0.5 and "surrogate's" in a["yorp_averaging"]
    v = a["yorp_drift_n_per_orbit"]
    assert a["yorp_increment_pre_omega_n"] + a["yorp_increment_post_omega_n"] == pytest.approx(
        v, rel=1e-12
    )
    if method == "random-theta":
        assert a["yorp_increment_pre_theta_rad"] == 0.0
    spec = spec_from_walk(ds)
    assert spec.yorp == a["yorp_y_n2"] and spec.method == method
    from spinmodel.surrogates import load

    again = run_ensemble(spec, load(a["surrogate"]))
    assert np.array_equal(again.omega.values, ds.omega.values, equal_nan=True)
    assert not np.array_equal(ds.omega.values, f0.omega.values, equal_nan=True)


def test_exact_walk_drifts_at_the_closed_form_rate_without_gravity():
    """sigma -> 0 (1e-9): the walk's spin change is the orbit-averaged drift
    2 pi Y / sqrt(1 - e^2) per orbit (`yorp.drift_per_orbit`, a closed form), both signs."""
    e, n = 0.9, 50
    for y in (0.01, -0.01):
        ds = run_ensemble(
            WalkSpec(
                method="exact",
                e=e,
                sigma=1e-9,
                chains=2,
                orbits=n,
                record_every=1,
                omega0_min=300.0,
                omega0_max=400.0,
                yorp=y,
            ),  # fmt: skip
            None,
        )
        dw = ds.omega_final.values - ds.omega_start.values
        want = n * yorp.drift_per_orbit(y, e)
        np.testing.assert_allclose(dw, want, rtol=1e-6)
        assert math.copysign(1.0, dw[0]) == math.copysign(1.0, y)


def test_a_kind_without_a_torque_kernel_is_refused_with_a_torque(monkeypatch):
    """The shipped kinds take the torque (tests/walks/test_surrogate_yorp.py); a plug-in kind
    written without ``torque_kernel`` (tests/plugin_kind.py) is refused with one, naming the
    kinds that have it, and accepted without."""
    from spinmodel.registry import SURROGATE_KINDS, register_kind

    for kind in ("random-theta", "theta-star", "symplectic"):
        WalkSpec(method=kind, e=0.9, sigma=0.2, chains=1, orbits=10, yorp=0.1)
    monkeypatch.setitem(SURROGATE_KINDS, "constant-kick", "tests.plugin_kind:ConstantKick")
    register_kind("constant-kick", "tests.plugin_kind:ConstantKick")
    with pytest.raises(ParameterError, match="no walk kernel with the torque") as err:
        WalkSpec(method="constant-kick", e=0.9, sigma=0.2, chains=1, orbits=10, yorp=0.1)
    assert "'theta-star'" in str(err.value) and "'constant-kick'" not in str(err.value)[-80:]
    WalkSpec(method="constant-kick", e=0.9, sigma=0.2, chains=1, orbits=10, yorp=0.0)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ("walk", "--e", "0.9", "--sigma", "0.2", "--method", "exact", "--yorp", "0.1"),
            "need the orbit",
        ),  # fmt: skip
        (("walk", *HY51, "--method", "exact", "--yorp", "nan"), "--yorp=nan is not finite"),
    ],
)
def test_bad_walk_torques_are_refused_in_one_line(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    res = run(*args, "--chains", "2", "--orbits", "10", "-o", "w.nc")
    assert res.exit_code == 2, res.output
    assert message in res.output.strip().splitlines()[-1], res.output
    assert list(tmp_path.iterdir()) == []  # nothing written


def _median_interval(t):
    """The median and its 95 % order-statistic interval (binomial ranks)."""
    from scipy.stats import binom

    ts, n = np.sort(t), t.size
    lo, hi = int(binom.ppf(0.025, n, 0.5)), int(binom.ppf(0.975, n, 0.5))
    return float(np.median(ts)), float(ts[max(lo - 1, 0)]), float(ts[min(hi, n - 1)])


@pytest.mark.slow
@pytest.mark.parametrize("y", [0.069, -0.069])
def test_walk_with_the_torque_agrees_with_the_split_walks(y):
    """The exaggerated case of docs/studies/yorp_methods_check.py (e 0.9, sigma 0.2, fission
    at 200 n, starts uniform over the prograde sea): the time to fission of `walk`'s exact
    chains with the torque (iterate_chains) against the split walks of
    `spinmodel.breakup.yorp_fission` (the zero-torque exact map with the torque's share
    added before and after each orbit, a different map): the medians' 95 % intervals
    overlap (80 chains each; docs/yorp.md's 1000-chain table is the sharp comparison)."""
    from spinmodel.breakup import yorp_fission as yf
    from spinmodel.breakup.start import Start

    br, _ = yf.sea(0.9, 0.2)
    n = 80
    ds = run_ensemble(
        WalkSpec(
            method="exact",
            e=0.9,
            sigma=0.2,
            chains=n,
            orbits=1500,
            record_every=1500,
            omega0_min=0.0,
            omega0_max=float(br.omega_upper),
            seed=7,
            fission_omega=200.0,
            yorp=y,
            capture="off",
        ),  # fmt: skip
        None,
    )
    t_walk = ds.fission_orbit.values.astype(float)
    assert np.all(t_walk > 0)  # every chain reaches the fission spin within 1500 orbits
    split = yf.yorp_walk_times("split", 0.9, 0.2, y, 200.0, Start("sea", 0.0, br.omega_upper),
                               n_chains=n, n_max=1500, seed=3)  # fmt: skip
    assert np.all(np.isfinite(split.times))
    m1, lo1, hi1 = _median_interval(t_walk)
    m2, lo2, hi2 = _median_interval(split.times)
    assert lo1 <= hi2 and lo2 <= hi1, ((m1, lo1, hi1), (m2, lo2, hi2))

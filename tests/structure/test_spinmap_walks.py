"""Break-up's first-passage walks and the walks take a SpinMap (issue 27).

Each form is checked against something it does not run: today's `walk_times(e, sigma)`
(the engine's compiled loop), the engine's scalar near field driven through the map loop,
a direct Python iteration of the standard map, the theta-star store's own walk kernel,
and closed forms (a constant kick).
"""

import math

import numpy as np
import pytest
import xarray as xr

from spinmodel import SpinModel, fast
from spinmodel.breakup import walk_times
from spinmodel.breakup.map_walks import walk_times_of
from spinmodel.bundled import bundled_path
from spinmodel.errors import ParameterError, SpinModelError
from spinmodel.exact import ExactMap
from spinmodel.portrait.orbits import standard_map
from spinmodel.spinmap import UpdateMap
from spinmodel.surrogates import Surrogate
from spinmodel.walkkernel import COMPLETED, FAILED, FISSION, LEFT_ABOVE, LEFT_BELOW
from spinmodel.walks.ensemble import run_ensemble
from spinmodel.walks.mapwalk import advance_chains, map_walk
from spinmodel.walks.spec import CaptureDetector, WalkSpec

from ..walks.test_walk import closed_form_store

E, SIGMA = 0.9684, 0.2
KW = dict(omega0=5.0, n_chains=6, n_max=3000, seed=3, chunk_size=4)


def bits(a, b) -> bool:
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def kick_map(c: float) -> UpdateMap:
    """omega' = omega + c, theta' = theta + omega' (closed-form first passages)."""
    return UpdateMap(lambda t, w: (t + w + c, w + c), angle_period=math.pi, name=f"kick {c:g}")


class ScalarEngine:
    """The engine's map with its scalar near field (`map_nodes(lanes=False)`, the arithmetic
    of `fast.iterate`): not an `EngineBackend`, so an ExactMap on it takes the map loop."""

    tol = 1e-10

    def describe(self):
        return "engine, scalar near field"

    def map(self, model, theta, omega):
        t1, w1, _ = fast.map_nodes(
            theta.ravel(), omega.ravel(), model.e, model.sigma, tol=self.tol, lanes=False
        )
        return t1.reshape(theta.shape), w1.reshape(theta.shape)

    def map_jacobian(self, model, theta, omega):  # pragma: no cover - not used by walks
        raise NotImplementedError


# ---------------------------------------------------------------- break-up: walk_times
def test_an_engine_exact_map_gives_walk_times_bit_for_bit():
    ref = walk_times(E, SIGMA, 40.0, **KW)
    assert np.isfinite(ref.times).sum() >= 3  # chains that pass: the comparison has content
    for got in (
        walk_times(ExactMap(SpinModel(E, SIGMA)), 40.0, **KW),
        walk_times_of(ExactMap(SpinModel(E, SIGMA), "engine"), 40.0, **KW),
        walk_times(m=ExactMap(SpinModel(E, SIGMA)), omega_fission=40.0, **KW),
    ):
        assert bits(got.times, ref.times) and bits(got.starts, ref.starts)
        assert (got.n_max, got.seed, got.omega_fission) == (ref.n_max, ref.seed, 40.0)
    band = dict(KW, omega0_range=(-5.0, 20.0))
    band.pop("omega0")
    ref = walk_times(E, SIGMA, 60.0, **band)
    got = walk_times(ExactMap(SpinModel(E, SIGMA)), 60.0, **band)
    assert bits(got.times, ref.times) and bits(got.starts, ref.starts)
    assert math.isnan(got.omega0)


def test_the_map_loop_on_the_engines_scalar_arithmetic_is_walk_times_bit_for_bit():
    """The loop of `advance_chains` (segments of m.iterate, the angle reduced, chains
    dropped at fission) reproduces the engine's own compiled loop chain for chain when the
    map does the same arithmetic per orbit."""
    m = ExactMap(SpinModel(E, SIGMA), ScalarEngine())
    kw = dict(KW, n_chains=4, n_max=1500)
    ref = walk_times(E, SIGMA, 40.0, **kw)
    got = walk_times(m, 40.0, **kw)
    assert np.isfinite(ref.times).sum() >= 2
    assert bits(got.times, ref.times)


def test_a_constant_kick_passes_after_the_closed_form_number_of_orbits():
    # sums of 0.25 are exact: first passage of 0 + k c >= 10.1 at k = ceil(40.4) = 41
    for seg in (1, 7, 100):
        wt = walk_times(kick_map(0.25), 10.1, omega0=0.0, n_chains=5, n_max=200, segment=seg)
        assert np.all(wt.times == math.ceil(10.1 / 0.25))
    # |omega| counts: a retrograde kick passes at -10.1 the same way
    wt = walk_times(kick_map(-0.25), 10.1, omega0=0.0, n_chains=3, n_max=200)
    assert np.all(wt.times == 41)
    # censored below the cap; the start is not tested (as the engine's stop_above)
    wt = walk_times(kick_map(0.25), 10.1, omega0=0.0, n_chains=3, n_max=40)
    assert wt.censored == 3
    wt = walk_times(kick_map(0.25), 10.1, omega0=20.0, n_chains=2, n_max=5)
    assert np.all(wt.times == 1)


def _standard_map_passage(K, theta, y, wf, n_max):
    """First passage of |y| >= wf along the standard map, iterated here one state at a time
    (x reduced as the map loop reduces it)."""
    x = theta
    for k in range(1, n_max + 1):
        y = y + K * np.sin(np.array([x]))[0]
        x = x + y
        x = x - 2 * math.pi * math.floor(x / (2 * math.pi))
        if abs(y) >= wf:
            return float(k)
    return math.inf


def test_the_standard_maps_passage_times_are_its_direct_iteration():
    K, wf = 2.5, 10.0
    wt = walk_times(standard_map(K), wf, omega0=0.0, n_chains=8, n_max=3000, seed=2)
    rng = np.random.default_rng(2)
    thetas = rng.uniform(0.0, math.pi, 8)
    want = [_standard_map_passage(K, th, 0.0, wf, 3000) for th in thetas]
    assert np.isfinite(want).sum() >= 6
    np.testing.assert_array_equal(wt.times, want)


def test_a_failed_map_step_is_a_one_line_error_naming_the_chain():
    m = UpdateMap(lambda t, w: (t + w, np.where(w > 3.0, np.nan, w + 1.0)), name="edge")
    # the engine's failure in walk_times(e, sigma) reaches the caller the same way: through
    # the executor's ChunkFailure (a SpinModelError) with the chunk's one-line message
    with pytest.raises(
        SpinModelError,
        match=r"chain 0 \(theta0=[0-9.]+, omega0=0.0\): the map step after orbit 4 failed"
        r".*on edge$",
    ):
        walk_times(m, 10.0, omega0=0.0, n_chains=2, n_max=50)
    with pytest.raises(ParameterError, match="does not implement SpinMap"):
        walk_times_of(object(), 10.0)
    with pytest.raises(ParameterError, match="wrap_period=1.0 is not a multiple"):
        walk_times(kick_map(1.0), 10.0, n_chains=1, n_max=5, wrap_period=1.0)


# ---------------------------------------------------------------- walks: map_walk
@pytest.fixture(scope="module")
def theta_star():
    return Surrogate(xr.open_dataset(bundled_path("2006 HY51", 0.2, "theta-star")))


def test_a_theta_star_map_walk_is_the_stores_walk_kernel(theta_star):
    """The store's own kernel (compiled loop, theta reduced each orbit) and the map walk of
    its spin_map() (the numpy update, segments of one orbit) from the same streams: every
    per-chain result and every record equal, bit for bit. Both maps are deterministic;
    what differs is only the label of a chain leaving the store (the kernel knows it left
    below or above, the map sees a failed step)."""
    orbits, every, fis = 100, 5, 300.0
    spec = WalkSpec(
        method="theta-star", e=E, sigma=SIGMA, chains=12, orbits=orbits, seed=4,
        record_every=every, omega0_min=20.0, omega0_max=120.0, threshold=200.0,
        fission_omega=fis, detector=CaptureDetector(n_stuck=orbits + 1),
    )  # fmt: skip
    ref = run_ensemble(spec, theta_star)
    got = map_walk(
        theta_star.spin_map(), 12, orbits, fission_omega=fis, threshold=200.0,
        record_every=every, seed=4, omega0_range=(20.0, 120.0),
    )  # fmt: skip
    stops = ref.stop_reason.values
    assert {FISSION, COMPLETED} <= set(stops.tolist())  # both kinds of ending are compared
    for v in (
        "omega_start", "theta_start", "omega_final", "theta_final", "omega_min", "omega_max",
        "omega_median", "orbits_run", "first_above", "fission_orbit", "omega",
    ):  # fmt: skip
        assert bits(got[v].values, ref[v].values), v
        assert got[v].attrs.get("units") == ref[v].attrs.get("units"), v
    left = np.isin(stops, (LEFT_BELOW, LEFT_ABOVE))
    assert np.array_equal(got.stop_reason.values[~left], stops[~left])
    assert np.all(got.stop_reason.values[left] == FAILED)
    assert got.attrs["kind"] == "map-walk" and got.attrs["map"] == "theta-star surrogate"


def test_a_chain_leaving_a_theta_star_store_stops_where_the_kernels_does():
    """A closed-form store whose kick carries chains out of its top: the kernel says "left
    surrogate above", the map walk "failed map step", at the same orbit and last state."""
    store = closed_form_store(
        lambda T, W: 4.0 + 0.8 * np.sin(2 * T), kind="theta-star", e=E, sigma=SIGMA
    )
    sur = Surrogate(store, outside="nan")
    spec = WalkSpec(
        method="theta-star", e=E, sigma=SIGMA, chains=10, orbits=30, seed=1, record_every=1,
        omega0_min=1850.0, omega0_max=1990.0, threshold=1e4, fission_omega=1e4,
        detector=CaptureDetector(n_stuck=31),
    )  # fmt: skip
    ref = run_ensemble(spec, sur)
    got = map_walk(
        sur.spin_map(), 10, 30, fission_omega=1e4, threshold=1e4, record_every=1, seed=1,
        omega0_range=(1850.0, 1990.0),
    )  # fmt: skip
    stops = ref.stop_reason.values
    assert set(stops.tolist()) == {COMPLETED, LEFT_ABOVE}
    np.testing.assert_array_equal(got.stop_reason.values, np.where(stops == COMPLETED, 0, FAILED))
    for v in ("orbits_run", "omega_final", "theta_final", "omega_max", "omega"):
        assert bits(got[v].values, ref[v].values), v


def test_a_map_walk_of_a_constant_kick_is_its_closed_form():
    ds = map_walk(
        kick_map(0.5), [[0.1, 0.0], [0.2, -3.0], [0.3, 40.0]], 100, fission_omega=20.0,
        record_every=10, segment=3,
    )  # fmt: skip
    # |omega| > 20 first at 0 + 0.5 k (k = 41), -3 + 0.5 k (k = 47); 40 n: after orbit 1
    np.testing.assert_array_equal(ds.fission_orbit.values, [41, 47, 1])
    np.testing.assert_array_equal(ds.orbits_run.values, [41, 47, 1])
    assert np.all(ds.stop_reason.values == FISSION)
    np.testing.assert_array_equal(ds.omega_max.values, [20.5, 20.5, 40.5])
    np.testing.assert_array_equal(ds.omega_min.values, [0.0, -3.0, 40.0])
    np.testing.assert_array_equal(ds.omega.values[0, :5], [0.0, 5.0, 10.0, 15.0, 20.0])
    assert np.all(np.isnan(ds.omega.values[0, 5:]))
    # the final angle: theta + sum of the spins after each orbit, reduced to [0, 2 pi)
    lifted = 0.1 + sum(0.5 * k for k in range(1, 42))
    assert ds.theta_final.values[0] == pytest.approx(lifted % (2 * math.pi), abs=1e-12)
    # no fission spin: every chain completes its orbits
    ds = map_walk(kick_map(0.5), 2, 30, record_every=30, omega0_range=(0.0, 1.0))
    assert np.all(ds.stop_reason.values == COMPLETED) and np.all(ds.orbits_run.values == 30)
    np.testing.assert_allclose(ds.omega_final.values - ds.omega_start.values, 15.0)


def test_a_failed_step_stops_a_map_walk_chain_at_its_last_good_state():
    m = UpdateMap(lambda t, w: (t + w, np.where(w > 3.0, np.nan, w + 1.0)), name="edge")
    ds = map_walk(m, [[0.0, 0.0], [0.0, -20.0]], 20, record_every=1)
    np.testing.assert_array_equal(ds.stop_reason.values, [FAILED, COMPLETED])
    np.testing.assert_array_equal(ds.orbits_run.values, [4, 20])  # 0 -> 4, then NaN
    assert ds.omega_final.values[0] == 4.0
    end = advance_chains(m, [[0.0, 0.0]], 20)
    assert end.failed[0] and not end.stopped[0] and end.orbits[0] == 4


def test_map_walk_refuses_bad_input_in_one_line():
    m = kick_map(1.0)
    with pytest.raises(ParameterError, match="starts=3 chains need omega0_range"):
        map_walk(m, 3, 10)
    with pytest.raises(ParameterError, match="shape"):
        map_walk(m, [1.0, 2.0, 3.0], 10)
    with pytest.raises(ParameterError, match="non-finite"):
        map_walk(m, [[0.0, np.nan]], 10)
    with pytest.raises(ParameterError, match="orbits"):
        map_walk(m, [[0.0, 1.0]], 0)
    with pytest.raises(ParameterError, match="does not implement SpinMap"):
        map_walk("map", [[0.0, 1.0]], 10)


def test_a_map_walk_resumes_from_its_checkpoint_and_does_not_depend_on_its_chunks(tmp_path):
    m = standard_map(2.5)
    kw = dict(fission_omega=12.0, record_every=7, seed=5, omega0_range=(-1.0, 1.0))
    whole = map_walk(m, 9, 400, segment=5, **kw)
    assert {FISSION, COMPLETED} <= set(whole.stop_reason.values.tolist())
    out = tmp_path / "walk.nc"
    calls = []

    class Interrupt(Exception):
        pass

    def stop_after_first_chunk(n):
        calls.append(n)
        if len(calls) == 2:  # inside the second chunk of chains
            raise Interrupt

    with pytest.raises(Interrupt):
        map_walk(
            m, 9, 400, segment=5, output=out, chunk_chains=4, progress=stop_after_first_chunk, **kw
        )
    parts = out.with_name(out.name + ".parts")
    assert sorted(p.name for p in parts.glob("part_*.npz")) == ["part_000000.npz"]
    with pytest.raises(SpinModelError, match="other settings .*seed"):
        map_walk(m, 9, 400, segment=5, output=out, chunk_chains=4, **dict(kw, seed=6))
    resumed = map_walk(m, 9, 400, segment=5, output=out, chunk_chains=4, **kw)
    assert out.exists() and not parts.exists()
    for ds in (resumed, xr.open_dataset(out), map_walk(m, 9, 400, segment=5, chunk_chains=2, **kw)):
        for v in whole.data_vars:
            assert bits(ds[v].values, whole[v].values), v


def test_a_map_walk_of_an_engine_exact_map_is_the_exact_walk():
    """`run_ensemble`'s exact method (`fast.iterate_chains`: the SIMD lanes of `map_nodes`,
    theta reduced each orbit inside the engine) against the map walk of `ExactMap`
    (`map_nodes` batched per orbit from Python, the angle reduced by the map loop), from
    the same streams: bit for bit."""
    orbits = 300
    spec = WalkSpec(
        method="exact", e=E, sigma=SIGMA, chains=8, orbits=orbits, seed=2, record_every=3,
        omega0_min=5.0, omega0_max=30.0, threshold=35.0, fission_omega=40.0,
        detector=CaptureDetector(n_stuck=orbits + 1),
    )  # fmt: skip
    ref = run_ensemble(spec)
    got = map_walk(
        ExactMap(SpinModel(E, SIGMA)), 8, orbits, fission_omega=40.0, threshold=35.0,
        record_every=3, seed=2, omega0_range=(5.0, 30.0),
    )  # fmt: skip
    assert {FISSION, COMPLETED} <= set(ref.stop_reason.values.tolist())
    for v in got.data_vars:
        assert bits(got[v].values, ref[v].values), v

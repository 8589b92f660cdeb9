"""The Monte-Carlo engine: long spin histories over a surrogate or the exact map.

Three methods, one observer:

* ``fast`` (the paper's random-theta method): omega_{i+1} = omega_i + d_omega(theta_i, omega_i)
  with theta_i uniform in [0, pi) drawn afresh every orbit;
* ``theta-star`` (the high-fidelity method of the authors' notebook):
  theta*_i = (theta_ap,i + pi omega_i) mod pi,
  omega_{i+1} = omega_i + d_omega(omega_i, theta*_i),
  theta_ap,i+1 = (theta_ap,i + pi (omega_i + omega_{i+1}) + d_phi(omega_i, theta*_i)) mod 2 pi;
* ``exact``: the compiled exact map (`spinmodel.fast`), for checking the other two.

Every chain has its own counter-based random stream (SplitMix64 of (seed, chain) seeding a
xoshiro256** generator), so a chain's history does not depend on how chains are split
among workers. Start states are the chain's first two draws: omega_0 uniform in the start
range, theta_0 uniform in [0, pi).

The observer (shared by all methods) keeps per-chain minimum, maximum, a 1-n histogram
(for medians and the stationary distribution), decimated history, first passage above a
threshold, fission (first passage of |omega| above the body's fission spin) and the authors'
"stuck in resonance" detector. A chain stops when captured, at fission, or when it leaves
the surrogate's range (recorded, never clamped).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numba as nb
import numpy as np
import xarray as xr

from .errors import MAX_SEED, ParameterError, StoreError, check_count, check_real, check_size
from .interp import pad_table, padded_eval, padded_eval_pair
from .symplectic import symplectic_step

METHODS = ("fast", "theta-star", "symplectic", "exact")
#: Largest ensemble accepted: stored omega records (8 bytes each) and chains (each with a
#: 6000-bin histogram).
MAX_RECORDS = 5e8
MAX_CHAINS = 1e5
#: Layout of the checkpoint pieces: keyed by their first chain, each holding its chains.
PARTS_LAYOUT = 2
STOP_REASONS = (
    "completed",
    "captured",
    "fission",
    "left surrogate below",
    "left surrogate above",
    "integration failure",
)
(COMPLETED, CAPTURED, FISSION, LEFT_BELOW, LEFT_ABOVE, FAILED) = range(6)
RUNNING = -1

# observer state layout
_F_MIN, _F_MAX, _F_TRACK, _F_LAST_THETA = range(4)
_I_DONE, _I_COUNT, _I_CAPT, _I_CAPT_ORBIT, _I_ABOVE, _I_FISSION, _I_STOP, _I_RESET = range(8)
NF, NI = 4, 8
_INV_PI = 1.0 / math.pi
_INV_2PI = 0.5 / math.pi


#: The authors' tracker step, rad/day, and the mean motion of 2006 HY51 their notebook
#: converts it with, 2 pi / (4.17 yr x 365.25 d) rad/day (reference notes).
DEFAULT_DELTA_RAD_DAY = 1e-4
NOTEBOOK_N_RAD_DAY = 2 * math.pi / (4.17 * 365.25)


@dataclass(frozen=True)
class CaptureDetector:
    """The authors' "stuck in resonance" detector (reference notes).

    A tracker follows omega: when omega leaves tracker +- width the tracker moves towards it
    by ``delta`` and the counter resets; otherwise the counter increments. A chain is
    captured when the counter exceeds ``n_stuck``; the capture orbit is where that quiet
    stretch began.

    Parameters
    ----------
    width : float
        Half-width of the band, units of n (production value 2 n).
    delta : float
        Tracker step, units of n (production value 1e-4 rad/day, i.e. 0.0242 n for 2006 HY51).
    n_stuck : int
        Orbits in the band that count as capture (production value 200,000).
    """

    width: float = 2.0
    delta: float = DEFAULT_DELTA_RAD_DAY / NOTEBOOK_N_RAD_DAY
    n_stuck: int = 200_000

    def __post_init__(self) -> None:
        check_real("capture_width", self.width, lo=0.0)
        check_real("capture_delta", self.delta, lo=0.0)
        check_count("n_stuck", self.n_stuck, minimum=1)


# ----------------------------------------------------------------------------- random streams
@nb.njit(cache=True, inline="always")
def _splitmix(x):
    x = (x + np.uint64(0x9E3779B97F4A7C15)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = x
    z = ((z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    z = ((z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)) & np.uint64(0xFFFFFFFFFFFFFFFF)
    return x, z ^ (z >> np.uint64(31))


@nb.njit(cache=True)
def _seed_stream(seed, chain, s):
    x = np.uint64(seed) ^ (np.uint64(chain) * np.uint64(0xD1B54A32D192ED03))
    for k in range(4):
        x, s[k] = _splitmix(x)


@nb.njit(cache=True, inline="always")
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@nb.njit(cache=True, inline="always")
def _uniform(s):
    """xoshiro256** -> double in [0, 1)."""
    result = _rotl(s[1] * np.uint64(5), 7) * np.uint64(9)
    t = s[1] << np.uint64(17)
    s[2] ^= s[0]
    s[3] ^= s[1]
    s[1] ^= s[2]
    s[0] ^= s[3]
    s[2] ^= t
    s[3] = _rotl(s[3], 45)
    return (result >> np.uint64(11)) * (1.0 / 9007199254740992.0)


def chain_uniforms(seed: int, chain: int, n: int) -> np.ndarray:
    """The first ``n`` draws of a chain's stream (for tests and reproducibility)."""
    return _draws(np.uint64(seed), np.uint64(chain), n)


@nb.njit(cache=True)
def _draws(seed, chain, n):
    s = np.empty(4, np.uint64)
    _seed_stream(seed, chain, s)
    out = np.empty(n)
    for k in range(n):
        out[k] = _uniform(s)
    return out


# ----------------------------------------------------------------------------- the observer
@nb.njit(cache=True, inline="always")
def _obs(omega, orbit, wmin, wmax, track, count, reset, above, hist, pf, n_stuck):
    """Observe the aphelion state after orbit ``orbit``: the one detector of every method.

    pf = (width, delta, fission, threshold, hist_lo, hist_bin). Returns the updated
    (wmin, wmax, track, count, reset, above) and the stop code (RUNNING to go on).
    """
    if omega < wmin:
        wmin = omega
    if omega > wmax:
        wmax = omega
    k = int(math.floor((omega - pf[4]) / pf[5]))
    if k < 0:
        k = 0
    elif k >= hist.size:
        k = hist.size - 1
    hist[k] += 1
    if above < 0 and omega > pf[3]:
        above = orbit
    code = RUNNING
    if abs(omega) > pf[2]:  # a retrograde spin breaks the body up as well
        code = FISSION
    elif abs(omega - track) > pf[0]:
        track += pf[1] if omega > track else -pf[1]
        count = 0
        reset = orbit
    else:
        count += 1
        if count > n_stuck:
            code = CAPTURED
    return wmin, wmax, track, count, reset, above, code


@nb.njit(cache=True)
def _obs_start(omega, theta, fs, is_, rec, hist, pf):
    """Initial observer state of a chain that starts at (theta, omega)."""
    fs[_F_MIN] = omega
    fs[_F_MAX] = omega
    fs[_F_TRACK] = omega
    fs[_F_LAST_THETA] = theta
    for k in range(NI):
        is_[k] = 0
    is_[_I_CAPT_ORBIT] = -1
    is_[_I_ABOVE] = 0 if omega > pf[3] else -1
    is_[_I_FISSION] = -1
    is_[_I_STOP] = RUNNING
    rec[:] = np.nan
    rec[0] = omega
    k = int(math.floor((omega - pf[4]) / pf[5]))
    hist[min(max(k, 0), hist.size - 1)] += 1


@nb.njit(cache=True)
def _obs_finish(code, orbit, theta, wmin, wmax, track, count, reset, above, fs, is_):
    fs[_F_MIN] = wmin
    fs[_F_MAX] = wmax
    fs[_F_TRACK] = track
    fs[_F_LAST_THETA] = theta
    is_[_I_DONE] = orbit
    is_[_I_COUNT] = count
    is_[_I_RESET] = reset
    is_[_I_ABOVE] = above
    if code == CAPTURED:
        is_[_I_CAPT] = 1
        is_[_I_CAPT_ORBIT] = reset
    elif code == FISSION:
        is_[_I_FISSION] = orbit
    is_[_I_STOP] = code


# ----------------------------------------------------------------------------- surrogate kernels
@nb.njit(cache=True)
def _walk_kernel(
    kind,
    P1,
    P2,
    n_w,
    n_p,
    w0,
    dw,
    method,
    chains,
    seed,
    n_orbits,
    start_lo,
    start_hi,
    given,
    pf,
    pi_,
    out_f,
    out_i,
    rec,
    hist,
    starts,
):
    s = np.empty(4, np.uint64)
    n_stuck = pi_[0]
    rec_every = pi_[1]
    pt = (pf[0], pf[1], pf[2], pf[3], pf[4], pf[5])  # in registers for the hot loop
    for c in range(chains.size):
        _seed_stream(seed, chains[c], s)
        omega = start_lo + (start_hi - start_lo) * _uniform(s)
        theta = math.pi * _uniform(s)
        if given[c, 1] == given[c, 1]:  # an explicit start replaces the two draws
            theta = given[c, 0]
            omega = given[c, 1]
        starts[c, 0] = omega
        starts[c, 1] = theta
        h = hist[c]
        r = rec[c]
        _obs_start(omega, theta, out_f[c], out_i[c], r, h, pf)
        wmin = omega
        wmax = omega
        track = omega
        count = 0
        reset = 0
        above = out_i[c, _I_ABOVE]
        code = RUNNING
        countdown = rec_every
        slot = 0
        orbit = 0
        for i in range(n_orbits):
            if kind == 0:
                d = padded_eval(P1, n_w, n_p, w0, dw, method, omega, theta)
                if d != d:
                    code = LEFT_BELOW if omega < w0 else LEFT_ABOVE
                    break
                omega = omega + d
                theta = math.pi * _uniform(s)
            elif kind == 2:
                th1, w1, ok = symplectic_step(P1, n_w, n_p, w0, dw, theta, omega)
                if not ok:
                    code = LEFT_BELOW if omega < w0 + 0.5 * (n_w - 1) * dw else LEFT_ABOVE
                    break
                theta = th1 - 2 * math.pi * math.floor(th1 * _INV_2PI)
                omega = w1
            else:
                # multiplying by 1/pi instead of dividing changes floor() only within
                # rounding of a multiple of pi, and is off the critical path's divider
                ts = theta + math.pi * omega
                ts = ts - math.pi * math.floor(ts * _INV_PI)
                d, dphi = padded_eval_pair(P1, P2, n_w, n_p, w0, dw, method, omega, ts)
                if d != d:
                    code = LEFT_BELOW if omega < w0 else LEFT_ABOVE
                    break
                new = omega + d
                theta = theta + math.pi * (omega + new) + dphi
                theta = theta - 2 * math.pi * math.floor(theta * _INV_2PI)
                omega = new
            orbit = i + 1
            countdown -= 1
            if countdown == 0:
                slot += 1
                r[slot] = omega
                countdown = rec_every
            wmin, wmax, track, count, reset, above, code = _obs(
                omega, orbit, wmin, wmax, track, count, reset, above, h, pt, n_stuck
            )
            if code != RUNNING:
                break
        if code == RUNNING:
            code = COMPLETED
        _obs_finish(code, orbit, theta, wmin, wmax, track, count, reset, above, out_f[c], out_i[c])
        starts[c, 2] = omega


@nb.njit(cache=True)
def _observe_seq(omegas, thetas, first_orbit, fs, is_, rec, hist, pf, pi_):
    """Feed a stretch of aphelion states (orbits first_orbit, ...) to a chain's observer.

    Returns the stop code and how many states were used.
    """
    wmin, wmax, track = fs[_F_MIN], fs[_F_MAX], fs[_F_TRACK]
    count, reset, above = is_[_I_COUNT], is_[_I_RESET], is_[_I_ABOVE]
    code = RUNNING
    used = 0
    orbit = first_orbit - 1
    for k in range(omegas.size):
        orbit = first_orbit + k
        if orbit % pi_[1] == 0:
            rec[orbit // pi_[1]] = omegas[k]
        wmin, wmax, track, count, reset, above, code = _obs(
            omegas[k], orbit, wmin, wmax, track, count, reset, above, hist, pf, pi_[0]
        )
        used = k + 1
        if code != RUNNING:
            break
    _obs_finish(
        code,
        orbit,
        thetas[used - 1] if used else fs[_F_LAST_THETA],
        wmin,
        wmax,
        track,
        count,
        reset,
        above,
        fs,
        is_,
    )
    return code, used


# ----------------------------------------------------------------------------- spec and chunks
@dataclass(frozen=True)
class WalkSpec:
    """An ensemble of walks.

    Parameters
    ----------
    method : {"fast", "theta-star", "exact"}
    e, sigma : float
        The model (checked against the surrogate's).
    chains, orbits : int
        Number of chains and the most orbits each runs.
    seed : int
        Seed of the counter-based streams.
    record_every : int
        Decimation of the stored omega history (every k-th aphelion).
    omega0_min, omega0_max : float
        Start spins are uniform in this range, units of n.
    threshold : float
        "first orbit above" threshold, units of n.
    fission_omega : float
        Fission spin, units of n.
    detector : CaptureDetector
    interpolation : {"bicubic", "linear"}
    starts : tuple of (theta, omega)
        Explicit start states, one per chain (rad, n); empty: drawn from the streams.
    body : str
    tol : float
        Tolerance of the exact method.
    hist_min, hist_max, hist_bin : float
        Histogram of omega (units of n) for medians and stationary distributions.
    """

    method: str
    e: float
    sigma: float
    chains: int
    orbits: int
    seed: int = 0
    record_every: int = 1000
    omega0_min: float = 20.0
    omega0_max: float = 970.0
    threshold: float = 1000.0
    fission_omega: float = math.inf
    detector: CaptureDetector = CaptureDetector()
    interpolation: str = "bicubic"
    body: str = ""
    tol: float = 1e-10
    hist_min: float = -2000.0
    hist_max: float = 4000.0
    hist_bin: float = 1.0
    starts: tuple = ()

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ParameterError(
                f"method={self.method!r} is unknown; accepted: "
                + ", ".join(repr(m) for m in METHODS)
            )
        check_count("chains", self.chains, minimum=1)
        check_count("orbits", self.orbits, minimum=1)
        check_count("record_every", self.record_every, minimum=1)
        check_count("seed", self.seed, minimum=0, maximum=MAX_SEED)
        check_real("omega0_min", self.omega0_min)
        check_real("omega0_max", self.omega0_max)
        check_real("threshold", self.threshold)
        if not (self.fission_omega == math.inf or math.isfinite(self.fission_omega)):
            check_real("fission_omega", self.fission_omega)
        check_real("tol", self.tol, lo=0.0)
        check_size(
            "stored records (chains x records per chain)",
            self.chains * (self.orbits // self.record_every + 1),
            MAX_RECORDS,
            "fewer --chains or a larger --record-every",
        )
        check_size("chains", self.chains, MAX_CHAINS, "fewer --chains")
        if self.omega0_max < self.omega0_min:
            raise ParameterError(
                f"omega0_max={self.omega0_max!r} is below omega0_min={self.omega0_min!r}"
            )
        if self.starts and len(self.starts) != self.chains:
            raise ParameterError(
                f"starts has {len(self.starts)} states for "
                f"chains={self.chains}; accepted: one (theta, omega) per chain"
            )
        if self.interpolation not in ("bicubic", "linear"):
            raise ParameterError(
                f"interpolation={self.interpolation!r} is unknown; accepted: 'bicubic', 'linear'"
            )

    @property
    def n_records(self) -> int:
        return self.orbits // self.record_every + 1

    @property
    def n_bins(self) -> int:
        return int(math.ceil((self.hist_max - self.hist_min) / self.hist_bin))

    def params(self):
        d = self.detector
        pf = np.array(
            [d.width, d.delta, self.fission_omega, self.threshold, self.hist_min, self.hist_bin]
        )
        pi_ = np.array([d.n_stuck, self.record_every], dtype=np.int64)
        return pf, pi_

    def given_starts(self, chains: np.ndarray) -> np.ndarray:
        """(theta, omega) per chain of ``chains``: explicit starts, NaN where drawn."""
        out = np.full((len(chains), 2), np.nan)
        if self.starts:
            out[:] = np.asarray(self.starts, dtype=float)[chains]
        return out

    def to_dict(self) -> dict:
        out = asdict(self)
        out["starts"] = [list(map(float, x)) for x in self.starts]
        out["fission_omega"] = repr(self.fission_omega)
        return out


def _alloc(spec: WalkSpec, n: int):
    return {
        "f": np.zeros((n, NF)),
        "i": np.zeros((n, NI), np.int64),
        "rec": np.full((n, spec.n_records), np.nan),
        "hist": np.zeros((n, spec.n_bins), np.int64),
        "starts": np.zeros((n, 3)),
    }


def walk_chunk(spec: WalkSpec, tables: tuple | None, chains: np.ndarray) -> dict:
    """Run the chains ``chains`` of an ensemble: the unit of parallel work."""
    chains = np.asarray(chains, dtype=np.int64)
    out = _alloc(spec, chains.size)
    pf, pi_ = spec.params()
    if spec.method == "exact":
        _exact_chains(spec, chains, out, pf, pi_)
    else:
        kind = {"fast": 0, "theta-star": 1, "symplectic": 2}[spec.method]
        P1, P2, n_w, n_p, w0, dw, method = tables
        _walk_kernel(
            kind,
            P1,
            P2,
            n_w,
            n_p,
            w0,
            dw,
            method,
            chains,
            np.uint64(spec.seed),
            spec.orbits,
            spec.omega0_min,
            spec.omega0_max,
            spec.given_starts(chains),
            pf,
            pi_,
            out["f"],
            out["i"],
            out["rec"],
            out["hist"],
            out["starts"],
        )
    out["chains"] = chains
    return out


def _exact_chains(spec, chains, out, pf, pi_, segment: int = 20_000):
    from . import fast
    from .errors import IntegrationError

    given = spec.given_starts(chains)
    for c, chain in enumerate(chains):
        u = chain_uniforms(spec.seed, int(chain), 2)
        omega = spec.omega0_min + (spec.omega0_max - spec.omega0_min) * u[0]
        theta = math.pi * u[1]
        if np.isfinite(given[c, 1]):
            theta, omega = given[c]
        out["starts"][c, :2] = omega, theta
        fs, is_, rec, hist = out["f"][c], out["i"][c], out["rec"][c], out["hist"][c]
        _obs_start(omega, theta, fs, is_, rec, hist, pf)
        done, code = 0, RUNNING
        while done < spec.orbits and code == RUNNING:
            n = min(segment, spec.orbits - done)
            try:
                th, om, _ = fast.iterate(theta, omega, spec.e, spec.sigma, n, tol=spec.tol)
            except IntegrationError:
                code = FAILED
                break
            code, used = _observe_seq(om[1:], th[1:], done + 1, fs, is_, rec, hist, pf, pi_)
            theta, omega = th[used], om[used]
            done += used
        is_[_I_STOP] = COMPLETED if code == RUNNING else code
        fs[_F_LAST_THETA] = theta
        out["starts"][c, 2] = omega


# ----------------------------------------------------------------------------- the ensemble
def surrogate_tables(surrogate, method: str):
    """Padded tables, grid shape and method code for the kernels, from a `Surrogate`
    (or the coefficients of a `SymplecticSurrogate`)."""
    if method == "symplectic":
        if not hasattr(surrogate, "kernel_args"):
            raise StoreError(
                "method 'symplectic' needs a symplectic surrogate "
                "(`spinmodel grid --kind symplectic`)"
            )
        C, n_w, n_p, w0, dw = surrogate.kernel_args()
        return (C, C, n_w, n_p, w0, dw, 0)
    if hasattr(surrogate, "kernel_args"):
        raise StoreError(
            f"method {method!r} needs a store of kind "
            f"{'random-theta' if method == 'fast' else 'theta-star'}, not a "
            "symplectic surrogate"
        )
    need = "random-theta" if method == "fast" else "theta-star"
    if surrogate.kind != need:
        raise StoreError(f"method {method!r} needs a {need!r} surrogate, not {surrogate.kind!r}")
    t1 = surrogate.tables["d_omega"]
    t2 = surrogate.tables.get("d_phi", t1)
    n_w, n_p = t1.shape
    return (
        pad_table(t1),
        pad_table(t2),
        n_w,
        n_p,
        surrogate.omega0,
        surrogate.d_omega_step,
        surrogate.method_code,
    )


def check_start_range(spec: WalkSpec, surrogate) -> None:
    if surrogate is None:
        return
    lo = getattr(surrogate, "omega0", None)
    lo = surrogate.omega_min if lo is None else lo
    hi = surrogate.omega_max
    for _theta, omega in spec.starts:
        if not lo <= omega <= hi:
            raise ParameterError(
                f"start omega={omega!r} is outside the surrogate; accepted: "
                f"within [{lo:g}, {hi:g}] n"
            )
    if not spec.starts and (spec.omega0_min < lo or spec.omega0_max > hi):
        raise ParameterError(
            f"start range [{spec.omega0_min:g}, {spec.omega0_max:g}] n is outside the "
            f"surrogate; accepted: within [{lo:g}, {hi:g}] n"
        )


def run_ensemble(
    spec: WalkSpec,
    surrogate=None,
    executor=None,
    *,
    output=None,
    chunk_chains: int | None = None,
    progress: Callable[[int], None] | None = None,
    on_start: Callable[[int, int], None] | None = None,
    notice: Callable[[str], None] | None = None,
    overwrite: bool = False,
) -> xr.Dataset:
    """Run an ensemble of chains; checkpointed when ``output`` is given.

    Parameters
    ----------
    spec : WalkSpec
    surrogate : Surrogate, optional
        Required for the surrogate methods; its (e, sigma) must match the spec's.
    executor : Executor, optional
        Default serial.
    output : path, optional
        Final netCDF file; finished chunks of chains are kept in ``OUTPUT.parts/`` so that
        an interrupted run resumes without losing a finished chain.
    chunk_chains : int, optional
        Chains per chunk (default: about four chunks per worker). Each chain has its own
        random stream, so neither this nor the executor shapes the results: a run resumes
        with any number of workers, locally or on dask.
    overwrite : bool
        Discard a partial run of other settings in ``OUTPUT.parts/`` instead of refusing it.
    notice : callable, optional
        Receives one-line notices (a damaged checkpoint piece recomputed).

    Returns
    -------
    xarray.Dataset
        Per-chain summaries on ``chain``, decimated ``omega`` on (chain, step), the pooled
        histogram on ``omega_bin``, and ensemble statistics in attrs and ``stat`` variables.
    """
    from .executor import Chunk, SerialExecutor
    from .parts import PartStore

    executor = executor or SerialExecutor()
    tables = None
    if spec.method != "exact":
        if surrogate is None:
            raise ParameterError(f"method {spec.method!r} needs a surrogate store")
        for name in ("e", "sigma"):
            if not math.isclose(getattr(surrogate, name), getattr(spec, name), rel_tol=1e-12):
                raise StoreError(
                    f"surrogate was built for {name}={getattr(surrogate, name)!r}, "
                    f"not the requested {name}={getattr(spec, name)!r}"
                )
        check_start_range(spec, surrogate)
        tables = surrogate_tables(surrogate, spec.method)
    per = chunk_chains or max(1, math.ceil(spec.chains / (4 * max(1, executor.workers))))
    per = check_count("chunk_chains", per, minimum=1)
    store = None
    results: dict[int, dict] = {}  # keyed by a piece's first chain
    if output is not None:
        sd = spec.to_dict()
        sd["surrogate_checksum"] = surrogate.ds.attrs.get("checksum") if surrogate else ""
        sd["parts_layout"] = PARTS_LAYOUT
        store = PartStore(output, sd, notice=notice)
        store.resume("walk", discard_other=overwrite)
        results = store.load_valid(store.keys(), lambda k, a: _valid_piece(spec, k, a))
    done = np.zeros(spec.chains, dtype=bool)
    for k in sorted(results):
        if np.any(done[results[k]["chains"]]):  # pragma: no cover - pieces are disjoint
            raise StoreError(f"{str(store.folder)!r} holds overlapping pieces; remove it")
        done[results[k]["chains"]] = True
    todo = np.flatnonzero(~done)
    if on_start is not None:
        on_start(spec.chains, int(done.sum()))
    chunks = []
    for lo in range(0, todo.size, per):
        ch = todo[lo : lo + per]
        chunks.append(
            Chunk(
                key=int(ch[0]),
                func=walk_chunk,
                args=(spec, tables, ch),
                label=f"chains {ch[0]}..{ch[-1]}",
            )
        )

    def on_result(k, res):
        if store is not None:
            store.save(k, res)
        results[k] = res
        if progress is not None:
            progress(len(res["chains"]))

    try:
        executor.run(chunks, on_result)
    finally:
        if store is not None:
            store.discard_if_empty()
    keys = sorted(results)
    ds = _assemble(
        spec,
        [results[k] for k in keys],
        surrogate,
        meta=store.meta() if store is not None else None,
    )
    if output is not None:
        from .io import write_netcdf_atomic

        write_netcdf_atomic(ds, output)
        store.remove()
    return ds


def _valid_piece(spec: WalkSpec, key: int, a: dict) -> bool:
    """A walk piece holds its chains (first = key) with arrays of the spec's shapes."""
    need = {
        "f": (NF,),
        "i": (NI,),
        "rec": (spec.n_records,),
        "hist": (spec.n_bins,),
        "starts": (3,),
    }
    ch = a.get("chains")
    if ch is None or ch.ndim != 1 or ch.size == 0 or int(ch[0]) != key:
        return False
    if ch.min() < 0 or ch.max() >= spec.chains or np.unique(ch).size != ch.size:
        return False
    return all(n in a and a[n].shape == (ch.size, *shape) for n, shape in need.items())


def _hist_median(hist: np.ndarray, lo: float, width: float) -> np.ndarray:
    """Medians of histogram rows (linear within the bin)."""
    hist = np.atleast_2d(hist)
    cum = np.cumsum(hist, axis=1)
    total = cum[:, -1]
    half = total / 2.0
    k = np.argmax(cum >= half[:, None], axis=1)
    before = np.where(k > 0, cum[np.arange(len(k)), k - 1], 0)
    inbin = np.maximum(hist[np.arange(len(k)), k], 1)
    return lo + width * (k + (half - before) / inbin)


def _assemble(spec: WalkSpec, parts: list[dict], surrogate, meta=None) -> xr.Dataset:
    from .provenance import provenance, set_history

    f = np.concatenate([p["f"] for p in parts])
    i = np.concatenate([p["i"] for p in parts])
    rec = np.concatenate([p["rec"] for p in parts])
    hist = np.concatenate([p["hist"] for p in parts])
    starts = np.concatenate([p["starts"] for p in parts])
    chain = np.concatenate([p["chains"] for p in parts])
    order = np.argsort(chain)
    f, i, rec, hist, starts, chain = (a[order] for a in (f, i, rec, hist, starts, chain))
    med = _hist_median(hist, spec.hist_min, spec.hist_bin)
    captured = i[:, _I_CAPT].astype(bool)
    orbit = np.arange(spec.n_records) * spec.record_every
    n_ = xr.Dataset(
        coords={
            "chain": (
                "chain",
                chain,
                {"units": "1", "long_name": "chain index (its random stream)"},
            ),
            "orbit": (
                "orbit",
                orbit,
                {
                    "units": "1",
                    "long_name": "orbit number of the recorded "
                    "aphelion (one record every record_every orbits)",
                },
            ),
            "omega_bin": (
                "omega_bin",
                spec.hist_min + spec.hist_bin * (np.arange(spec.n_bins) + 0.5),
                {"units": "n", "long_name": "centre of omega histogram bin"},
            ),
        }
    )

    def var(dims, data, units, long):
        return (dims, data, {"units": units or "1", "long_name": long})

    ds = n_.assign(
        omega_start=var("chain", starts[:, 0], "n", "start spin"),
        theta_start=var("chain", starts[:, 1], "rad", "start aphelion angle"),
        omega_final=var("chain", starts[:, 2], "n", "final aphelion spin"),
        theta_final=var(
            "chain",
            f[:, _F_LAST_THETA],
            "rad",
            "final aphelion angle (theta_ap; for the fast method the last drawn angle)",
        ),
        omega_min=var("chain", f[:, _F_MIN], "n", "lowest aphelion spin"),
        omega_max=var("chain", f[:, _F_MAX], "n", "highest aphelion spin"),
        omega_median=var("chain", med, "n", f"median aphelion spin ({spec.hist_bin:g} n bins)"),
        orbits_run=var("chain", i[:, _I_DONE], "", "orbits run"),
        first_above=var(
            "chain",
            i[:, _I_ABOVE],
            "",
            f"first orbit with omega > {spec.threshold:g} n (-1: never)",
        ),
        captured=var("chain", captured, "", "captured in resonance (authors' detector)"),
        capture_orbit=var(
            "chain",
            i[:, _I_CAPT_ORBIT],
            "",
            "orbit where the captured stretch began (-1: not captured)",
        ),
        fission_orbit=var(
            "chain",
            i[:, _I_FISSION],
            "",
            "first orbit with |omega| above the fission spin (-1: none)",
        ),
        stop_reason=var("chain", i[:, _I_STOP].astype(np.int8), "", "why the chain stopped"),
        omega=var(("chain", "orbit"), rec, "n", "aphelion spin, every record_every-th orbit"),
        omega_hist=var("omega_bin", hist.sum(axis=0), "", "aphelion states per bin, all chains"),
    )
    ds["stop_reason"].attrs["units"] = "1"
    ds["stop_reason"].attrs["flag_values"] = np.arange(len(STOP_REASONS), dtype=np.int8)
    ds["stop_reason"].attrs["flag_meanings"] = " ".join(r.replace(" ", "_") for r in STOP_REASONS)
    ds["captured"] = ds.captured.astype(np.int8)
    ds["captured"].attrs = {
        "long_name": "captured in resonance (authors' detector)",
        "units": "1",
        "flag_values": np.array([0, 1], np.int8),
        "flag_meanings": "free captured",
    }
    stats = ensemble_statistics(ds, hist, spec)
    attrs = provenance(
        kind="walk",
        method=spec.method,
        body=spec.body or None,
        e=spec.e,
        sigma=spec.sigma,
        chains=spec.chains,
        orbits=spec.orbits,
        seed=spec.seed,
        record_every=spec.record_every,
        interpolation=spec.interpolation if spec.method != "exact" else None,
        tol=spec.tol if spec.method == "exact" else None,
        capture_width=spec.detector.width,
        capture_delta=spec.detector.delta,
        n_stuck=spec.detector.n_stuck,
        fission_omega=spec.fission_omega,
        threshold=spec.threshold,
        omega0_min=spec.omega0_min,
        omega0_max=spec.omega0_max,
        surrogate=surrogate.ds.attrs.get("source_path") if surrogate is not None else None,
        surrogate_checksum=surrogate.ds.attrs.get("checksum") if surrogate is not None else None,
        surrogate_grid=surrogate.ds.attrs.get("grid_spec") if surrogate is not None else None,
    )
    if meta is not None:
        set_history(attrs, meta)
    ds.attrs = attrs
    for k, v in stats.items():
        ds[k] = (
            (),
            v[0],
            {"long_name": v[2], "units": v[3], "ci95_low": v[1][0], "ci95_high": v[1][1]},
        )
    return ds


def ensemble_statistics(
    ds: xr.Dataset, hist: np.ndarray, spec: WalkSpec, n_boot: int = 1000, seed: int = 12345
) -> dict:
    """Pooled median, maximum, capture and fission figures with bootstrap 95 % intervals.

    Intervals resample chains with replacement (``n_boot`` times, fixed seed). The fission
    probability's upper bound is the one-sided 95 % Clopper-Pearson bound.
    """
    from scipy.stats import beta

    n = ds.sizes["chain"]
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    counts = np.stack([np.bincount(row, minlength=n) for row in idx])
    pooled = counts @ hist
    med_b = _hist_median(pooled, spec.hist_min, spec.hist_bin)
    omax = ds.omega_max.values
    capt = ds.captured.values.astype(bool)
    corb = np.where(capt, ds.capture_orbit.values, np.inf)

    def ci(samples):
        s = np.asarray(samples, float)
        s = s[np.isfinite(s)]
        return (
            (float(np.percentile(s, 2.5)), float(np.percentile(s, 97.5)))
            if s.size
            else (math.nan, math.nan)
        )

    def q(x, p):
        v = np.quantile(x, p, method="inverted_cdf") if x.size else math.inf
        return float(v) if np.isfinite(v) else math.nan

    out = {
        "stat_median_omega": (
            float(_hist_median(hist.sum(0), spec.hist_min, spec.hist_bin)[0]),
            ci(med_b),
            "median aphelion spin over all orbits of all chains",
            "n",
        ),
        "stat_max_omega": (
            float(omax.max()),
            ci(omax[idx].max(axis=1)),
            "highest aphelion spin of the ensemble",
            "n",
        ),
        "stat_fraction_captured": (
            float(capt.mean()),
            ci(capt[idx].mean(axis=1)),
            "fraction of chains captured",
            "1",
        ),
        "stat_capture_q25": (
            q(corb, 0.25),
            ci([q(r, 0.25) for r in corb[idx]]),
            "orbits by which 25 % of chains were captured",
            "1",
        ),
        "stat_capture_q50": (
            q(corb, 0.5),
            ci([q(r, 0.5) for r in corb[idx]]),
            "orbits by which 50 % of chains were captured",
            "1",
        ),
    }
    k = int((ds.fission_orbit.values >= 0).sum())
    upper = float(beta.ppf(0.95, k + 1, n - k)) if k < n else 1.0
    out["stat_fission_probability"] = (
        k / n,
        (0.0 if k == 0 else float(beta.ppf(0.025, k, n - k + 1)), upper),
        "fraction of chains reaching fission (ci95_high: one-sided "
        "95 % Clopper-Pearson upper bound)",
        "1",
    )
    return out


def spec_from_walk(ds: xr.Dataset) -> WalkSpec:
    """The WalkSpec that reproduces a walk dataset's chains (explicit starts from the file)."""
    a = ds.attrs
    if a.get("kind") != "walk":
        raise ParameterError(f"not a walk dataset (kind={a.get('kind')!r})")
    starts = tuple(zip(ds.theta_start.values.tolist(), ds.omega_start.values.tolist(), strict=True))
    return WalkSpec(
        method=a["method"],
        e=float(a["e"]),
        sigma=float(a["sigma"]),
        chains=int(a["chains"]),
        orbits=int(a["orbits"]),
        seed=int(a["seed"]),
        record_every=int(a["record_every"]),
        omega0_min=float(a["omega0_min"]),
        omega0_max=float(a["omega0_max"]),
        threshold=float(a["threshold"]),
        fission_omega=float(a["fission_omega"]),
        detector=CaptureDetector(
            width=float(a["capture_width"]),
            delta=float(a["capture_delta"]),
            n_stuck=int(a["n_stuck"]),
        ),
        interpolation=str(a.get("interpolation", "bicubic")),
        body=str(a.get("body", "")),
        tol=float(a.get("tol", 1e-10)),
        starts=starts,
    )

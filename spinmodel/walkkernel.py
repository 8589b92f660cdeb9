"""The public kernel interface of the walks: streams, the observer, the chain loop and the
layout of what a kernel reads and writes.

A surrogate kind plugs its one-orbit step into `walk_loop` from its own module: it writes
a step with the signature ``step(P1, P2, n_w, n_p, w0, dw, interpolation, theta, omega, s)
-> (theta', omega', code)`` (theta' reduced to [0, 2 pi) for a deterministic map, drawn
from the chain's stream ``s`` with `uniform` for a random-angle one; ``code`` `RUNNING`,
or `LEFT_BELOW` / `LEFT_ABOVE` when the step leaves the surrogate) and a cached kernel

    @nb.njit(cache=True)
    def walk_kernel(P1, P2, n_w, ..., hist):  # walk_loop's arguments after ``step``
        walk_loop(my_step, P1, P2, n_w, ..., hist)

A kind whose walks take the YORP torque also writes ``torque_kernel``, the same three
lines with `walk_loop_torque` and the four increments (``pre_theta, pre_omega,
post_theta, post_omega``, `spinmodel.walks.torque`) after ``method``; `walk_loop` is
`walk_loop_torque` with zero increments, so one loop serves both.

numba cannot cache a function that takes a jitted function as an argument at the top
level, but it caches a kernel that passes a fixed one inside (the arguments spelled out:
``*args`` or an inline="always" step would make the step a first-class function value,
slower and uncacheable): so each kind's kernel is
compiled (and cached) for that kind alone, and adding a kind touches only its module
and the registry. This module imports nothing of spinmodel: the walk engine
(`spinmodel.walk`) and every kind depend on it, never the other way round.

**The arrays a kernel shares with Python** are described here by name, not by position:
a chunk's per-chain results are `ChainOutputs` (``f``, ``i``, ``rec``, ``hist``) whose
``f`` and ``i`` rows are records of `CHAIN_FLOATS` and `CHAIN_INTS` (numpy structured
dtypes; `ChainOutputs.floats` / `.ints` are the record views), and the observer's
parameters are built by `observer_params` from keywords. The column positions are this
module's own business (numba needs them as compile-time integers; they follow the field
order of the dtypes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

#: Stop codes of a chain (`spinmodel.walk.STOP_REASONS` names them).
(COMPLETED, CAPTURED, FISSION, LEFT_BELOW, LEFT_ABOVE, FAILED) = range(6)
RUNNING = -1

#: Per-chain float results, one record per chain (the observer's state at the end).
CHAIN_FLOATS = np.dtype(
    [
        (name, np.float64)
        for name in (
            "omega_min",  # smallest aphelion spin seen, n
            "omega_max",  # largest, n
            "track",  # the capture detector's tracking spin, n
            "theta_final",  # last state, rad (reduced) ...
            "omega_final",  # ... and n
            "omega_start",  # start state, n ...
            "theta_start",  # ... and rad
        )
    ]
)
#: Per-chain integer results.
CHAIN_INTS = np.dtype(
    [
        (name, np.int64)
        for name in (
            "orbits_run",  # orbits completed
            "count",  # orbits the detector has seen within its window
            "captured",  # 1 if the detector stopped the chain
            "capture_orbit",  # orbit the captured stretch began (-1: none)
            "first_above",  # first orbit above the threshold spin (-1: never)
            "fission_orbit",  # orbit of fission (-1: none)
            "stop_reason",  # a stop code (COMPLETED, ...)
            "reset",  # orbit of the detector's last reset
        )
    ]
)
#: The observer's float parameters (`observer_params`).
OBSERVER_FLOATS = np.dtype(
    [(n, np.float64) for n in ("width", "delta", "fission", "threshold", "hist_lo", "hist_bin")]
)
#: The observer's integer parameters.
OBSERVER_INTS = np.dtype([(n, np.int64) for n in ("n_stuck", "record_every")])
NF, NI = len(CHAIN_FLOATS.names), len(CHAIN_INTS.names)

# column positions (compile-time constants of the kernels), from the dtypes' field order
_F_MIN, _F_MAX, _F_TRACK, _F_LAST_THETA, _F_LAST_OMEGA, _F_START_OMEGA, _F_START_THETA = range(NF)
_I_DONE, _I_COUNT, _I_CAPT, _I_CAPT_ORBIT, _I_ABOVE, _I_FISSION, _I_STOP, _I_RESET = range(NI)
_P_WIDTH, _P_DELTA, _P_FISSION, _P_THRESHOLD, _P_HIST_LO, _P_HIST_BIN = range(6)
_Q_N_STUCK, _Q_RECORD_EVERY = range(2)


@dataclass
class ChainOutputs:
    """The arrays a kernel fills for ``n`` chains: ``f`` (n, NF) and ``i`` (n, NI) rows of
    `CHAIN_FLOATS` / `CHAIN_INTS`, ``rec`` (n, records) recorded spins, ``hist`` (n, bins + 2)
    histogram with a below (0) and an above (last) slot."""

    f: np.ndarray
    i: np.ndarray
    rec: np.ndarray
    hist: np.ndarray

    @classmethod
    def allocate(cls, n: int, n_records: int, n_bins: int) -> ChainOutputs:
        return cls(
            np.zeros((n, NF)),
            np.zeros((n, NI), np.int64),
            np.full((n, n_records), np.nan),
            np.zeros((n, n_bins + 2), np.int64),
        )

    @property
    def floats(self) -> np.ndarray:
        """``f`` as a record array (a view: writing a field writes ``f``)."""
        return self.f.view(CHAIN_FLOATS)[:, 0]

    @property
    def ints(self) -> np.ndarray:
        """``i`` as a record array (a view)."""
        return self.i.view(CHAIN_INTS)[:, 0]


def observer_params(
    *,
    width: float,
    delta: float,
    fission: float,
    threshold: float,
    hist_lo: float,
    hist_bin: float,
    n_stuck: int,
    record_every: int,
):
    """The observer's parameters as the kernels take them: (float array, int array).

    width/delta/n_stuck: the capture detector's window, tracking step and orbit count;
    fission: |omega| at fission, n; threshold: the first-passage spin, n; hist_lo/hist_bin:
    the histogram's lower edge and bin, n; record_every: orbits between recorded spins.
    """
    pf = np.empty(1, OBSERVER_FLOATS)
    pf[0] = (width, delta, fission, threshold, hist_lo, hist_bin)
    pi_ = np.empty(1, OBSERVER_INTS)
    pi_[0] = (n_stuck, record_every)
    return pf.view(np.float64).copy(), pi_.view(np.int64).copy()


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
def uniform(s):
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


# ----------------------------------------------------------------------------- the observer
@nb.njit(cache=True, inline="always")
def _hist_add(hist, omega, lo, width):
    """Count omega in its bin: hist[1:-1] cover [lo, lo + width (hist.size - 2)), hist[0]
    counts the states below and hist[-1] those above (never clipped into an edge bin)."""
    x = (omega - lo) / width
    n = hist.size - 2
    if x < 0.0:
        hist[0] += 1
    elif x >= n:
        hist[n + 1] += 1
    else:
        hist[int(math.floor(x)) + 1] += 1


@nb.njit(cache=True, inline="always")
def observe(omega, orbit, wmin, wmax, track, count, reset, above, hist, pf, n_stuck):
    """Observe the aphelion state after orbit ``orbit``: the one detector of every method.

    pf: the float parameters (positions ``_P_*``). hist has a slot below its range (0) and
    one above it (last). Returns the updated (wmin, wmax, track, count, reset, above) and
    the stop code (RUNNING to go on).
    """
    if omega < wmin:
        wmin = omega
    if omega > wmax:
        wmax = omega
    _hist_add(hist, omega, pf[_P_HIST_LO], pf[_P_HIST_BIN])
    if above < 0 and omega > pf[_P_THRESHOLD]:
        above = orbit
    code = RUNNING
    if abs(omega) > pf[_P_FISSION]:  # a retrograde spin breaks the body up as well
        code = FISSION
    elif abs(omega - track) > pf[_P_WIDTH]:
        track += pf[_P_DELTA] if omega > track else -pf[_P_DELTA]
        count = 0
        reset = orbit
    else:
        count += 1
        if count > n_stuck:
            code = CAPTURED
    return wmin, wmax, track, count, reset, above, code


@nb.njit(cache=True)
def obs_start(omega, theta, fs, is_, rec, hist, pf):
    """Initial observer state of a chain that starts at (theta, omega)."""
    fs[_F_MIN] = omega
    fs[_F_MAX] = omega
    fs[_F_TRACK] = omega
    fs[_F_LAST_THETA] = theta
    fs[_F_LAST_OMEGA] = omega
    fs[_F_START_OMEGA] = omega
    fs[_F_START_THETA] = theta
    for k in range(NI):
        is_[k] = 0
    is_[_I_CAPT_ORBIT] = -1
    is_[_I_ABOVE] = 0 if omega > pf[_P_THRESHOLD] else -1
    is_[_I_FISSION] = -1
    is_[_I_STOP] = RUNNING
    rec[:] = np.nan
    rec[0] = omega
    _hist_add(hist, omega, pf[_P_HIST_LO], pf[_P_HIST_BIN])


@nb.njit(cache=True)
def obs_finish(code, orbit, theta, omega, wmin, wmax, track, count, reset, above, fs, is_):
    fs[_F_MIN] = wmin
    fs[_F_MAX] = wmax
    fs[_F_TRACK] = track
    fs[_F_LAST_THETA] = theta
    fs[_F_LAST_OMEGA] = omega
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


# ----------------------------------------------------------------------------- the chain loop
_INV_2PI = 0.5 / math.pi


@nb.njit(cache=True, inline="always")
def walk_loop(
    step, P1, P2, n_w, n_p, w0, dw, method, chains, seed, n_orbits, start_lo, start_hi, given,
    pf, pi_, out_f, out_i, rec, hist,
):  # fmt: skip
    """Run chains of a surrogate map whose one-orbit step is ``step`` (module docstring).

    Each chain seeds its stream from (seed, chain), draws omega_0 uniform in
    [start_lo, start_hi) and theta_0 uniform in [0, pi) (unless ``given`` holds its start),
    and runs up to ``n_orbits`` orbits through the observer. No torque: `walk_loop_torque`
    with zero increments, whose constant branch the compiler removes.
    """
    walk_loop_torque(
        step, P1, P2, n_w, n_p, w0, dw, method, 0.0, 0.0, 0.0, 0.0, chains, seed, n_orbits,
        start_lo, start_hi, given, pf, pi_, out_f, out_i, rec, hist,
    )  # fmt: skip


@nb.njit(cache=True, inline="always")
def walk_loop_torque(
    step,
    P1,
    P2,
    n_w,
    n_p,
    w0,
    dw,
    method,
    pre_theta,
    pre_omega,
    post_theta,
    post_omega,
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
):
    """`walk_loop` with a per-orbit increment around each step (the YORP torque's share of
    the orbit, `spinmodel.walks.torque`): (pre_theta, pre_omega) added to the aphelion
    state before ``step``, (post_theta, post_omega) after it, theta' then reduced to
    [0, 2 pi). All four zero: `walk_loop`'s chains, bit for bit (the increments are not
    added at all). A step that leaves the surrogate from the pre-incremented state ends the
    chain at the last aphelion state, as without a torque.
    """
    torque = pre_theta != 0.0 or pre_omega != 0.0 or post_theta != 0.0 or post_omega != 0.0
    s = np.empty(4, np.uint64)
    n_stuck = pi_[_Q_N_STUCK]
    rec_every = pi_[_Q_RECORD_EVERY]
    pt = (pf[0], pf[1], pf[2], pf[3], pf[4], pf[5])  # in registers for the hot loop
    for c in range(chains.size):
        _seed_stream(seed, chains[c], s)
        omega = start_lo + (start_hi - start_lo) * uniform(s)
        theta = math.pi * uniform(s)
        if given[c, 1] == given[c, 1]:  # an explicit start replaces the two draws
            theta = given[c, 0]
            omega = given[c, 1]
        h = hist[c]
        r = rec[c]
        obs_start(omega, theta, out_f[c], out_i[c], r, h, pf)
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
            if torque:
                th1, w1, code = step(
                    P1, P2, n_w, n_p, w0, dw, method, theta + pre_theta, omega + pre_omega, s
                )
                th1 += post_theta
                th1 -= 2 * math.pi * math.floor(th1 * _INV_2PI)
                w1 += post_omega
            else:
                th1, w1, code = step(P1, P2, n_w, n_p, w0, dw, method, theta, omega, s)
            if code != RUNNING:
                break
            theta = th1
            omega = w1
            orbit = i + 1
            countdown -= 1
            if countdown == 0:
                slot += 1
                r[slot] = omega
                countdown = rec_every
            wmin, wmax, track, count, reset, above, code = observe(
                omega, orbit, wmin, wmax, track, count, reset, above, h, pt, n_stuck
            )
            if code != RUNNING:
                break
        if code == RUNNING:
            code = COMPLETED
        obs_finish(
            code, orbit, theta, omega, wmin, wmax, track, count, reset, above, out_f[c], out_i[c]
        )


# ----------------------------------------------------------------------------- from Python
def chain_uniforms(seed: int, chain: int, n: int) -> np.ndarray:
    """The first ``n`` draws of a chain's stream (its start is the first two)."""
    return _draws(np.uint64(seed), np.uint64(chain), n)


@nb.njit(cache=True)
def _draws(seed, chain, n):
    s = np.empty(4, np.uint64)
    _seed_stream(seed, chain, s)
    out = np.empty(n)
    for k in range(n):
        out[k] = uniform(s)
    return out


@nb.njit(cache=True)
def observe_states(omegas, thetas, first_orbit, fs, is_, rec, hist, pf, pi_):
    """Feed a stretch of aphelion states (orbits first_orbit, ...) to a chain's observer
    (``fs``, ``is_``: the chain's rows of `ChainOutputs`; the exact walk's way in).

    Returns the stop code and how many states were used.
    """
    wmin, wmax, track = fs[_F_MIN], fs[_F_MAX], fs[_F_TRACK]
    count, reset, above = is_[_I_COUNT], is_[_I_RESET], is_[_I_ABOVE]
    code = RUNNING
    used = 0
    orbit = first_orbit - 1
    every = pi_[_Q_RECORD_EVERY]
    for k in range(omegas.size):
        orbit = first_orbit + k
        if orbit % every == 0:
            rec[orbit // every] = omegas[k]
        wmin, wmax, track, count, reset, above, code = observe(
            omegas[k], orbit, wmin, wmax, track, count, reset, above, hist, pf, pi_[_Q_N_STUCK]
        )
        used = k + 1
        if code != RUNNING:
            break
    obs_finish(
        code,
        orbit,
        thetas[used - 1] if used else fs[_F_LAST_THETA],
        omegas[used - 1] if used else fs[_F_LAST_OMEGA],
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


__all__ = [
    "CAPTURED",
    "CHAIN_FLOATS",
    "CHAIN_INTS",
    "COMPLETED",
    "FAILED",
    "FISSION",
    "LEFT_ABOVE",
    "LEFT_BELOW",
    "NF",
    "NI",
    "OBSERVER_FLOATS",
    "OBSERVER_INTS",
    "RUNNING",
    "ChainOutputs",
    "chain_uniforms",
    "obs_finish",
    "obs_start",
    "observe",
    "observe_states",
    "observer_params",
    "uniform",
    "walk_loop",
    "walk_loop_torque",
]

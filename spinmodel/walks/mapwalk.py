"""Walks through any `spinmodel.spinmap.SpinMap` (issue 27): chains advanced in segments of
``m.iterate``, the angle reduced at each segment's end, fed to the walks' one observer.

`advance_chains` is the loop (shared with `spinmodel.breakup.map_walks.walk_times_of`):
every chain runs until its orbit cap, the first state where ``stop`` holds (that state
included), or a failed map step (a non-finite state, or a call that raises
`SpinModelError` / `ArithmeticError`: the chain ends at its last good state). `map_walk`
is the ensemble form: the per-chain results of `spinmodel.walks.ensemble.run_ensemble`
that make sense for any map, as a Dataset with the same names, units and attributes where
they coincide.

**Angle reduction.** Inside a segment the map's angle stays lifted (``m.iterate``), so it
grows by ~2 pi omega per orbit and loses precision; at each segment's end it is reduced
to [0, P) as ``a - P floor(a / P)``, the engine's formula (`spinmodel.fast.iterate`'s
``wrap``). P (``wrap_period``) is a multiple of the map's ``angle_period`` L: by default
2 pi where L divides 2 pi (the exact map, the surrogates, the standard map: the aphelion
angle as the engine and the walk kernels store it), else L. With ``segment=1`` (the
default) every orbit starts from a reduced angle, as in the compiled walks. Segments end
at orbits segment, 2 segment, ... of every chain: a call cut short because another chain
of the batch ended goes on lifted, so a chain's states do not depend on its batch (for a
map whose result for a state does not, `spinmap.call_status`). The states handed to the
observer and the final state are reduced.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..errors import ParameterError, SpinModelError, check_count, check_real
from ..io import write_netcdf_atomic
from ..parts import PartStore
from ..provenance import cf_units, provenance, set_history
from ..spinmap import SpinMap, as_states, call_status, map_attrs
from ..walkkernel import (
    COMPLETED,
    FAILED,
    FISSION,
    NF,
    NI,
    ChainOutputs,
    chain_uniforms,
    obs_start,
    observe_states,
    observer_params,
)
from .spec import NEVER, STOP_REASONS
from .stats import record_median

TWO_PI = 2.0 * math.pi
#: Stop codes a map walk uses (the walk's codes, `STOP_REASONS`; FAILED is a failed map
#: step: a non-finite state, or a call that raised).
MAP_STOPS = (COMPLETED, FISSION, FAILED)


def check_map(m) -> SpinMap:
    """``m`` if it implements `SpinMap`, else a one-line `ParameterError`."""
    if not isinstance(m, SpinMap):
        raise ParameterError(
            f"map={m!r} does not implement SpinMap (spinmodel.spinmap); accepted: an "
            "exact.ExactMap, a surrogate's spin_map(), a portrait.periodic.ReversibleMap"
        )
    return m


def wrap_period_of(m, wrap_period: float | None = None) -> float:
    """The period P the angle is reduced by (module docstring): ``wrap_period`` checked to
    be a positive multiple of ``m.angle_period``, or the default."""
    L = float(m.angle_period)
    if wrap_period is None:
        k = TWO_PI / L
        return TWO_PI if abs(k - round(k)) < 1e-12 and round(k) >= 1 else L
    P = check_real("wrap_period", wrap_period, lo=0.0, lo_open=True)
    k = P / L
    if abs(k - round(k)) > 1e-9 or round(k) < 1:
        raise ParameterError(
            f"wrap_period={wrap_period!r} is not a multiple of the map's angle period "
            f"{L!r}; accepted: k * {L!r} for an integer k >= 1"
        )
    return P


@dataclass(frozen=True)
class ChainEnds:
    """Where `advance_chains` left each chain.

    Attributes
    ----------
    state : numpy.ndarray
        (n, 2) last good state (angle reduced to [0, P)).
    orbits : numpy.ndarray
        Orbits completed (int64).
    stopped : numpy.ndarray
        True where ``stop`` held at the last state.
    failed : numpy.ndarray
        True where the next map step failed (the chain ended before its cap).
    """

    state: np.ndarray
    orbits: np.ndarray
    stopped: np.ndarray
    failed: np.ndarray


def _segment(m, X, k, stop):
    """``m.iterate(X, k, stop)`` as (k', nl, 2) states after the start (k' <= k), or, if
    the batch raises, one orbit at a time through `spinmap.call_status` (NaN where a state
    fails)."""
    try:
        S = np.asarray(m.iterate(X, k, stop), dtype=float)[1:]
    except (SpinModelError, ArithmeticError):
        S = np.full((k, *X.shape), np.nan)
        cur = X
        for r in range(k):
            cur, _ = call_status(m, cur)
            S[r] = cur
            if np.any(stop(cur)):
                return S[: r + 1]
    return S


def advance_chains(
    m,
    X,
    orbits: int,
    *,
    stop: Callable[[np.ndarray], np.ndarray] | None = None,
    segment: int = 1,
    wrap_period: float | None = None,
    deliver: Callable[[np.ndarray, np.ndarray, int, np.ndarray], None] | None = None,
    block: int = 1024,
    progress: Callable[[int], None] | None = None,
) -> ChainEnds:
    """Advance chains from the states ``X`` (n, 2) through the SpinMap ``m`` (module notes).

    Parameters
    ----------
    orbits : int
        Orbit cap per chain.
    stop : callable, optional
        ``stop(states (nl, 2)) -> bool (nl,)``: a chain ends at its first state where it
        holds (after at least one orbit; the start is not tested).
    segment : int
        Orbits per ``m.iterate`` call; the angle is reduced at each segment's end.
    deliver : callable, optional
        ``deliver(chains, S, first_orbit, counts)``: the states of a block of orbits,
        S (rows, len(chains), 2) for orbits first_orbit, first_orbit + 1, ...; chain j's
        good states are ``S[:counts[j], j]`` (NaN after them).
    progress : callable, optional
        Called with the orbits a block advanced (the slowest chain's count).
    """
    m = check_map(m)
    X = np.array(as_states(X), dtype=float).reshape(-1, 2)
    orbits = check_count("orbits", orbits, minimum=1)
    segment = check_count("segment", segment, minimum=1)
    P = wrap_period_of(m, wrap_period)
    n = X.shape[0]
    stop_fn = stop if stop is not None else (lambda S: np.zeros(S.shape[:-1], bool))

    def ends(S):
        return np.any(~np.isfinite(S), axis=-1) | np.asarray(stop_fn(S), bool)

    done = np.zeros(n, np.int64)
    stopped = np.zeros(n, bool)
    failed = np.zeros(n, bool)
    live = np.arange(n)
    rows = max(1, min(int(block), 2_000_000 // max(1, n)))
    start = 0  # orbits before the current block
    while live.size:
        buf = np.full((rows, n, 2), np.nan)
        top = min(rows, orbits - start)
        r = 0
        while live.size and r < top:
            k = min(segment - (start + r) % segment, top - r)  # to the segment's end
            S = _segment(m, X[live], k, ends)
            kk, nl = S.shape[0], live.size
            if kk == 0:  # a map whose iterate returned no orbit: nothing more to run
                failed[live] = True
                break
            bad = ~np.all(np.isfinite(S), axis=-1)
            hit = bad | np.asarray(stop_fn(S), bool)
            ended = hit.any(axis=0)
            first = np.where(ended, hit.argmax(axis=0), kk)
            broke = ended & bad[np.minimum(first, kk - 1), np.arange(nl)]
            good = np.where(broke, first, np.minimum(first + 1, kk))
            R = S.copy()
            R[..., 0] = S[..., 0] - P * np.floor(S[..., 0] / P)
            if (start + r + kk) % segment == 0:  # a segment's end: go on reduced
                S = R
            buf[r : r + kk, live] = R
            for j in np.flatnonzero(ended):
                buf[r + good[j] : r + kk, live[j]] = np.nan
            has = good > 0
            X[live[has]] = S[good[has] - 1, np.flatnonzero(has)]
            done[live] = start + r + good
            failed[live[broke]] = True
            stopped[live[ended & ~broke]] = True
            r += kk
            live = live[~ended]
        if deliver is not None:
            counts = np.clip(done - start, 0, rows)
            which = np.flatnonzero(counts > 0)
            if which.size:
                deliver(which, buf[: int(counts.max()), which], start + 1, counts[which])
        if progress is not None:
            progress(int(top))
        start += top
        if start >= orbits:
            break
    X[:, 0] = X[:, 0] - P * np.floor(X[:, 0] / P)  # chains that ended inside a segment
    return ChainEnds(state=X, orbits=done, stopped=stopped, failed=failed)


def draw_starts(n_chains: int, seed: int, omega0_range: tuple[float, float]) -> np.ndarray:
    """(theta, omega) of chains 0..n-1 drawn as the walk kernels draw them: from chain c's
    stream (seed, c) (`walkkernel.chain_uniforms`), omega = lo + (hi - lo) u_0 and
    theta = pi u_1."""
    lo, hi = (check_real("omega0_range", v) for v in omega0_range)
    if hi < lo:
        raise ParameterError(f"omega0_range=({lo!r}, {hi!r}); accepted: lo <= hi")
    out = np.empty((n_chains, 2))
    for c in range(n_chains):
        u = chain_uniforms(seed, c, 2)
        out[c] = math.pi * u[1], lo + (hi - lo) * u[0]
    return out


def _starts(starts, seed, omega0_range):
    if np.ndim(starts) == 0:
        n = check_count("starts", starts, minimum=1)
        if omega0_range is None:
            raise ParameterError(
                f"starts={starts!r} chains need omega0_range=(lo, hi); accepted: a count "
                "with omega0_range, or an array of (theta, omega) starts of shape (n, 2)"
            )
        return draw_starts(n, seed, omega0_range), True
    X = as_states(starts).reshape(-1, 2)
    if not np.all(np.isfinite(X)):
        raise ParameterError("starts hold a non-finite state; accepted: finite (theta, omega)")
    return X.copy(), False


def _run_chains(m, X, orbits, fis, thr, record_every, segment, wrap_period, progress) -> dict:
    """The observer's results of chains from ``X``: ``f``, ``i`` (`ChainOutputs` rows) and
    ``rec``, with the stop reason, orbits run and final state set."""
    n, n_rec = X.shape[0], orbits // record_every + 1
    pf, pi_ = observer_params(
        width=math.inf, delta=0.0, fission=fis, threshold=thr, hist_lo=0.0, hist_bin=1.0,
        n_stuck=NEVER, record_every=record_every,
    )  # fmt: skip
    out = ChainOutputs.allocate(n, n_rec, 1)
    for c in range(n):
        obs_start(X[c, 1], X[c, 0], out.f[c], out.i[c], out.rec[c], out.hist[c], pf)

    def deliver(chains, S, first, counts):
        for j, c in enumerate(chains):
            k = int(counts[j])
            w = np.ascontiguousarray(S[:k, j, 1])
            t = np.ascontiguousarray(S[:k, j, 0])
            observe_states(w, t, first, out.f[c], out.i[c], out.rec[c], out.hist[c], pf, pi_)

    ends = advance_chains(
        m,
        X,
        orbits,
        stop=lambda S: np.abs(S[..., 1]) > fis,
        segment=segment,
        wrap_period=wrap_period,
        deliver=deliver,
        progress=progress,
    )
    fl, it = out.floats, out.ints
    it["stop_reason"] = np.where(
        ends.failed, FAILED, np.where(it["stop_reason"] == FISSION, FISSION, COMPLETED)
    )
    fl["theta_final"], fl["omega_final"] = ends.state[:, 0], ends.state[:, 1]
    it["orbits_run"] = ends.orbits
    return {"f": out.f, "i": out.i, "rec": out.rec}


def map_walk(
    m,
    starts,
    orbits: int,
    *,
    fission_omega: float | None = None,
    threshold: float | None = None,
    record_every: int | None = None,
    seed: int = 0,
    omega0_range: tuple[float, float] | None = None,
    segment: int = 1,
    wrap_period: float | None = None,
    progress: Callable[[int], None] | None = None,
    output=None,
    chunk_chains: int | None = None,
    overwrite: bool = False,
    notice: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Chains of any `SpinMap` ``m`` as a walk Dataset (the names of `run_ensemble`'s).

    Parameters
    ----------
    m : SpinMap
    starts : int or array of shape (n, 2)
        A number of chains, their starts drawn as the walk kernels draw them
        (`draw_starts`: seed ``seed``, spins in ``omega0_range``), or (theta, omega) starts.
    orbits : int
        Orbit cap per chain.
    fission_omega : float, optional
        A chain stops after the first orbit with |omega| > fission_omega (the observer's
        rule, `spinmodel.walkkernel.observe`); none: no fission.
    threshold : float, optional
        ``first_above`` records the first orbit with omega > threshold (absent without one).
    record_every : int, optional
        Orbits between recorded spins (default ``orbits // 1000``, at least 1).
    segment, wrap_period
        Orbits per ``m.iterate`` call and the angle's reduction (module notes).
    progress : callable, optional
        Called with the orbits each block of a chunk advanced.
    output : path, optional
        netCDF file written at the end (atomically); finished chunks of chains are kept in
        ``OUTPUT.parts/`` meanwhile, so an interrupted run resumes where it stopped (a
        folder of other settings is refused, or discarded with ``overwrite``; the map is
        identified by its `spinmap.map_attrs` only).
    chunk_chains : int, optional
        Chains per chunk (advanced together; default all, or 64 with ``output``). The
        chains do not depend on it.
    notice : callable, optional
        One-line notices (a damaged checkpoint piece recomputed).

    Returns
    -------
    xarray.Dataset
        On ``chain``: omega_start, theta_start, omega_final, theta_final (reduced to
        [0, P)), omega_min, omega_max, omega_median, orbits_run, fission_orbit, stop_reason
        (completed, fission, failed map step), first_above (with a threshold); ``omega`` on
        (chain, orbit). No capture detector (its step is a body's), no histogram.
    """
    m = check_map(m)
    orbits = check_count("orbits", orbits, minimum=1)
    record_every = check_count(
        "record_every", max(1, orbits // 1000) if record_every is None else record_every
    )
    seed = check_count("seed", seed, minimum=0)
    segment = check_count("segment", segment, minimum=1)
    P = wrap_period_of(m, wrap_period)
    X, drawn = _starts(starts, seed, omega0_range)
    fis = math.inf if fission_omega is None else check_real("fission_omega", fission_omega, lo=0.0)
    thr = math.inf if threshold is None else check_real("threshold", threshold)
    n = X.shape[0]
    per = check_count("chunk_chains", chunk_chains or (64 if output is not None else n))
    settings = dict(
        orbits=orbits, record_every=record_every, seed=seed, segment=segment,
        wrap_period=P, fission_omega=fission_omega, threshold=threshold,
        omega0_range=list(omega0_range) if drawn else None,
    )  # fmt: skip
    store, pieces = _resume(m, X, settings, per, output, overwrite, notice)
    try:
        for lo in range(0, n, per):
            if lo in pieces:
                continue
            res = _run_chains(m, X[lo : lo + per], orbits, fis, thr, record_every, segment, P,
                              progress)  # fmt: skip
            if store is not None:
                store.save(lo, res)
            pieces[lo] = res
    finally:
        if store is not None:
            store.discard_if_empty()
    cat = {k: np.concatenate([pieces[lo][k] for lo in sorted(pieces)]) for k in ("f", "i", "rec")}
    out = ChainOutputs(cat["f"], cat["i"], cat["rec"], np.zeros((n, 3), np.int64))
    ds = _map_walk_dataset(
        m, out, orbits, record_every, seed, fission_omega, threshold,
        omega0_range if drawn else None, segment, P,
    )  # fmt: skip
    if store is not None:
        set_history(ds.attrs, store.meta())
        write_netcdf_atomic(ds, output)
        store.remove()
    return ds


def _resume(m, X, settings, per, output, overwrite, notice):
    """The checkpoint folder of ``output`` (None without one) and its valid pieces, keyed
    by their first chain."""
    if output is None:
        return None, {}
    spec = {
        **settings,
        "map": {k: v for k, v in map_attrs(m).items()},
        "angle_period": float(m.angle_period),
        "starts_sha256": hashlib.sha256(np.ascontiguousarray(X).tobytes()).hexdigest(),
        "chains": int(X.shape[0]),
        "chunk_chains": per,
        "layout": "map-walk 1",
    }
    store = PartStore(output, spec, notice=notice)
    store.resume("map walk", discard_other=overwrite)
    n_rec = settings["orbits"] // settings["record_every"] + 1

    def valid(key, a):
        k = min(per, X.shape[0] - key) if 0 <= key < X.shape[0] and key % per == 0 else -1
        shapes = {"f": (k, NF), "i": (k, NI), "rec": (k, n_rec)}
        return k > 0 and all(name in a and a[name].shape == sh for name, sh in shapes.items())

    return store, store.load_valid(store.keys(), valid, finite=("f",))


def _map_walk_dataset(m, out, orbits, record_every, seed, fission, threshold, band, segment, P):
    fl, it = out.floats, out.ints
    n, n_rec = out.rec.shape

    def var(data, units, long, dims="chain"):
        return (dims, data, {**cf_units(units or "1"), "long_name": long})

    data = {
        "omega_start": var(fl["omega_start"].copy(), "n", "start spin"),
        "theta_start": var(fl["theta_start"].copy(), "rad", "start angle"),
        "omega_final": var(fl["omega_final"].copy(), "n", "final spin"),
        "theta_final": var(fl["theta_final"].copy(), "rad", f"final angle, reduced to [0, {P:g})"),
        "omega_min": var(fl["omega_min"].copy(), "n", "lowest spin"),
        "omega_max": var(fl["omega_max"].copy(), "n", "highest spin"),
        "omega_median": var(
            record_median(out.rec),
            "n",
            "median of the recorded spins (every record_every-th orbit; exact order statistic)",
        ),
        "orbits_run": var(it["orbits_run"].copy(), "", "orbits run"),
        "fission_orbit": var(
            it["fission_orbit"].copy(),
            "",
            "first orbit with |omega| above the fission spin (-1: none)",
        ),
        "stop_reason": var(it["stop_reason"].astype(np.int8), "", "why the chain stopped"),
        "omega": var(out.rec, "n", "spin, every record_every-th orbit", ("chain", "orbit")),
    }
    if threshold is not None:
        data["first_above"] = var(
            it["first_above"].copy(), "", f"first orbit with omega > {threshold:g} n (-1: never)"
        )
    coords = {
        "chain": ("chain", np.arange(n), {"units": "1", "long_name": "chain index"}),
        "orbit": (
            "orbit",
            np.arange(n_rec) * record_every,
            {"units": "1", "long_name": "orbit number of the recorded state"},
        ),
    }
    ds = xr.Dataset(data, coords=coords)
    ds["stop_reason"].attrs["flag_values"] = np.array(MAP_STOPS, np.int8)
    ds["stop_reason"].attrs["flag_meanings"] = " ".join(
        ("failed map step" if c == FAILED else STOP_REASONS[c]).replace(" ", "_") for c in MAP_STOPS
    )
    lo, hi = band if band is not None else (None, None)
    ma = map_attrs(m)
    ds.attrs = provenance(
        kind="map-walk",
        title=f"spinmodel walks of a spin map: {ma.get('map', 'map')}",
        **ma,
        angle_period=float(m.angle_period),
        wrap_period=P,
        segment=segment,
        chains=n,
        orbits=orbits,
        seed=seed,
        record_every=record_every,
        fission_omega=fission,
        threshold=threshold,
        omega0_min=lo,
        omega0_max=hi,
    )
    return ds


__all__ = [
    "MAP_STOPS",
    "ChainEnds",
    "advance_chains",
    "check_map",
    "draw_starts",
    "map_walk",
    "wrap_period_of",
]

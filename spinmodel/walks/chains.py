"""Running a chunk of chains: the surrogate kernels and the exact map's lanes, fed to
the one observer (`spinmodel.walkkernel`; split from spinmodel.walk, issue 27)."""

from __future__ import annotations

import math

import numpy as np

from ..kernelcache import ensure_compiled
from ..registry import EXACT
from ..surrogates import (
    kind_class,
)
from ..surrogates.base import KernelTables
from ..walkkernel import (
    COMPLETED,
    FAILED,
    RUNNING,
    ChainOutputs,
    chain_uniforms,
    obs_start,
    observe_states,
)
from . import torque
from .spec import WalkSpec

#: The per-chain results a chunk returns, by name: fields of the kernels' records
#: (`walkkernel.CHAIN_FLOATS`, `walkkernel.CHAIN_INTS`).
CHAIN_FIELDS = (
    "omega_start",
    "theta_start",
    "omega_final",
    "theta_final",
    "omega_min",
    "omega_max",
    "orbits_run",
    "first_above",
    "captured",
    "capture_orbit",
    "fission_orbit",
    "stop_reason",
)


def _alloc(spec: WalkSpec, n: int) -> dict:
    o = ChainOutputs.allocate(n, spec.n_records, spec.n_bins)
    return {"f": o.f, "i": o.i, "rec": o.rec, "hist": o.hist}


def _named(out: dict, chains: np.ndarray) -> dict:
    """A chunk's results as named per-chain arrays (`CHAIN_FIELDS`), records and histograms."""
    o = ChainOutputs(out["f"], out["i"], out["rec"], out["hist"])
    fl, it = o.floats, o.ints
    res = {name: (fl if name in fl.dtype.names else it)[name].copy() for name in CHAIN_FIELDS}
    res["rec"] = out["rec"]
    res["hist"] = out["hist"]
    res["chains"] = chains
    return res


def walk_chunk(spec: WalkSpec, tables: KernelTables | None, chains: np.ndarray) -> dict:
    """Run the chains ``chains`` of an ensemble: the unit of parallel work.

    Returns named arrays over the chunk's chains (`CHAIN_FIELDS`: start and final state,
    extremes, orbits run, first passage, capture, fission, stop reason), ``rec`` (recorded
    spins), ``hist`` (histogram with below/above slots) and ``chains``.
    """
    chains = np.asarray(chains, dtype=np.int64)
    spec.check_records(chains.size)
    out = _alloc(spec, chains.size)
    pf, pi_ = spec.params()
    if spec.method == EXACT:
        _exact_chains(spec, chains, out, pf, pi_)
    else:
        cls = kind_class(spec.method)
        kernel, inc = cls.walk_kernel, ()
        if spec.yorp != 0.0:  # the torque's per-orbit increment (spinmodel.walks.torque)
            kernel = torque.torque_kernel(cls)
            inc = torque.kernel_increment(spec.yorp, spec.e, cls.redraws_angle)
        args = (
            *tables,
            *inc,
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
        )
        ensure_compiled(kernel, *args)  # one worker compiles, the others load its cache
        kernel(*args)
    return _named(out, chains)


def _exact_chains(spec, chains, out, pf, pi_, segment: int = 20_000, budget: int = 2_000_000):
    """The exact map along a chunk's chains: all of them advance together through
    `fast.iterate_chains` (SIMD lanes) in segments of at most ``segment`` orbits (fewer
    when chains x segment would pass ``budget`` stored states); after each segment every
    chain's states go to its observer, and chains that stopped drop out.  A chain whose
    integration fails stops as FAILED at the start of that segment."""
    from .. import fast  # the exact engine's kernels load only for exact walks

    given = spec.given_starts(chains)
    nch = chains.size
    theta = np.empty(nch)
    omega = np.empty(nch)
    for c, chain in enumerate(chains):
        u = chain_uniforms(spec.seed, int(chain), 2)
        omega[c] = spec.omega0_min + (spec.omega0_max - spec.omega0_min) * u[0]
        theta[c] = math.pi * u[1]
        if np.isfinite(given[c, 1]):
            theta[c], omega[c] = given[c]
        obs_start(omega[c], theta[c], out["f"][c], out["i"][c], out["rec"][c], out["hist"][c], pf)
    done = np.zeros(nch, dtype=np.int64)
    code = np.full(nch, RUNNING, dtype=np.int64)
    step = max(1, min(segment, budget // max(1, nch)))
    # the torque (WalkSpec.yorp); none: the call as without it, bit for bit
    torque = {"yorp": spec.yorp, "yorp_check": False} if spec.yorp != 0.0 else {}
    live = np.arange(nch)
    while live.size:
        n = int(min(step, spec.orbits - done[live[0]]))
        th, om, status, info = fast.iterate_chains(
            theta[live], omega[live], spec.e, spec.sigma, n, tol=spec.tol, **torque
        )
        for idx, c in enumerate(live):
            if status[idx] != fast.STATUS_OK:
                code[c] = FAILED
                continue
            fs, is_, rec, hist = out["f"][c], out["i"][c], out["rec"][c], out["hist"][c]
            code[c], used = observe_states(
                om[idx, 1 : n + 1], th[idx, 1 : n + 1], done[c] + 1, fs, is_, rec, hist, pf, pi_
            )
            theta[c], omega[c] = th[idx, used], om[idx, used]
            done[c] += used
        live = live[(code[live] == RUNNING) & (done[live] < spec.orbits)]
    o = ChainOutputs(out["f"], out["i"], out["rec"], out["hist"])
    fl, it = o.floats, o.ints
    for c in range(nch):
        it["stop_reason"][c] = COMPLETED if code[c] == RUNNING else code[c]
        fl["theta_final"][c] = theta[c]
        fl["omega_final"][c] = omega[c]

"""Times to fission along the chains of any `spinmodel.spinmap.SpinMap` (issue 27): the map
form of `spinmodel.breakup.fission.walk_times`.

``walk_times_of(m, omega_fission, ...)`` takes the start rule of ``walk_times(e, sigma,
...)`` (angles uniform in [0, pi) from ``seed``, then the spins) and returns the same
`WalkTimes`: the first orbit after which |omega| >= omega_fission (the engine's
``stop_above`` rule; the start is not tested), inf where a chain has not passed after
``n_max`` orbits. Two paths:

* an `exact.ExactMap` on the compiled engine (`exact.backends.EngineBackend`) runs in the
  engine's own loop, `fast.iterate` with ``stop_above``: the call ``walk_times`` makes,
  so the same bits (its near field is the scalar one; ``m(X)`` runs the SIMD lanes, which
  differ by rounding from the first orbit on, so a map loop could not give these bits);
* any other map runs through `spinmodel.walks.mapwalk.advance_chains`: ``m.iterate`` in
  segments of ``segment`` orbits (default 1), the angle reduced to [0, P) at each
  segment's end, a chain dropped when it passes. A failed map step (a non-finite state,
  or a call that raises) is an error naming the chain, as the engine's failure is in
  ``walk_times``.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import IntegrationError, check_count, check_real
from ..walks.mapwalk import advance_chains, check_map, wrap_period_of
from .fission import WalkTimes, _walk_chunk


def _engine_of(m):
    """(e, sigma, tol) when ``m`` is an ExactMap on the compiled engine, else None."""
    from ..exact import EngineBackend, ExactMap

    if isinstance(m, ExactMap) and isinstance(m.backend, EngineBackend):
        return m.model.e, m.model.sigma, m.backend.tol
    return None


def _map_chunk(m, starts, omega_fission, thetas, n_max, segment, wrap_period, first_chain):
    X = np.column_stack([thetas, starts])
    ends = advance_chains(
        m,
        X,
        n_max,
        stop=lambda S: np.abs(S[..., 1]) >= omega_fission,
        segment=segment,
        wrap_period=wrap_period,
    )
    if ends.failed.any():
        j = int(np.flatnonzero(ends.failed)[0])
        raise IntegrationError(
            f"chain {first_chain + j} (theta0={float(thetas[j])!r}, omega0={float(starts[j])!r}): "
            "the map "
            f"step after orbit {int(ends.orbits[j])} failed (non-finite state or an error) "
            f"on {getattr(m, 'name', type(m).__name__)}"
        )
    return np.where(ends.stopped, ends.orbits.astype(float), math.inf)


def walk_times_of(
    m,
    omega_fission: float,
    omega0: float = 0.0,
    n_chains: int = 64,
    n_max: int = 100_000,
    seed: int = 0,
    executor=None,
    chunk_size: int = 8,
    omega0_range: tuple[float, float] | None = None,
    *,
    segment: int = 1,
    wrap_period: float | None = None,
) -> WalkTimes:
    """First passage of |omega| to ``omega_fission`` along the chains of SpinMap ``m``.

    Parameters as `spinmodel.breakup.fission.walk_times` after (e, sigma, ...) (module
    notes), and ``segment`` / ``wrap_period`` of `spinmodel.walks.mapwalk` for a map that
    is not the engine's. A chunk of ``chunk_size`` chains advances together (one batched
    ``m.iterate``); ``executor`` runs the chunks (the map must then pickle).
    """
    from ..executor import Chunk, SerialExecutor

    m = check_map(m)
    omega_fission = check_real("omega_fission", omega_fission, lo=0.0)
    n_chains = check_count("n_chains", n_chains)
    n_max = check_count("n_max", n_max)
    chunk_size = check_count("chunk_size", chunk_size)
    segment = check_count("segment", segment)
    wrap_period = wrap_period_of(m, wrap_period)  # refused here, not inside a chunk
    rng = np.random.default_rng(seed)
    thetas = rng.uniform(0.0, math.pi, n_chains)
    if omega0_range is not None:
        lo, hi = (check_real("omega0_range", v) for v in omega0_range)
        starts = rng.uniform(lo, hi, n_chains)
    else:
        starts = np.full(n_chains, check_real("omega0", omega0))
    engine = _engine_of(m)

    def chunk(i):
        sl = slice(i, i + chunk_size)
        if engine is not None:
            e, sigma, tol = engine
            args = (e, sigma, starts[sl], omega_fission, thetas[sl], n_max, tol)
            return _walk_chunk, args
        return _map_chunk, (m, starts[sl], omega_fission, thetas[sl], n_max, segment,
                            wrap_period, i)  # fmt: skip

    chunks = []
    for i in range(0, n_chains, chunk_size):
        func, args = chunk(i)
        label = f"chains {i}-{min(i + chunk_size, n_chains) - 1}"
        chunks.append(Chunk(key=i, func=func, args=args, label=label))
    got: dict[int, np.ndarray] = {}
    ex = executor if executor is not None else SerialExecutor()
    ex.run(chunks, lambda k, r: got.__setitem__(k, r))
    return WalkTimes(
        times=np.concatenate([got[k] for k in sorted(got)]),
        n_max=n_max,
        omega0=math.nan if omega0_range is not None else float(omega0),
        omega_fission=float(omega_fission),
        seed=seed,
        starts=starts,
    )


__all__ = ["walk_times_of"]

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
from .walkrun import WalkTimes, _walk_chunk, run_walks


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
    m = check_map(m)
    omega_fission = check_real("omega_fission", omega_fission, lo=0.0)
    n_max = check_count("n_max", n_max)
    chunk_size = check_count("chunk_size", chunk_size)
    segment = check_count("segment", segment)
    wrap_period = wrap_period_of(m, wrap_period)  # refused here, not inside a chunk
    engine = _engine_of(m)

    def chunk(i, thetas, starts):
        if engine is not None:
            e, sigma, tol = engine
            return _walk_chunk, (e, sigma, starts, omega_fission, thetas, n_max, tol)
        return _map_chunk, (m, starts, omega_fission, thetas, n_max, segment, wrap_period, i)

    return run_walks(
        chunk, omega_fission, omega0, n_chains, n_max, seed, executor, chunk_size, omega0_range
    )


__all__ = ["walk_times_of"]

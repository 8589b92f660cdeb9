"""Exact walks to fission on the compiled engine: the `WalkTimes` record, the chunk of chains
on `fast.iterate`, and the start rule and executor loop that `fission.walk_times` and
`map_walks.walk_times_of` share (split from fission.py so that the SpinMap form imports no
module that imports it back)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import fast
from ..errors import check_count, check_real


@dataclass(frozen=True)
class WalkTimes:
    """First-passage times of exact walks (|omega| >= omega_fission), in orbits.

    Attributes
    ----------
    times : numpy.ndarray
        Orbits to fission per chain; inf where a chain did not reach it in ``n_max``.
    n_max : int
    omega0, omega_fission : float
        Start spin (NaN for a band of starts) and fission spin, units of n.
    seed : int
    starts : numpy.ndarray, optional
        Start spin of each chain, units of n.
    """

    times: np.ndarray
    n_max: int
    omega0: float
    omega_fission: float
    seed: int
    starts: np.ndarray | None = None

    @property
    def censored(self) -> int:
        """Chains that had not reached fission after n_max orbits."""
        return int(np.sum(~np.isfinite(self.times)))

    def fraction_ci(self, level: float = 0.95) -> tuple[float, float, float]:
        """Fraction of chains at fission within ``n_max`` orbits, with its Clopper-Pearson
        interval."""
        from scipy.stats import beta

        n = self.times.size
        k = n - self.censored
        a = (1 - level) / 2
        lo = 0.0 if k == 0 else float(beta.ppf(a, k, n - k + 1))
        hi = 1.0 if k == n else float(beta.ppf(1 - a, k + 1, n - k))
        return k / n, lo, hi

    def quantile_ci(self, p: float, level: float = 0.95) -> tuple[float, float, float, bool]:
        """The p-quantile of the first-passage time (orbits), its distribution-free
        order-statistic interval, and whether it is only a lower bound.

        The estimate is numpy's default (linear) quantile. Where it needs a chain still
        running at ``n_max`` (fewer than a fraction ~p reached fission) the censored chains
        count as ``n_max``: the value is then a lower bound (True), and so is an interval
        end that falls on a censored chain (it is reported as ``n_max``).
        """
        from scipy.stats import binom

        t = np.sort(self.times)
        n = t.size
        capped = np.minimum(t, float(self.n_max))
        pos = p * (n - 1)
        bound = bool(not np.isfinite(t[min(int(math.ceil(pos)), n - 1)]))
        a = (1 - level) / 2
        lo_i = max(int(binom.ppf(a, n, p)) - 1, 0)
        hi_i = min(int(binom.ppf(1 - a, n, p)), n - 1)
        return float(np.quantile(capped, p)), float(capped[lo_i]), float(capped[hi_i]), bound

    def capped_mean_ci(
        self, level: float = 0.95, n_boot: int = 4000, seed: int = 1
    ) -> tuple[float, float, float]:
        """Mean of min(T, n_max) with its bootstrap percentile interval (orbits): the mean
        where every chain reached fission, a lower bound of it otherwise."""
        t = np.minimum(self.times, float(self.n_max))
        rng = np.random.default_rng(seed)
        boots = np.empty(n_boot)
        block = max(1, 2_000_000 // t.size)  # 4000 x 20000 indices at once would be 640 MB
        for i in range(0, n_boot, block):
            m = min(block, n_boot - i)
            boots[i : i + m] = t[rng.integers(0, t.size, size=(m, t.size))].mean(axis=1)
        lo, hi = np.quantile(boots, [(1 - level) / 2, (1 + level) / 2])
        return float(t.mean()), float(lo), float(hi)

    def mean_ci(
        self, level: float = 0.95, n_boot: int = 4000, seed: int = 1
    ) -> tuple[float, float, float]:
        """Sample mean and its bootstrap percentile interval (orbits); NaN if censored."""
        t = self.times
        if self.censored:
            return math.nan, math.nan, math.nan
        rng = np.random.default_rng(seed)
        boots = rng.choice(t, size=(n_boot, t.size), replace=True).mean(axis=1)
        lo, hi = np.quantile(boots, [(1 - level) / 2, (1 + level) / 2])
        return float(t.mean()), float(lo), float(hi)

    def median_ci(self, level: float = 0.95) -> tuple[float, float, float]:
        """Sample median with its distribution-free order-statistic interval (orbits)."""
        from scipy.stats import binom

        t = np.sort(self.times)
        n = t.size
        a = (1 - level) / 2
        lo_i = int(binom.ppf(a, n, 0.5)) - 1
        hi_i = int(binom.ppf(1 - a, n, 0.5))
        lo_i = max(lo_i, 0)
        hi_i = min(hi_i, n - 1)
        return float(np.median(t)), float(t[lo_i]), float(t[hi_i])


def _walk_chunk(e, sigma, omega0, omega_fission, thetas, n_max, tol):
    out = np.empty(len(thetas))
    starts = np.broadcast_to(np.asarray(omega0, dtype=float), (len(thetas),))
    for i, th in enumerate(thetas):
        _, _, status, info = fast.iterate(
            th,
            float(starts[i]),
            e,
            sigma,
            n_max,
            tol=tol,
            record_every=n_max,
            stop_above=omega_fission,
            full_output=True,
        )
        out[i] = info["orbits_done"] if status == fast.STATUS_STOP_ABOVE else math.inf
    return out


def _walk_times_engine(
    e: float,
    sigma: float,
    omega_fission: float,
    omega0: float = 0.0,
    n_chains: int = 64,
    n_max: int = 100_000,
    seed: int = 0,
    executor=None,
    chunk_size: int = 8,
    tol: float = 1e-10,
    omega0_range: tuple[float, float] | None = None,
) -> WalkTimes:
    """`walk_times` of (e, sigma): the chains on `fast.iterate` (parameters there)."""

    def chunk(i, thetas, starts):
        return _walk_chunk, (e, sigma, starts, omega_fission, thetas, n_max, tol)

    return run_walks(
        chunk, omega_fission, omega0, n_chains, n_max, seed, executor, chunk_size, omega0_range
    )


def run_walks(
    chunk, omega_fission, omega0, n_chains, n_max, seed, executor, chunk_size, omega0_range
) -> WalkTimes:
    """Both forms of `walk_times`: the start rule (angles uniform in [0, pi) from ``seed``,
    then spins), ``chunk(first_chain, thetas, starts) -> (func, args)`` run per chunk of
    chains on the executor (func returns their times), the `WalkTimes`."""
    from ..executor import Chunk, SerialExecutor

    n_chains = check_count("n_chains", n_chains)
    n_max = check_count("n_max", n_max)
    rng = np.random.default_rng(seed)
    thetas = rng.uniform(0.0, math.pi, n_chains)
    if omega0_range is not None:
        lo, hi = (check_real("omega0_range", v) for v in omega0_range)
        starts = rng.uniform(lo, hi, n_chains)
    else:
        starts = np.full(n_chains, check_real("omega0", omega0))
    chunks = []
    for i in range(0, n_chains, chunk_size):
        func, args = chunk(i, thetas[i : i + chunk_size], starts[i : i + chunk_size])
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

"""Time to fission: exact first-passage walks and the Fokker-Planck diffusion of the spin.

Diffusion description. Over uniform aphelion angle the one-orbit kick has drift
mu(omega) = <d> and mean square D(omega) = <d^2> (units n and n^2 per orbit, from the exact
map, `kick.kick_statistics`). The spin density P(omega, N) after N orbits obeys

    dP/dN = -d(mu P)/domega + (1/2) d^2(D P)/domega^2.

For an area-preserving map the uniform density is stationary, so mu = D'/2 ("Hamiltonian"
form) and the flux is -(1/2) D dP/domega. The mean first-passage time T1 from omega_0 to the
absorbing fission spin omega_f, with a reflecting wall at the sea's lower barrier a
(an invariant circle no orbit crosses), solves (1/2)(D T1')' = -1, T1'(a) = 0, T1(omega_f) = 0:

    T1(omega_0) = int_{omega_0}^{omega_f} 2 (y - a) / D(y) dy,

and its second moment T2 solves (1/2)(D T2')' = -2 T1: T2(omega_0) = int 4 C(y) / D(y) dy,
C(y) = int_a^y T1. The same with the measured drift (psi = exp int 2 mu / D) is returned as a
check of the mu = D'/2 assumption.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, check_count, check_real
from ..spinmap import SpinMap
from .barrier import Barrier
from .kick import kick_statistics
from .walkrun import WalkTimes, _walk_chunk, _walk_times_engine, run_walks  # noqa: F401


def _cumtrapz(y, x):
    out = np.zeros_like(y)
    out[1:] = np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))
    return out


@dataclass(frozen=True)
class DiffusionTime:
    """First-passage time of the Fokker-Planck diffusion, in orbits.

    Attributes
    ----------
    mean, std : float
        Mean and standard deviation of the first-passage time, orbits (Hamiltonian form).
    mean_drift : float
        Mean with the measured drift instead of mu = D'/2, orbits.
    omega0, omega_fission, lower : float
        Start spin, fission spin and the reflecting lower wall, units of n.
    k_eff_min : float
        Smallest K_eff on the way (below ~3 the random-phase assumption fails).
    grid_points : int
    """

    mean: float
    std: float
    mean_drift: float
    omega0: float
    omega_fission: float
    lower: float
    k_eff_min: float
    grid_points: int


def diffusion_time_from_stats(
    omega,
    msq,
    mean_kick,
    omega0: float,
    omega_fission: float,
    lower: float,
    k_eff=None,
    n_fine: int = 4001,
    lower_absorbing: bool = False,
) -> DiffusionTime:
    """First-passage moments from tabulated kick statistics (see the module notes).

    ``omega`` must cover [lower, omega_fission]; log D and mu are interpolated linearly
    onto ``n_fine`` points. With ``lower_absorbing`` the lower end absorbs too (fission
    counts |omega|: used when the retrograde barrier lies beyond -omega_fission, with
    ``lower = -omega_fission``); the measured-drift variant is then not computed (NaN).
    """
    w = np.asarray(omega, dtype=float)
    if not (w[0] <= lower + 1e-9 * abs(lower) and w[-1] >= omega_fission * (1 - 1e-12)):
        raise ParameterError(
            f"kick table spans [{w[0]:.4g}, {w[-1]:.4g}] n; accepted: a "
            f"table covering [{lower:.4g}, {omega_fission:.4g}] n"
        )
    if not lower < omega0 < omega_fission:
        raise ParameterError(
            f"omega0={omega0!r} n is not inside ({lower:.4g}, "
            f"{omega_fission:.4g}) n; accepted: a start spin in the sea"
        )
    y = np.linspace(lower, omega_fission, n_fine)
    d = np.exp(np.interp(y, w, np.log(np.maximum(msq, 1e-300))))
    mu = np.interp(y, w, mean_kick)
    if lower_absorbing:
        inv = 1.0 / d
        c_int = _cumtrapz(inv, y)
        z_int = _cumtrapz(y * inv, y)
        c = z_int[-1] / c_int[-1]
        t1 = 2.0 * (c * c_int - z_int)  # T1(y) = int_a^y 2 (c - z) / D dz
        cc = _cumtrapz(t1, y)
        k2 = _cumtrapz(cc * inv, y)[-1] / c_int[-1]
        t2 = 4.0 * (k2 * c_int - _cumtrapz(cc * inv, y))
        m1 = float(np.interp(omega0, y, t1))
        m2 = float(np.interp(omega0, y, t2))
        kmin = math.nan
        if k_eff is not None:
            sel = (w >= lower) & (w <= omega_fission)
            kmin = float(np.min(np.asarray(k_eff)[sel])) if sel.any() else math.nan
        return DiffusionTime(
            mean=m1,
            std=math.sqrt(max(m2 - m1 * m1, 0.0)),
            mean_drift=math.nan,
            omega0=float(omega0),
            omega_fission=float(omega_fission),
            lower=float(lower),
            k_eff_min=kmin,
            grid_points=int(w.size),
        )
    # T1(y) = int_y^b 2 (z - a) / D dz
    g1 = 2.0 * (y - lower) / d
    c1 = _cumtrapz(g1, y)
    t1 = c1[-1] - c1
    cc = _cumtrapz(t1, y)
    g2 = 4.0 * cc / d
    c2 = _cumtrapz(g2, y)
    t2 = c2[-1] - c2
    # measured drift: T1 = int_y^b (1/psi) int_a^z 2 psi / D
    lpsi = _cumtrapz(2.0 * mu / d, y)
    lpsi -= lpsi.max()
    inner = _cumtrapz(2.0 * np.exp(lpsi) / d, y)
    # where the drift potential spans more than the float range, exp(-lpsi) overflows: the
    # drift-inclusive time is then not representable and is reported as NaN, not as inf * 0
    with np.errstate(over="ignore", invalid="ignore"):
        gd = inner * np.exp(-lpsi)
        cd = _cumtrapz(gd, y)
        td = cd[-1] - cd
    m1 = float(np.interp(omega0, y, t1))
    m2 = float(np.interp(omega0, y, t2))
    md = float(np.interp(omega0, y, td)) if np.all(np.isfinite(td)) else math.nan
    kmin = math.nan
    if k_eff is not None:
        sel = (w >= omega0) & (w <= omega_fission)
        kmin = float(np.min(np.asarray(k_eff)[sel])) if sel.any() else math.nan
    return DiffusionTime(
        mean=m1,
        std=math.sqrt(max(m2 - m1 * m1, 0.0)),
        mean_drift=md,
        omega0=float(omega0),
        omega_fission=float(omega_fission),
        lower=float(lower),
        k_eff_min=kmin,
        grid_points=int(w.size),
    )


def diffusion_time(
    e: float,
    sigma: float,
    omega_fission: float,
    omega0: float = 0.0,
    barrier: Barrier | None = None,
    n_grid: int = 160,
    n_theta: int = 32,
    tol: float = 1e-10,
) -> DiffusionTime:
    """Fokker-Planck first-passage time from ``omega0`` to ``omega_fission`` (units of n).

    Parameters
    ----------
    e, sigma : float
    omega_fission : float
        Fission spin, units of n (must lie below the sea's upper barrier).
    omega0 : float
        Start spin, units of n.
    barrier : Barrier, optional
        The sea's barriers; the lower one is the reflecting wall (computed when omitted).
    n_grid : int
        Spins of the exact kick table between the lower wall and omega_fission.
    """
    from .barrier import barrier as _barrier

    omega_fission = check_real("omega_fission", omega_fission, lo=0.0)
    n_grid = check_count("n_grid", n_grid, minimum=8)
    br = barrier if barrier is not None else _barrier(e, sigma)
    if omega_fission > br.omega_upper:
        raise ParameterError(
            f"omega_fission={omega_fission:.6g} n lies above the sea's barrier "
            f"{br.omega_upper:.6g} n: the sea never reaches it"
        )
    # fission counts |omega|: where the retrograde barrier lies beyond -omega_fission, the
    # lower end absorbs too
    both = -br.omega_lower >= omega_fission
    lower = -omega_fission if both else br.omega_lower
    grid = np.linspace(lower, omega_fission, n_grid)
    ks = kick_statistics(e, sigma, grid, n_theta=n_theta, tol=tol)
    return diffusion_time_from_stats(
        grid,
        ks.msq,
        ks.mean,
        omega0,
        omega_fission,
        lower,
        k_eff=ks.k_eff,
        lower_absorbing=both,
    )


# ---------------------------------------------------------------- exact walks
def walk_times(*args, **kwargs) -> WalkTimes:
    """First passage of |omega| to ``omega_fission`` (units of n; retrograde spins break up
    too) along exact chains, or along any SpinMap: the first argument (or the keyword ``m``)
    decides, as in `portrait.chaos_map`.

    * ``walk_times(e, sigma, omega_fission, omega0=0.0, n_chains=64, n_max=100_000, seed=0,
      executor=None, chunk_size=8, tol=1e-10, omega0_range=None)``: the exact map on the
      compiled engine (`fast.iterate`). Start angles uniform in [0, pi) from ``seed``,
      spins ``omega0`` or, with ``omega0_range``, uniform in that band, drawn after the
      angles (`WalkTimes.starts`); ``n_max`` caps each chain; ``executor`` runs the chunks.
    * ``walk_times(m, omega_fission, ...)``: any `spinmodel.spinmap.SpinMap`
      (`spinmodel.breakup.map_walks.walk_times_of`; an ExactMap on the engine: the same bits).
    """
    if isinstance(args[0] if args else kwargs.get("m"), SpinMap):
        from .map_walks import walk_times_of

        return walk_times_of(*args, **kwargs)
    return _walk_times_engine(*args, **kwargs)


@dataclass(frozen=True)
class DiffusionSurvival:
    """Survival P(T > t) of the Fokker-Planck diffusion (Hamiltonian form), in orbits.

    Attributes
    ----------
    rates : numpy.ndarray
        Decay rates -lambda_k of the generator's eigenmodes, per orbit (ascending).
    weights : numpy.ndarray
        Weights c_k with P(T > t) = sum_k c_k exp(-rate_k t).
    """

    rates: np.ndarray
    weights: np.ndarray

    def survival(self, t) -> np.ndarray:
        """P(T > t) for orbits ``t``."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        return np.exp(-np.outer(tt, self.rates)) @ self.weights

    def fraction_by(self, t: float) -> float:
        """P(T <= t): the fraction at fission within ``t`` orbits."""
        return float(1.0 - self.survival(t)[0])

    @property
    def mean(self) -> float:
        """Mean first-passage time, orbits."""
        return float(np.sum(self.weights / self.rates))

    @property
    def std(self) -> float:
        """Standard deviation of the first-passage time, orbits."""
        second = float(np.sum(2.0 * self.weights / self.rates**2))
        return math.sqrt(max(second - self.mean**2, 0.0))

    def capped_mean(self, t: float) -> float:
        """E[min(T, t)] = int_0^t P(T > s) ds, orbits (what walks capped at t estimate)."""
        r = self.rates
        return float(np.sum(self.weights * -np.expm1(-r * t) / r))

    def quantile(self, p: float) -> float:
        """The time t (orbits) at which P(T <= t) = p."""
        from scipy.optimize import brentq

        hi = 1.0
        while self.survival(hi)[0] > 1 - p:
            hi *= 2.0
        return float(brentq(lambda t: self.survival(t)[0] - (1 - p), 0.0, hi, rtol=1e-8))


def diffusion_survival(
    omega,
    msq,
    omega0: float,
    omega_fission: float,
    lower: float,
    n_cells: int = 1200,
    lower_absorbing: bool = False,
) -> DiffusionSurvival:
    """Distribution of the first-passage time of the diffusion (see the module notes).

    Finite volumes on [lower, omega_fission] with the flux -(1/2) D dP/domega (reflecting
    at ``lower``, absorbing at ``omega_fission``); the generator is a symmetric tridiagonal
    matrix (the uniform density is stationary), diagonalised exactly, so
    P(T > t) = sum_k (1^T v_k) v_k[i0] exp(lambda_k t).
    With ``lower_absorbing`` the lower end absorbs too (fission at -omega_fission).
    ``omega0`` is a start spin (units of n) or a band (lo, hi) of starts uniform in spin:
    then v_k[i0] is averaged over the cells whose centres lie in the band (the cell of lo
    where none does).
    """
    from scipy.linalg import eigh_tridiagonal

    n_cells = check_count("n_cells", n_cells, minimum=16)
    w = np.asarray(omega, dtype=float)
    h = (omega_fission - lower) / n_cells
    centres = lower + (np.arange(n_cells) + 0.5) * h
    faces = lower + np.arange(1, n_cells + 1) * h  # the last face is the absorbing end
    dface = np.exp(np.interp(faces, w, np.log(np.maximum(msq, 1e-300))))
    c = 0.5 * dface / (h * h)
    diag = np.zeros(n_cells)
    diag[:-1] -= c[:-1]
    diag[1:] -= c[:-1]
    diag[-1] -= 2.0 * c[-1]  # P = 0 at the absorbing face, half a cell away
    if lower_absorbing:
        d_lo = math.exp(float(np.interp(lower, w, np.log(np.maximum(msq, 1e-300)))))
        diag[0] -= 2.0 * 0.5 * d_lo / (h * h)
    off = c[:-1]
    lam, vec = eigh_tridiagonal(diag, off)
    if np.ndim(omega0) == 0:
        i0 = int(np.clip(np.searchsorted(centres, omega0), 0, n_cells - 1))
        weights = vec.sum(axis=0) * vec[i0]
    else:
        b_lo, b_hi = (float(v) for v in omega0)
        sel = np.flatnonzero((centres >= b_lo) & (centres <= b_hi))
        if sel.size == 0:
            sel = np.array([int(np.clip(np.searchsorted(centres, b_lo), 0, n_cells - 1))])
        weights = vec.sum(axis=0) * vec[sel].mean(axis=0)
    order = np.argsort(-lam)
    return DiffusionSurvival(rates=-lam[order], weights=weights[order])


# ---------------------------------------------------------------- random-phase kick chain
def kick_chain_times(
    table,
    omega_fission: float,
    omega0: float = 0.0,
    *,
    lower: float,
    lower_absorbing: bool = False,
    n_chains: int = 20_000,
    n_max: int = 100_000,
    seed: int = 0,
    omega0_range: tuple[float, float] | None = None,
) -> WalkTimes:
    """First passage of the random-phase chain of exact kicks (Monte-Carlo), in orbits.

    Each orbit, omega' = omega + d(theta*, omega) with the pericentre phase theta* drawn
    uniform afresh: the Markov chain behind the Fokker-Planck diffusion, with the exact
    one-orbit kick distribution at each spin (bilinear in the table `kick.KickTable`) and
    no small-kick approximation, but also without the phase memory of the exact map (its
    islands and sticky layers).

    Parameters
    ----------
    table : spinmodel.breakup.kick.KickTable
        Kicks covering [lower, omega_fission].
    omega_fission : float
        Fission spin, units of n: |omega| >= omega_fission absorbs.
    omega0 : float
        Start spin, units of n (or ``omega0_range``: a band, starts uniform in it).
    lower : float
        The sea's lower wall, units of n: reflecting (the retrograde barrier, an invariant
        circle of the exact map), or with ``lower_absorbing`` the retrograde fission spin.
    n_chains, n_max, seed : int
        Chains, the orbit cap per chain, and the seed of the phases and starts.

    Returns
    -------
    WalkTimes
    """
    n_chains = check_count("n_chains", n_chains)
    n_max = check_count("n_max", n_max)
    w, d = np.asarray(table.omega), np.asarray(table.kick)
    if not (w[0] <= lower + 1e-9 * abs(lower) and w[-1] >= omega_fission * (1 - 1e-12)):
        raise ParameterError(
            f"kick table spans [{w[0]:.4g}, {w[-1]:.4g}] n; accepted: a "
            f"table covering [{lower:.4g}, {omega_fission:.4g}] n"
        )
    n_th = d.shape[1]
    rng = np.random.default_rng(seed)
    if omega0_range is not None:
        starts = rng.uniform(float(omega0_range[0]), float(omega0_range[1]), n_chains)
    else:
        starts = np.full(n_chains, float(omega0))
    om = starts.copy()
    times = np.full(n_chains, math.inf)
    done = np.abs(om) >= omega_fission
    times[done] = 0.0
    alive = np.flatnonzero(~done)
    for k in range(1, n_max + 1):
        if alive.size == 0:
            break
        x = om[alive]
        i = np.clip(np.searchsorted(w, x) - 1, 0, w.size - 2)
        tw = np.clip((x - w[i]) / (w[i + 1] - w[i]), 0.0, 1.0)
        u = rng.uniform(0.0, n_th, x.size)
        j = np.minimum(u.astype(np.int64), n_th - 1)
        tu = u - j
        j1 = (j + 1) % n_th  # theta* is periodic with period pi
        kick = (1 - tw) * ((1 - tu) * d[i, j] + tu * d[i, j1]) + tw * (
            (1 - tu) * d[i + 1, j] + tu * d[i + 1, j1]
        )
        x = x + kick
        if not lower_absorbing:
            x = np.where(x < lower, 2.0 * lower - x, x)  # no orbit crosses the barrier
        om[alive] = x
        hit = np.abs(x) >= omega_fission
        times[alive[hit]] = k
        alive = alive[~hit]
    return WalkTimes(
        times=times,
        n_max=n_max,
        omega0=math.nan if omega0_range is not None else float(omega0),
        omega_fission=float(omega_fission),
        seed=seed,
        starts=starts,
    )

"""Accuracy of the symplectic surrogate against the exact map, beside the bicubic
theta-star surrogate, and the cost per orbit of each compiled step."""

from __future__ import annotations

import math
import time

import numba as nb
import numpy as np
import xarray as xr

from .. import fast
from ..area import surrogate_det_minus_1, theta_star_step
from ..errors import ParameterError, check_count, check_real
from ..surrogates import ThetaStarSurrogate
from ..surrogates.theta_star import theta_star_update
from .kernels import symplectic_step
from .store import SymplecticSurrogate


@nb.njit(cache=True)
def _time_symplectic(C, n_w, n_p, w0, dw, theta, omega, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(theta.size):
            t1, w1, ok = symplectic_step(C, n_w, n_p, w0, dw, theta[k], omega[k])
            acc += w1
    return acc


@nb.njit(cache=True)
def _time_theta_star(P1, P2, n_w, n_p, w0, dw, method, theta, omega, reps):
    acc = 0.0
    for _ in range(reps):
        for k in range(theta.size):
            t1, new = theta_star_update(P1, P2, n_w, n_p, w0, dw, method, theta[k], omega[k])
            acc += new + 1e-30 * t1
    return acc


def _wrap_pi(x):
    """x reduced to [-pi/2, pi/2): angle errors modulo the body's half-turn symmetry."""
    return (x + math.pi / 2) % math.pi - math.pi / 2


def _stats(x) -> dict:
    x = np.abs(np.asarray(x, float))
    return {
        "max": float(x.max()),
        "p99": float(np.percentile(x, 99)),
        "median": float(np.median(x)),
    }


def accuracy_report(
    sym: SymplecticSurrogate,
    store_ds: xr.Dataset,
    *,
    omega_min=None,
    omega_max=None,
    points: int = 2000,
    seed: int = 0,
    tol: float = 1e-10,
    timing_points: int = 20000,
    timing_reps: int = 20,
) -> dict:
    """One-step errors against the exact map, beside the bicubic theta-star surrogate.

    Parameters
    ----------
    sym : SymplecticSurrogate
    store_ds : xarray.Dataset
        The theta-star store it was fitted to (the bicubic comparison).
    omega_min, omega_max : float, optional
        Band of random start spins, units of n; default the surrogate's valid range less
        2 n at each end.
    points : int
        Random off-node starts: theta_ap uniform in [0, 2 pi), omega uniform in the band.

    Returns
    -------
    dict
        ``symplectic`` and ``bicubic``: max/p99/median of |omega' error| (n) and of
        |theta' error| modulo pi (rad), plus |det J - 1|; ``cost``: seconds per orbit of
        each compiled step and their ratio; the band, points and seed.
    """
    points = check_count("points", points, minimum=10)
    lo = sym.omega_min + 2.0 if omega_min is None else check_real("omega_min", omega_min)
    hi = sym.omega_max - 2.0 if omega_max is None else check_real("omega_max", omega_max)
    if not sym.omega_min <= lo < hi <= sym.omega_max:
        raise ParameterError(
            f"band [{lo:g}, {hi:g}] n; accepted: within the surrogate's "
            f"[{sym.omega_min:g}, {sym.omega_max:g}] n"
        )
    rng = np.random.default_rng(seed)
    th = rng.uniform(0, 2 * math.pi, points)
    w = rng.uniform(lo, hi, points)
    t_ex, w_ex, _ = fast.map_nodes(th, w, sym.e, sym.sigma, tol=tol)
    t_s, w_s, ok = sym.step(th, w, raise_outside=False)
    sur = ThetaStarSurrogate(store_ds)
    t_b, w_b = theta_star_step(sur, th, w)
    dm1_s = sym.det_minus_1(th, w)
    dm1_b = surrogate_det_minus_1(sur, th, w)
    rep = {
        "band": (lo, hi),
        "points": points,
        "seed": seed,
        "failed_steps": int((~ok).sum()),
        "symplectic": {
            "omega": _stats((w_s - w_ex)[ok]),
            "theta_mod_pi": _stats(_wrap_pi(t_s - t_ex)[ok]),
            "det_minus_1": _stats(dm1_s[ok]),
        },
        "bicubic": {
            "omega": _stats(w_b - w_ex),
            "theta_mod_pi": _stats(_wrap_pi(t_b - t_ex)),
            "det_minus_1": _stats(dm1_b),
        },
    }
    # cost: the same random states, many passes, both compiled steps
    tp = rng.uniform(0, 2 * math.pi, timing_points)
    wp = rng.uniform(lo, hi, timing_points)
    args_b = tuple(sur.kernel_tables())
    _time_symplectic(*sym.kernel_args(), tp[:10], wp[:10], 1)
    _time_theta_star(*args_b, tp[:10], wp[:10], 1)
    t0 = time.perf_counter()
    _time_symplectic(*sym.kernel_args(), tp, wp, timing_reps)
    t_sym = (time.perf_counter() - t0) / (timing_points * timing_reps)
    t0 = time.perf_counter()
    _time_theta_star(*args_b, tp, wp, timing_reps)
    t_ts = (time.perf_counter() - t0) / (timing_points * timing_reps)
    rep["cost"] = {
        "symplectic_s_per_orbit": t_sym,
        "theta_star_s_per_orbit": t_ts,
        "ratio": t_sym / t_ts,
    }
    return rep


def format_report(rep: dict) -> str:
    """The accuracy report as a short plain-text table."""
    lines = [
        f"band {rep['band'][0]:g}..{rep['band'][1]:g} n, {rep['points']} random starts "
        f"(seed {rep['seed']}), failed symplectic steps: {rep['failed_steps']}",
        f"{'':12s}{'quantity':>16s}{'max':>11s}{'p99':>11s}{'median':>11s}",
    ]
    for name in ("symplectic", "bicubic"):
        for q, label in (
            ("omega", "|omega' err| n"),
            ("theta_mod_pi", "|theta' err| rad"),
            ("det_minus_1", "|det J - 1|"),
        ):
            s = rep[name][q]
            lines.append(
                f"{name:12s}{label:>16s}{s['max']:11.3e}{s['p99']:11.3e}{s['median']:11.3e}"
            )
    c = rep["cost"]
    lines.append(
        f"cost per orbit: symplectic {c['symplectic_s_per_orbit'] * 1e9:.1f} ns, "
        f"theta-star bicubic {c['theta_star_s_per_orbit'] * 1e9:.1f} ns "
        f"(ratio {c['ratio']:.2f})"
    )
    return "\n".join(lines)

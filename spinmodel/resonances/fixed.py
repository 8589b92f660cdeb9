"""Fixed points (resonances) of the spin model: Newton from a guess, and the paper's
update-amplitude criterion.

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..constants import PAPER_OMEGA0, PAPER_ORBITS, PAPER_THETA0
from ..errors import (
    ParameterError,
    check_count,
    check_real,
)
from ..model import SpinModel
from ..settings import IntegratorSettings
from .common import DEFAULT_ABSTOL, MAX_JUMP, MAX_PERIOD, OMEGA_LIMIT, FixedPointError, Resonance
from .islands import island_half_width
from .points import _map_many, exact_step, solve_periodic_point


def criterion_agreement(points: Sequence[Resonance]) -> tuple[int, int]:
    """(agreeing, total) restoring roots where elliptic <=> Omega < n/pi."""
    rest = [p for p in points if p.restoring]
    return sum((p.kind == "elliptic") == p.paper_criterion for p in rest), len(rest)


def _check_guess(theta0, omega0):
    theta0 = check_real("theta0", theta0)
    omega0 = check_real("omega0", omega0, lo=-OMEGA_LIMIT, hi=OMEGA_LIMIT)
    return theta0, omega0


def estimate_half_turns(model: SpinModel, theta0: float, omega0: float, period: int = 1) -> int:
    """m = round((theta_k - theta_0)/pi) after k orbits from the guess (fast engine)."""
    th, w = float(theta0), float(omega0)
    for _ in range(period):
        t1, w1 = _map_many(model, th, w)
        th, w = float(t1[0]), float(w1[0])
    return int(round((th - theta0) / math.pi))


def find_fixed_point(
    model: SpinModel,
    theta0: float = PAPER_THETA0,
    omega0: float = PAPER_OMEGA0,
    *,
    period: int = 1,
    half_turns: int | None = None,
    settings: IntegratorSettings | None = None,
    solver: str = "newton",
    abstol: float = DEFAULT_ABSTOL,
    max_iter: int = 20,
    max_jump: float = MAX_JUMP,
    amplitude: bool = True,
    island: bool = True,
    island_orbits: int = PAPER_ORBITS,
) -> Resonance:
    """Newton-refine a resonance of the exact map from a guess, with its stability.

    Parameters
    ----------
    model : SpinModel
    theta0 : float
        Guess of the aphelion angle, rad from pericentre (default: the paper's Fig. 6 start).
    omega0 : float
        Guess of the aphelion spin, units of n, |omega0| < 20000.
    period : int
        k in [1, 12].
    half_turns : int, optional
        m; default round((theta_k - theta0)/pi) after k orbits from the guess.
    settings : IntegratorSettings, optional
        CVODES settings of the Newton solve and monodromy.
    solver : {"newton", "kinsol"}
    abstol : float
        Stopping tolerance on max |G| (rad / n); keep it above the noise floor (~1e-9).
    max_iter : int
    max_jump : float
        Largest accepted |omega - omega0| of the result, units of n.
    amplitude : bool
        Also compute the paper's Omega (fast engine, 65 orbits).
    island : bool
        Also estimate the island half-width of an elliptic point (fast engine).
    island_orbits : int
        Orbits each trial start of the island estimate must stay trapped.

    Returns
    -------
    Resonance
        A `PeriodicOrbit` of the exact map (``theta``, ``omega``, ``half_turns``, ...);
        a period-k result holds the k points of its cycle.

    Raises
    ------
    ParameterError
        Bad guess, period or half_turns.
    FixedPointError
        Newton did not converge or left the neighbourhood of the guess.
    """
    if not isinstance(model, SpinModel):
        raise ParameterError(f"model={model!r} is not a SpinModel")
    theta0, omega0 = _check_guess(theta0, omega0)
    period = check_count("period", period, minimum=1)
    if period > MAX_PERIOD:
        raise ParameterError(
            f"period={period} is out of range; accepted: an integer in [1, {MAX_PERIOD}]"
        )
    max_jump = check_real("max_jump", max_jump, lo=0.0)
    if half_turns is None:
        half_turns = estimate_half_turns(model, theta0, omega0, period)
    else:
        half_turns = check_count("half_turns", half_turns, minimum=-(10**9))
        expected = 2 * period * omega0
        if abs(half_turns - expected) > 2 * period * max(1.0, 0.05 * abs(omega0)):
            raise ParameterError(
                f"half_turns={half_turns} is inconsistent with omega0={omega0} and "
                f"period={period}; accepted: about 2 k omega0 = {expected:.0f}"
            )
    shift = (half_turns * math.pi, 0.0)
    pp = solve_periodic_point(
        exact_step(settings),
        (theta0, omega0),
        period=period,
        shift=shift,
        params=(model.p,),
        solver=solver,
        abstol=abstol,
        max_iter=max_iter,
        angle_period=math.pi,
    )
    theta, omega = pp.x
    if abs(omega - omega0) > max_jump:
        raise FixedPointError(
            f"Newton from (theta0={theta0}, omega0={omega0}) converged to omega={omega:.6f}, "
            f"{abs(omega - omega0):.3g} n from the guess (> max_jump {max_jump} n: another "
            f"resonance); residual {pp.residual:.3g}; give a closer guess or half_turns",
            pp.residual,
        )
    fp = Resonance(
        points=pp.points,
        period=period,
        winding=half_turns,
        monodromy=pp.monodromy,
        residual=pp.residual,
        stability=pp.stability,
        symmetric=False,
        iterations=pp.iterations,
        method="casadi",
    )
    return _decorate(model, fp, amplitude=amplitude, island=island, island_orbits=island_orbits)


def _decorate(
    model, fp: Resonance, *, amplitude: bool, island: bool, island_orbits: int
) -> Resonance:
    Om = update_amplitude(model, fp.theta, fp.omega) if amplitude else math.nan
    isl = (
        island_half_width(model, fp, orbits=island_orbits)
        if island and fp.kind == "elliptic"
        else math.nan
    )
    return replace(fp, Omega=Om, island=isl)


# ---------------------------------------------------------------- paper criterion
def update_amplitude(
    model: SpinModel, theta, omega, *, width: float = 1.0, samples: int = 65
) -> np.ndarray | float:
    """The paper's local amplitude Omega of the spin update near (theta, omega).

    Parameters
    ----------
    theta : float or array_like
        Aphelion angle, rad (held fixed).
    omega : float or array_like
        Centre spin, units of n.
    width : float
        Width of the omega window, units of n (default 1 n: one full period of the update
        in omega at fixed aphelion angle, since theta* = theta + pi omega).
    samples : int
        Orbits per point (fast engine, else CVODES).

    Returns
    -------
    float or numpy.ndarray
        Omega = (max - min)/2 of d_omega(theta, omega') = omega'' - omega' over
        omega' in [omega - width/2, omega + width/2], units of n.

    Notes
    -----
    The paper writes d_omega(x0, y0 + delta) = Omega sin(2 pi delta / n) at fixed x = x0
    and asks Omega < n/pi for the root with the restoring sign.
    """
    samples = check_count("samples", samples, minimum=3)
    width = check_real("width", width, lo=0.0)
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    theta, omega = np.broadcast_arrays(theta, omega)
    off = np.linspace(-width / 2, width / 2, samples)
    W = omega[:, None] + off[None, :]
    T = np.broadcast_to(theta[:, None], W.shape)
    _, w1 = _map_many(model, T.ravel(), W.ravel())
    d = w1.reshape(W.shape) - W
    amp = 0.5 * (d.max(axis=1) - d.min(axis=1))
    return float(amp[0]) if amp.size == 1 else amp

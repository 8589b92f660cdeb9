"""Periodic points of any map given as a CasADi Function (Newton by casadi.rootfinder)
and the exact one-orbit step of the spin model as such a Function.

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import casadi as ca
import numpy as np

from .. import fast
from ..aphelion import AphelionMap
from ..casadi_quiet import quietly
from ..errors import (
    IntegrationError,
    ParameterError,
    check_count,
    check_real,
)
from ..model import SpinModel, integrator
from ..portrait.periodic import PeriodicOrbit, classify
from ..settings import IntegratorSettings, default_settings
from .common import (
    DEFAULT_ABSTOL,
    FAST_SCAN_TOL,
    MAX_PERIOD,
    PARABOLIC_TOL,
    DeprecatedRecord,
    FixedPointError,
    warn_deprecated,
)


class PeriodicPoint(metaclass=DeprecatedRecord):
    """Deprecated alias of `PeriodicOrbit`, kept for one release (calling it warns).

    `solve_periodic_point` returns a `PeriodicOrbit`, whose ``x`` (= ``points[0]``),
    ``monodromy``, ``residual``, ``iterations`` and ``stability`` are what a
    PeriodicPoint had. ``PeriodicPoint(x, monodromy, residual, iterations, stability)``
    warns and builds a period-1 orbit of winding 0; ``isinstance(o, PeriodicPoint)`` is
    ``isinstance(o, PeriodicOrbit)``.
    """

    replaced_by = PeriodicOrbit

    def __new__(cls, x, monodromy, residual, iterations, stability) -> PeriodicOrbit:
        warn_deprecated(
            "spinmodel.resonance.PeriodicPoint", "spinmodel.portrait.periodic.PeriodicOrbit"
        )
        return PeriodicOrbit(
            points=(tuple(float(v) for v in x),),
            period=1,
            winding=0,
            monodromy=monodromy,
            residual=residual,
            stability=stability,
            symmetric=False,
            iterations=iterations,
        )


@functools.cache
def _cycle_functions(step: ca.Function, period: int, solver: str, abstol: float, max_iter: int):
    """G(x, params..., shift), M(x, params...), Phi^k(x, params...) and the rootfinder."""
    n = step.size1_in(0)
    x = ca.MX.sym("x", n)
    params = [ca.MX.sym(step.name_in(i), step.sparsity_in(i)) for i in range(1, step.n_in())]
    shift = ca.MX.sym("shift", n)
    y = x
    for _ in range(period):
        y = step(y, *params)
    names = ["x"] + [step.name_in(i) for i in range(1, step.n_in())]
    G = ca.Function(
        "cycle_residual", [x, *params, shift], [y - x - shift], names + ["shift"], ["g"]
    )
    M = ca.Function("monodromy", [x, *params], [ca.jacobian(y, x)], names, ["M"])
    P = ca.Function("cycle_map", [x, *params], [y], names, ["y"])
    opts = {"abstol": abstol, "max_iter": max_iter, "error_on_fail": False}
    if solver == "newton":
        # The step test would stop early on an ill-conditioned residual: rely on |G|.
        opts["abstolStep"] = 0.0
    rf = ca.rootfinder("cycle_rootfinder", solver, G, opts)
    return G, M, P, rf


def solve_periodic_point(
    step: ca.Function,
    x0: Sequence[float],
    *,
    period: int = 1,
    shift: Sequence[float] | None = None,
    params: Sequence = (),
    solver: str = "newton",
    abstol: float = DEFAULT_ABSTOL,
    max_iter: int = 20,
    parabolic_tol: float = PARABOLIC_TOL,
    angle_period: float | None = None,
) -> PeriodicOrbit:
    """Newton solve of Phi^k(x) = x + shift for any map given as a CasADi Function.

    Parameters
    ----------
    step : casadi.Function
        One application of the map, ``step(x, *params) -> x'``; its first input and output
        are the state. Its Jacobian is whatever CasADi derives (for an integrator: the
        forward sensitivities).
    x0 : sequence of float
        Initial guess.
    period : int
        k >= 1.
    shift : sequence of float, optional
        Lattice shift after k steps (default zero), e.g. (m pi, 0).
    params : sequence
        Further inputs of ``step`` (held fixed).
    solver : {"newton", "kinsol"}
        CasADi rootfinder plugin.
    abstol : float
        Stopping tolerance on max |G|; keep it above the map's noise floor.
    max_iter : int
        Most Newton iterations.
    angle_period : float, optional
        L, the period of the map in x[0] (pi for the spin map): the orbit's ``winding``
        is then shift[0] / L and its images x_1 .. x_{k-1} have the angle reduced to
        [0, L). Without it the lattice is unknown: ``winding`` is 0 and the images are
        kept lifted.

    Returns
    -------
    PeriodicOrbit
        ``points[0]`` (``x``) the converged point as Newton returned it, ``points[1:]``
        its images under ``step`` (k - 1 more evaluations), ``monodromy``, ``residual``,
        ``iterations``, ``stability``; ``symmetric`` False, ``symmetry`` "" (not
        classified).

    Raises
    ------
    FixedPointError
        No convergence; the message and ``.residual`` carry the last residual.
    """
    period = check_count("period", period, minimum=1)
    if period > MAX_PERIOD:
        raise ParameterError(
            f"period={period} is out of range; accepted: an integer in [1, {MAX_PERIOD}]"
        )
    if solver not in ("newton", "kinsol"):
        raise ParameterError(f"solver={solver!r} is unknown; accepted: 'newton', 'kinsol'")
    abstol = check_real("abstol", abstol, lo=0.0, hi=1.0)
    max_iter = check_count("max_iter", max_iter, minimum=1)
    n = step.size1_in(0)
    x0 = np.asarray(x0, dtype=float).ravel()
    if x0.size != n or not np.all(np.isfinite(x0)):
        raise ParameterError(f"x0={x0.tolist()!r} is not {n} finite numbers")
    shift = np.zeros(n) if shift is None else np.asarray(shift, dtype=float).ravel()
    G, M, _, rf = _cycle_functions(step, period, solver, abstol, max_iter)
    where = f"Newton from x0={x0.tolist()} (period {period})"
    try:
        # CasADi prints the inputs of every nested Function that fails: kept off the screen
        with quietly(where):
            g = np.asarray(G(x0, *params, shift), dtype=float).ravel()
            if np.all(np.isfinite(g)) and np.max(np.abs(g)) <= abstol:
                # Already converged (e.g. a root polished by the fast engine): Newton would
                # stop at once, after paying for a Jacobian the monodromy below recomputes.
                x, stats = x0, {"success": True, "iter_count": 0}
            else:
                x = np.asarray(rf(x0, *params, shift), dtype=float).ravel()
                stats = rf.stats()
                g = np.asarray(G(x, *params, shift), dtype=float).ravel()
    except IntegrationError:
        raise
    except RuntimeError as exc:
        raise FixedPointError(
            f"Newton from x0={x0.tolist()} (period {period}) failed inside the map: "
            f"{str(exc).splitlines()[-1]}; last residual unknown"
        ) from None
    residual = float(np.max(np.abs(g))) if np.all(np.isfinite(g)) else math.nan
    iterations = int(stats.get("iter_count", -1))
    if not (stats.get("success", False) and residual <= abstol):
        raise FixedPointError(
            f"Newton from x0={x0.tolist()} (period {period}) did not converge in "
            f"{iterations if iterations >= 0 else max_iter} iterations: last residual "
            f"{residual:.3g} > abstol {abstol:.3g} at x={x.tolist()}",
            residual,
        )
    try:
        with quietly(f"monodromy at x={x.tolist()}"):
            Mx = np.asarray(M(x, *params), dtype=float)
    except IntegrationError:
        raise
    except RuntimeError as exc:
        raise IntegrationError(
            f"monodromy at x={x.tolist()} failed: {str(exc).splitlines()[-1]}"
        ) from None
    return PeriodicOrbit(
        points=_cycle(step, x, params, period, angle_period),
        period=period,
        winding=0 if angle_period is None else int(round(shift[0] / angle_period)),
        monodromy=tuple(tuple(float(v) for v in row) for row in Mx),
        residual=residual,
        stability=classify(Mx, parabolic_tol),
        symmetric=False,
        iterations=iterations,
    )


def _cycle(step, x, params, period: int, angle_period: float | None) -> tuple:
    """x and its k - 1 images under ``step`` (angle reduced to [0, L) when L is known)."""
    pts = [tuple(float(v) for v in x)]
    y = x
    for _ in range(period - 1):
        try:
            with quietly(f"the cycle from x={x.tolist()}"):
                y = np.asarray(step(y, *params), dtype=float).ravel()
        except IntegrationError:
            raise
        except RuntimeError as exc:
            raise IntegrationError(
                f"the cycle from x={x.tolist()} failed: {str(exc).splitlines()[-1]}"
            ) from None
        p = y.copy()
        if angle_period is not None:
            p[0] -= angle_period * math.floor(p[0] / angle_period)
        pts.append(tuple(float(v) for v in p))
    return tuple(pts)


# ---------------------------------------------------------------- the spin model
@functools.cache
def exact_step(settings: IntegratorSettings | None = None) -> ca.Function:
    """The exact aphelion map as a CasADi Function ``step(x, p) -> x'`` (CVODES or IDAS).

    Parameters
    ----------
    settings : IntegratorSettings, optional
        CVODES or IDAS settings (default `default_settings("cvodes")`).

    Returns
    -------
    casadi.Function
        x = [theta (rad), omega (n)], p = [e, sigma]; its Jacobian uses the integrator's
        forward sensitivities.
    """
    settings = settings or default_settings("cvodes")
    if settings.method not in ("cvodes", "idas"):
        raise ParameterError(
            f"settings.method={settings.method!r}; accepted: 'cvodes' or "
            "'idas' (the finder differentiates through their sensitivities)"
        )
    F = integrator(settings)
    x = ca.MX.sym("x", 2)
    p = ca.MX.sym("p", 2)
    # IDAS integrates the time DAE with the eccentric anomaly as algebraic state z,
    # started at aphelion (E = -pi), as in spinmodel.model.sensitivity_functions.
    args = {"x0": x, "p": p, **({"z0": -math.pi} if settings.method == "idas" else {})}
    xf = F(**args)["xf"]
    return ca.Function(
        "aphelion_step", [x, p], [xf[:, -1] if xf.size2() > 1 else xf], ["x", "p"], ["xf"]
    )


def _map_many(model: SpinModel, theta, omega, tol: float = FAST_SCAN_TOL):
    """One orbit for many nodes (compiled engine); broadcast shape of the inputs."""
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    theta, omega = np.broadcast_arrays(theta, omega)
    res = fast.one_orbit(theta.ravel(), omega.ravel(), model.e, model.sigma, tol=tol)
    return res.theta.reshape(theta.shape), res.omega.reshape(theta.shape)


def _jacobian_many(model: SpinModel, theta, omega, tol: float = FAST_SCAN_TOL):
    """2x2 Jacobians for many nodes (compiled engine), shape (n, 2, 2)."""
    theta = np.atleast_1d(np.asarray(theta, dtype=float))
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    return fast.one_orbit_jacobian(theta, omega, model.e, model.sigma, tol=tol).jacobian


def _iterate(model: SpinModel, theta0: float, omega0: float, orbits: int, backend: str = "fast"):
    amap = AphelionMap(
        model, backend=backend, **({"tol": FAST_SCAN_TOL} if backend == "fast" else {})
    )
    return amap.iterate(theta0, omega0, orbits)

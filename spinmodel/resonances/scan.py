"""Scans for symmetric fixed points on the symmetry lines (bracketed by the engine).

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..errors import (
    ParameterError,
    check_real,
)
from ..model import SpinModel
from ..portrait.periodic import classify
from ..roots import illinois
from ..settings import IntegratorSettings
from .common import DEFAULT_ABSTOL, OMEGA_LIMIT, FixedPointError, Resonance
from .fixed import find_fixed_point, update_amplitude
from .islands import island_half_widths
from .points import _jacobian_many, _map_many


# ---------------------------------------------------------------- scans
def _bracket_roots(f, a, b, fa, fb, iterations: int = 30, xtol: float = 1e-12):
    """`spinmodel.roots.illinois` with the resonance scans' rule ("ordered")."""
    return illinois(f, a, b, fa, fb, iterations=iterations, xtol=xtol, rule="ordered")


def scan_fixed_points(
    model: SpinModel,
    omega_min: float,
    omega_max: float,
    *,
    step: float = 0.01,
    lines: Sequence[float] = (0.0, math.pi / 2),
    refine: str = "casadi",
    settings: IntegratorSettings | None = None,
    abstol: float = DEFAULT_ABSTOL,
    island: bool = True,
    island_orbits: int = 100,
    period_tol: float = 1e-6,
    progress=None,
    on_start=None,
) -> list[Resonance]:
    """All symmetric period-1 resonances with omega in [omega_min, omega_max].

    Parameters
    ----------
    model : SpinModel
    omega_min, omega_max : float
        Band of aphelion spin, units of n.
    step : float
        Grid spacing in omega for bracketing, units of n (roots are ~1/2 n apart; keep it
        well below that).
    lines : sequence of float
        Symmetry lines theta_s (rad) searched at aphelion.
    refine : {"casadi", "fast"}
        "casadi": CasADi Newton + CVODES monodromy from each bracketed root (about 1-4 s a
        point at 1000 n); "fast": keep the fast-engine root and variational Jacobian.
    island : bool
        Estimate the island half-width of each elliptic point (``island_orbits`` orbits
        per trial start).
    period_tol : float
        |omega' - omega| (n) below which a root on a line is period 1 (not period 2).
    progress : callable, optional
        Called with 1 after each point is refined.
    on_start : callable, optional
        Called with no argument once the parameters are checked, before any work.

    Returns
    -------
    list of Resonance
        Sorted by omega; each on Fix(I0) (``symmetry`` "I0").
    """
    omega_min = check_real("omega_min", omega_min, lo=-OMEGA_LIMIT, hi=OMEGA_LIMIT)
    omega_max = check_real("omega_max", omega_max, lo=-OMEGA_LIMIT, hi=OMEGA_LIMIT)
    if omega_max <= omega_min:
        raise ParameterError(
            f"omega_max={omega_max} is not above omega_min={omega_min}; "
            "accepted: omega_min < omega_max"
        )
    step = check_real("step", step, lo=0.0, hi=0.25)
    if refine not in ("casadi", "fast"):
        raise ParameterError(f"refine={refine!r} is unknown; accepted: 'casadi', 'fast'")
    if on_start is not None:
        on_start()
    grid = np.arange(omega_min, omega_max + step / 2, step)
    points: list[Resonance] = []
    for s in lines:
        s = float(s)

        def g(w, s=s):
            t1, _ = _map_many(model, np.full(np.shape(w), s), w)
            return np.sin(t1 - s)

        gv = g(grid)
        idx = np.flatnonzero(np.sign(gv[:-1]) * np.sign(gv[1:]) < 0)
        if idx.size == 0:
            continue
        roots = _bracket_roots(g, grid[idx], grid[idx + 1], gv[idx], gv[idx + 1])
        t1, w1 = _map_many(model, np.full(roots.shape, s), roots)
        keep = np.abs(w1 - roots) < period_tol
        roots, t1, w1 = roots[keep], t1[keep], w1[keep]
        if roots.size == 0:
            continue
        m = np.rint((t1 - s) / math.pi).astype(int)
        jac = _jacobian_many(model, np.full(roots.shape, s), roots)
        amp = np.atleast_1d(update_amplitude(model, np.full(roots.shape, s), roots))
        for j in range(roots.size):
            res = max(abs(t1[j] - s - m[j] * math.pi), abs(w1[j] - roots[j]))
            fp = Resonance.from_point(
                theta=s,
                omega=float(roots[j]),
                period=1,
                half_turns=int(m[j]),
                residual=float(res),
                iterations=0,
                monodromy=tuple(tuple(float(v) for v in r) for r in jac[j]),
                stability=classify(jac[j]),
                Omega=float(amp[j]),
                method="fast",
                symmetry="I0",
            )
            if refine == "casadi":
                try:
                    fp2 = find_fixed_point(
                        model,
                        s,
                        float(roots[j]),
                        half_turns=int(m[j]),
                        settings=settings,
                        abstol=abstol,
                        amplitude=False,
                        island=False,
                    )
                    fp = replace(fp2, Omega=fp.Omega, symmetric=True, symmetry="I0")
                except FixedPointError:
                    # Keep the fast root; its method says it was not refined.
                    fp = replace(fp, method="fast-unrefined")
            points.append(fp)
            if progress is not None:
                progress(1)
    if island and points:
        widths = island_half_widths(model, points, orbits=island_orbits)
        points = [replace(p, island=float(wd)) for p, wd in zip(points, widths, strict=True)]
    points.sort(key=lambda p: (p.omega, p.theta))
    return points

"""Island half-widths around elliptic fixed points, by trapped orbits.

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..constants import PAPER_ORBITS
from ..errors import (
    ParameterError,
    check_count,
)
from ..model import SpinModel
from .common import ISLAND_BAND, ISLAND_THETA, Resonance
from .points import _map_many


# ---------------------------------------------------------------- islands
def _trapped(model, fps: Sequence[Resonance], idx, omega0, orbits: int) -> np.ndarray:
    """Do the cycles from (theta_fp, omega0) stay in the island band for ``orbits`` cycles?

    ``idx[i]`` is the fixed point of start i; all starts are advanced together.
    """
    period = fps[0].period
    th = np.array([fps[i].theta for i in idx], dtype=float)
    ref = th.copy()
    w = np.asarray(omega0, dtype=float).copy()
    w_fp = np.array([fps[i].omega for i in idx], dtype=float)
    dm = np.array([fps[i].half_turns for i in idx], dtype=float) * math.pi
    ok = np.ones(th.shape, dtype=bool)
    for _ in range(orbits):
        live = np.flatnonzero(ok)
        if live.size == 0:
            break
        t1, w1 = th[live], w[live]
        for _ in range(period):
            t1, w1 = _map_many(model, t1, w1)
        ref[live] += dm[live]
        dth = np.mod(t1 - ref[live] + math.pi / 2, math.pi) - math.pi / 2
        good = (np.abs(w1 - w_fp[live]) < ISLAND_BAND) & (np.abs(dth) < ISLAND_THETA)
        ok[live] = good & np.isfinite(w1)
        # Re-centre theta on the reference (the map has period pi in theta) against rounding.
        th[live] = ref[live] + dth
        w[live] = w1
    return ok


def island_half_widths(
    model: SpinModel, fps: Sequence[Resonance], *, orbits: int = PAPER_ORBITS, bisections: int = 7
) -> np.ndarray:
    """Half-width along omega of the stable island around each elliptic point, units of n.

    Starts (theta_fp, omega_fp +- delta) are iterated ``orbits`` cycles with the fast
    engine; a start counts as trapped if every cycle stays within |omega - omega_fp| <
    0.25 n (half the spacing of neighbouring resonances) and |theta offset mod pi| <
    0.45 pi. delta is bisected in [0, 0.25 n] on both sides at once (all points advanced
    together); the smaller side's largest trapped delta is returned. It is an estimate:
    bisection assumes one boundary, and a sticky chaotic layer can hold an orbit longer
    than ``orbits``, so the value shrinks slowly as ``orbits`` grows.

    Parameters
    ----------
    fps : sequence of Resonance
        Points of one period.
    orbits : int
        Cycles each trial start must stay trapped.
    bisections : int
        Bisection steps (resolution 0.25 n / 2^bisections).

    Returns
    -------
    numpy.ndarray
        One value per point: NaN for a non-elliptic point, 0.25 n if the whole band holds.
    """
    orbits = check_count("orbits", orbits, minimum=1)
    bisections = check_count("bisections", bisections, minimum=0)
    out = np.full(len(fps), np.nan)
    ell = [i for i, p in enumerate(fps) if p.kind == "elliptic"]
    if not ell:
        return out
    if len({fps[i].period for i in ell}) != 1:
        raise ParameterError("island_half_widths takes points of one period at a time")
    idx = np.repeat(np.asarray(ell), 2)
    sign = np.tile([1.0, -1.0], len(ell))
    w_fp = np.array([fps[i].omega for i in idx])
    lo = np.zeros(idx.size)
    hi = np.full(idx.size, ISLAND_BAND)
    full = _trapped(model, fps, idx, w_fp + sign * ISLAND_BAND * 0.999, orbits)
    lo[full] = hi[full]
    for _ in range(bisections):
        todo = np.flatnonzero(hi - lo > 0)
        if todo.size == 0:
            break
        mid = 0.5 * (lo[todo] + hi[todo])
        ok = _trapped(model, fps, idx[todo], w_fp[todo] + sign[todo] * mid, orbits)
        lo[todo] = np.where(ok, mid, lo[todo])
        hi[todo] = np.where(ok, hi[todo], mid)
    out[ell] = lo.reshape(-1, 2).min(axis=1)
    return out


def island_half_width(
    model: SpinModel, fp: Resonance, *, orbits: int = PAPER_ORBITS, bisections: int = 7
) -> float:
    """`island_half_widths` of one point (NaN unless elliptic)."""
    return float(island_half_widths(model, [fp], orbits=orbits, bisections=bisections)[0])

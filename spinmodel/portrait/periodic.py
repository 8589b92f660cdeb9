"""Periodic orbits of any reversible area-preserving map of the cylinder (generic, numpy).

The map is given by two vectorised callables (independent of the spin model)::

    advance(X) -> X'            X, X' of shape (n, 2): one step, no Jacobian (cheap)
    step(X) -> (X', J)          J of shape (n, 2, 2): one step with its Jacobian

with component 0 an angle of period ``angle_period`` (L) and component 1 the action. The
returned angle is *lifted* (not reduced): X'[:, 0] - X[:, 0] is the true advance, so that
the winding of an orbit is known. A reversor I0 (an involution with Phi^-1 = I0 Phi I0,
vectorised, acting on reduced states) makes Phi = I1 I0 with I1 = Phi I0 a second
involution.

Symmetric orbits (Greene 1979; De Vogelaere 1958). Start on Fix(I0), x_0 = I0 x_0. Then
I0 x_i = x_{-i}, and

* period k = 2j: x_j lies on Fix(I0) again (I0 x_j = x_j), and conversely x_0, x_j on
  Fix(I0) imply x_{2j} = x_0 (mod the lattice);
* period k = 2j + 1: I0 x_j = x_{j+1}, i.e. x_j lies on Fix(I0 Phi): Phi(x_j) = I0(x_j).

So one scalar equation in the position s along the line suffices: component 0 of
I0(x_j) - x_j (even k) or of Phi(x_j) - I0(x_j) (odd k), reduced modulo L. For the odd
case the scalar equation can have roots off Fix(I0 Phi) where the map has no twist, so
every root is checked by the full closure |Phi^k(x_0) - x_0 - (m L, 0)| and spurious roots
are dropped. Asymmetric orbits: 2-D Newton on G(x) = Phi^k(x) - x - (m L, 0), with
dG/dx = M - I from the monodromy matrix M (product of the one-step Jacobians along the
orbit).

Rotation number: nu = m / k, where m is the number of lattice periods L the angle advances
over one period (the lifted advance (x_k - x_0)/(k L)). For the aphelion map of the spin
model the angle is theta with L = pi (the half-turn symmetry), so nu = lim (theta_k -
theta_0)/(k pi) ~ 2 <omega>/n; for the standard map x' = x + y', y' = y + K sin x the angle
is x with L = 2 pi and nu = <y>/(2 pi).

Stability: Greene's residue R = (2 - tr M)/4; elliptic 0 < R < 1, hyperbolic R < 0,
reflection hyperbolic R > 1, parabolic |tr M| = 2 (within a tolerance).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SpinModelError, check_count

__all__ = [
    "PARABOLIC_TOL",
    "PeriodicOrbit",
    "PeriodicOrbitError",
    "ReversibleMap",
    "Stability",
    "classify",
    "find_symmetric_orbits",
    "monodromy",
    "refine_orbit",
    "standard_map",
]

#: |tr M| within this of 2 counts as parabolic.
PARABOLIC_TOL = 1e-6


class PeriodicOrbitError(SpinModelError, ArithmeticError):
    """Newton did not converge to a periodic orbit (message carries the last residual)."""

    def __init__(self, message: str, residual: float = math.nan) -> None:
        super().__init__(message)
        self.residual = residual


# ---------------------------------------------------------------- stability
@dataclass(frozen=True)
class Stability:
    """Linear stability of a periodic point from its monodromy matrix.

    Attributes
    ----------
    trace, determinant : float
        Of the monodromy matrix M (det M = 1 for an area-preserving map).
    eigenvalues : tuple of complex
        The two eigenvalues of M, the one of larger modulus (or positive imaginary part) first.
    residue : float
        Greene's residue R = (2 - tr M)/4.
    kind : {"elliptic", "hyperbolic", "parabolic"}
        "hyperbolic" includes reflection hyperbolic (tr < -2, R > 1).
    rotation_number : float
        arccos(tr/2)/(2 pi) per period for an elliptic point (in (0, 1/2)), NaN otherwise.
    """

    trace: float
    determinant: float
    eigenvalues: tuple[complex, complex]
    residue: float
    kind: str
    rotation_number: float

    @property
    def multiplier(self) -> float:
        """Largest |eigenvalue|: the growth factor per period of the unstable direction."""
        return float(max(abs(v) for v in self.eigenvalues))

    @property
    def reflection(self) -> bool:
        """tr M < -2 (R > 1): hyperbolic with reflection (negative multipliers)."""
        return bool(self.trace < -2.0 and self.kind == "hyperbolic")


def classify(monodromy, parabolic_tol: float = PARABOLIC_TOL) -> Stability:
    """Classify a periodic point of a 2-D area-preserving map from its monodromy matrix.

    Parameters
    ----------
    monodromy : array_like, shape (2, 2)
        d Phi^k / dx at the point.
    parabolic_tol : float
        |tr M| - 2 within this counts as parabolic.

    Returns
    -------
    Stability

    Notes
    -----
    R = (2 - tr M)/4; elliptic for 0 < R < 1, hyperbolic for R < 0 (tr > 2, positive
    multipliers) or R > 1 (tr < -2, reflection hyperbolic), parabolic at |tr| = 2.
    """
    M = np.asarray(monodromy, dtype=float)
    if M.shape != (2, 2) or not np.all(np.isfinite(M)):
        raise ParameterError(
            f"monodromy of shape {M.shape} with non-finite entries or not 2x2; "
            "accepted: a finite 2x2 matrix"
        )
    tr = float(np.trace(M))
    det = float(np.linalg.det(M))
    ev = np.linalg.eigvals(M).astype(complex)
    ev = tuple(sorted(ev, key=lambda z: (-abs(z), -z.imag)))
    if abs(abs(tr) - 2.0) <= parabolic_tol:
        kind = "parabolic"
    elif abs(tr) < 2.0:
        kind = "elliptic"
    else:
        kind = "hyperbolic"
    nu = math.acos(tr / 2.0) / (2 * math.pi) if kind == "elliptic" else math.nan
    return Stability(
        trace=tr,
        determinant=det,
        eigenvalues=(complex(ev[0]), complex(ev[1])),
        residue=(2.0 - tr) / 4.0,
        kind=kind,
        rotation_number=nu,
    )


# ---------------------------------------------------------------- the map
@dataclass(frozen=True)
class ReversibleMap:
    """A reversible area-preserving map of the cylinder, as vectorised callables.

    Attributes
    ----------
    advance : callable
        ``advance(X) -> X'`` for X of shape (n, 2); the angle (component 0) is returned
        lifted (not reduced modulo ``angle_period``).
    step : callable
        ``step(X) -> (X', J)``, J of shape (n, 2, 2) (rows: outputs, columns: inputs).
    reversor : callable
        ``reversor(X) -> I0 X``, an involution with Phi^-1 = I0 Phi I0.
    angle_period : float
        L: the map commutes with (x, y) -> (x + L, y).
    name : str
        For messages.
    """

    advance: Callable[[np.ndarray], np.ndarray]
    step: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    reversor: Callable[[np.ndarray], np.ndarray]
    angle_period: float
    name: str = "map"

    def wrap(self, v):
        """v reduced to [-L/2, L/2)."""
        L = self.angle_period
        return v - L * np.floor(v / L + 0.5)


def standard_map(K: float) -> ReversibleMap:
    """Chirikov's standard map x' = x + y', y' = y + K sin x (L = 2 pi).

    Reversor I0(x, y) = (-x, y + K sin x); Fix(I0) = {x = 0} and {x = pi} (mod 2 pi).
    The fixed point (pi, 0) has tr M = 2 - K (elliptic for 0 < K < 4), (0, 0) has 2 + K.
    """
    K = float(K)

    def advance(X):
        X = np.asarray(X, dtype=float)
        y1 = X[:, 1] + K * np.sin(X[:, 0])
        return np.column_stack([X[:, 0] + y1, y1])

    def step(X):
        X = np.asarray(X, dtype=float)
        c = K * np.cos(X[:, 0])
        J = np.empty((X.shape[0], 2, 2))
        J[:, 0, 0] = 1.0 + c
        J[:, 0, 1] = 1.0
        J[:, 1, 0] = c
        J[:, 1, 1] = 1.0
        return advance(X), J

    def reversor(X):
        X = np.asarray(X, dtype=float)
        return np.column_stack([-X[:, 0], X[:, 1] + K * np.sin(X[:, 0])])

    return ReversibleMap(advance, step, reversor, 2 * math.pi, f"standard map K={K:g}")


# ---------------------------------------------------------------- orbits
@dataclass(frozen=True)
class PeriodicOrbit:
    """A periodic orbit Phi^k(x_0) = x_0 + (m L, 0) with its linear stability.

    Attributes
    ----------
    points : tuple of (float, float)
        x_0 .. x_{k-1}, angle reduced to [0, L).
    period : int
        k (minimal).
    winding : int
        m: lattice periods L the angle advances in one period.
    monodromy : tuple of tuple of float
        M = d Phi^k / dx at x_0.
    residual : float
        max |Phi^k(x_0) - x_0 - (m L, 0)|.
    stability : Stability
    symmetric : bool
        Found on a symmetry line (True) or by 2-D Newton (False).
    """

    points: tuple[tuple[float, float], ...]
    period: int
    winding: int
    monodromy: tuple[tuple[float, float], tuple[float, float]]
    residual: float
    stability: Stability
    symmetric: bool = True

    @property
    def rotation_number(self) -> float:
        """nu = m / k (lattice periods of the angle per step)."""
        return self.winding / self.period

    @property
    def residue(self) -> float:
        return self.stability.residue

    @property
    def x(self) -> tuple[float, float]:
        return self.points[0]

    def same_as(self, other: PeriodicOrbit, L: float, tol: float = 1e-6) -> bool:
        """Same orbit (same period and winding, a common point modulo L)."""
        if other.period != self.period or other.winding != self.winding:
            return False
        a = np.asarray(self.points)
        b = np.asarray(other.points[0])
        d0 = np.abs((a[:, 0] - b[0] + L / 2) % L - L / 2)
        return bool(np.any((d0 < tol) & (np.abs(a[:, 1] - b[1]) < tol)))


def _reduce(pm: ReversibleMap, X):
    """(X with the angle in [0, L), integer lattice counts removed)."""
    L = pm.angle_period
    n = np.floor(X[:, 0] / L)
    Y = X.copy()
    Y[:, 0] -= n * L
    return Y, n.astype(np.int64)


def monodromy(pm: ReversibleMap, x0, period: int):
    """Iterate orbits with their Jacobians (vectorised over starts).

    Parameters
    ----------
    x0 : array_like, shape (2,) or (n, 2)
        Start(s).
    period : int
        Steps k.

    Returns
    -------
    points : numpy.ndarray, shape (k + 1, 2) or (n, k + 1, 2)
        x_0 .. x_k (angle reduced to [0, L)).
    lifts : int or numpy.ndarray of int
        Lattice periods removed along the way (x_k lifted = points[k] + (lifts L, 0)).
    M : numpy.ndarray, shape (2, 2) or (n, 2, 2)
        d Phi^k/dx at x_0 (product of the one-step Jacobians along the orbit).
    """
    X = np.asarray(x0, dtype=float)
    single = X.ndim == 1
    X = X.reshape(-1, 2)
    X, _ = _reduce(pm, X)
    n = X.shape[0]
    pts = [X.copy()]
    M = np.broadcast_to(np.eye(2), (n, 2, 2)).copy()
    lifts = np.zeros(n, dtype=np.int64)
    for _ in range(period):
        X1, J = pm.step(X)
        M = np.einsum("nij,njk->nik", np.asarray(J, dtype=float).reshape(n, 2, 2), M)
        X, c = _reduce(pm, np.asarray(X1, dtype=float).reshape(n, 2))
        lifts += c
        pts.append(X.copy())
    pts = np.stack(pts, axis=1)
    if single:
        return pts[0], int(lifts[0]), M[0]
    return pts, lifts, M


def _make_orbit(pm, pts, lifts, M, period, x0, symmetric, parabolic_tol):
    L = pm.angle_period
    x0r = pts[0]
    m = int(round((pts[-1][0] + lifts * L - x0r[0]) / L))
    g = np.array([pts[-1][0] + lifts * L - x0r[0] - m * L, pts[-1][1] - x0r[1]])
    return PeriodicOrbit(
        points=tuple((float(p[0]), float(p[1])) for p in pts[:-1]),
        period=period,
        winding=m,
        monodromy=tuple(tuple(float(v) for v in r) for r in M),
        residual=float(np.max(np.abs(g))),
        stability=classify(M, parabolic_tol),
        symmetric=symmetric,
    )


def refine_orbit(
    pm: ReversibleMap,
    x0: Sequence[float],
    period: int,
    *,
    winding: int | None = None,
    tol: float = 1e-10,
    max_iter: int = 30,
    max_step: float | None = None,
    parabolic_tol: float = PARABOLIC_TOL,
    symmetric: bool = False,
) -> PeriodicOrbit:
    """2-D Newton for Phi^k(x) = x + (m L, 0) from a guess (symmetric or asymmetric orbits).

    Parameters
    ----------
    pm : ReversibleMap
    x0 : (float, float)
        Guess.
    period : int
        k >= 1.
    winding : int, optional
        m; default round(lifted angle advance / L) after k steps from the guess.
    tol : float
        Stop when max |G| < tol (in the units of the state).
    max_iter : int
    max_step : float, optional
        Largest Newton step (max norm); longer steps are scaled down.

    Returns
    -------
    PeriodicOrbit
        ``symmetric`` as passed (the orbit is not tested for symmetry).

    Raises
    ------
    PeriodicOrbitError
        No convergence in ``max_iter`` iterations.
    """
    period = check_count("period", period, minimum=1)
    L = pm.angle_period
    x = np.asarray(x0, dtype=float).ravel().copy()
    res = math.inf
    for _ in range(max_iter + 1):
        pts, lifts, M = monodromy(pm, x, period)
        xk = pts[-1][0] + lifts * L + (x[0] - pts[0][0])
        m = int(round((xk - x[0]) / L)) if winding is None else int(winding)
        g = np.array([xk - x[0] - m * L, pts[-1][1] - pts[0][1]])
        res = float(np.max(np.abs(g)))
        if not np.isfinite(res):
            break
        if res < tol:
            return _make_orbit(pm, pts, lifts, M, period, x, symmetric, parabolic_tol)
        try:
            dx = np.linalg.solve(M - np.eye(2), -g)
        except np.linalg.LinAlgError:
            break
        if max_step is not None and np.max(np.abs(dx)) > max_step:
            dx *= max_step / np.max(np.abs(dx))
        x = x + dx
    raise PeriodicOrbitError(
        f"Newton for a period-{period} orbit of the {pm.name} from x0={list(map(float, x0))} "
        f"did not converge: last residual {res:.3g} > tol {tol:.3g}",
        res,
    )


def _symmetric_residual(pm: ReversibleMap, X0, period: int):
    """The scalar symmetry condition after floor(k/2) steps, reduced to [-L/2, L/2)."""
    j = period // 2
    X = np.asarray(X0, dtype=float)
    for _ in range(j):
        X, _ = _reduce(pm, np.asarray(pm.advance(X), dtype=float))
    if period % 2 == 0:
        d = pm.reversor(X)[:, 0] - X[:, 0]
    else:
        d = np.asarray(pm.advance(X), dtype=float)[:, 0] - pm.reversor(X)[:, 0]
    return pm.wrap(d)


def _closure(pm: ReversibleMap, X0, period: int):
    """(winding m, closure residual max |G|) of k map steps for many starts."""
    L = pm.angle_period
    X, _ = _reduce(pm, np.asarray(X0, dtype=float))
    start = X.copy()
    lifts = np.zeros(X.shape[0], dtype=np.int64)
    for _ in range(period):
        X, n = _reduce(pm, np.asarray(pm.advance(X), dtype=float))
        lifts += n
    adv = X[:, 0] + lifts * L - start[:, 0]
    m = np.rint(adv / L).astype(np.int64)
    g = np.maximum(np.abs(adv - m * L), np.abs(X[:, 1] - start[:, 1]))
    return m, g


def _illinois(f, a, b, fa, fb, iterations: int = 60, xtol: float = 1e-14):
    """Vectorised Illinois regula falsi on brackets [a, b] with fa fb < 0."""
    a, b, fa, fb = (np.array(v, dtype=float) for v in (a, b, fa, fb))
    side = np.zeros(a.shape, dtype=int)
    for _ in range(iterations):
        done = np.abs(b - a) <= xtol * np.maximum(1.0, np.abs(a))
        if np.all(done):
            break
        c = np.where(done, a, (a * fb - b * fa) / (fb - fa))
        bad = ~np.isfinite(c) | (c <= np.minimum(a, b)) | (c >= np.maximum(a, b))
        c = np.where(bad, 0.5 * (a + b), c)
        fc = f(c)
        left = np.sign(fc) == np.sign(fb)
        # c replaces b; a is kept when f(c) has the sign of f(b) (Illinois: its value is
        # halved when it is kept twice in a row), else b becomes the new a.
        a_new = np.where(left, a, b)
        fa_new = np.where(left, np.where(side == 1, fa / 2, fa), fb)
        side = np.where(left, 1, -1)
        a_new = np.where(done, a, a_new)
        b_new = np.where(done, b, c)
        fa_new = np.where(done, fa, fa_new)
        fb_new = np.where(done, fb, fc)
        a, b, fa, fb = a_new, b_new, fa_new, fb_new
    return np.where(np.abs(fa) < np.abs(fb), a, b)


#: A grid point whose |residual| is below this fraction of the increments beside it marks
#: the intervals on either side for refinement (see `_brackets`).
NEAR_ZERO = 0.05


def _brackets(f, s, h, L, depth: int = 4, split: int = 8):
    """Sign-change brackets of the reduced residual h = f(s) on the grid s.

    A sign change across which h moves by more than L/4 is either a wrap of the reduced
    residual (not a root) or a root where the residual is steep (a strongly hyperbolic
    orbit: |d theta'/d omega| large).  On a grid that resolves the residual (steps below
    L/4) a wrap jumps by more than 3L/4; an interval whose jump lies between L/4 and 3L/4 is
    split into ``split`` parts and re-examined, up to ``depth`` times, so such a steep root
    is kept, while wraps cost no extra evaluations.
    """
    sign = np.sign(h[:-1]) * np.sign(h[1:]) <= 0
    dh = np.abs(h[1:] - h[:-1])
    jump = dh > L / 4
    # Near a bifurcation (e.g. the period doubling near 963 n) roots come in close pairs or
    # triplets: an interval can hold two roots (no sign change at its ends) beside a grid
    # point where |h| is tiny against the increments around it. Such intervals are split too.
    near = np.zeros(h.size - 1, dtype=bool)
    if h.size > 2:
        inc = np.maximum(np.r_[dh[0], dh], np.r_[dh, dh[-1]])
        tiny = np.abs(h) < NEAR_ZERO * inc
        near = (tiny[:-1] | tiny[1:]) & ~jump
    if depth <= 0:
        near[:] = False
    idx = np.flatnonzero(sign & ~jump & ~near)
    a, b, fa, fb = [s[idx]], [s[idx + 1]], [h[idx]], [h[idx + 1]]
    amb = np.flatnonzero((sign & jump & (dh < 0.75 * L)) | near)
    if depth > 0 and amb.size:
        t = np.linspace(0.0, 1.0, split + 1)
        for i in amb:
            sub = s[i] + (s[i + 1] - s[i]) * t
            hs = np.concatenate([[h[i]], f(sub[1:-1]), [h[i + 1]]])
            ra, rb, rfa, rfb = _brackets(f, sub, hs, L, depth - 1, split)
            a.append(ra)
            b.append(rb)
            fa.append(rfa)
            fb.append(rfb)
    return tuple(np.concatenate(v) for v in (a, b, fa, fb))


def find_symmetric_orbits(
    pm: ReversibleMap,
    line: Callable[[np.ndarray], np.ndarray],
    s_grid,
    period: int,
    *,
    winding: int | Sequence[int] | None = None,
    closure_tol: float = 1e-7,
    parabolic_tol: float = PARABOLIC_TOL,
    minimal: bool = True,
    progress=None,
) -> list[PeriodicOrbit]:
    """Symmetric period-k orbits through one symmetry line, by 1-D root finding.

    Parameters
    ----------
    pm : ReversibleMap
    line : callable
        ``line(s) -> X`` of shape (n, 2): points of Fix(I0) parametrised by s (e.g.
        ``lambda w: np.column_stack([np.zeros_like(w), w])`` for the line theta = 0).
    s_grid : array_like
        Increasing grid of s for bracketing (must resolve the roots: the symmetric
        residual turns by L over ~1/(k twist) in s).
    period : int
        k >= 1.
    winding : int or sequence of int, optional
        Keep only orbits with these m (default: all).
    closure_tol : float
        Largest accepted max |Phi^k(x_0) - x_0 - (m L, 0)|: roots of the scalar condition
        that do not close (possible for odd k where the map lacks twist) are dropped.
    minimal : bool
        Drop orbits whose minimal period is a proper divisor of k.
    progress : callable, optional
        Called with the number of orbits whose monodromy was computed.

    Returns
    -------
    list of PeriodicOrbit
        Distinct orbits (one entry per orbit, x_0 on the line), sorted by s.
    """
    period = check_count("period", period, minimum=1)
    s = np.asarray(s_grid, dtype=float).ravel()
    if s.size < 2 or not np.all(np.diff(s) > 0):
        raise ParameterError("s_grid must be an increasing grid of at least 2 points")
    L = pm.angle_period

    def f(v):
        return _symmetric_residual(pm, line(np.asarray(v, dtype=float)), period)

    a, b, fa, fb = _brackets(f, s, f(s), L)
    if a.size == 0:
        return []
    roots = _illinois(f, a, b, fa, fb)
    roots = np.unique(roots)
    X0 = line(roots)
    m, g = _closure(pm, X0, period)
    ok = g < closure_tol
    if winding is not None:
        ok &= np.isin(m, np.atleast_1d(np.asarray(winding, dtype=np.int64)))
    if minimal and period > 1:
        for d in range(1, period):
            if period % d == 0 and np.any(ok):
                _, gd = _closure(pm, X0[ok], d)
                sub = np.flatnonzero(ok)
                ok[sub[gd < closure_tol]] = False
    out: list[PeriodicOrbit] = []
    sel = np.flatnonzero(ok)
    if sel.size == 0:
        return out
    pts, lifts, M = monodromy(pm, X0[sel], period)
    for i in range(sel.size):
        orb = _make_orbit(pm, pts[i], lifts[i], M[i], period, X0[sel[i]], True, parabolic_tol)
        if not any(orb.same_as(o, L, tol=max(1e-6, 10 * closure_tol)) for o in out):
            out.append(orb)
    if progress is not None:
        progress(sel.size)
    return out

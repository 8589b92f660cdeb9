"""Periodic orbits of a reversible map: stability (residue, kind), the map type
(`ReversibleMap`, the standard map), the orbit type, its monodromy and Newton refinement.

Split from spinmodel.portrait.periodic (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, SpinModelError, check_count
from ..spinmap import MapBase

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
    """A reversible area-preserving map of the cylinder, as vectorised callables; a
    `spinmodel.spinmap.SpinMap` (``m(X)``, ``m.jacobian``, ``m.iterate``).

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

    # the SpinMap protocol (spinmodel.spinmap) over the callables
    def __call__(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return self.advance(X.reshape(-1, 2)).reshape(X.shape)

    def jacobian(self, X) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        return np.asarray(self.step(X.reshape(-1, 2))[1]).reshape(*X.shape[:-1], 2, 2)

    def iterate(self, X, n: int, stop=None) -> np.ndarray:
        return MapBase.iterate(self, X, n, stop)


def standard_map(K: float) -> ReversibleMap:
    """Chirikov's standard map x' = x + y', y' = y + K sin x (L = 2 pi).

    Reversor I0(x, y) = (-x, y + K sin x); Fix(I0) = {x = 0} and {x = pi} (mod 2 pi).
    I1 = Phi I0 is (x, y) -> (y - x, y); Fix(I1) = {x = y/2} and {x = y/2 + pi}.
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

    The toolkit's one periodic-point type (issue 27). The resonance finders return its
    subclass `spinmodel.resonances.common.Resonance` (theta, omega, half_turns and the
    paper's Omega); CasADi Newton (`spinmodel.resonances.points.solve_periodic_point`)
    returns it too.

    Attributes
    ----------
    points : tuple of (float, float)
        x_0 .. x_{k-1}. The finders of `spinmodel.portrait` reduce the angle to [0, L);
        the CasADi Newton and the resonance finders keep x_0 where Newton put it (the
        paper's endpoint is theta = 3 pi/2) and reduce only the images x_1 ..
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
        Found on a symmetry line (True) or by 2-D Newton (False); `find_orbits_in_box`
        sets it from `orbit_symmetry` (True: the orbit is its own I0 image).
    symmetry : str
        "I0" (points on Fix(I0)), "I1" (on Fix(I1) only), "I0+I1" (odd period: one on
        each), "asymmetric", or "" (not classified: `refine_orbit` results).
    iterations : int
        Newton iterations taken (0: found by bracketing, or already converged at the guess).
    """

    points: tuple[tuple[float, float], ...]
    period: int
    winding: int
    monodromy: tuple[tuple[float, float], tuple[float, float]]
    residual: float
    stability: Stability
    symmetric: bool = True
    symmetry: str = ""
    iterations: int = 0

    @property
    def kind(self) -> str:
        """The stability class ("elliptic", "hyperbolic", "parabolic")."""
        return self.stability.kind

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


def _make_orbit(pm, pts, lifts, M, period, x0, symmetric, parabolic_tol, symmetry="", iterations=0):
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
        symmetry=symmetry,
        iterations=iterations,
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
    for it in range(max_iter + 1):
        pts, lifts, M = monodromy(pm, x, period)
        xk = pts[-1][0] + lifts * L + (x[0] - pts[0][0])
        m = int(round((xk - x[0]) / L)) if winding is None else int(winding)
        g = np.array([xk - x[0] - m * L, pts[-1][1] - pts[0][1]])
        res = float(np.max(np.abs(g)))
        if not np.isfinite(res):
            break
        if res < tol:
            return _make_orbit(
                pm, pts, lifts, M, period, x, symmetric, parabolic_tol, iterations=it
            )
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

"""One protocol for every map the toolkit iterates (issue 27).

A `SpinMap` maps states X of shape (..., 2), X[..., 0] the angle (returned lifted, not
reduced modulo `angle_period`) and X[..., 1] the spin, as celmech's maps and scipy's
solvers do with one calling convention:

* ``m(X) -> X'`` one application;
* ``m.jacobian(X) -> J`` of shape (..., 2, 2) (rows: outputs, columns: inputs);
* ``m.iterate(X, n, stop=None) -> (n + 1, ..., 2)`` the start and n applications,
  ending early at the first state where ``stop(X_k)`` is true (any, for a batch);
* ``m.reversor(X)``: an involution R with m^-1 = R m R (the portrait tools' symmetry);
* ``m.angle_period``: L, the map commutes with (x, y) -> (x + L, y).

The exact map is `spinmodel.exact.ExactMap` (backends as classes: the compiled engine,
CVODES, IDAS); `portrait.periodic.ReversibleMap` (a map built from callables, e.g. the
standard map) and the surrogates' `as_spin_map` implement the same protocol (the 3D map
does not: `spin3d.trace3d.TraceMap3D` is its own), so periodic orbits, residues, island
areas, chaos maps (`portrait.chaos.chaos_map(m, ...)`) and planar traces
(`aphelion.run_trace(m, ...)`) take any of them. `MapBase` supplies ``iterate``, the
finite-difference Jacobian and the names the portrait tools call (``advance`` = one
application, ``step`` = map and Jacobian, ``wrap``).

Optional capabilities (checked by attribute, never by a name string): what a tool needs
beyond the protocol, with a fallback where one exists.

* ``m.call_status(X) -> (X', status)``: one application that reports a failed state
  (status != 0, X' NaN there) instead of raising. Chaos maps use it to keep going past a
  failed cell; without it `call_status` here calls ``m(X)`` and, if that raises a
  `SpinModelError` or `ArithmeticError`, retries the states one by one (the same numbers
  for a map whose result for a state does not depend on the batch, as the engine's).
* ``m.map_attrs() -> dict``: the attributes that describe the map in a dataset and in a
  checkpoint's resume spec (e.g. ``e``, ``sigma``, ``integrator``). Without it `map_attrs`
  here takes ``e`` and ``sigma`` from ``m.model``, ``integrator`` from ``m.describe()`` and
  ``map`` from ``m.name``, where the map has them.
* ``m.check_spin(omega, name)``: refuse a start the map cannot run (the CasADi backends'
  spin limit), before any work or output; absent, nothing is refused.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Protocol, runtime_checkable

import numpy as np

from .errors import ParameterError, SpinModelError

#: Step of the central finite-difference Jacobian (rad and n).
FD_STEP = 1e-6


@runtime_checkable
class SpinMap(Protocol):
    """The protocol (module docstring)."""

    angle_period: float

    def __call__(self, X) -> np.ndarray: ...

    def jacobian(self, X) -> np.ndarray: ...

    def iterate(self, X, n: int, stop: Callable | None = None) -> np.ndarray: ...

    def reversor(self, X) -> np.ndarray: ...


def as_states(X) -> np.ndarray:
    """X as a float array of shape (..., 2), or a `ParameterError` naming its shape."""
    X = np.asarray(X, dtype=float)
    if X.ndim == 0 or X.shape[-1] != 2:
        raise ParameterError(
            f"states of shape {X.shape} given; accepted: shape (..., 2), (angle, spin) last"
        )
    return X


class MapBase:
    """Defaults of the protocol for a class that defines ``__call__`` (and ``jacobian``,
    else central differences of ``__call__``)."""

    angle_period: float = math.pi
    name: str = "map"

    def jacobian(self, X) -> np.ndarray:
        return self.fd_step(X)[1]

    def step(self, X) -> tuple[np.ndarray, np.ndarray]:
        """(m(X), jacobian(X)); classes that get both from one integration override it."""
        return self(X), self.jacobian(X)

    def advance(self, X) -> np.ndarray:
        return self(X)

    def reversor(self, X) -> np.ndarray:
        """(theta, omega) -> (-theta, omega): time reversal of the spin at aphelion."""
        X = as_states(X)
        return np.stack([-X[..., 0], X[..., 1]], axis=-1)

    def wrap(self, v):
        """v reduced to [-L/2, L/2)."""
        L = self.angle_period
        return v - L * np.floor(v / L + 0.5)

    def iterate(self, X, n: int, stop: Callable | None = None) -> np.ndarray:
        X = as_states(X)
        out = np.empty((int(n) + 1, *X.shape))
        out[0] = X
        for k in range(int(n)):
            out[k + 1] = self(out[k])
            if stop is not None and np.any(stop(out[k + 1])):
                return out[: k + 2]
        return out

    def fd_step(self, X, h: float = FD_STEP) -> tuple[np.ndarray, np.ndarray]:
        """(m(X), J) with J from central differences of step ``h`` in both components (one
        call of ``m`` on 5 n states), for X of shape (n, 2)."""
        X = np.asarray(X, dtype=float)
        n = X.shape[0]
        d = np.array([[h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]])
        Y = np.concatenate([X[None, :, :], X[None, :, :] + d[:, None, :]]).reshape(-1, 2)
        out = self.advance(Y).reshape(5, n, 2)
        J = np.empty((n, 2, 2))
        J[:, :, 0] = (out[1] - out[2]) / (2 * h)
        J[:, :, 1] = (out[3] - out[4]) / (2 * h)
        return out[0], J


class UpdateMap(MapBase):
    """A `SpinMap` from a function ``update(theta, omega) -> (theta', omega')`` on arrays
    (a surrogate's `update`, say), with ``jacobian`` by central differences unless given.

    Parameters
    ----------
    update : callable
    angle_period : float
    name : str
    jacobian : callable, optional
        ``jacobian(theta, omega) -> J`` of shape (..., 2, 2).
    """

    def __init__(self, update, angle_period: float = math.pi, name: str = "map", jacobian=None):
        self.update = update
        self.angle_period = float(angle_period)
        self.name = name
        self._jacobian = jacobian

    def __call__(self, X) -> np.ndarray:
        X = as_states(X)
        t1, w1 = self.update(X[..., 0], X[..., 1])
        return np.stack([np.asarray(t1, float), np.asarray(w1, float)], axis=-1)

    def jacobian(self, X) -> np.ndarray:
        X = as_states(X)
        if self._jacobian is not None:
            return np.asarray(self._jacobian(X[..., 0], X[..., 1]), float)
        flat = X.reshape(-1, 2)
        return self.fd_step(flat)[1].reshape(*X.shape[:-1], 2, 2)


class _Adapted(MapBase):
    """A bare `SpinMap` given the names the portrait tools call."""

    def __init__(self, m) -> None:
        self.m = m
        self.angle_period = float(m.angle_period)
        self.name = getattr(m, "name", type(m).__name__)

    def __call__(self, X):
        return self.m(X)

    def jacobian(self, X):
        return self.m.jacobian(X)

    def reversor(self, X):
        return self.m.reversor(X)

    def iterate(self, X, n, stop=None):
        return self.m.iterate(X, n, stop)


def as_map_base(m) -> MapBase:
    """``m`` if it already has ``advance``, ``step`` and ``wrap`` (a `MapBase`, a
    `portrait.periodic.ReversibleMap`), else ``m`` wrapped so that it has them."""
    if all(hasattr(m, a) for a in ("advance", "step", "wrap", "reversor", "angle_period")):
        return m
    if not isinstance(m, SpinMap):
        raise ParameterError(f"map={m!r} does not implement SpinMap (spinmodel.spinmap)")
    return _Adapted(m)


def call_status(m, X) -> tuple[np.ndarray, np.ndarray]:
    """(m(X), status) for X of shape (n, 2): ``m.call_status`` if the map has it, else
    ``m(X)`` with a failing batch retried state by state (status 1 and NaN where a state
    raises `SpinModelError` or `ArithmeticError`; status 1 where the result is not finite)."""
    X = as_states(X)
    own = getattr(m, "call_status", None)
    if own is not None:
        X1, st = own(X)
        return np.asarray(X1, dtype=float), np.asarray(st)
    try:
        X1 = np.asarray(m(X), dtype=float)
    except (SpinModelError, ArithmeticError):
        X1 = np.full(X.shape, np.nan)
        for i in range(X.shape[0]):
            try:
                X1[i] = np.asarray(m(X[i : i + 1]), dtype=float)[0]
            except (SpinModelError, ArithmeticError):
                pass
    st = np.where(np.all(np.isfinite(X1), axis=-1), 0, 1)
    return X1, st


def map_attrs(m) -> dict:
    """The attributes describing map ``m`` (``m.map_attrs()`` if it has it; else ``e`` and
    ``sigma`` of ``m.model``, ``integrator`` = ``m.describe()``, ``map`` = ``m.name``,
    each where the map has it)."""
    own = getattr(m, "map_attrs", None)
    if own is not None:
        return dict(own())
    out = {}
    model = getattr(m, "model", None)
    for key in ("e", "sigma"):
        if hasattr(model, key):
            out[key] = float(getattr(model, key))
    if callable(getattr(m, "describe", None)):
        out["integrator"] = str(m.describe())
    out["map"] = str(getattr(m, "name", type(m).__name__))
    return out


__all__ = [
    "FD_STEP",
    "MapBase",
    "SpinMap",
    "UpdateMap",
    "as_map_base",
    "as_states",
    "call_status",
    "map_attrs",
]

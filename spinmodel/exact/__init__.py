"""The exact aphelion map as a `SpinMap`, on a backend chosen by name or given as an
object (issue 27).

    >>> m = ExactMap(SpinModel(0.9684, 0.2))          # the compiled engine
    >>> X1 = m([[0.3, 200.0], [1.0, 500.0]])           # shape (2, 2): theta', omega'
    >>> ExactMap(SpinModel(0.9684, 0.2), "cvodes").jacobian([0.3, 200.0])

Backends are classes (`backends`: `EngineBackend`, `CVODESBackend`, `IDASBackend`),
registered by name in `spinmodel.registry.EXACT_BACKENDS` (the entry-point group
``spinmodel.exact_backends``); `make_backend` turns a name, an alias (``fast``) or a
backend class or instance into a backend. Adding one: a class with the methods of
`ExactBackend` in its own module and one registry line (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import math

import numpy as np

from .. import fast
from ..errors import ParameterError
from ..model import SpinModel
from ..registry import BACKEND_ALIASES, EXACT_BACKENDS
from ..spinmap import FD_STEP, MapBase, as_states
from ..spinmap import call_status as protocol_call_status
from .backends import (
    FAST_TOL,
    MAX_CASADI_OMEGA,
    CasADiBackend,
    CVODESBackend,
    EngineBackend,
    ExactBackend,
    IDASBackend,
)

#: How `ExactMap.jacobian` differentiates: the backend's variational equations or
#: sensitivities, or central differences of the map (20-50 times cheaper on the engine;
#: relative accuracy ~1e-4).
JACOBIANS = ("variational", "fd")


def backend_name(name: str, option: str = "backend") -> str:
    """The registry's name of backend ``name`` (``"engine"`` for its deprecated alias
    ``"fast"``), else `ParameterError` naming ``option`` and listing the accepted names."""
    key = BACKEND_ALIASES.get(name, name) if isinstance(name, str) else None
    if key not in EXACT_BACKENDS:
        accepted = (*EXACT_BACKENDS, *BACKEND_ALIASES)
        raise ParameterError(
            f"{option}={name!r} is unknown; accepted: " + ", ".join(repr(b) for b in accepted)
        )
    return key


def backend_class(name: str) -> type:
    """The class of backend ``name`` (a registry name or alias)."""
    key = backend_name(name)
    module, _, cls = EXACT_BACKENDS[key].partition(":")
    return getattr(importlib.import_module(module), cls)


def make_backend(backend="engine", *, settings=None, tol: float = FAST_TOL) -> ExactBackend:
    """A backend from a name, a backend class or a backend instance (returned as it is)."""
    if isinstance(backend, str):
        return backend_class(backend)(settings=settings, tol=tol)
    if isinstance(backend, type):
        return backend(settings=settings, tol=tol)
    if all(hasattr(backend, m) for m in ("map", "map_jacobian", "describe")):
        return backend
    raise ParameterError(
        f"backend={backend!r} is neither a backend name, class nor instance; accepted: "
        + ", ".join(repr(b) for b in (*EXACT_BACKENDS, *BACKEND_ALIASES))
    )


class ExactMap(MapBase):
    """The exact aphelion map of ``model`` as a `SpinMap` (angle period pi).

    Parameters
    ----------
    model : SpinModel
    backend : str, backend class or instance
        ``"engine"`` (alias ``"fast"``), ``"cvodes"``, ``"idas"`` or any registered one.
    settings : IntegratorSettings, optional
        CasADi backends.
    tol : float
        Engine tolerance.
    jacobian : {"variational", "fd"}
        `JACOBIANS`.
    """

    angle_period = math.pi

    def __init__(
        self,
        model: SpinModel,
        backend="engine",
        *,
        settings=None,
        tol: float = FAST_TOL,
        jacobian: str = "variational",
    ) -> None:
        if not isinstance(model, SpinModel):
            raise ParameterError(f"model={model!r} is not a SpinModel")
        if jacobian not in JACOBIANS:
            raise ParameterError(f"jacobian={jacobian!r} is unknown; accepted: variational, fd")
        self.model = model
        self.backend = make_backend(backend, settings=settings, tol=tol)
        self.jacobian_method = jacobian
        if isinstance(self.backend, EngineBackend):
            self.name = f"aphelion map (fast tol={self.backend.tol:g}, {jacobian} Jacobian)"
        else:
            self.name = f"aphelion map ({self.backend.describe()})"

    def describe(self) -> str:
        return self.backend.describe()

    def call_status(self, X) -> tuple[np.ndarray, np.ndarray]:
        """(X', status) for states X of shape (n, 2): a failed state reported (status != 0,
        X' NaN there), not raised (the `SpinMap` capability, `spinmodel.spinmap`).

        On the engine: one call with the engine's own per-state status
        (`spinmodel.fast.map_nodes` with ``raise_on_fail=False``, as `portrait.chaos.
        EngineMap`; its codes ``spinmodel.fast.STATUS_*``, a non-finite result without one
        counted as ``STATUS_NONFINITE``); a state's result does not depend on the batch, so
        the states that succeed have the bits of ``m(X)``. On another backend (a failure
        raises): the protocol's fallback, the batch retried state by state where it raises
        (status 1 there)."""
        X = as_states(X).reshape(-1, 2)
        if not isinstance(self.backend, EngineBackend):
            return protocol_call_status(self.__call__, X)
        th1, w1, st = fast.map_nodes(X[:, 0].copy(), X[:, 1].copy(), self.model.e,
                                     self.model.sigma, self.backend.tol,
                                     raise_on_fail=False)  # fmt: skip
        X1 = np.column_stack([th1, w1])
        st = np.asarray(st).copy()
        st[(st == fast.STATUS_OK) & ~np.all(np.isfinite(X1), axis=-1)] = fast.STATUS_NONFINITE
        X1[st != fast.STATUS_OK] = np.nan
        return X1, st

    def map_attrs(self) -> dict:
        """The attributes naming this map in a dataset and a checkpoint's resume spec (the
        `SpinMap` capability): ``e``, ``sigma``, ``integrator`` (the backend's
        ``describe()``) and ``map`` (``name``), as `spinmodel.spinmap.map_attrs` has always
        found them on an ExactMap, so files and checkpoints written before still match."""
        return {
            "e": float(self.model.e),
            "sigma": float(self.model.sigma),
            "integrator": str(self.backend.describe()),
            "map": str(self.name),
        }

    def __call__(self, X) -> np.ndarray:
        X = as_states(X)
        t1, w1 = self.backend.map(self.model, X[..., 0].copy(), X[..., 1].copy())
        return np.stack([t1, w1], axis=-1)

    def step(self, X) -> tuple[np.ndarray, np.ndarray]:
        X = as_states(X)
        shape = X.shape[:-1]
        flat = X.reshape(-1, 2)
        if self.jacobian_method == "fd":
            out, J = self.fd_step(flat, FD_STEP)
        else:
            t1, w1, J = self.backend.map_jacobian(self.model, flat[:, 0].copy(), flat[:, 1].copy())
            out = np.column_stack([t1, w1])
        return out.reshape(*shape, 2), np.asarray(J).reshape(*shape, 2, 2)

    def jacobian(self, X) -> np.ndarray:
        return self.step(X)[1]

    def iterate(self, X, n: int, stop=None) -> np.ndarray:
        """The start and ``n`` orbits; one state without ``stop`` runs in the backend's own
        loop (the engine's, with the angle reduced each orbit and the turns added back)."""
        X = as_states(X)
        if X.shape == (2,) and stop is None:
            red, om, turns = self.backend.trajectory(self.model, float(X[0]), float(X[1]), n)
            return np.column_stack([red + 2 * math.pi * turns, om])
        return super().iterate(X, n, stop)


__all__ = [
    "FAST_TOL",
    "JACOBIANS",
    "MAX_CASADI_OMEGA",
    "CVODESBackend",
    "CasADiBackend",
    "EngineBackend",
    "ExactBackend",
    "ExactMap",
    "IDASBackend",
    "backend_class",
    "backend_name",
    "make_backend",
]

"""The exact one-orbit aphelion map: public entry point of the compiled engine.

The engine is the subpackage spinmodel/engine/ (one module per concept):

- ``engine/taylor.py``: Taylor's method with automatic-differentiation recurrences (near
  field around pericentre, and whole orbits at low spin);
- ``engine/farfield.py``: the averaging (near-identity) transformation far from
  pericentre;
- ``engine/dop853.py``: the DOP853 Runge-Kutta integrator (own tableau; ``method="rk"``);
- ``engine/api.py``: the model, the one-orbit kernel, batch / iteration / Jacobian kernels
  and the functions re-exported here (signatures and semantics as documented there).

Units: time in 1/n, spin omega in units of n, angles in rad.
"""

from __future__ import annotations

from .engine.api import (
    DEFAULT_MAX_STEPS,
    FAR_FRACTION,
    OMEGA_FAR_MIN,
    OMEGA_SCALE_CAP,
    RK_TOL_FACTOR,
    STATUS_MAX_STEPS,
    STATUS_MESSAGES,
    STATUS_NONFINITE,
    STATUS_OK,
    STATUS_STEP_UNDERFLOW,
    STATUS_STOP_ABOVE,
    STATUS_STOP_BELOW,
    TAYLOR_TOL_FACTOR,
    iterate,
    map_nodes,
    map_nodes_jacobian,
    warmup,
)

__all__ = [
    "STATUS_OK",
    "STATUS_MAX_STEPS",
    "STATUS_NONFINITE",
    "STATUS_STEP_UNDERFLOW",
    "STATUS_STOP_ABOVE",
    "STATUS_STOP_BELOW",
    "STATUS_MESSAGES",
    "map_nodes",
    "map_nodes_jacobian",
    "iterate",
    "warmup",
    "DEFAULT_MAX_STEPS",
    "FAR_FRACTION",
    "OMEGA_FAR_MIN",
    "OMEGA_SCALE_CAP",
    "RK_TOL_FACTOR",
    "TAYLOR_TOL_FACTOR",
]

"""The surrogate interface: what every kind of surrogate map offers walks and diagnostics.

A surrogate kind is a class implementing `SurrogateMap`, registered by name in
`spinmodel.surrogates.REGISTRY`. The walk kernels are compiled once for every kind: a
kind's ``step_code`` selects its one-orbit step there (`STEP_RANDOM_THETA`,
`STEP_THETA_STAR`, `STEP_SYMPLECTIC`), fed with the arrays of its `KernelTables`.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol, runtime_checkable

import numpy as np
import xarray as xr

#: Step codes of the compiled walk kernel (one per kind of one-orbit step).
STEP_RANDOM_THETA = 0
STEP_THETA_STAR = 1
STEP_SYMPLECTIC = 2


class KernelTables(NamedTuple):
    """The arrays and grid a kind's compiled step reads.

    ``P1``/``P2``: padded tables (theta-star: d_omega and d_phi; random-theta: d_omega twice;
    symplectic: the theta*-major coefficients twice); knots ``w0 + k dw`` (n),
    k = 0..n_w-1, by n_p angle knots over [0, pi); ``interpolation``: the interpolation code
    (`spinmodel.interp.METHODS`; unused by the symplectic step).
    """

    P1: np.ndarray
    P2: np.ndarray
    n_w: int
    n_p: int
    w0: float
    dw: float
    interpolation: int


@runtime_checkable
class SurrogateMap(Protocol):
    """A one-orbit surrogate of the exact aphelion map.

    Attributes
    ----------
    kind : str
        Registry name (also the ``kind`` attribute of its files).
    step_code : int
        Which compiled step the walk kernel runs (``STEP_*``).
    redraws_angle : bool
        True when the map draws a fresh aphelion angle every orbit (random-theta): such a
        chain has no deterministic angle, so a quiet stretch of spin is not a resonance and
        the capture detector means nothing there.
    interpolation : str
        How the stored function is evaluated ("linear", "bicubic").
    ds : xarray.Dataset
        The store it serves.
    """

    kind: str
    step_code: int
    redraws_angle: bool
    interpolation: str
    ds: xr.Dataset

    @property
    def e(self) -> float: ...

    @property
    def sigma(self) -> float: ...

    @property
    def omega_min(self) -> float:
        """Lowest spin the map serves, units of n."""

    @property
    def omega_max(self) -> float:
        """Highest spin the map serves, units of n."""

    def kernel_tables(self) -> KernelTables:
        """The arrays the compiled step reads."""

    def update(self, theta, omega, uniforms=None) -> tuple[np.ndarray, np.ndarray]:
        """One orbit from aphelion states (theta rad, omega n): (theta', omega').

        theta' is unwrapped (theta' ~ theta + 2 pi omega) for the deterministic kinds; the
        random-theta kind needs ``uniforms`` in [0, 1) and returns theta' = pi u. NaN where
        the step leaves the surrogate.
        """

    def start_range(self, omega0_min: float | None, omega0_max: float) -> tuple[float, float]:
        """The default start-spin range of walks (omega0_min None: the kind's default)."""

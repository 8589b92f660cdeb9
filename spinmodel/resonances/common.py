"""Constants and the periodic-point type of the resonance tools (`Resonance`, a
`PeriodicOrbit`; `FixedPoint` its deprecated alias).

Split from spinmodel.resonance (issue 27), which re-exports every name.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..constants import RESONANCE_ABSTOL
from ..portrait.periodic import PeriodicOrbit, PeriodicOrbitError, Stability

#: Newton's tolerance on max |G| (`spinmodel.constants.RESONANCE_ABSTOL`, which says why).
DEFAULT_ABSTOL = RESONANCE_ABSTOL
#: |trace M| within this of 2 counts as parabolic.
PARABOLIC_TOL = 1e-6
#: Longest cycle the finder accepts.
MAX_PERIOD = 12
#: Largest |omega| (units of n) accepted for a guess; beyond it one orbit costs seconds.
OMEGA_LIMIT = 20_000.0
#: A Newton result more than this far in omega from the guess (units of n) is refused:
#: neighbouring resonances are 1/2 n apart, so it belongs to another one.
MAX_JUMP = 0.5
#: Half-width in omega of the band an orbit must stay in to count as trapped in an island
#: (units of n): half the spacing of neighbouring period-1 resonances.
ISLAND_BAND = 0.25
#: Largest |theta offset| (mod pi, rad) from the fixed point for an orbit still trapped.
ISLAND_THETA = 0.45 * math.pi
#: Tolerance of the fast engine in scans.
FAST_SCAN_TOL = 1e-12
# The paper's resonance check (Fig. 6): PAPER_THETA0, PAPER_OMEGA0, PAPER_ORBITS (from
# spinmodel.constants, re-exported here for existing callers).

KINDS = ("elliptic", "hyperbolic", "parabolic")


#: Newton did not converge to a periodic point: the toolkit's one such error,
#: `portrait.periodic.PeriodicOrbitError` (this name kept for existing code).
FixedPointError = PeriodicOrbitError


@dataclass(frozen=True)
class Resonance(PeriodicOrbit):
    """A resonance of the spin model, Phi^k(theta, omega) = (theta + m pi, omega): a
    `PeriodicOrbit` of the exact map (angle period pi) with the resonance tools' extras.

    The orbit's fields hold the point: ``points[0] = (theta, omega)`` as Newton or the scan
    found it (theta not reduced modulo pi: the paper's endpoint is 3 pi/2), ``points[1:]``
    the rest of a period-k cycle (angle reduced to [0, pi)), ``winding`` = m (half-turns),
    ``residual``, ``iterations``, ``monodromy``, ``stability``; ``symmetric``/``symmetry``
    are "I0" for points found on a symmetry line by `scan_fixed_points`, unclassified
    (False, "") for Newton from a guess. The names the resonance tools always had are
    properties: ``theta``, ``omega``, ``half_turns``, ``kind``.

    Attributes
    ----------
    Omega : float
        Local update amplitude, units of n (see `update_amplitude`); NaN if not computed.
    island : float
        Half-width of the island along omega at fixed theta, units of n (see
        `island_half_width`); NaN if not computed or not elliptic.
    method : str
        "casadi" (Newton and monodromy from CVODES sensitivities), "fast" (the engine's
        root and variational Jacobian) or "fast-unrefined" (CasADi Newton failed).
    """

    Omega: float = math.nan
    island: float = math.nan
    method: str = "casadi"

    @property
    def theta(self) -> float:
        """Aphelion angle from the pericentre direction, rad (``points[0][0]``)."""
        return self.points[0][0]

    @property
    def omega(self) -> float:
        """Aphelion spin rate, units of n (``points[0][1]``)."""
        return self.points[0][1]

    @property
    def half_turns(self) -> int:
        """m, half-turns of the body per cycle (``winding``: the angle period is pi)."""
        return self.winding

    @property
    def paper_criterion(self) -> bool:
        """Omega < n/pi (the paper's stability condition)."""
        return bool(self.Omega < 1.0 / math.pi)

    @property
    def restoring(self) -> bool:
        """trace M < 2: the root where the update opposes an omega offset (the paper's
        "minus sign" root, the only one its criterion speaks about); trace > 2 roots are
        hyperbolic whatever Omega is."""
        return bool(self.stability.trace < 2.0)

    @classmethod
    def from_point(
        cls,
        theta: float,
        omega: float,
        period: int,
        half_turns: int,
        residual: float,
        iterations: int,
        monodromy,
        stability: Stability,
        Omega: float = math.nan,
        island: float = math.nan,
        method: str = "casadi",
        *,
        cycle: tuple[tuple[float, float], ...] = (),
        symmetry: str = "",
    ) -> Resonance:
        """A resonance from the fields of the old `FixedPoint` (its keywords, its order);
        ``cycle`` the points x_1 .. x_{k-1} of a period-k cycle, ``symmetry`` "I0" for a
        point on a symmetry line."""
        return cls(
            points=((float(theta), float(omega)), *cycle),
            period=int(period),
            winding=int(half_turns),
            monodromy=monodromy,
            residual=residual,
            stability=stability,
            symmetric=symmetry != "",
            symmetry=symmetry,
            iterations=int(iterations),
            Omega=Omega,
            island=island,
            method=method,
        )


class DeprecatedRecord(type):
    """Metaclass of a deprecated record name: calling it warns and builds the new record;
    ``isinstance`` / ``issubclass`` answer for the new type, so old checks keep working."""

    def __instancecheck__(cls, obj) -> bool:
        return isinstance(obj, cls.replaced_by)

    def __subclasscheck__(cls, sub) -> bool:
        return issubclass(sub, cls.replaced_by)


def warn_deprecated(old: str, new: str) -> None:
    warnings.warn(
        f"{old} is deprecated and will be removed after one release; use {new} "
        "(the one periodic-point family, docs/architecture.md)",
        DeprecationWarning,
        stacklevel=3,
    )


class FixedPoint(metaclass=DeprecatedRecord):
    """Deprecated alias of `Resonance`, kept for one release (calling it warns).

    ``FixedPoint(theta=..., omega=..., ...)`` warns and returns
    ``Resonance.from_point(...)``; ``isinstance(r, FixedPoint)`` is ``isinstance(r,
    Resonance)``. Every attribute a FixedPoint had reads the same on a Resonance; only
    `dataclasses.replace` of ``theta``/``omega``/``half_turns`` (now properties) is gone:
    replace ``points``/``winding``.
    """

    replaced_by = Resonance

    def __new__(cls, *args, **kwargs) -> Resonance:
        warn_deprecated("spinmodel.resonance.FixedPoint", "spinmodel.resonances.Resonance")
        return Resonance.from_point(*args, **kwargs)

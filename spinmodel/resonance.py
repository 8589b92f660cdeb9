"""Spin-orbit resonances: periodic points of the exact aphelion map and their stability.

The implementation is the package `spinmodel.resonances`, one module per concept
(`common`: constants and the resonance record `Resonance` (a `PeriodicOrbit`; `FixedPoint`
its deprecated alias); `points`: periodic points of a CasADi map;
`fixed`: Newton from a guess and the paper's criterion; `islands`; `scan`; `datasets`;
`verify`); this module is its public face and keeps every name it had (issue 27).

A resonance of period k with m half-turns is a point x = (theta, omega) at aphelion with

    Phi^k(x) = x + (m pi, 0),

Phi the exact one-orbit map (`spinmodel.aphelion`); the torque has period pi in theta, so
such a point repeats itself every k orbits. The Newton solve uses ``casadi.rootfinder``
on G(x) = Phi^k(x) - x - (m pi, 0), whose Jacobian CasADi builds from the CVODES forward
sensitivities; the monodromy matrix M = d Phi^k / dx comes from the same sensitivities.
Scans bracket symmetric fixed points with the compiled engine (`spinmodel.fast`) first.

Stability (Greene 1979): with tr = trace M (det M = 1, area preservation) the residue is
R = (2 - tr)/4; the point is elliptic for 0 < R < 1 (|tr| < 2), hyperbolic for R < 0 or
R > 1 and parabolic for |tr| = 2. An elliptic point turns its neighbourhood by the
rotation number nu = arccos(tr/2)/(2 pi) per k orbits.

The paper's criterion (Makarov, Goldin & Veras 2020, section "Spin-orbit resonances") is
that a root of the update function is stable when the local amplitude Omega of the spin
update is below n/pi. Here Omega is half the peak-to-peak of d_omega(theta, omega') =
omega'' - omega' over omega' within +-1/2 n of the point at the point's own aphelion angle
(`update_amplitude`). The criterion is the Chirikov bound: with x = 2 theta* and
p = 4 pi omega the map is close to the standard map with K = 4 pi Omega, stable for K < 4.

Symmetry: the equation of motion is reversible, Phi^-1 = R Phi R with R(theta, omega) =
(-theta, omega) at aphelion, and Phi commutes with theta -> theta + pi, so symmetric
periodic orbits cross the lines theta = 0 and theta = pi/2 (mod pi) at aphelion. On such a
line a point whose image lands on the same line mod pi is either a period-1 point or one
point of a symmetric period-2 orbit; `scan` brackets sin(theta' - theta_s) = 0 on each line
and keeps the roots with omega' = omega.
"""

from __future__ import annotations

from .constants import PAPER_OMEGA0, PAPER_ORBITS, PAPER_THETA0  # noqa: F401
from .portrait.periodic import PeriodicOrbitError, Stability, classify  # noqa: F401
from .resonances.common import (  # noqa: F401
    DEFAULT_ABSTOL,
    FAST_SCAN_TOL,
    ISLAND_BAND,
    ISLAND_THETA,
    KINDS,
    MAX_JUMP,
    MAX_PERIOD,
    OMEGA_LIMIT,
    PARABOLIC_TOL,
    FixedPoint,
    FixedPointError,
    Resonance,
)
from .resonances.datasets import (  # noqa: F401
    fixed_points_dataset,
    refine_walk_captures,
)
from .resonances.fixed import (  # noqa: F401
    criterion_agreement,
    estimate_half_turns,
    find_fixed_point,
    update_amplitude,
)
from .resonances.islands import (  # noqa: F401
    island_half_width,
    island_half_widths,
)
from .resonances.points import (  # noqa: F401
    PeriodicPoint,
    exact_step,
    solve_periodic_point,
)
from .resonances.scan import (  # noqa: F401
    scan_fixed_points,
)
from .resonances.verify import (  # noqa: F401
    verify_orbit,
)

__all__ = [
    "DEFAULT_ABSTOL",
    "FixedPoint",
    "FixedPointError",
    "PAPER_OMEGA0",
    "PAPER_ORBITS",
    "PAPER_THETA0",
    "PeriodicPoint",
    "Resonance",
    "Stability",
    "classify",
    "criterion_agreement",
    "estimate_half_turns",
    "exact_step",
    "find_fixed_point",
    "fixed_points_dataset",
    "island_half_width",
    "scan_fixed_points",
    "solve_periodic_point",
    "update_amplitude",
    "verify_orbit",
]

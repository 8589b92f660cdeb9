"""The body catalogue: orbits and shapes of the paper's high-eccentricity minor bodies.

A `Body` carries the physical edges of the problem (mean motion in rad/day, radius, the
spin rate of rotational fission); the models work in the paper's internal units (time in
1/n, spin in n).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field, replace
from importlib import resources

from .errors import ParameterError, UnknownBodyError, check_real

DAYS_PER_YEAR = 365.25
G_SI = 6.67430e-11  # m^3 kg^-1 s^-2 (CODATA 2018)
#: The paper's fission threshold (Veras et al. 2020): P_rot = 3 h.
DEFAULT_FISSION_PERIOD_HOURS = 3.0


@dataclass(frozen=True)
class Body:
    """A minor body on a Keplerian orbit, with an assumed triaxiality.

    Parameters
    ----------
    name : str
        Catalogue name, e.g. ``"2006 HY51"``.
    e : float
        Orbital eccentricity, in (0, 1).
    period_yr : float
        Orbital period in Julian years (365.25 d).
    a_au, q_au : float or None
        Semimajor axis and perihelion distance in au (informative).
    radius_m, mass_kg : float or None
        Mean radius in metres and mass in kilograms, where known.
    sigma : float or None
        Assumed triaxiality (B - A)/C; None where the catalogue has no value.
    fission_period_hours : float
        Rotation period at which the body breaks up (default 3 h as in the paper).
    n_rad_per_day_quoted : float or None
        The mean motion as quoted by the source (kept for reference; `n_rad_per_day` is
        derived from the period so that every body is treated alike).
    source : str
        Where the numbers come from.
    """

    name: str
    e: float
    period_yr: float
    a_au: float | None = None
    q_au: float | None = None
    radius_m: float | None = None
    mass_kg: float | None = None
    sigma: float | None = None
    fission_period_hours: float = DEFAULT_FISSION_PERIOD_HOURS
    n_rad_per_day_quoted: float | None = None
    kind: str = "asteroid"
    number: str = ""
    source: str = field(default="", compare=False)

    def __post_init__(self) -> None:
        check_real("e", self.e, lo=0.0, hi=1.0)
        check_real("period_yr", self.period_yr, lo=0.0)
        check_real("fission_period_hours", self.fission_period_hours, lo=0.0)
        if self.sigma is not None:
            check_real("sigma", self.sigma, lo=0.0, hi=1.0)

    @property
    def period_days(self) -> float:
        """Orbital period in days."""
        return self.period_yr * DAYS_PER_YEAR

    @property
    def n_rad_per_day(self) -> float:
        """Mean motion n = 2 pi / P_orb in rad/day."""
        return 2 * math.pi / self.period_days

    @property
    def fission_omega(self) -> float:
        """Spin rate of rotational fission in units of n."""
        return spin_from_period_hours(self.fission_period_hours, self.n_rad_per_day)

    def spin_period_days(self, omega):
        """Rotation period in days for spin ``omega`` in units of n."""
        return 2 * math.pi / (abs(omega) * self.n_rad_per_day) if omega else math.inf

    def with_sigma(self, sigma: float) -> Body:
        """A copy with another assumed triaxiality."""
        return replace(self, sigma=check_real("sigma", sigma, lo=0.0, hi=1.0))

    def with_fission_period(self, hours: float) -> Body:
        """A copy with another fission threshold (rotation period in hours)."""
        return replace(self, fission_period_hours=check_real("fission_period_hours", hours, lo=0.0))

    def with_fission_density(self, density_kg_m3: float) -> Body:
        """A copy whose fission threshold is the spin barrier of a strengthless sphere.

        Notes
        -----
        A rubble pile of bulk density rho sheds mass at the equator when
        omega^2 R > G M / R^2, i.e. at P_crit = sqrt(3 pi / (G rho)).
        """
        rho = check_real("density_kg_m3", density_kg_m3, lo=0.0)
        hours = math.sqrt(3 * math.pi / (G_SI * rho)) / 3600.0
        return replace(self, fission_period_hours=hours)


def spin_from_period_hours(period_hours: float, n_rad_per_day: float) -> float:
    """Spin rate in units of n for a rotation period in hours."""
    return 2 * math.pi / (period_hours / 24.0) / n_rad_per_day


def _f(x: str) -> float | None:
    return float(x) if x.strip() else None


def _load() -> dict[str, Body]:
    text = resources.files("spinmodel.data").joinpath("bodies.csv").read_text(encoding="utf-8")
    out: dict[str, Body] = {}
    for row in csv.DictReader(text.splitlines()):
        period = float(row["period_yr"])
        a = _f(row["a_au"])
        q = _f(row["q_au"])
        e = _f(row["e"])
        if a is None:
            a = period ** (2.0 / 3.0)  # Kepler's third law for a Sun-orbiting body, in au
        if e is None:
            if q is None:
                raise ParameterError(f"catalogue row {row['name']!r} has neither e nor q")
            e = 1.0 - q / a
        out[row["name"]] = Body(
            name=row["name"], e=e, period_yr=period, a_au=a, q_au=q,
            radius_m=_f(row["radius_m"]), mass_kg=_f(row["mass_kg"]), sigma=_f(row["sigma"]),
            n_rad_per_day_quoted=_f(row["n_rad_per_day"]), kind=row["kind"],
            number=row["number"], source=row["source"])
    return out


CATALOGUE: dict[str, Body] = _load()
DEFAULT_BODY = "2006 HY51"


def names() -> list[str]:
    """Names of the catalogue bodies, in catalogue order."""
    return list(CATALOGUE)


def get(name: str) -> Body:
    """The catalogue body called ``name`` (case and space insensitive; numbers work too).

    Raises
    ------
    UnknownBodyError
        If no body matches; the message lists the known names.
    """
    key = " ".join(str(name).split()).lower()
    for body in CATALOGUE.values():
        if key in (body.name.lower(), body.number.lower(), f"{body.number} ({body.name})".lower()):
            return body
    known = ", ".join(repr(n) for n in CATALOGUE)
    raise UnknownBodyError(f"unknown body {name!r}; known bodies: {known}")


def resolve(body: str | None = None, e: float | None = None,
            sigma: float | None = None) -> tuple[Body | None, float, float]:
    """The (body, e, sigma) a command runs on.

    Parameters
    ----------
    body : str, optional
        Catalogue name; the default body (2006 HY51) when neither body nor e is given.
    e : float, optional
        Explicit eccentricity (overrides the body's).
    sigma : float, optional
        Explicit triaxiality (overrides the body's assumed value).

    Returns
    -------
    body, e, sigma
        ``body`` is None for an explicit model with no catalogue body.
    """
    from .model import check_sigma
    from .orbit import check_eccentricity

    b = get(body) if body is not None else (get(DEFAULT_BODY) if e is None else None)
    e_val = check_eccentricity(e) if e is not None else b.e
    if sigma is not None:
        s_val = check_sigma(sigma)
    elif b is not None and b.sigma is not None:
        s_val = b.sigma
    else:
        who = f"body {b.name!r} has no assumed sigma" if b is not None else "no body given"
        raise ParameterError(f"{who}; give sigma (accepted: a finite number in (0, 1))")
    if b is not None and sigma is not None:
        b = b.with_sigma(s_val)
    return b, e_val, s_val

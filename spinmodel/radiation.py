"""The YORP parameters of one run: a coefficient or a measured rate, the body's size and
density, and the host's luminosity (the Sun, or a white dwarf from its cooling age).

`spinmodel.yorp` holds the physics (the Scheeres 2007 normalisation, the units, the exact
map with the torque); this module turns what a user states into the one number the
models need, Y (the torque at r = a in units of n^2), for a given body:

- ``coefficient`` C (dimensionless, signed: > 0 spins up) with the radius R and bulk
  density rho, and the host luminosity L (units of L_sun): the rate follows
  L G1 C / (2 pi rho R^2 a^2 sqrt(1 - e^2)) (`yorp.rate_from_coefficient`);
- or ``rate``, the orbit-averaged spin acceleration measured at the body's own orbit (what
  a light-curve campaign gives; any unit of `yorp.RATE_UNITS`). A measured rate already
  contains the host's flux at that orbit, so it is not combined with a luminosity.

The density, where not given, is the one whose strengthless-sphere spin barrier is the
body's fission period, rho = 3 pi / (G P^2) (1211 kg m^-3 for 3 h): the same criterion the
fission spin uses, so the two cannot disagree.

White dwarf luminosity: Mestel's (1952) cooling law, L proportional to M t^(-7/5), in the
"modified-Mestel" form L ~ (0.1 + t_cool / Myr)^-1.18 used for planetary systems around
white dwarfs (Bonsor & Wyatt 2010, MNRAS 409, 1631; Veras 2016, R. Soc. Open Sci. 3, 150571),

    L_WD = 3.26 L_sun (M / 0.6 M_sun) (0.1 + t_cool / Myr)^-1.18

(`white_dwarf_luminosity`). What was checked against a source, and what was not (issue 30):

* The form, the 0.1 Myr offset and the exponent 1.18 are those of the BSE code (Hurley,
  Tout & Pols 2002; its file hrdiag.f, e.g. the public copy in nuaghi/BSE_IC10X-1 at commit
  c64bf66), whose words are "modified-Mestel cooling" and
  ``lum = 300.d0*mt*zpars(14)/(xx*(aj+0.1d0))**1.18d0`` for ``aj.lt.9000.0`` (aj: the
  age in Myr, mt the mass in M_sun, zpars(14) = Z^0.4, xx = aco = 16 for a carbon-oxygen
  core), and beyond 9000 Myr a steeper ``**6.48d0`` branch that this law does not have
  (so above ~9 Gyr it overestimates L). The plain Mestel branch there is
  ``635.d0*mt*zpars(14)/(xx*(aj+0.1d0))**1.4d0``.
* The prefactor 3.26 L_sun (and the composition factor (Z/0.02)^0.4 that Bonsor & Wyatt's
  form is recalled to carry) could not be read in Bonsor & Wyatt (2010) or Veras (2016)
  here: neither text is available to this project. BSE's own constants give
  300 x 0.6 x 0.02^0.4 / 16^1.18 = 1.43 L_sun at Z = 0.02, not 3.26.
* Against a published cooling track, the Montreal sequence for a 0.6 M_sun carbon-oxygen
  white dwarf with a hydrogen atmosphere (Bergeron et al., table ``Table_Mass_0.6``:
  M_bol and age by T_eff), 3.26 L_sun gives the track's luminosity within a factor 1.9
  (0.75-1.83, rms 0.16 dex) from 1 Myr to 10 Gyr, where BSE's 1.43 L_sun would be 0.33-0.80
  (tests/applications/test_radiation.py). So 3.26 is kept: it is the better fit to the
  track at hand, but it is not confirmed from its source. A 1e-3 L_sun white dwarf is
  949 Myr old by this law and ~810 Myr by the track.

It is an analytic fit, not a cooling track; it has no composition factor here (solar
metallicity, carbon-oxygen core assumed).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from . import yorp
from .errors import ParameterError, check_real

#: Constants of the modified-Mestel law (module notes): L_sun, Myr, exponent. The offset and
#: exponent are BSE's (hrdiag.f); the prefactor is Bonsor & Wyatt's (2010), not checked
#: against their text (unavailable here), within a factor 1.9 of the Montreal 0.6 M_sun track.
MESTEL_L0 = 3.26
MESTEL_T0_MYR = 0.1
MESTEL_EXPONENT = 1.18

_RATE_RE = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z/0-9^]*)\s*$")


def white_dwarf_luminosity(cooling_age_myr: float, mass_msun: float = 0.6) -> float:
    """A white dwarf's luminosity in L_sun from its cooling age (Mestel's law, module notes)."""
    t = check_real("cooling_age_myr", cooling_age_myr, lo=0.0, lo_open=False)
    m = check_real("mass_msun", mass_msun, lo=0.0)
    return MESTEL_L0 * (m / 0.6) * (MESTEL_T0_MYR + t) ** -MESTEL_EXPONENT


def white_dwarf_cooling_age(luminosity_lsun: float, mass_msun: float = 0.6) -> float:
    """The cooling age in Myr of a white dwarf of this luminosity (inverse of
    `white_dwarf_luminosity`)."""
    lum = check_real("luminosity_lsun", luminosity_lsun, lo=0.0)
    m = check_real("mass_msun", mass_msun, lo=0.0)
    return (MESTEL_L0 * (m / 0.6) / lum) ** (1.0 / MESTEL_EXPONENT) - MESTEL_T0_MYR


def parse_rate(text: str) -> tuple[float, str]:
    """(value, unit) of a spin acceleration written VALUE[UNIT], e.g. "3.54e-8",
    "3.54e-8rad/day2", "2e-4 deg/day2" (no unit: rad/day2; units: `yorp.RATE_UNITS`)."""
    m = _RATE_RE.match(str(text))
    if m is None:
        raise ParameterError(
            f"--yorp-rate {text!r} is not VALUE[UNIT]; accepted: a number followed by one of "
            + ", ".join(yorp.RATE_UNITS)
            + " (default rad/day2), e.g. 3.5e-8rad/day2"
        )
    unit = m.group(2) or "rad/day2"
    if unit not in yorp.RATE_UNITS:
        raise ParameterError(
            f"--yorp-rate unit {unit!r} is not a spin-acceleration unit; accepted: "
            + ", ".join(yorp.RATE_UNITS)
        )
    return float(check_real("--yorp-rate", float(m.group(1)))), unit


def density_from_fission_hours(hours: float) -> float:
    """The bulk density, kg m^-3, whose strengthless-sphere spin barrier is ``hours``."""
    from .bodies import G_SI

    p = check_real("fission_hours", hours, lo=0.0) * 3600.0
    return 3.0 * math.pi / (G_SI * p * p)


@dataclass(frozen=True)
class Radiation:
    """YORP as stated by a user: a coefficient with size and density, or a measured rate.

    Attributes
    ----------
    coefficient : float or None
        C (Scheeres 2007), signed.
    rate : float or None
        Orbit-averaged spin acceleration at the body's orbit, in ``rate_unit``, signed.
    rate_unit : str
    radius_m : float or None
        Mean radius (needed with ``coefficient``; default: the body's).
    density_kg_m3 : float or None
        Bulk density (default: from the body's fission period).
    luminosity_lsun : float
        Host luminosity, L_sun (with ``coefficient`` only).
    cooling_age_myr : float
        The white dwarf cooling age the luminosity came from (NaN if stated directly).
    """

    coefficient: float | None = None
    rate: float | None = None
    rate_unit: str = "rad/day2"
    radius_m: float | None = None
    density_kg_m3: float | None = None
    luminosity_lsun: float = 1.0
    cooling_age_myr: float = math.nan

    def __post_init__(self) -> None:
        if self.coefficient is not None and self.rate is not None:
            raise ParameterError(
                "both a YORP coefficient (--yorp) and a rate (--yorp-rate) given; accepted: one"
            )
        if self.coefficient is None and self.rate is None:
            raise ParameterError(
                "no YORP coefficient or rate given; accepted: --yorp or --yorp-rate"
            )
        if self.coefficient is not None:
            check_real("--yorp", self.coefficient)
        else:
            check_real("--yorp-rate", self.rate)
            yorp.to_unit(self.rate_unit)
            if self.luminosity_lsun != 1.0 or math.isfinite(self.cooling_age_myr):
                raise ParameterError(
                    "--luminosity / --cooling-age with --yorp-rate: a measured rate already "
                    "contains the host's flux at the body's orbit; accepted: --yorp C with them"
                )
        if self.radius_m is not None:
            check_real("--radius-m", self.radius_m, lo=0.0)
        if self.density_kg_m3 is not None:
            check_real("--density", self.density_kg_m3, lo=0.0)
        check_real("--luminosity", self.luminosity_lsun, lo=0.0)

    @property
    def is_zero(self) -> bool:
        """No torque at all (C = 0 or a zero rate)."""
        return (self.coefficient if self.coefficient is not None else self.rate) == 0.0

    @property
    def sign(self) -> int:
        """+1 spin-up, -1 spin-down, 0 none."""
        v = self.coefficient if self.coefficient is not None else self.rate
        return (v > 0) - (v < 0)

    def radius_for(self, body) -> float:
        r = self.radius_m if self.radius_m is not None else getattr(body, "radius_m", None)
        if r is None:
            raise ParameterError(
                f"body {body.name!r} has no radius; accepted: --radius-m R with --yorp"
            )
        return float(r)

    def density_for(self, body) -> float:
        if self.density_kg_m3 is not None:
            return float(self.density_kg_m3)
        return density_from_fission_hours(body.fission_period_hours)

    def rate_rad_per_day2(self, body) -> float:
        """The orbit-averaged spin acceleration at the body's orbit, rad/day^2."""
        if self.rate is not None:
            return yorp.to_rad_per_day2(self.rate, self.rate_unit)
        return yorp.rate_from_coefficient(
            self.coefficient,
            self.radius_for(body),
            self.density_for(body),
            body.a,
            body.e,
            self.luminosity_lsun,
        )

    def coefficient_for(self, body) -> float:
        """C (Scheeres 2007) at this body (implied by a rate; NaN without a radius)."""
        if self.coefficient is not None:
            return float(self.coefficient)
        r = self.radius_m if self.radius_m is not None else getattr(body, "radius_m", None)
        if r is None:
            return math.nan
        return yorp.coefficient_from_rate(
            self.rate_rad_per_day2(body), r, self.density_for(body), body.a, body.e
        )

    def y(self, body) -> float:
        """Y, the torque at r = a in units of n^2 (the equation of motion's term)."""
        return yorp.dimensionless(self.rate_rad_per_day2(body), body.n_rad_per_day, body.e)

    def drift(self, body) -> float:
        """Mean spin change per orbit, units of n (`yorp.drift_per_orbit`)."""
        return yorp.drift_per_orbit(self.y(body), body.e)

    def attrs(self, body=None) -> dict:
        """Dataset attributes (with units) describing the torque."""
        out = {
            "yorp_normalisation": "Scheeres 2007, Icarus 188, 430: d omega/dt = L G1 C / "
            "(2 pi rho R^2 r^2), G1 = L_sun / (4 pi c)",
            "yorp_given": "coefficient" if self.coefficient is not None else "rate",
            "yorp_luminosity_lsun": float(self.luminosity_lsun),
        }
        if math.isfinite(self.cooling_age_myr):
            out["yorp_cooling_age_myr"] = float(self.cooling_age_myr)
            out["yorp_luminosity_relation"] = (
                "Mestel 1952 as in Bonsor & Wyatt 2010 (MNRAS 409, 1631): 3.26 L_sun (M/0.6) "
                "(0.1 + t/Myr)^-1.18"
            )
        if self.rate is not None:
            out["yorp_rate"] = float(self.rate)
            out["yorp_rate_unit"] = self.rate_unit
        if body is not None:
            out["yorp_coefficient"] = float(self.coefficient_for(body))
            out["yorp_rate_rad_per_day2"] = float(self.rate_rad_per_day2(body))
            out["yorp_y_n2"] = float(self.y(body))
            out["yorp_drift_n_per_orbit"] = float(self.drift(body))
            if self.coefficient is not None:
                out["yorp_radius_m"] = self.radius_for(body)
            out["yorp_density_kg_m3"] = self.density_for(body)
        elif self.coefficient is not None:
            out["yorp_coefficient"] = float(self.coefficient)
            if self.radius_m is not None:
                out["yorp_radius_m"] = float(self.radius_m)
            if self.density_kg_m3 is not None:
                out["yorp_density_kg_m3"] = float(self.density_kg_m3)
        return out


__all__ = [
    "MESTEL_EXPONENT",
    "MESTEL_L0",
    "MESTEL_T0_MYR",
    "Radiation",
    "density_from_fission_hours",
    "parse_rate",
    "white_dwarf_cooling_age",
    "white_dwarf_luminosity",
]


class YorpTraceMap:
    """The exact aphelion map with the torque, shaped for `spinmodel.aphelion.run_trace`
    (the attributes and methods it uses: ``model``, ``backend``, ``impl``, ``describe``,
    ``check_spin``, ``iterate_reduced``).

    CasADi backends use `yorp.YorpMap`; ``backend="fast"`` needs the compiled engine's
    ``yorp=`` option (refused with a one-line error where the engine has none).
    """

    def __init__(self, e: float, sigma: float, y: float, backend: str = "cvodes", tol=1e-10):
        from types import SimpleNamespace

        from .aphelion import AphelionMap
        from .model import SpinModel

        self.model = SimpleNamespace(e=float(e), sigma=float(sigma))
        self.backend = backend
        self.tol = tol
        self.y = float(y)
        self._plain = AphelionMap(SpinModel(e, sigma), backend=backend, tol=tol)
        # what run_trace inspects of an AphelionMap beside the methods below (its backend
        # object, e.g. for the default checkpoint size)
        self.impl = getattr(self._plain, "impl", None)
        if backend == "fast" and not fast_has_yorp():
            raise ParameterError(
                "--yorp with --integrator fast: this build's compiled engine has no YORP "
                "torque yet; accepted: --integrator cvodes or idas with --yorp"
            )
        self._map = None if backend == "fast" else yorp.YorpMap(e, sigma, self.y, backend)

    def describe(self) -> str:
        return f"{self._plain.describe()} with the YORP torque Y = {self.y:.6g} n^2"

    def check_spin(self, omega, name: str = "omega") -> None:
        self._plain.check_spin(omega, name)
        # below f'_peri the rotation average is not valid (`yorp.check_averaging`)
        for w in np.atleast_1d(np.asarray(omega, dtype=float)).ravel():
            yorp.check_averaging(float(w), self.model.e)

    def iterate_reduced(self, theta0: float, omega0: float, orbits: int):
        from . import fast

        if self.backend == "fast":
            res = fast.trajectory(theta0, omega0, self.model.e, self.model.sigma, orbits,
                                  tol=self.tol, yorp=self.y)  # fmt: skip
            if np.size(res.omega) != orbits + 1:  # the engine stops where the average fails
                self._slow(float(np.asarray(res.omega)[-1]), np.size(res.omega) - 1)
            return (np.asarray(res.theta, float), np.asarray(res.omega, float),
                    np.asarray(res.turns, float))  # fmt: skip
        th = np.empty(orbits + 1)
        om = np.empty(orbits + 1)
        turns = np.zeros(orbits + 1)
        th[0], om[0] = theta0, omega0
        t, w, n_turns = float(theta0), float(omega0), 0.0
        for k in range(orbits):
            if k and abs(w) <= self._rate:  # as the compiled engine: an orbit's start
                self._slow(w, k)
            t1, w1 = self._map(t, w)
            t1 = float(t1)
            red = t1 % (2 * math.pi)
            n_turns += round((t1 - red) / (2 * math.pi))
            t, w = red, float(w1)
            th[k + 1], om[k + 1], turns[k + 1] = t, w, n_turns
        return th, om, turns

    @property
    def _rate(self) -> float:
        return math.sqrt((1.0 + self.model.e) / (1.0 - self.model.e) ** 3)

    def _slow(self, omega: float, orbit: int) -> None:
        """Refuse to go on once the spin is below f'_peri (`yorp.check_averaging`)."""
        raise ParameterError(
            f"the spin fell to omega={omega:.6g} n after orbit {orbit}, below the orbital rate "
            f"at pericentre ({self._rate:.4g} n), where the rotation-averaged YORP torque is "
            "not valid; accepted: a start, torque or number of orbits that keeps |omega| above it"
        )


def fast_has_yorp() -> bool:
    """True when `spinmodel.fast.iterate` accepts ``yorp=`` (the compiled engine's torque)."""
    import inspect

    from . import fast

    try:
        return "yorp" in inspect.signature(fast.iterate).parameters
    except (TypeError, ValueError):
        return False

"""Body options shared by subcommands: a catalogue body, any orbit around any host, or an
explicit model.

``@body_options`` adds --body, --a, --e, --q, --period-years, --host-mass, --host,
--fission-hours and --density (``spinmodel breakup``, which has a repeatable --sigma of its
own); `body_from_options` turns them into a `spinmodel.bodies.Body`.

Both also add the radiation options --radius-m, --yorp C, --yorp-rate VALUE[UNIT],
--luminosity L and --cooling-age MYR (`radiation_from_options` turns them into a
`spinmodel.radiation.Radiation`, or None when no torque is asked for). Commands that cannot
use a torque refuse them with the reason (`YORP_REFUSALS`).

``@model_options`` adds the same options plus --sigma to the other subcommands and hands
the command one ``body_spec`` argument, a `spinmodel.bodyspec.BodySpec`; `resolve` asks the
library what it describes (the library does the checking; errors are one line, exit code
2, through ``user_errors``).
"""

from __future__ import annotations

import functools
import math

import click

from spinmodel import bodies, bodyspec

BODY_KEYS = (
    "body",
    "a_au",
    "e",
    "q_au",
    "period_yr",
    "host_mass",
    "host",
    "fission_hours",
    "density",
)

#: `spinmodel.bodyspec.BodySpec` field of each option's keyword argument.
SPEC_FIELD = {
    "body": "body",
    "e": "e",
    "sigma": "sigma",
    "a_au": "a_au",
    "q_au": "q_au",
    "period_yr": "period_yr",
    "host_mass": "host_mass_msun",
    "host": "host",
    "fission_hours": "fission_hours",
    "density": "density_kg_m3",
}

#: How the options are named in error messages, by `BodySpec` field.
OPTION_NAMES = {
    "body": "--body",
    "e": "--e",
    "sigma": "--sigma",
    "a_au": "--a",
    "q_au": "--q",
    "period_yr": "--period-years",
    "host_mass_msun": "--host-mass",
    "host": "--host",
    "fission_hours": "--fission-hours",
    "density_kg_m3": "--density",
}

_BODY_HELP = "Catalogue body (see `spinmodel bodies`)."
_E_HELP = "Eccentricity in (0, 1)."
_MODEL_BODY_HELP = (
    'Catalogue body (default "2006 HY51" when no orbit and no --e is given; see '
    "`spinmodel bodies`)."
)
_MODEL_E_HELP = (
    "Eccentricity in (0, 1): with --a, --q or --period-years part of an orbit; alone "
    "(with --sigma) an explicit model without orbital period (no fission spin, no years)."
)


def _options(model: bool) -> list:
    body_help, e_help = (_MODEL_BODY_HELP, _MODEL_E_HELP) if model else (_BODY_HELP, _E_HELP)
    with_orbit = "; with an orbit" if model else ""
    opts = [
        click.option("--body", default=None, metavar="NAME", help=body_help),
        click.option(
            "--a", "a_au", type=float, default=None, metavar="AU", help="Semimajor axis in au."
        ),
        click.option("--e", "e", type=float, default=None, metavar="E", help=e_help),
        click.option(
            "--q", "q_au", type=float, default=None, metavar="AU", help="Pericentre distance in au."
        ),
        click.option(
            "--period-years",
            "period_yr",
            type=float,
            default=None,
            metavar="P",
            help="Orbital period in years (Kepler's law with the host mass).",
        ),
        click.option(
            "--host-mass",
            "host_mass",
            type=float,
            default=None,
            metavar="M",
            help=f"Host mass in solar masses (default 1{with_orbit}).",
        ),
        click.option(
            "--host",
            type=click.Choice(sorted(bodies.HOSTS)),
            default=None,
            help=f"Host preset (white-dwarf = 0.6 M_sun{with_orbit}).",
        ),
    ]
    if model:
        opts.append(
            click.option(
                "--sigma",
                type=float,
                default=None,
                metavar="S",
                help="Triaxiality (B-A)/C in (0, 1); overrides the body's assumed value.",
            )
        )
    opts += [
        click.option(
            "--fission-hours",
            type=float,
            default=None,
            metavar="H",
            help="Fission rotation period in hours (default 3"
            + ("; needs a body or an orbit)." if model else ")."),
        ),
        click.option(
            "--density",
            type=float,
            default=None,
            metavar="RHO",
            help="Bulk density in kg/m^3: fission at the strengthless-sphere "
            "limit sqrt(3 pi / (G rho)) (not with --fission-hours).",
        ),
    ]
    return opts


#: The radiation options' keyword arguments.
YORP_KEYS = ("radius_m", "yorp", "yorp_rate", "luminosity", "cooling_age")

#: Why a command that takes model options has no use for the torque (it is refused there).
YORP_REFUSALS = {
    "portrait": "the phase portrait and its invariant circles belong to the area-preserving "
    "map with zero flux; the torque destroys every rotational circle (docs/yorp.md), so "
    "there is nothing to draw",
    "grid": "a surrogate grid tabulates the zero-torque map; the torque is added per orbit by "
    "the walks that use it (`spinmodel walk --yorp`, `spinmodel breakup --yorp`)",
    "resonance": "spin-orbit resonances are periodic orbits of the area-preserving map; the "
    "torque's flux moves every orbit through them",
    "forecast": "the forecast has no torque yet",
    "area": "the area check measures the zero-torque map",
    "plot": "plot draws a dataset; the torque is recorded in the dataset that ran it",
}


def _yorp_options() -> list:
    return [
        click.option(
            "--radius-m",
            "radius_m",
            type=float,
            default=None,
            metavar="R",
            help="Mean radius in metres (YORP; default: the catalogue body's).",
        ),
        click.option(
            "--yorp",
            "yorp",
            type=float,
            default=None,
            metavar="C",
            help="YORP coefficient C (Scheeres 2007; dimensionless, signed: > 0 spins up), "
            "with the radius and the bulk density (--density; default: the density of the "
            "fission period).",
        ),
        click.option(
            "--yorp-rate",
            "yorp_rate",
            default=None,
            metavar="VALUE[UNIT]",
            help="Measured orbit-averaged spin acceleration, signed; units rad/day2 "
            "(default), deg/day2, rad/s2, rad/yr2 (e.g. 3.5e-8rad/day2; not with --yorp).",
        ),
        click.option(
            "--luminosity",
            "luminosity",
            type=float,
            default=None,
            metavar="L_SUN",
            help="Host luminosity in L_sun for --yorp (default 1, the Sun; needed for "
            "another host).",
        ),
        click.option(
            "--cooling-age",
            "cooling_age",
            type=float,
            default=None,
            metavar="MYR",
            help="White-dwarf host: its luminosity from this cooling age, Myr (Mestel's "
            "law; not with --luminosity).",
        ),
    ]


def radiation_from_options(kwargs: dict):
    """The `spinmodel.radiation.Radiation` the options ask for, or None (no torque).

    Refuses (one line, `ParameterError`) --yorp with --yorp-rate, --luminosity with
    --cooling-age, a non-solar host without a luminosity, and the size, luminosity or age
    options without a torque to act on.
    """
    from spinmodel.errors import ParameterError
    from spinmodel.radiation import Radiation, parse_rate, white_dwarf_luminosity

    c, rate = kwargs.get("yorp"), kwargs.get("yorp_rate")
    lum, age = kwargs.get("luminosity"), kwargs.get("cooling_age")
    if c is not None and rate is not None:
        raise ParameterError(
            f"both --yorp {c:g} and --yorp-rate {rate} given; accepted: one of them"
        )
    if lum is not None and age is not None:
        raise ParameterError(
            f"both --luminosity {lum:g} and --cooling-age {age:g} given; accepted: one of them"
        )
    if c is None and rate is None:
        given = [
            opt
            for key, opt in (
                ("radius_m", "--radius-m"),
                ("luminosity", "--luminosity"),
                ("cooling_age", "--cooling-age"),
            )
            if kwargs.get(key) is not None
        ]
        if given:
            raise ParameterError(
                f"{' / '.join(given)} without a torque (they set only the YORP torque); "
                "accepted: --yorp C or --yorp-rate VALUE[UNIT] with them"
            )
        return None
    solar = kwargs.get("host") in (None, "sun") and kwargs.get("host_mass") in (None, 1.0)
    host_mass = bodies.host_mass(kwargs.get("host_mass"), kwargs.get("host"))
    if age is not None:
        lum = white_dwarf_luminosity(age, host_mass)
    if c is not None and lum is None and not solar:
        raise ParameterError(
            "--yorp with a host other than the Sun needs its luminosity; accepted: "
            "--luminosity L_SUN or --cooling-age MYR (a white dwarf)"
        )
    if rate is not None:
        if lum is not None:
            raise ParameterError(
                "--luminosity / --cooling-age with --yorp-rate: a measured rate already "
                "contains the host's flux at the body's orbit; accepted: --yorp C with them"
            )
        value, unit = parse_rate(rate)
        return Radiation(rate=value, rate_unit=unit, radius_m=kwargs.get("radius_m"),
                         density_kg_m3=kwargs.get("density"))  # fmt: skip
    return Radiation(
        coefficient=c,
        radius_m=kwargs.get("radius_m"),
        density_kg_m3=kwargs.get("density"),
        luminosity_lsun=1.0 if lum is None else lum,
        cooling_age_myr=math.nan if age is None else float(age),
    )


def body_options(func):
    """Decorator: the body-description options (values land in the keyword arguments)."""
    for opt in reversed(_options(model=False) + _yorp_options()):
        func = opt(func)
    return func


def model_options(func):
    """Decorator: the body options and --sigma, handed to the command as ``body_spec``, a
    `spinmodel.bodyspec.BodySpec` (resolve it with `resolve`)."""

    import inspect

    takes_radiation = "radiation" in inspect.signature(func).parameters

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        ykw = {k: kwargs.pop(k) for k in YORP_KEYS}
        ykw.update(density=kwargs.get("density"), host=kwargs.get("host"),
                   host_mass=kwargs.get("host_mass"))  # fmt: skip
        spec = {SPEC_FIELD[k]: kwargs.pop(k) for k in list(kwargs) if k in SPEC_FIELD}
        from spinmodel.errors import SpinModelError

        from .common import UserError

        if takes_radiation:
            try:
                kwargs["radiation"] = radiation_from_options(ykw)
            except SpinModelError as exc:
                raise UserError(str(exc).splitlines()[0]) from None
        elif any(ykw[k] is not None for k in YORP_KEYS):
            ctx = click.get_current_context(silent=True)
            path = ctx.command_path.split()[1:] if ctx is not None else []
            name = " ".join(path) or func.__name__
            given = [f"--{k.replace('_', '-')}" for k in YORP_KEYS if ykw[k] is not None]
            why = YORP_REFUSALS.get(path[0] if path else name, "this command has no torque")
            raise UserError(f"{' / '.join(given)} with `spinmodel {name}`: {why}")
        return func(*args, body_spec=bodyspec.BodySpec(**spec), **kwargs)

    for opt in reversed(_options(model=True) + _yorp_options()):
        wrapper = opt(wrapper)
    return wrapper


def resolve(model: bodyspec.BodySpec) -> tuple[bodies.Body | None, float, float]:
    """(body, e, sigma) of the options (`BodySpec.resolve`, errors naming the options)."""
    return model.resolve(OPTION_NAMES)


def describes_body(kwargs: dict) -> bool:
    """True when the options name a body or an orbit (not only host or fission)."""
    return any(kwargs.get(k) is not None for k in ("body", "a_au", "e", "q_au", "period_yr"))


def body_from_options(kwargs: dict, sigma: float | None = None) -> bodies.Body:
    """The Body the options describe (raises SpinModelError on bad input)."""
    return bodies.body_from(
        kwargs.get("body"),
        a_au=kwargs.get("a_au"),
        e=kwargs.get("e"),
        q_au=kwargs.get("q_au"),
        period_yr=kwargs.get("period_yr"),
        host_mass_msun=kwargs.get("host_mass"),
        host=kwargs.get("host"),
        sigma=sigma,
        fission_hours=kwargs.get("fission_hours"),
        density_kg_m3=kwargs.get("density"),
    )

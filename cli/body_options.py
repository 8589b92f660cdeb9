"""Body options shared by subcommands: a catalogue body, any orbit around any host, or an
explicit model.

``@body_options`` adds --body, --a, --e, --q, --period-years, --host-mass, --host,
--fission-hours and --density (``spinmodel breakup``, which has a repeatable --sigma of its
own); `body_from_options` turns them into a `spinmodel.bodies.Body`.

``@model_options`` adds the same options plus --sigma to the other subcommands and hands
the command one ``body_spec`` argument, a `spinmodel.bodies.BodySpec`; `resolve` asks the
library what it describes (the library does the checking; errors are one line, exit code
2, through ``user_errors``).
"""

from __future__ import annotations

import functools

import click

from spinmodel import bodies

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

#: `spinmodel.bodies.BodySpec` field of each option's keyword argument.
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


def body_options(func):
    """Decorator: the body-description options (values land in the keyword arguments)."""
    for opt in reversed(_options(model=False)):
        func = opt(func)
    return func


def model_options(func):
    """Decorator: the body options and --sigma, handed to the command as ``body_spec``, a
    `spinmodel.bodies.BodySpec` (resolve it with `resolve`)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        spec = {SPEC_FIELD[k]: kwargs.pop(k) for k in list(kwargs) if k in SPEC_FIELD}
        return func(*args, body_spec=bodies.BodySpec(**spec), **kwargs)

    for opt in reversed(_options(model=True)):
        wrapper = opt(wrapper)
    return wrapper


def resolve(model: bodies.BodySpec) -> tuple[bodies.Body | None, float, float]:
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

"""Body options shared by subcommands: a catalogue body or any orbit around any host.

``@body_options`` adds --body, --a, --e, --q, --period-years, --host-mass, --host, --sigma,
--fission-hours and --density; `body_from_options` turns them into a `spinmodel.bodies.Body`
(the library does the checking; errors are one line, exit code 2, through ``user_errors``).
"""

from __future__ import annotations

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
    "sigma",
    "fission_hours",
    "density",
)


def body_options(func):
    """Decorator: the body-description options (values land in the keyword arguments)."""
    opts = [
        click.option(
            "--body", default=None, metavar="NAME", help="Catalogue body (see `spinmodel bodies`)."
        ),
        click.option(
            "--a", "a_au", type=float, default=None, metavar="AU", help="Semimajor axis in au."
        ),
        click.option(
            "--e", "e", type=float, default=None, metavar="E", help="Eccentricity in (0, 1)."
        ),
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
            help="Host mass in solar masses (default 1).",
        ),
        click.option(
            "--host",
            type=click.Choice(sorted(bodies.HOSTS)),
            default=None,
            help="Host preset (white-dwarf = 0.6 M_sun).",
        ),
        click.option(
            "--fission-hours",
            type=float,
            default=None,
            metavar="H",
            help="Fission rotation period in hours (default 3).",
        ),
        click.option(
            "--density",
            type=float,
            default=None,
            metavar="RHO",
            help="Bulk density in kg/m^3: fission at the strengthless-sphere "
            "limit sqrt(3 pi / (G rho)).",
        ),
    ]
    for opt in reversed(opts):
        func = opt(func)
    return func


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

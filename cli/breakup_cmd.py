"""`spinmodel breakup`: the break-up atlas, or the verdict and time to fission for one body."""

from __future__ import annotations

import os
from pathlib import Path

import click

from spinmodel.errors import ParameterError, check_count
from spinmodel.registry import ATLAS_SIGMA as DEFAULT_SIGMA

from .body_options import (
    YORP_KEYS,
    body_from_options,
    body_options,
    describes_body,
    radiation_from_options,
)
from .common import UserError, check_output_folder, notice, refuse_given, user_errors


def _executor(workers):
    from spinmodel.executor import ProcessExecutor, SerialExecutor

    if workers is None or workers == 1:
        return SerialExecutor()
    if workers < 1:
        raise ParameterError(f"workers={workers!r} is out of range; accepted: an integer >= 1")
    return ProcessExecutor(workers)


def _claim(output: Path | None, overwrite: bool) -> None:
    if output is None:
        return
    from spinmodel.io import check_replaceable

    check_output_folder(output)
    check_replaceable(output, overwrite)
    if os.path.lexists(output) and not overwrite:
        raise UserError(f"--output {str(output)!r} exists; accepted: a new file, or --overwrite")


def _distinct_sigmas(sigmas: tuple) -> tuple:
    """The --sigma values with repeats removed (said on standard error)."""
    out = tuple(dict.fromkeys(sigmas))
    if len(out) < len(sigmas):
        twice = sorted({s for s in sigmas if sigmas.count(s) > 1})
        notice(
            f"--sigma {', '.join(f'{s:g}' for s in twice)} given more than once; using each once"
        )
    return out


@click.command("breakup")
@body_options
@click.option(
    "--sigma",
    "sigmas",
    type=float,
    multiple=True,
    help="Triaxiality (B-A)/C (repeatable; atlas default 0.1 0.2 0.3 0.4 0.5; a "
    "catalogue body's assumed value otherwise).",
)
@click.option(
    "--e-count",
    type=int,
    default=20,
    show_default=True,
    help="Atlas: eccentricities, 1 - e log-spaced from 0.1 to 1e-4.",
)
@click.option(
    "--walks",
    type=int,
    default=0,
    show_default=True,
    help="Body: also run this many exact walks to fission (if affordable).",
)
@click.option(
    "--split-walks",
    type=int,
    default=0,
    show_default=True,
    help="Body with --yorp: also run this many walks of the zero-torque exact map plus the "
    "YORP increment per orbit, to fission.",
)
@click.option(
    "--max-orbits",
    type=int,
    default=200_000,
    show_default=True,
    help="Body: orbit cap per exact walk.",
)
@click.option(
    "--omega0",
    type=float,
    default=None,
    metavar="W",
    help="Body: start spin in units of n (negative: retrograde; 0: the sticky layer where "
    "the first-order kick vanishes). Default start: spin uniform over the prograde chaotic "
    "sea below the barrier and the fission spin.",
)
@click.option(
    "--period-hours",
    type=float,
    default=None,
    metavar="P",
    help="Body: start from the rotation period measured now, hours (prograde unless "
    "--retrograde); not with --omega0.",
)
@click.option(
    "--retrograde",
    is_flag=True,
    help="Body: the --period-hours spin, or the default start, is retrograde.",
)
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Body: seed of the exact walks' starts and angles (the kick chain uses seed + 1).",
)
@click.option("--workers", type=int, default=None, help="Local worker processes (1 = serial).")
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="netCDF file to write (atlas: required).",
)
@click.option("--overwrite", is_flag=True, help="Replace an existing output file.")
@user_errors
def breakup_cmd(
    sigmas,
    e_count,
    walks,
    split_walks,
    max_orbits,
    omega0,
    period_hours,
    retrograde,
    seed,
    workers,
    output,
    overwrite,
    **body_kw,
):
    """Which orbits spin apart, and how fast.

    Without a body: the atlas of the largest break-up pericentre q_max over e and sigma for
    the given host (default: the Sun and a 0.6 M_sun white dwarf) and fission criterion.
    With --body NAME or an orbit (--a/--e/--q/--period-years): the verdict and the time to
    fission from a start (--omega0 or --period-hours; default: a spin uniform over the
    prograde chaotic sea below the fission spin): median, quartiles, the fraction at fission
    within --max-orbits and the mean, from exact walks (--walks), a random-phase kick chain
    and the Fokker-Planck diffusion.

    With --yorp C (or --yorp-rate R for a body): without a body, the break-up boundary with
    the torque, q_max over radius (--radius-m, default 0.1, 0.3, 1, 3 km) and time (1, 10,
    100 Myr, 4.5 Gyr) at e = 0.9684 for the Sun and a white dwarf (0.6 M_sun, --luminosity
    or --cooling-age, default 1e-3 L_sun); with a body, the time to fission with the torque
    (median, quartiles, fission_fraction) from the drift-diffusion with the transit above the
    sea, the kick chain with the drift, and --walks / --split-walks walks.
    """
    from spinmodel.breakup import report
    from spinmodel.breakup.atlas import build_atlas
    from spinmodel.io import write_netcdf_atomic

    sigmas = _distinct_sigmas(sigmas)
    atlas = not describes_body(body_kw)
    ykw = {k: body_kw.pop(k) for k in YORP_KEYS}
    boundary = atlas and ykw["yorp"] is not None
    if boundary:
        refuse_given(
            {"split_walks": "--split-walks"},
            "without a body: the boundary runs no walks",
            "--body NAME or an orbit with them",
        )
    radiation = None if boundary else radiation_from_options({**ykw, **body_kw})
    if split_walks and (radiation is None or radiation.is_zero):
        raise UserError(
            f"--split-walks {split_walks} without a torque; accepted: --yorp C or --yorp-rate "
            "R with a body (without a torque the walks are --walks)"
        )
    if atlas and radiation is not None:
        raise UserError(
            "--yorp-rate without a body: a measured rate belongs to one orbit; accepted: "
            "--yorp C for the boundary, or --body NAME / an orbit with --yorp-rate"
        )
    if atlas:
        refuse_given(
            {"walks": "--walks", "max_orbits": "--max-orbits"},
            "without a body: the atlas runs no exact walks",
            "--body NAME or an orbit (--a/--e/--q/--period-years) with them",
        )
    else:  # checked before any work, also where no break-up (and no walk) happens
        check_count("--walks", walks, minimum=0)
        check_count("--max-orbits", max_orbits, minimum=1)
    seed_given = (
        click.get_current_context().get_parameter_source("seed")
        == click.core.ParameterSource.COMMANDLINE
    )
    if not describes_body(body_kw) and (
        omega0 is not None or period_hours is not None or retrograde or seed_given
    ):
        raise UserError(
            "--omega0 / --period-hours / --retrograde / --seed without a body: the atlas has no "
            "start and runs no walks; accepted: --body NAME or an orbit (--a/--e/--q/"
            "--period-years) with them"
        )
    if omega0 is not None and period_hours is not None:
        raise UserError("both --omega0 and --period-hours given; accepted: one of them")
    from spinmodel.errors import check_real

    if omega0 is not None:
        check_real("--omega0", omega0)
    if period_hours is not None:
        check_real("--period-hours", period_hours, lo=0.0)
    if boundary:
        return _boundary(sigmas, ykw, body_kw, output, overwrite)
    _claim(output, overwrite)
    hours = report.fission_period_hours(body_kw.get("fission_hours"), body_kw.get("density"))
    if atlas:
        if output is None:
            raise UserError("the atlas needs --output FILE.nc (or give --body / an orbit)")
        e_vals = report.atlas_eccentricities(e_count)
        hosts = report.atlas_hosts(body_kw.get("host_mass"), body_kw.get("host"))
        with _executor(workers) as ex:
            ds = build_atlas(
                e_vals,
                sigmas or DEFAULT_SIGMA,
                hosts=hosts,
                fission_hours=hours,
                executor=ex,
                progress=lambda d, t: click.echo(f"  {d}/{t} (e, sigma) done", err=True),
            )
        write_netcdf_atomic(ds, output)
        for i, h in enumerate(ds.host_name.values):
            qs = ", ".join(
                f"sigma {s:g}: {q:.4g} au"
                for s, q in zip(ds.sigma.values, ds.q_max_envelope.isel(host=i).values, strict=True)
            )
            click.echo(
                f"{h}: largest break-up pericentre over e <= {ds.e.values.max():.6g} "
                f"({hours:g} h fission): {qs}"
            )
        click.echo(f"wrote {output} ({ds.attrs['wall_seconds']:.0f} s on {ds.attrs['executor']})")
        return
    body = body_from_options(body_kw)
    from spinmodel.breakup.times import summary

    if radiation is not None and not radiation.is_zero:
        return _body_yorp(body, radiation, sigmas, walks, split_walks, max_orbits, omega0,
                          period_hours, retrograde, seed, workers, output)  # fmt: skip

    with _executor(workers) as ex:
        reports = report.body_report(
            body,
            sigmas,
            walks=walks,
            max_orbits=max_orbits,
            omega0=omega0,
            period_hours=period_hours,
            retrograde=retrograde,
            seed=seed,
            executor=ex,
        )
    for r in reports:
        click.echo(r.verdict.summary())
        if r.times is not None:
            click.echo(summary(r.times, body.period_yr))
    if output is not None:
        ds = report.body_dataset(body, reports)
        if radiation is not None:  # --yorp 0: today's numbers, the torque recorded
            ds.attrs.update(radiation.attrs(body))
        write_netcdf_atomic(ds, output)
        click.echo(f"wrote {output}")


def _body_yorp(body, radiation, sigmas, walks, split_walks, max_orbits, omega0, period_hours,
               retrograde, seed, workers, output):  # fmt: skip
    """`spinmodel breakup --body NAME --yorp C`: the time to fission with the torque."""
    from spinmodel.breakup import yorp_report
    from spinmodel.io import write_netcdf_atomic

    check_count("--split-walks", split_walks, minimum=0)
    with _executor(workers) as ex:
        reports = yorp_report.yorp_body_report(
            body,
            radiation,
            sigmas,
            walks=walks,
            split_walks=split_walks,
            max_orbits=max_orbits,
            omega0=omega0,
            period_hours=period_hours,
            retrograde=retrograde,
            seed=seed,
            executor=ex,
        )
    for r in reports:
        click.echo(r.verdict.summary())
        click.echo(yorp_report.yorp_summary(r, body, radiation))
    if output is not None:
        write_netcdf_atomic(yorp_report.yorp_body_dataset(body, reports, radiation), output)
        click.echo(f"wrote {output}")


#: The white dwarf's luminosity in the boundary when none is given, L_sun.
DEFAULT_WD_LUMINOSITY = 1e-3


def _boundary(sigmas, ykw, body_kw, output, overwrite):
    """`spinmodel breakup --yorp C -o FILE`: q_max with the torque over radius and time."""
    from spinmodel import bodies
    from spinmodel.breakup.yorp_fission import BOUNDARY_RADII_M, boundary_dataset
    from spinmodel.errors import check_real
    from spinmodel.io import write_netcdf_atomic
    from spinmodel.radiation import white_dwarf_cooling_age, white_dwarf_luminosity

    if ykw["yorp_rate"] is not None:
        raise UserError(
            "both --yorp and --yorp-rate given; accepted: one of them (the boundary takes --yorp)"
        )
    c = check_real("--yorp", ykw["yorp"])
    if ykw["luminosity"] is not None and ykw["cooling_age"] is not None:
        raise UserError("both --luminosity and --cooling-age given; accepted: one of them")
    if output is None:
        raise UserError("the boundary needs --output FILE.nc (or give --body / an orbit)")
    _claim(output, overwrite)
    radii = BOUNDARY_RADII_M
    if ykw["radius_m"] is not None:
        radii = (check_real("--radius-m", ykw["radius_m"], lo=0.0),)
    wd_mass = bodies.HOSTS["white-dwarf"]
    if ykw["cooling_age"] is not None:
        wd_lum = white_dwarf_luminosity(ykw["cooling_age"], wd_mass)
    elif ykw["luminosity"] is not None:
        wd_lum = check_real("--luminosity", ykw["luminosity"], lo=0.0)
    else:
        wd_lum = DEFAULT_WD_LUMINOSITY
    sun = ("Sun", 1.0, 1.0)
    wd = ("white dwarf", wd_mass, wd_lum)
    host = body_kw.get("host")
    if body_kw.get("host_mass") is not None:
        raise UserError(
            "--host-mass with the YORP boundary; accepted: --host sun or --host white-dwarf "
            "(with --luminosity or --cooling-age)"
        )
    hosts = (sun,) if host == "sun" else (wd,) if host == "white-dwarf" else (sun, wd)
    hours = report_hours(body_kw)
    sigma = sigmas[0] if sigmas else 0.2
    click.echo(
        f"YORP boundary: C = {c:g}, e = 0.9684, sigma = {sigma:g}, fission {hours:g} h; "
        f"white dwarf {wd_mass:g} M_sun at {wd_lum:.3g} L_sun (Mestel cooling age "
        f"{white_dwarf_cooling_age(wd_lum, wd_mass):.4g} Myr)",
        err=True,
    )
    ds = boundary_dataset(
        [c],
        sigma=sigma,
        radii_m=radii,
        hosts=hosts,
        fission_hours=hours,
        progress=lambda d, t: click.echo(f"  {d}/{t} (host, radius, horizon) done", err=True),
    )
    write_netcdf_atomic(ds, output)
    for h, name in enumerate(ds.host_name.values):
        click.echo(f"{name} ({ds.host_luminosity_lsun.values[h]:.3g} L_sun): q_max in au, "
                   f"C = {c:g}; without radiation {ds.q_max_gravity.values[h]:.4g} au")  # fmt: skip
        click.echo("    radius   " + "  ".join(f"{t:>10.3g} yr" for t in ds.horizon.values))
        for j, r in enumerate(ds.radius.values):
            row = "  ".join(f"{q:>13.4g}" for q in ds.q_max.values[h, 0, j])
            click.echo(f"  {r:>6g} m  {row}")
    click.echo(f"wrote {output}")


def report_hours(body_kw) -> float:
    from spinmodel.breakup import report

    return report.fission_period_hours(body_kw.get("fission_hours"), body_kw.get("density"))

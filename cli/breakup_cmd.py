"""`spinmodel breakup`: the break-up atlas, or the verdict and time to fission for one body."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from spinmodel import bodies
from spinmodel.errors import ParameterError

from .body_options import body_from_options, body_options, describes_body
from .common import UserError, check_output_folder, user_errors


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
    check_output_folder(output)
    if output.exists() and not overwrite:
        raise UserError(f"--output {str(output)!r} exists; accepted: a new file, or --overwrite")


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
    "--max-orbits",
    type=int,
    default=200_000,
    show_default=True,
    help="Body: orbit cap per exact walk.",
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
def breakup_cmd(sigmas, e_count, walks, max_orbits, workers, output, overwrite, **body_kw):
    """Which orbits spin apart, and how fast.

    Without a body: the atlas of the largest break-up pericentre q_max over e and sigma for
    the given host (default: the Sun and a 0.6 M_sun white dwarf) and fission criterion.
    With --body NAME or an orbit (--a/--e/--q/--period-years): the verdict and, where the
    chaotic sea reaches the fission spin, the time to fission in years.
    """
    from spinmodel import breakup

    _claim(output, overwrite)
    if not describes_body(body_kw):
        from spinmodel.breakup.atlas import DEFAULT_E, DEFAULT_SIGMA, build_atlas
        from spinmodel.io import write_netcdf_atomic

        if output is None:
            raise UserError("the atlas needs --output FILE.nc (or give --body / an orbit)")
        if e_count < 2:
            raise UserError(f"--e-count {e_count!r} is out of range; accepted: >= 2")
        e_vals = DEFAULT_E if e_count == 20 else tuple(1.0 - np.logspace(-1, -4, e_count))
        hosts = None
        if body_kw.get("host_mass") is not None or body_kw.get("host") is not None:
            m = bodies.host_mass(body_kw.get("host_mass"), body_kw.get("host"))
            hosts = {body_kw.get("host") or f"{m:g} M_sun": m}
        hours = _fission_hours(body_kw)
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
        for h in ds.host.values:
            qs = ", ".join(
                f"sigma {s:g}: {q:.4g} au"
                for s, q in zip(ds.sigma.values, ds.q_max_envelope.sel(host=h).values, strict=True)
            )
            click.echo(
                f"{h}: largest break-up pericentre over e <= {ds.e.values.max():.6g} "
                f"({hours:g} h fission): {qs}"
            )
        click.echo(f"wrote {output} ({ds.attrs['wall_seconds']:.0f} s on {ds.attrs['executor']})")
        return
    body = body_from_options(body_kw)
    sig_list = list(sigmas) or ([body.sigma] if body.sigma is not None else [])
    if not sig_list:
        raise UserError(
            f"body {body.name!r} has no assumed sigma; give --sigma "
            "(accepted: a finite number in (0, 1))"
        )
    rows = []
    for s in sig_list:
        v = breakup.verdict(body, s)
        click.echo(v.summary())
        t_yr = lo_yr = hi_yr = math.nan
        if v.possible:
            dt = breakup.diffusion_time(body.e, s, v.omega_fission, barrier=v.barrier)
            t_yr = body.years(dt.mean)
            sd = body.years(dt.std)
            note = (
                ""
                if dt.k_eff_min >= 3
                else (
                    f" (K_eff falls to {dt.k_eff_min:.2g} on the way: near the barrier the "
                    "diffusion time is a lower bound)"
                )
            )
            click.echo(
                f"  time to fission (Fokker-Planck from omega = 0): mean "
                f"{body.describe_time(dt.mean)}, spread (1 sd) {sd:.3g} yr{note}"
            )
            lo_yr, hi_yr = t_yr - sd, t_yr + sd
            if walks:
                wt = breakup.walk_times(
                    body.e, s, v.omega_fission, n_chains=walks, n_max=max_orbits, executor=None
                )
                if wt.censored:
                    click.echo(
                        f"  exact walks: {wt.censored} of {walks} had not reached "
                        f"fission after {max_orbits} orbits"
                    )
                else:
                    m, a, b = wt.mean_ci()
                    click.echo(
                        f"  exact walks ({walks}): mean {body.describe_time(m)}, 95% CI "
                        f"[{body.years(a):.3g}, {body.years(b):.3g}] yr"
                    )
                    lo_yr, hi_yr, t_yr = body.years(a), body.years(b), body.years(m)
        rows.append((s, v, t_yr, lo_yr, hi_yr))
    if output is not None:
        _write_body(output, body, rows)
        click.echo(f"wrote {output}")


def _fission_hours(kw) -> float:
    if kw.get("fission_hours") is not None and kw.get("density") is not None:
        raise ParameterError("both --fission-hours and --density given; accepted: one")
    if kw.get("density") is not None:
        return bodies.fission_period_from_density(kw["density"])
    if kw.get("fission_hours") is not None:
        return float(kw["fission_hours"])
    return bodies.DEFAULT_FISSION_PERIOD_HOURS


def _write_body(output: Path, body, rows) -> None:
    import xarray as xr

    from spinmodel.io import write_netcdf_atomic
    from spinmodel.provenance import provenance

    s = np.array([r[0] for r in rows])
    ds = xr.Dataset(
        {
            "fission_time": (
                "sigma",
                np.array([r[2] for r in rows]),
                {
                    "units": "yr",
                    "long_name": "time to fission (NaN where the chaotic sea never "
                    "reaches the fission spin)",
                },
            ),
            "fission_time_low": (
                "sigma",
                np.array([r[3] for r in rows]),
                {"units": "yr", "long_name": "lower end of the time-to-fission interval"},
            ),
            "fission_time_high": (
                "sigma",
                np.array([r[4] for r in rows]),
                {"units": "yr", "long_name": "upper end of the time-to-fission interval"},
            ),
            "omega_barrier": (
                "sigma",
                np.array([r[1].barrier.omega_upper for r in rows]),
                {"units": "n", "long_name": "upper barrier of the chaotic sea"},
            ),
            "omega_fission": (
                (),
                rows[0][1].omega_fission,
                {"units": "n", "long_name": "fission spin"},
            ),
            "breakup_possible": (
                "sigma",
                np.array([int(r[1].possible) for r in rows]),
                {"units": "1", "long_name": "1 where the sea reaches the fission spin"},
            ),
        },
        coords={"sigma": ("sigma", s, {"units": "1", "long_name": "triaxiality (B - A)/C"})},
    )
    ds.attrs.update(
        provenance(
            body=body.name,
            e=body.e,
            a_au=body.a,
            q_au=body.q,
            period_yr=body.period_yr,
            host_mass_msun=body.host_mass_msun,
            fission_period_hours=body.fission_period_hours,
            mean_motion_rad_per_day=body.n_rad_per_day,
        )
    )
    write_netcdf_atomic(ds, output)

"""`spinmodel trace`: exact aphelion states of N orbits."""

from __future__ import annotations

import click

from spinmodel import AphelionMap, SpinModel, bodies
from spinmodel.io import write_netcdf_atomic

from .common import (check_output_folder, integrator_option, model_options, output_option,
                     user_errors)
from .progress import progress_bar


@click.command("trace")
@model_options
@click.option("--theta0", type=float, default=0.0, show_default=True,
              help="Aphelion angle of the long axis from pericentre, rad.")
@click.option("--omega0", type=float, default=200.0, show_default=True,
              help="Aphelion spin rate, units of n.")
@click.option("--orbits", type=int, default=400, show_default=True, help="Number of orbits.")
@integrator_option("cvodes")
@output_option("trace.nc")
@user_errors
def trace_cmd(body, e, sigma, theta0, omega0, orbits, integrator, output) -> None:
    """Integrate the exact equation of motion for ORBITS orbits, aphelion to aphelion.

    Defaults reproduce the setting of the paper's Fig. 1 (2006 HY51, sigma = 0.2, 400 orbits).
    """
    check_output_folder(output)
    b, e, sigma = bodies.resolve(body, e, sigma)
    amap = AphelionMap(SpinModel(e, sigma), backend=integrator)
    from spinmodel.errors import check_count, check_real

    check_count("orbits", orbits, minimum=1)
    check_real("theta0", theta0)
    check_real("omega0", omega0)
    with progress_bar(total=orbits, unit="orbit", desc="trace") as bar:
        ds = amap.trace(theta0, omega0, orbits, body=b.name if b else None, callback=bar.update)
    write_netcdf_atomic(ds, output)
    om = ds.omega.values
    click.echo(f"{orbits} orbits of {b.name if b else 'e=' + str(e)} (e={e}, sigma={sigma}) "
               f"with {integrator}: omega from {om[0]:.3f} n to {om[-1]:.3f} n, "
               f"range [{om.min():.3f}, {om.max():.3f}] n; wrote {output}")

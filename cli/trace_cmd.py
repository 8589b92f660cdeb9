"""`spinmodel trace`: exact aphelion states of N orbits, checkpointed and resumable."""

from __future__ import annotations

import click

from spinmodel import AphelionMap, SpinModel, bodies
from spinmodel.aphelion import run_trace

from .common import (
    claim_output,
    integrator_option,
    model_options,
    notice,
    output_option,
    user_errors,
)
from .progress import ResumableProgress


@click.command("trace")
@model_options
@click.option("--theta0", type=float, default=0.0, show_default=True,
              help="Aphelion angle of the long axis from pericentre, rad.")
@click.option("--omega0", type=float, default=200.0, show_default=True,
              help="Aphelion spin rate, units of n.")
@click.option("--orbits", type=int, default=400, show_default=True, help="Number of orbits.")
@click.option("--checkpoint-every", type=int, default=None,
              help="Orbits per checkpoint piece, >= 1 (default 10000 fast, 50 CasADi).")
@click.option("--tol", type=float, default=1e-10, show_default=True,
              help="Tolerance of the fast engine.")
@integrator_option("cvodes")
@output_option("trace.nc")
@user_errors
def trace_cmd(body, e, sigma, theta0, omega0, orbits, checkpoint_every, tol, integrator,
              output, overwrite) -> None:
    """Integrate the exact equation of motion for ORBITS orbits, aphelion to aphelion.

    Defaults reproduce the setting of the paper's Fig. 1 (2006 HY51, sigma = 0.2, 400 orbits).
    Long runs (e.g. --integrator fast --orbits 1000000) checkpoint to OUTPUT.parts/ and resume
    from there when rerun after an interruption.
    """
    b, e, sigma = bodies.resolve(body, e, sigma)
    amap = AphelionMap(SpinModel(e, sigma), backend=integrator, tol=tol)
    with claim_output(output, overwrite=overwrite, checkpointed=True), \
            ResumableProgress("orbit", "trace") as bar:
        ds = run_trace(amap, theta0, omega0, orbits, output=output,
                       checkpoint_every=checkpoint_every, body=b.name if b else None,
                       progress=bar.update, on_start=bar.on_start, notice=notice,
                       overwrite=overwrite)
    om = ds.omega.values
    click.echo(f"{orbits} orbits of {b.name if b else 'e=' + str(e)} (e={e}, sigma={sigma}) "
               f"with {amap.describe()}: omega from {om[0]:.3f} n to {om[-1]:.3f} n, "
               f"range [{om.min():.3f}, {om.max():.3f}] n; wrote {output}")

"""`spinmodel area`: area preservation (det J) of the exact map or a theta-star surrogate."""

from __future__ import annotations

from pathlib import Path

import click

from spinmodel.bodies import spin_text
from spinmodel.registry import INTERPOLATIONS

from .body_options import model_options, resolve
from .common import claim_output, output_option, user_errors


@click.command("area")
@model_options
@click.option(
    "--surrogate",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="theta-star store to diagnose (default: the bundled one).",
)
@click.option("--exact", is_flag=True, help="Diagnose the exact map instead (compiled engine).")
@click.option(
    "--interpolation",
    type=click.Choice(sorted(INTERPOLATIONS)),
    default="bicubic",
    show_default=True,
    help="Interpolation of the surrogate store.",
)
@click.option(
    "--omega-min",
    type=float,
    default=955.0,
    show_default=True,
    help="Lowest aphelion spin of the grid, units of n.",
)
@click.option(
    "--omega-max",
    type=float,
    default=975.0,
    show_default=True,
    help="Highest aphelion spin of the grid, units of n.",
)
@click.option(
    "--omega-points",
    type=int,
    default=201,
    show_default=True,
    help="Spin points of the grid, both ends included (>= 2).",
)
@click.option(
    "--theta-points",
    type=int,
    default=32,
    show_default=True,
    help="Angle points over [0, pi), spacing pi/N (>= 1).",
)
@output_option("area.nc")
@user_errors
def area_cmd(
    body_spec,
    surrogate,
    exact,
    interpolation,
    omega_min,
    omega_max,
    omega_points,
    theta_points,
    output,
    overwrite,
):
    """Map det J - 1 over (omega, theta): 0 for an area-preserving map.

    A negative departure near an elliptic fixed point makes the surrogate map an attractor
    (spurious resonance capture). Prints where the departure is largest and its sign.
    """
    from spinmodel.area import area_source, check_grid, det_map_of
    from spinmodel.io import check_output, write_netcdf_atomic
    from spinmodel.surrogates import open_store

    b, e, sigma = resolve(body_spec)
    check_grid(omega_min, omega_max, omega_points, theta_points)
    path = area_source(b, e, sigma, exact=exact, surrogate=surrogate)
    check_output(output, inputs=[("--surrogate", path)])
    # the store is opened and checked (layout, model, finite values) before the lock
    store = None if path is None else open_store(path, e=e, sigma=sigma, kind="theta-star")
    with claim_output(output, inputs=[("--surrogate", path)], overwrite=overwrite):
        ds = det_map_of(
            e,
            sigma,
            store,
            interpolation=interpolation,
            omega_min=omega_min,
            omega_max=omega_max,
            omega_points=omega_points,
            theta_points=theta_points,
        )
        write_netcdf_atomic(ds, output)
    a = ds.attrs
    click.echo(
        f"{a['map']}: max |det J - 1| = {a['max_abs_departure']:.3e} "
        f"({'expanding' if a['departure_sign'] > 0 else 'contracting'}) at omega = "
        f"{spin_text(a['worst_omega'], b, '.3f')}, theta = {a['worst_theta']:.3f} rad; "
        f"mean log det = {a['mean_log_det']:.3e} over {omega_min:g}..{omega_max:g} n; "
        f"wrote {output}"
    )

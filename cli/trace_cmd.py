"""`spinmodel trace`: exact aphelion states of N orbits, checkpointed and resumable."""

from __future__ import annotations

import click

from spinmodel.bodies import spin_text, time_text
from spinmodel.errors import ParameterError

from .body_options import model_options, resolve
from .common import (
    claim_output,
    given_option,
    integrator_option,
    notice,
    output_option,
    user_errors,
)
from .names import library_backend, shown_backend
from .progress import ResumableProgress


@click.command("trace")
@model_options
@click.option(
    "--theta0",
    type=float,
    default=0.0,
    show_default=True,
    help="Aphelion angle of the long axis from pericentre, rad.",
)
@click.option(
    "--omega0", type=float, default=200.0, show_default=True, help="Aphelion spin rate, units of n."
)
@click.option("--orbits", type=int, default=400, show_default=True, help="Number of orbits.")
@click.option(
    "--checkpoint-every",
    type=int,
    default=None,
    help="Orbits per checkpoint piece, >= 1 (default 10000 on the engine, 50 on CVODES or "
    "IDAS; with --model 3d: 20 on the engine, 10 on CVODES or IDAS).",
)
@click.option(
    "--tol",
    type=float,
    default=1e-10,
    show_default=True,
    help="Tolerance of the compiled engine (--integrator engine).",
)
@integrator_option("cvodes")
@click.option(
    "--model",
    "model_kind",
    type=click.Choice(["planar", "3d"]),
    default="planar",
    show_default=True,
    help="Planar model, or the 3D rigid body (spinmodel.spin3d).",
)
@click.option(
    "--obliquity",
    type=float,
    default=0.0,
    show_default=True,
    help="3D: tilt of the C axis from the orbit normal, degrees.",
)
@click.option(
    "--rho",
    type=float,
    default=0.6,
    show_default=True,
    help="3D: (C-A)/B in [sigma, 1] (0.6: homogeneous ellipsoid with c = a/2).",
)
@click.option(
    "--wobble",
    type=float,
    default=0.0,
    show_default=True,
    help="3D: angle between the spin and the C axis, degrees.",
)
@click.option(
    "--node",
    type=float,
    default=0.0,
    show_default=True,
    help="3D: azimuth from pericentre of the tilt axis, degrees.",
)
@click.option(
    "--yorp-c2",
    type=float,
    default=0.0,
    show_default=True,
    help="3D with --yorp/--yorp-rate: the P2(cos obliquity) share c2 of the torque's spin "
    "component (docs/spin3d.md; 0: no obliquity dependence).",
)
@click.option(
    "--yorp-obliquity-ratio",
    type=float,
    default=0.0,
    show_default=True,
    help="3D with --yorp/--yorp-rate: the obliquity component Y_eps as a multiple of the "
    "spin component Y (signed; 0: none).",
)
@output_option("trace.nc")
@user_errors
def trace_cmd(
    body_spec,
    theta0,
    omega0,
    orbits,
    checkpoint_every,
    tol,
    integrator,
    model_kind,
    obliquity,
    rho,
    wobble,
    node,
    yorp_c2,
    yorp_obliquity_ratio,
    output,
    overwrite,
    radiation=None,
) -> None:
    """Integrate the exact equation of motion for ORBITS orbits, aphelion to aphelion.

    Defaults reproduce the setting of the paper's Fig. 1 (2006 HY51, sigma = 0.2, 400 orbits).
    Long runs (e.g. --integrator engine --orbits 1000000) checkpoint to OUTPUT.parts/ and resume
    from there when rerun after an interruption; so do 3D traces (--model 3d).
    With --yorp C or --yorp-rate R the YORP torque is on (a body or an orbit; the spin must
    stay above the pericentre rate, where the rotation average holds; --model 3d: the spin
    component along the C axis only); --yorp 0 is the same map as without it.
    """
    from spinmodel import AphelionMap, SpinModel
    from spinmodel.aphelion import run_trace

    integrator = library_backend(integrator)  # the library's name of the engine: "fast"
    b, e, sigma = resolve(body_spec)
    if radiation is not None and b is None:
        raise ParameterError(
            "--yorp / --yorp-rate need the orbit (mean motion and semimajor axis); accepted: "
            "--body NAME or an orbit (--a/--q/--period-years with --e)"
        )
    given3d = [
        f"--{name.replace('_', '-')}"
        for name in ("yorp_c2", "yorp_obliquity_ratio")
        if given_option(name)
    ]
    if given3d and model_kind != "3d":
        raise ParameterError(
            f"{' / '.join(given3d)} with the planar model, which has no obliquity; "
            "accepted: --model 3d, or leave it out"
        )
    if given3d and radiation is None:
        raise ParameterError(
            f"{' / '.join(given3d)} without a torque; accepted: with --yorp C or "
            "--yorp-rate VALUE[UNIT], or leave it out"
        )
    if model_kind == "3d":
        return _trace_3d(
            radiation,
            b,
            e,
            sigma,
            rho,
            theta0,
            omega0,
            orbits,
            obliquity,
            node,
            wobble,
            checkpoint_every,
            tol,
            integrator,
            output,
            overwrite,
            yorp_c2,
            yorp_obliquity_ratio,
        )
    if (obliquity, wobble) != (0.0, 0.0):
        raise ParameterError(
            f"--obliquity {obliquity:g} / --wobble {wobble:g} with the planar "
            "model; accepted: 0, or --model 3d"
        )
    given = [f"--{name}" for name in ("rho", "node") if given_option(name)]
    if given:
        raise ParameterError(
            f"{' / '.join(given)} with the planar model, which has no such setting; "
            "accepted: --model 3d, or leave it out"
        )
    if radiation is not None and not radiation.is_zero:
        from spinmodel.radiation import YorpTraceMap

        amap = YorpTraceMap(e, sigma, radiation.y(b), backend=integrator, tol=tol)
    else:
        amap = AphelionMap(SpinModel(e, sigma), backend=integrator, tol=tol)
    amap.check_spin(omega0, "omega0")  # before the output is claimed
    with (
        claim_output(output, overwrite=overwrite, checkpointed=True),
        ResumableProgress("orbit", "trace") as bar,
    ):
        ds = run_trace(
            amap,
            theta0,
            omega0,
            orbits,
            output=output,
            checkpoint_every=checkpoint_every,
            body=b.name if b else None,
            progress=bar.update,
            on_start=bar.on_start,
            notice=notice,
            overwrite=overwrite,
        )
        if radiation is not None:  # the torque's parameters, with units, in the dataset
            from spinmodel.io import write_netcdf_atomic

            ds.attrs.update(radiation.attrs(b))
            write_netcdf_atomic(ds, output)
    om = ds.omega.values
    click.echo(
        f"{time_text(orbits, b, 'd')} of {b.name if b else 'e=' + str(e)} (e={e}, "
        f"sigma={sigma}) with {shown_backend(amap.describe())}: omega from "
        f"{spin_text(om[0], b, '.3f')} to {spin_text(om[-1], b, '.3f')}, "
        f"range [{om.min():.3f}, {om.max():.3f}] n; wrote {output}"
    )


def _trace_3d(
    radiation,
    b,
    e,
    sigma,
    rho,
    theta0,
    omega0,
    orbits,
    obliquity,
    node,
    wobble,
    checkpoint_every,
    tol,
    integrator,
    output,
    overwrite,
    yorp_c2=0.0,
    ratio=0.0,
) -> None:
    """`trace --model 3d`: the 3D rigid body from a tilted start (spinmodel.spin3d); with a
    torque, docs/spin3d.md's rotation-averaged form: spin component Y (a/r)^2 [(1 - c2) +
    c2 P2(cos eps)] along C and obliquity component Y_eps = ``ratio`` * Y."""
    import math

    import numpy as np

    from spinmodel.spin3d import AphelionMap3D, SpinModel3D, run_trace3d

    yk = {}
    if radiation is not None:
        y = radiation.y(b)
        yk = {"yorp": y, "yorp_c2": yorp_c2, "yorp_obliquity": ratio * y}
    model = SpinModel3D(e, sigma, rho)
    if yk:
        # the start in degrees first (errors name the value as given), then refuse a start
        # where the rotation average fails, before the output is claimed
        from spinmodel.errors import check_real

        kw = {"lo": 0.0, "hi": 180.0, "lo_open": False, "hi_open": False}
        check_real("obliquity", obliquity, **kw)
        check_real("node", node)
        check_real("wobble", wobble, **kw)
        AphelionMap3D(model, integrator, tol=tol, **yk).check_start(
            model.state(
                theta0,
                omega0,
                obliquity=math.radians(obliquity),
                node=math.radians(node),
                wobble=math.radians(wobble),
            )
        )
    with (
        claim_output(output, overwrite=overwrite, checkpointed=True),
        ResumableProgress("orbit", "trace") as bar,
    ):
        ds = run_trace3d(
            model,
            theta0,
            omega0,
            orbits,
            obliquity_deg=obliquity,
            node_deg=node,
            wobble_deg=wobble,
            backend=integrator,
            tol=tol,
            body=b.name if b else None,
            output=output,
            checkpoint_every=checkpoint_every,
            progress=bar.update,
            on_start=bar.on_start,
            notice=notice,
            overwrite=overwrite,
            extra_attrs=None if radiation is None else radiation.attrs(b),
            **yk,
        )
    wz = ds.omega_z.values
    obl = np.degrees(ds.obliquity.values)
    click.echo(
        f"{time_text(orbits, b, 'd')} of {b.name if b else 'e=' + str(e)} in 3D (e={e}, "
        f"sigma={sigma}, rho={rho}) with {shown_backend(ds.attrs['integrator'])}: omega_z from "
        f"{spin_text(wz[0], b, '.3f')} to {spin_text(wz[-1], b, '.3f')}, obliquity from "
        f"{obl[0]:.3f} to {obl[-1]:.3f} deg; wrote {output}"
    )

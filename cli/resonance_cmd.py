"""`spinmodel resonance`: periodic points of the exact map, their stability and a check orbit."""

from __future__ import annotations

import math
import time

import click

from spinmodel.bodies import spin_text, time_text
from spinmodel.constants import PAPER_OMEGA0, PAPER_ORBITS, PAPER_THETA0, RESONANCE_ABSTOL
from spinmodel.errors import check_count

from .body_options import model_options, resolve
from .common import claim_output, output_option, refuse_given, user_errors
from .names import SCAN_INTEGRATORS, integrator_type, library_backend, refine_type, scan_refine
from .progress import progress_bar


def _model(body_spec):
    from spinmodel import SpinModel

    b, e, sigma = resolve(body_spec)
    return b, SpinModel(e, sigma)


def _describe(fp, body=None) -> str:
    st = fp.stability
    ev = ", ".join(f"{z.real:+.6f}{z.imag:+.6f}i" for z in st.eigenvalues)
    extra = (
        f", rotation number {st.rotation_number:.4f}, island +-{fp.island:.4f} n"
        if fp.kind == "elliptic"
        else f", multiplier {st.multiplier:.4f}"
    )
    return (
        f"theta={fp.theta:.8f} rad, omega={spin_text(fp.omega, body, '.6f')}, period {fp.period}, "
        f"m={fp.half_turns}: {fp.kind} (trace {st.trace:+.6f}, eigenvalues {ev}, "
        f"residue {st.residue:+.4f}{extra}); Omega={fp.Omega:.4f} n "
        f"({'<' if fp.paper_criterion else '>='} 1/pi); residual {fp.residual:.2g}, "
        f"{fp.iterations} Newton iteration(s)"
    )


@click.group("resonance")
def resonance_cmd() -> None:
    """Spin-orbit resonances: fixed points and cycles of the exact aphelion map.

    Default runs reproduce the paper's Fig. 6 check (2006 HY51, sigma = 0.2, start
    theta = 4.71115727 rad, omega = 966.514171 n, 400 orbits).
    """


@resonance_cmd.command("find")
@model_options
@click.option(
    "--theta0",
    type=float,
    default=PAPER_THETA0,
    show_default=True,
    help="Guess of the aphelion angle from pericentre, rad.",
)
@click.option(
    "--omega0",
    type=float,
    default=PAPER_OMEGA0,
    show_default=True,
    help="Guess of the aphelion spin rate, units of n.",
)
@click.option(
    "--half-turns",
    type=int,
    default=None,
    help="Half-turns m per cycle (default: from k orbits of the guess).",
)
@click.option("--period", type=int, default=1, show_default=True, help="Orbits per cycle k.")
@click.option(
    "--from-walk",
    "from_walk",
    type=click.Path(dir_okay=False),
    default=None,
    help="Walk output (theta_final, omega_final, captured): refine every "
    "captured endpoint instead of --theta0/--omega0.",
)
@click.option(
    "--abstol",
    type=float,
    default=RESONANCE_ABSTOL,
    show_default=True,
    help="Newton tolerance on max|G| (keep above the ~1e-9 noise floor).",
)
@click.option(
    "--max-iter", type=int, default=20, show_default=True, help="Most Newton iterations (>= 1)."
)
@click.option(
    "--island-orbits",
    type=int,
    default=PAPER_ORBITS,
    show_default=True,
    help="Orbits a start must stay trapped in the island estimate.",
)
@output_option("resonance_find.nc")
@user_errors
def find_cmd(
    body_spec,
    theta0,
    omega0,
    half_turns,
    period,
    from_walk,
    abstol,
    max_iter,
    island_orbits,
    output,
    overwrite,
) -> None:
    """Newton-refine a resonance (CasADi rootfinder, CVODES sensitivities) and classify it."""
    import numpy as np

    from spinmodel import resonance as res
    from spinmodel.io import open_checked, write_netcdf_atomic

    with claim_output(output, inputs=[("--from-walk", from_walk)], overwrite=overwrite):
        b, model = _model(body_spec)
        name = b.name if b else None
        check_count("max_iter", max_iter, minimum=1)
        check_count("island_orbits", island_orbits, minimum=1)
        t0 = time.perf_counter()
        kw = dict(period=period, abstol=abstol, max_iter=max_iter, island_orbits=island_orbits)
        if from_walk is None:
            fp = res.find_fixed_point(model, theta0, omega0, half_turns=half_turns, **kw)
            ds = res.fixed_points_dataset([fp], model, body=name, integrator="cvodes")
            click.echo(_describe(fp, b))
        else:
            walk = open_checked(from_walk, required=("theta_final", "omega_final", "captured"))
            n_cap = int(np.asarray(walk["captured"].values, dtype=bool).sum())
            with progress_bar(total=n_cap, unit="chain", desc="find") as bar:
                ds, failures = res.refine_walk_captures(
                    model, walk, source=from_walk, body=name, progress=bar.update, **kw
                )
            for msg in failures:
                click.echo(f"warning: {msg}", err=True)
            kinds = [str(k) for k in ds["stability"].values]
            click.echo(
                f"{ds.sizes['point']} of {n_cap} captured endpoints refined "
                f"({kinds.count('elliptic')} elliptic, {kinds.count('hyperbolic')} "
                f"hyperbolic, {kinds.count('parabolic')} parabolic)"
            )
        write_netcdf_atomic(ds, output)
        click.echo(f"wrote {output} in {time.perf_counter() - t0:.1f} s")


@resonance_cmd.command("scan")
@model_options
@click.option(
    "--omega-min",
    type=float,
    default=955.0,
    show_default=True,
    help="Lower end of the omega band, units of n.",
)
@click.option(
    "--omega-max",
    type=float,
    default=975.0,
    show_default=True,
    help="Upper end of the omega band, units of n.",
)
@click.option(
    "--step",
    type=float,
    default=0.01,
    show_default=True,
    help="Bracketing grid spacing in omega, units of n.",
)
@click.option(
    "--integrator",
    type=integrator_type(SCAN_INTEGRATORS),
    default="cvodes",
    show_default=True,
    help="Backend of the final Newton step and the monodromy matrix: CVODES "
    "sensitivities (CasADi) or the compiled exact engine's variational equations.",
)
@click.option(
    "--refine",
    type=refine_type(),
    default=None,
    hidden=True,
    help="Deprecated spelling of --integrator: casadi = cvodes, fast = engine.",
)
@click.option(
    "--island/--no-island",
    default=True,
    show_default=True,
    help="Estimate island half-widths of elliptic points.",
)
@click.option(
    "--island-orbits",
    type=int,
    default=100,
    show_default=True,
    help="Orbits a start must stay trapped in the island estimate (>= 1).",
)
@output_option("resonance_scan.nc")
@user_errors
def scan_cmd(
    body_spec,
    omega_min,
    omega_max,
    step,
    integrator,
    refine,
    island,
    island_orbits,
    output,
    overwrite,
) -> None:
    """All symmetric period-1 resonances in an omega band (theta = 0 and pi/2 lines)."""
    from spinmodel import resonance as res
    from spinmodel.io import write_netcdf_atomic

    if refine is not None:  # --refine casadi|fast, the old spelling of --integrator
        refuse_given(
            {"integrator": "--integrator"},
            "with --refine, its deprecated spelling",
            "--integrator cvodes|engine alone",
        )
        integrator = refine
    refine = scan_refine(integrator)  # the library's "casadi" / "fast"

    with claim_output(output, inputs=(), overwrite=overwrite):
        b, model = _model(body_spec)
        name = b.name if b else None
        check_count("island_orbits", island_orbits, minimum=1)
        t0 = time.perf_counter()

        def on_start():
            click.echo(
                f"scanning {omega_min:g}..{omega_max:g} n for period-1 points (step "
                f"{step:g} n, Newton and monodromy on {integrator}) ...",
                err=True,
            )

        pts = res.scan_fixed_points(
            model,
            omega_min,
            omega_max,
            step=step,
            refine=refine,
            island=island,
            island_orbits=island_orbits,
            on_start=on_start,
        )
        ds = res.fixed_points_dataset(
            pts,
            model,
            body=name,
            integrator=refine,
            omega_min=omega_min,
            omega_max=omega_max,
            step=step,
        )
        write_netcdf_atomic(ds, output)
        wall = time.perf_counter() - t0
        ell = [p for p in pts if p.kind == "elliptic"]
        agree, rest = res.criterion_agreement(pts)
        low = (
            f"lowest elliptic omega {spin_text(min(p.omega for p in ell), b, '.4f')}"
            if ell
            else "no elliptic point"
        )
        click.echo(
            f"{len(pts)} period-1 points in [{omega_min}, {omega_max}] n: "
            f"{len(ell)} elliptic, "
            f"{low}; Jacobian class agrees with Omega < 1/pi at {agree}/{rest} restoring "
            f"roots (the other {len(pts) - rest} have trace > 2); "
            f"wrote {output} in {wall:.1f} s"
        )


@resonance_cmd.command("verify")
@model_options
@click.option(
    "--theta0",
    type=float,
    default=PAPER_THETA0,
    show_default=True,
    help="Start aphelion angle, rad.",
)
@click.option(
    "--omega0",
    type=float,
    default=PAPER_OMEGA0,
    show_default=True,
    help="Start aphelion spin rate, units of n.",
)
@click.option(
    "--orbits",
    type=int,
    default=PAPER_ORBITS,
    show_default=True,
    help="Exact orbits integrated from the start (>= 1).",
)
@click.option(
    "--integrator",
    type=integrator_type(),
    default="cvodes",
    show_default=True,
    help="Backend of the verification orbits: CasADi CVODES, CasADi IDAS or the compiled "
    "exact engine.",
)
@output_option("resonance_verify.nc")
@user_errors
def verify_cmd(body_spec, theta0, omega0, orbits, integrator, output, overwrite) -> None:
    """Integrate exact orbits from a start and measure its circulation around the resonance."""
    from spinmodel import resonance as res
    from spinmodel.io import write_netcdf_atomic

    with claim_output(output, inputs=(), overwrite=overwrite):
        b, model = _model(body_spec)
        name = b.name if b else None
        check_count("orbits", orbits, minimum=1)
        t0 = time.perf_counter()
        fp = res.find_fixed_point(model, theta0, omega0)
        click.echo("resonance: " + _describe(fp, b))
        ds = res.verify_orbit(
            model,
            theta0,
            omega0,
            orbits,
            fixed_point=fp,
            backend=library_backend(integrator),
            body=name,
        )
        write_netcdf_atomic(ds, output)
        a = ds.attrs
        circ = a.get("circulations", math.nan)
        click.echo(
            f"{time_text(orbits, b, 'd')} with {integrator}: omega in [{a['omega_min']:.6f}, "
            f"{a['omega_max']:.6f}] n (band {a['omega_max'] - a['omega_min']:.4f} n), "
            f"{circ:.2f} circulations ({a['mean_rotation']:.4f} per orbit vs rotation "
            f"number {fp.stability.rotation_number:.4f}), "
            f"{'inside' if a['inside_island'] else 'NOT inside'} the island; "
            f"wrote {output} in {time.perf_counter() - t0:.1f} s"
        )

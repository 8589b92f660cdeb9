"""`spinmodel grid`: build a surrogate store, resumably and in parallel; or check one."""

from __future__ import annotations

import time
from pathlib import Path

import click

from spinmodel.errors import ParameterError
from spinmodel.registry import SURROGATE_KINDS

from .body_options import OPTION_NAMES, SPEC_FIELD, model_options, resolve
from .common import (
    claim_output,
    executor_options,
    integrator_option,
    notice,
    overwrite_option,
    refuse_given,
    user_errors,
)
from .names import library_backend
from .progress import ResumableProgress, progress_bar


@click.command("grid")
@model_options
@click.option(
    "--kind",
    type=click.Choice(tuple(SURROGATE_KINDS)),
    default="random-theta",
    show_default=True,
    help='Surrogate kind: random-theta (the paper\'s "fast method"), theta-star (its '
    "high-fidelity method), or symplectic, the area-preserving generating-function fit of "
    "a theta-star store (--from).",
)
@click.option(
    "--from",
    "from_store",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="symplectic: the theta-star store to fit, or --check's "
    "source store for a symplectic file (default: bundled).",
)
@click.option(
    "--omega-min", type=float, default=None, help="Lowest spin node, n (default per kind)."
)
@click.option("--omega-max", type=float, default=None, help="Highest spin node, n.")
@click.option("--omega-step", type=float, default=None, help="Spin node spacing, n.")
@click.option(
    "--theta-points", type=int, default=None, help="Angle nodes over [0, pi], both ends included."
)
@click.option(
    "--tol",
    type=float,
    default=1e-10,
    show_default=True,
    help="Tolerance of the compiled engine (--integrator engine).",
)
@click.option(
    "--block-rows",
    type=int,
    default=8,
    show_default=True,
    help="omega rows per block (the unit saved as it finishes); a resume needs the same value.",
)
@integrator_option("engine")
@executor_options
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Store to write (default: KIND.nc).",
)
@overwrite_option
@click.option(
    "--check",
    "check_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Instead of building: check STORE against the exact map.",
)
@click.option(
    "--samples",
    type=int,
    default=200,
    show_default=True,
    help="Off-node points recomputed by --check, >= 1 (>= 10 for a symplectic store).",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of --check's sample.")
@user_errors
def grid_cmd(
    body_spec,
    kind,
    from_store,
    omega_min,
    omega_max,
    omega_step,
    theta_points,
    tol,
    block_rows,
    integrator,
    workers,
    scheduler,
    output,
    overwrite,
    check_path,
    samples,
    seed,
):
    """Build a gridded update function (surrogate store) from the exact map.

    Rerunning the same command after an interruption resumes: finished omega-blocks are kept
    in OUTPUT.parts/ and only the rest is computed.
    """
    from spinmodel.check import check_file, is_symplectic_file
    from spinmodel.executor import make_executor
    from spinmodel.grid import GridBuild, GridSpec

    build_only = {
        "kind": "--kind",
        "omega_min": "--omega-min",
        "omega_max": "--omega-max",
        "omega_step": "--omega-step",
        "theta_points": "--theta-points",
        "block_rows": "--block-rows",
        "workers": "--workers",
        "scheduler": "--scheduler",
        "output": "--output",
        "overwrite": "--overwrite",
    }
    if check_path is not None:
        refuse_given(
            {**build_only, **{k: OPTION_NAMES[f] for k, f in SPEC_FIELD.items()}},
            "with --check, which only reads STORE (its model and grid are the store's)",
            "--check STORE with --samples, --seed, --integrator, --tol (and --from for a "
            "symplectic STORE)",
        )
        if from_store is not None and not is_symplectic_file(check_path):
            raise ParameterError(
                f"--from with --check of {str(check_path)!r}, a grid store checked against "
                "the exact map alone; accepted: --from only with a symplectic STORE"
            )
        with progress_bar(total=samples, unit="point", desc="check") as bar:
            text = check_file(
                check_path,
                from_store,
                samples=samples,
                seed=seed,
                integrator=library_backend(integrator),
                tol=tol,
                progress=bar.update,
            )
        click.echo(text)
        return
    refuse_given(
        {"samples": "--samples", "seed": "--seed"},
        "without --check (they set its sample)",
        "--check STORE, or leave them out",
    )
    b, e, sigma = resolve(body_spec)
    if kind == "symplectic":
        refuse_given(
            {
                "omega_step": "--omega-step",
                "theta_points": "--theta-points",
                "block_rows": "--block-rows",
                "integrator": "--integrator",
                "tol": "--tol",
            },
            "with --kind symplectic, which fits the --from store (no exact map is run)",
            "--omega-min / --omega-max, --from, --output",
        )
        _symplectic(b, e, sigma, from_store, omega_min, omega_max, output, overwrite)
        return
    if from_store is not None:
        raise ParameterError(
            f"--from with --kind {kind}, which is built from the exact map; accepted: "
            "--from with --kind symplectic (or with --check of a symplectic store)"
        )
    spec = GridSpec.for_kind(
        kind,
        e,
        sigma,
        omega_min=omega_min,
        omega_max=omega_max,
        omega_step=omega_step,
        theta_points=theta_points,
        integrator=library_backend(integrator),  # the library's "fast" for the engine
        tol=tol,
        body=b.name if b else "",
    )
    output = output or Path(f"{kind}.nc")
    build = GridBuild(spec, output, block_rows=block_rows, overwrite=overwrite, notice=notice)
    with claim_output(output, overwrite=overwrite, existing="check", checkpointed=True):
        state = build.check_compatible()
        if state == "done":
            click.echo(f"{output} is complete for this grid; nothing to do")
            return
        with (
            make_executor(workers, scheduler) as ex,
            ResumableProgress("node", f"grid {kind}") as bar,
        ):
            ds = build.run(ex, progress=bar.update, on_start=bar.on_start)
    click.echo(
        f"wrote {output}: {kind} {ds.sizes['omega']} x {spec.theta_points} nodes, "
        f"omega {spec.omega_min:g}..{spec.omega_max:g} n step {spec.omega_step:g}, "
        f"e={e}, sigma={sigma}, {ex.describe()}"
    )


def _symplectic(body, e, sigma, from_store, omega_min, omega_max, output, overwrite) -> None:
    """Fit the generating function of a theta-star store and write it."""
    from spinmodel.check import symplectic_source
    from spinmodel.surrogates import open_store
    from spinmodel.symplectic import fit_generating_function, write_symplectic

    output = output or Path("symplectic.nc")
    src = symplectic_source(body, e, sigma, from_store)
    with claim_output(output, inputs=[("--from", src)], overwrite=overwrite):
        store = open_store(src, e=e, sigma=sigma, kind="theta-star")
        _check_band(store, omega_min, omega_max)  # before the "fitting" line
        t = time.perf_counter()
        click.echo(f"fitting V(theta*, omega') to {src} ...", err=True)
        ds = fit_generating_function(store, omega_min, omega_max)
        write_symplectic(ds, output)
    a = ds.attrs
    top = a["omega_prime_min"] + (a["omega_prime_points"] - 1) * a["omega_prime_step"]
    click.echo(
        f"wrote {output}: symplectic surrogate over omega' {a['omega_prime_min']:g}.."
        f"{top:g} n from {src} in {time.perf_counter() - t:.1f} s"
    )


def _check_band(store, omega_min, omega_max) -> None:
    """Refuse a --omega-min/--omega-max outside the store's nodes, or reversed."""
    from spinmodel.errors import check_real

    lo, hi = float(store.omega.values[0]), float(store.omega.values[-1])
    for option, value in (("--omega-min", omega_min), ("--omega-max", omega_max)):
        if value is not None:
            check_real(option, value, lo=lo, hi=hi, lo_open=False, hi_open=False)
    if omega_min is not None and omega_max is not None and omega_max <= omega_min:
        raise ParameterError(
            f"--omega-max={omega_max:g} is not above --omega-min={omega_min:g}; accepted: "
            "--omega-min < --omega-max"
        )

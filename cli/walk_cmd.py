"""`spinmodel walk`: Monte-Carlo ensembles of long spin histories."""

from __future__ import annotations

import math
from pathlib import Path

import click

from spinmodel.bodies import time_text
from spinmodel.registry import INTERPOLATIONS, RESOLUTIONS

from .body_options import model_options, resolve
from .common import (
    claim_output,
    executor_options,
    given_option,
    notice,
    output_option,
    user_errors,
)
from .names import walk_method_type
from .progress import ResumableProgress


@click.command("walk")
@model_options
@click.option(
    "--method",
    type=walk_method_type(),
    default="random-theta",
    show_default=True,
    help="The map a walk iterates: random-theta = the paper's surrogate with a fresh "
    'random angle every orbit (its "fast method"); theta-star = its high-fidelity '
    "surrogate; symplectic = area-preserving surrogate (bundled, or from "
    "`grid --kind symplectic`); exact = the exact map on the compiled engine.",
)
@click.option(
    "--surrogate",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Surrogate store (default: the bundled one for body and sigma).",
)
@click.option(
    "--resolution",
    type=click.Choice(sorted(RESOLUTIONS)),
    default="fine",
    show_default=True,
    help="Which bundled random-theta store to use.",
)
@click.option(
    "--interpolation",
    type=click.Choice(sorted(INTERPOLATIONS)),
    default=None,
    help="Surrogate interpolation (default: linear for random-theta, which the "
    "convergence study shows robust at low spin; bicubic for theta-star, as the authors).",
)
@click.option(
    "--chains",
    type=int,
    default=100,
    show_default=True,
    help="Number of chains (independent spin histories), >= 1.",
)
@click.option(
    "--orbits", type=int, default=5_000_000, show_default=True, help="Most orbits per chain."
)
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Seed of the chains' random streams, an integer in [0, 2^64 - 1]; chain c "
    "of seed s is the same in every run.",
)
@click.option(
    "--record-every",
    type=int,
    default=None,
    help="Keep every k-th aphelion spin, k >= 1 (default: ~1000 records per chain).",
)
@click.option(
    "--omega0-min",
    type=float,
    default=None,
    help="Start spins uniform from, n (default 20; for --method symplectic the "
    "surrogate's lower edge + 1 n).",
)
@click.option(
    "--omega0-max",
    type=float,
    default=970.0,
    show_default=True,
    help="... to, n (the authors' 0..4 rad/day ~ 0..970 n).",
)
@click.option(
    "--threshold",
    type=float,
    default=1000.0,
    show_default=True,
    help="Record the first orbit above this spin, n.",
)
@click.option(
    "--capture-width",
    type=float,
    default=2.0,
    show_default=True,
    help="Detector band half-width, n.",
)
@click.option(
    "--capture-delta",
    type=float,
    default=None,
    help="Detector tracker step, rad/day (needs a body or an orbit; default 1e-4 rad/day, "
    "the authors' value; for an explicit model 0.0242 n, its value for 2006 HY51).",
)
@click.option(
    "--n-stuck",
    type=int,
    default=200_000,
    show_default=True,
    help="Orbits inside the band that count as capture. The detector runs on the "
    "deterministic maps only: random-theta chains redraw their angle every orbit, so "
    "it does not stop them (the summary and the dataset say so).",
)
@click.option(
    "--tol",
    type=float,
    default=1e-10,
    show_default=True,
    help="Tolerance of the compiled engine (--method exact).",
)
@executor_options
@output_option("walk.nc")
@user_errors
def walk_cmd(
    body_spec,
    method,
    surrogate,
    resolution,
    interpolation,
    chains,
    orbits,
    seed,
    record_every,
    omega0_min,
    omega0_max,
    threshold,
    capture_width,
    capture_delta,
    n_stuck,
    tol,
    workers,
    scheduler,
    output,
    overwrite,
    radiation=None,
):
    """Run an ensemble of spin histories and print its statistics.

    With no arguments: the paper's random-theta ensemble (its "fast method") for 2006 HY51
    at sigma = 0.2 (100 chains x 5e6 orbits) on the bundled surrogate. An interrupted run
    resumes from the chains it finished (kept in OUTPUT.parts/).
    With --yorp C or --yorp-rate R (a body or an orbit) the walk feels the YORP torque: the
    exact method on the compiled engine with the torque on, a surrogate method with the
    torque's share of each orbit added before and after its step (docs/yorp.md); the
    rotation average is applied at every spin, as in the walks of `spinmodel breakup
    --yorp`. --yorp 0 is the walk without it, bit for bit.
    """
    from spinmodel.executor import make_executor

    _refuse_idle_options(method, surrogate, interpolation)
    b = _refuse_radiation(radiation, body_spec, method)
    with make_executor(workers, scheduler) as ex:
        ex.prepare(["spinmodel.walk"])  # the workers start while the walk is planned
        _walk(ex, body_spec, method, surrogate, resolution, interpolation, chains, orbits,
              seed, record_every, omega0_min, omega0_max, threshold, capture_width,
              capture_delta, n_stuck, tol, output, overwrite, radiation, b)  # fmt: skip


def _refuse_radiation(radiation, body_spec, method):
    """Refuse a torque the walk cannot take (no orbit), before the workers start; returns
    the body (or None) when a torque is given. A kind without a torque kernel is refused
    by `WalkSpec`."""
    from spinmodel.errors import ParameterError

    if radiation is None:
        return None
    b, _, _ = resolve(body_spec)
    if b is None:
        raise ParameterError(
            "--yorp / --yorp-rate need the orbit (mean motion and semimajor axis); accepted: "
            "--body NAME or an orbit (--a/--q/--period-years with --e)"
        )
    return b


def _refuse_idle_options(method, surrogate, interpolation) -> None:
    """Refuse the options that cannot act with this method, before the workers start."""
    from spinmodel.errors import ParameterError

    if surrogate is not None and method == "exact":
        raise ParameterError(
            "--surrogate with --method exact, which runs the exact map itself; accepted: "
            "one of them"
        )
    if method == "exact" and interpolation is not None:
        raise ParameterError(
            "--interpolation with --method exact, which interpolates no store; accepted: "
            "another --method, or leave it out"
        )
    if given_option("resolution") and (surrogate is not None or method != "random-theta"):
        why = "a given --surrogate" if surrogate is not None else f"--method {method}"
        raise ParameterError(
            f"--resolution with {why}: it picks one of the bundled random-theta stores; "
            "accepted: --resolution with the bundled store of --method random-theta"
        )


def _walk(ex, body_spec, method, surrogate, resolution, interpolation, chains, orbits, seed,
          record_every, omega0_min, omega0_max, threshold, capture_width, capture_delta,
          n_stuck, tol, output, overwrite, radiation=None, body=None):  # fmt: skip
    from spinmodel.walk import plan_walk, run_ensemble

    b, e, sigma = resolve(body_spec)
    spec, sur = plan_walk(
        method,
        b,
        e,
        sigma,
        chains,
        orbits,
        seed=seed,
        record_every=record_every,
        omega0_min=omega0_min,
        omega0_max=omega0_max,
        threshold=threshold,
        capture_width=capture_width,
        capture_delta_rad_day=capture_delta,
        n_stuck=n_stuck,
        surrogate=surrogate,
        resolution=resolution,
        interpolation=interpolation,
        tol=tol,
        delta_option="--capture-delta",
        yorp=radiation.y(body) if radiation is not None else 0.0,
    )
    path = sur.ds.attrs["source_path"] if sur is not None else None
    with (
        claim_output(
            output, inputs=[("--surrogate", path)], overwrite=overwrite, checkpointed=True
        ),
        ResumableProgress("chain", f"walk {method}") as bar,
    ):
        ds = run_ensemble(
            spec,
            sur,
            ex,
            output=output,
            progress=bar.update,
            on_start=bar.on_start,
            notice=notice,
            overwrite=overwrite,
            extra_attrs=radiation.attrs(body) if radiation is not None else None,
        )
    click.echo(format_summary(ds, b))
    if radiation is not None:
        click.echo(
            f"with the YORP torque: Y = {ds.attrs['yorp_y_n2']:.6g} n^2, a drift of "
            f"{ds.attrs['yorp_drift_n_per_orbit']:.6g} n per orbit (C = "
            f"{ds.attrs['yorp_coefficient']:.6g}, Scheeres 2007)"
        )
    click.echo(f"wrote {output}")


def format_summary(ds, body) -> str:
    """The walk's statistics as a table: spins in n (and, with a body, in rad/day and as
    rotation periods), times in orbits (and years)."""

    def physical(val, unit):
        if body is None or not math.isfinite(val):
            return ""
        if unit == "n":
            u = body.spin_units(val)
            return f"= {u['rad_per_day']:.4g} rad/d, P_rot {u['period_hours']:.4g} h"
        if unit == "orb":
            return f"= {body.years(val):.3g} yr"
        return ""

    def row(name, key, unit="n", fmt="{:10.1f}"):
        v = ds[key]
        lo, hi = v.attrs["ci95_low"], v.attrs["ci95_high"]
        val = float(v)
        text = fmt.format(val) if math.isfinite(val) else f"{'n/a':>10}"
        ci = (
            f"[{fmt.format(lo).strip()}, {fmt.format(hi).strip()}]"
            if math.isfinite(lo) and math.isfinite(hi)
            else ""
        )
        return f"  {name:<34} {text} {unit:<5} {physical(val, unit):<30}  95% CI {ci}"

    a = ds.attrs
    head = (
        f"{a['method']} walk: {a.get('body', 'explicit model')} e={a['e']} sigma={a['sigma']}, "
        f"{a['chains']} chains x up to {time_text(a['orbits'], body)}, seed {a['seed']}"
    )
    reasons = ds.stop_reason.attrs["flag_meanings"].split()
    counts = [int((ds.stop_reason.values == k).sum()) for k in range(len(reasons))]
    stops = ", ".join(
        f"{r.replace('_', ' ')}: {c}" for r, c in zip(reasons, counts, strict=True) if c
    )
    capture = (
        [
            row("fraction captured", "stat_fraction_captured", "", "{:10.3f}"),
            row("25 % captured by orbit", "stat_capture_q25", "orb", "{:10.3g}"),
            row("50 % captured by orbit", "stat_capture_q50", "orb", "{:10.3g}"),
        ]
        if a.get("capture_detector", "on") == "on"
        else [f"  {'capture detector':<34} {'n/a':>10}        ({a['capture_detector']})"]
    )
    lines = [
        head,
        row("median spin (recorded orbits)", "stat_median_omega"),
        row("maximum spin", "stat_max_omega"),
        *capture,
        row("fission probability", "stat_fission_probability", "", "{:10.3g}")
        if body is not None
        else f"  {'fission probability':<34} {'n/a':>10}        (explicit model: no fission "
        "spin; give --body or an orbit, --a/--q/--period-years)",
        f"  chains stopped: {stops}",
    ]
    return "\n".join(lines)

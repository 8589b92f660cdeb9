"""`spinmodel plot`: the paper's figures and a few more, from datasets or computed afresh."""

from __future__ import annotations

import contextlib
from pathlib import Path

import click

from spinmodel.errors import check_count, check_real
from spinmodel.registry import FIGURES

from .body_options import model_options, resolve
from .common import claim_output, overwrite_option, user_errors
from .progress import progress_bar

FIGURE_NAMES = tuple(FIGURES)


@contextlib.contextmanager
def _bar(total, unit, desc):
    bar = progress_bar(total=total, unit=unit, desc=desc)
    try:
        yield bar
    finally:
        bar.close()


@click.command("plot")
@click.argument("figure", type=click.Choice(FIGURE_NAMES), metavar="FIGURE")
@click.argument("datasets", nargs=-1, type=click.Path(dir_okay=False, path_type=Path))
@model_options
@click.option(
    "--quick", is_flag=True, help="Reduced sizes when computing (seconds; for tests and previews)."
)
@click.option(
    "--orbits",
    type=int,
    default=None,
    help="Exact orbits (fig1, fig2, fig6) or walk orbits (fig5) when computing.",
)
@click.option(
    "--chain", type=int, default=0, show_default=True, help="fig5: position of the chain to show."
)
@click.option(
    "--omega",
    type=float,
    default=200.0,
    show_default=True,
    help="fig3: aphelion spin of the curve, units of n.",
)
@click.option("--dpi", type=int, default=110, show_default=True, help="Resolution of a PNG.")
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Image to write: .png, .pdf or .svg by extension (default FIGURE.png).",
)
@overwrite_option
@user_errors
def plot_cmd(figure, datasets, body_spec, quick, orbits, chain, omega, dpi, output, overwrite):
    """Draw FIGURE from DATASETS (netCDF files the toolkit wrote), or compute what it needs.

    \b
    fig1        aphelion spin of 400 exact orbits         (trace)
    fig2        spin update vs aphelion spin              (one or more traces)
    fig3        d_omega(theta) at omega = 200 n           (store and/or exact curve)
    fig4        surrogate surface d_omega(theta, omega)   (store)
    fig5        a 50,000-orbit section of a walk          (walk, record_every 1)
    fig6        orbits from the paper's resonance start   (trace or resonance verify)
    stationary  spin distribution per walk method         (one or more walks)
    capture     resonance-capture orbit CDF               (one or more walks)
    section     Poincare section around a resonance       (resonance scan [+ traces])
    breakup-atlas  q_max and time to fission over e, sigma (breakup atlas; required)

    Without DATASETS the data are computed with toolkit defaults: exact orbits on the
    compiled exact engine, walks on the bundled surrogate stores (capture: the theta-star
    store). For section a resonance scan alone is completed with traces on the engine.
    """
    from spinmodel import plot

    output = plot.check_image_path(output or Path(f"{figure}.png"), "--output")
    plot.check_dpi(dpi, "--dpi")
    with claim_output(
        output, inputs=[("DATASETS", p) for p in datasets], overwrite=overwrite, writes="image"
    ):
        _plot(figure, datasets, body_spec, quick, orbits, chain, omega, dpi, output)


def _plot(figure, datasets, body_spec, quick, orbits, chain, omega, dpi, output):
    from spinmodel import plot
    from spinmodel.figures import check_datasets, datasets_for, describe, draw_options, needs_data
    from spinmodel.io import open_checked

    check_real("omega", omega)
    if orbits is not None:
        check_count("orbits", orbits, minimum=1)
    loaded = [open_checked(p) for p in datasets]
    check_datasets(figure, loaded, [repr(str(p)) for p in datasets])
    b = e = sigma = None
    if needs_data(figure, loaded):
        b, e, sigma = resolve(body_spec)
    loaded = datasets_for(
        figure,
        loaded,
        quick=quick,
        body=b,
        e=e,
        sigma=sigma,
        orbits=orbits,
        progress=_bar,
        omega=omega,
    )
    fig = plot.make_figure(figure, loaded, **draw_options(figure, chain=chain, omega=omega))
    plot.save_figure(fig, output, dpi=dpi)
    click.echo(f"{figure}: {describe(figure, loaded)}; wrote {output}")

"""Options and error handling shared by the subcommands."""

from __future__ import annotations

import functools
from pathlib import Path

import click

from spinmodel.errors import SpinModelError


class UserError(click.ClickException):
    """A SpinModelError shown as one line with exit code 2."""

    exit_code = 2


def user_errors(func):
    """Turn SpinModelError into a one-line click error (exit code 2, no traceback)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except SpinModelError as exc:
            raise UserError(str(exc)) from None

    return wrapper


def model_options(func):
    """--body, --e, --sigma."""
    func = click.option("--sigma", type=float, default=None,
                        help="Triaxiality (B-A)/C in (0, 1); overrides the body's assumed value.")(func)
    func = click.option("--e", "e", type=float, default=None,
                        help="Eccentricity in (0, 1), instead of a catalogue body.")(func)
    func = click.option("--body", default=None, metavar="NAME",
                        help='Catalogue body (default "2006 HY51"; see `spinmodel bodies`).')(func)
    return func


def integrator_option(default: str = "cvodes"):
    return click.option("--integrator", type=click.Choice(["cvodes", "idas", "fast"]),
                        default=default, show_default=True,
                        help="Exact-map backend: CasADi CVODES, CasADi IDAS or the compiled engine.")


def output_option(default: str | None):
    return click.option("--output", "-o", type=click.Path(dir_okay=False, path_type=Path),
                        default=default, show_default=True, help="netCDF file to write.")


def check_output_folder(path: Path) -> None:
    """Refuse an output path whose folder does not exist, before any work is done."""
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise UserError(f"--output {str(path)!r}: folder {str(folder)!r} does not exist")


def executor_options(func):
    """--workers, --scheduler."""
    func = click.option("--scheduler", default=None, metavar="ADDRESS",
                        help="dask.distributed scheduler, e.g. tcp://host:8786 (overrides --workers).")(func)
    func = click.option("--workers", type=int, default=None,
                        help="Local worker processes (default: all cores; 1 = serial).")(func)
    return func

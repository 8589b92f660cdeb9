"""Options, the output policy and error handling shared by the subcommands."""

from __future__ import annotations

import contextlib
import functools
from pathlib import Path

import click

from spinmodel.errors import SpinModelError

from .names import integrator_type


class UserError(click.ClickException):
    """A SpinModelError shown as one line with exit code 2."""

    exit_code = 2


def user_errors(func):
    """Turn SpinModelError and OS errors into a one-line click error (exit code 2)."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except SpinModelError as exc:
            raise UserError(str(exc).splitlines()[0] if str(exc) else repr(exc)) from None
        except OSError as exc:  # a full disk, a permission, a vanished folder ...
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            raise UserError(f"{where}{exc.strerror or exc}") from None

    return wrapper


def integrator_option(default: str = "cvodes"):
    """--integrator {cvodes, idas, engine} (``fast``: the deprecated spelling of engine);
    the command receives the new spelling (`names.library_backend` gives the library's)."""
    return click.option(
        "--integrator",
        type=integrator_type(),
        default=default,
        show_default=True,
        help="Exact-map backend: CasADi CVODES, CasADi IDAS or the compiled exact engine.",
    )


def overwrite_option(func):
    return click.option(
        "--overwrite",
        is_flag=True,
        help="Replace an existing output (written atomically at the end); "
        "without it an existing output is refused.",
    )(func)


def output_option(default: str | None):
    """--output/-o and --overwrite."""

    def deco(func):
        func = overwrite_option(func)
        return click.option(
            "--output",
            "-o",
            type=click.Path(dir_okay=False, path_type=Path),
            default=default,
            show_default=True,
            help="netCDF file to write.",
        )(func)

    return deco


def check_output_folder(path: Path) -> None:
    """Refuse an output path whose folder does not exist or is not writable, before any work."""
    from spinmodel.io import check_output

    check_output(path)


def given_option(name: str) -> bool:
    """True when the running command's parameter ``name`` was given (not its default)."""
    ctx = click.get_current_context(silent=True)
    if ctx is None:
        return False
    source = ctx.get_parameter_source(name)
    return source is not None and source not in (
        click.core.ParameterSource.DEFAULT,
        click.core.ParameterSource.DEFAULT_MAP,
    )


def refuse_given(options: dict[str, str], why: str, accepted: str) -> None:
    """Refuse the options among ``options`` (parameter name -> option) that were given,
    because they cannot act (``why``), before any work."""
    from spinmodel.errors import ParameterError

    given = [opt for name, opt in options.items() if given_option(name)]
    if given:
        raise ParameterError(f"{' / '.join(given)} {why}; accepted: {accepted}")


def notice(message: str) -> None:
    """A one-line notice on standard error."""
    click.echo(message, err=True)


#: What the running command has claimed, for the line printed on an interruption.
RUN_STATE: dict = {}


@contextlib.contextmanager
def claim_output(
    path: Path,
    *,
    inputs=(),
    overwrite: bool = False,
    existing: str = "refuse",
    checkpointed: bool = False,
    writes: str = "netCDF",
):
    """The output policy, around a command's whole work.

    Checks the output path (folder writable, not an input), refuses an existing output
    unless ``overwrite`` (``existing="check"``: the command decides, e.g. a grid that is
    already complete), and holds the output's lock until the command ends.

    Parameters
    ----------
    path : Path
        The output.
    inputs : iterable of (option, path)
        The command's input files.
    overwrite : bool
        ``--overwrite``.
    existing : {"refuse", "check"}
        What to do with an existing output when not overwriting.
    checkpointed : bool
        The command keeps finished pieces in ``OUTPUT.parts/`` (for the interruption line).
    writes : {"netCDF", "image"}
        What the command writes: ``--overwrite`` replaces only a file of that kind (never a
        device, FIFO or the toolkit's own data; `spinmodel.io.check_replaceable`).
    """
    from spinmodel.io import OutputLock, check_output, check_replaceable, refuse_existing

    check_output(path, inputs=inputs)
    check_replaceable(path, overwrite, writes=writes)  # before the lock is created
    with OutputLock(path):
        if existing == "refuse":
            refuse_existing(path, overwrite, writes=writes)
        RUN_STATE.clear()
        RUN_STATE.update(output=Path(path), checkpointed=checkpointed)
        yield Path(path)


def interrupted_line() -> str:
    """What an interrupted command kept and how to resume it."""
    out = RUN_STATE.get("output")
    if out is None:
        return "interrupted; nothing was written"
    parts = out.with_name(out.name + ".parts")
    if not RUN_STATE.get("checkpointed") or not parts.is_dir():
        return f"interrupted; nothing was written ({out} is written only when complete)"
    pieces = len(list(parts.glob("part_*.npz")))
    bar = RUN_STATE.get("progress")
    done = ""
    if bar is not None and bar.total:
        done = f" ({bar.done} of {bar.total} {bar.unit}s)"
    return (
        f"interrupted; kept {pieces} finished piece(s){done} in {parts}/; rerun the same "
        "command to resume"
    )


def executor_options(func):
    """--workers, --scheduler."""
    func = click.option(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="dask.distributed scheduler, e.g. tcp://host:8786 (overrides --workers).",
    )(func)
    func = click.option(
        "--workers",
        type=int,
        default=None,
        help="Local worker processes (default: all cores; 1 = serial).",
    )(func)
    return func

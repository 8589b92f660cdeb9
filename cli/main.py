"""The `spinmodel` command."""

from __future__ import annotations

import signal
import sys

import click

from spinmodel import __version__
from spinmodel.provenance import set_command

from .area_cmd import area_cmd
from .bodies_cmd import bodies_cmd
from .breakup_cmd import breakup_cmd
from .common import interrupted_line
from .forecast_cmd import forecast_cmd
from .grid_cmd import grid_cmd
from .names import flush_deprecations
from .plot_cmd import plot_cmd
from .portrait_cmd import portrait_cmd
from .resonance_cmd import resonance_cmd
from .trace_cmd import trace_cmd
from .walk_cmd import walk_cmd


class Terminated(KeyboardInterrupt):
    """SIGTERM, handled like Ctrl-C: pieces kept, workers stopped, lock released."""


def _on_sigterm(signum, frame):
    raise Terminated


def _interrupt_in(exc: BaseException | None) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt (or Terminated) that ``exc`` is or was raised from, if any."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


class OneLineErrors(click.Group):
    """A group whose usage errors are one line ("Error: ...", exit code 2), like ours.

    Ctrl-C (and SIGTERM) print one line saying what was kept and how to resume, with exit
    code 130 (143 for SIGTERM).
    """

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        flush_deprecations(show=False)  # none left from an earlier call in this process
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        argv = kwargs.get("args", args[0] if args else None)
        set_command(["spinmodel", *(sys.argv[1:] if argv is None else argv)])
        try:
            previous = signal.signal(signal.SIGTERM, _on_sigterm)
        except ValueError:  # not the main thread
            previous = None
        ok = False
        try:
            code = super().main(*args, standalone_mode=False, **kwargs)
            ok = True
        except click.UsageError as exc:  # no usage block, no "Try --help" line
            click.echo(f"Error: {exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except (click.exceptions.Abort, KeyboardInterrupt, SystemError) as exc:
            # Ctrl-C inside a compiled kernel surfaces as a SystemError set on the interrupt
            cause = _interrupt_in(exc)
            if isinstance(exc, SystemError) and cause is None:
                raise
            click.echo(interrupted_line(), err=True)
            sys.exit(143 if isinstance(cause, Terminated) else 130)
        finally:
            # old spellings: one line each once the command has done its work (a refused
            # command answers with its one-line error alone)
            flush_deprecations(show=ok)
            set_command(None)
            if previous is not None:
                signal.signal(signal.SIGTERM, previous)
        sys.exit(code if isinstance(code, int) else 0)


@click.group(cls=OneLineErrors, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="spinmodel")
def cli() -> None:
    """Chaotic spin of triaxial minor bodies on highly eccentric orbits (Makarov et al. 2020)."""


cli.add_command(bodies_cmd)
cli.add_command(trace_cmd)
cli.add_command(grid_cmd)
cli.add_command(walk_cmd)
cli.add_command(resonance_cmd)
cli.add_command(plot_cmd)
cli.add_command(portrait_cmd)
cli.add_command(area_cmd)
cli.add_command(breakup_cmd)
cli.add_command(forecast_cmd)


def main() -> None:
    """Console-script entry point."""
    cli()

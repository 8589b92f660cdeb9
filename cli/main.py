"""The `spinmodel` command."""

from __future__ import annotations

import sys

import click

from spinmodel import __version__

from .area_cmd import area_cmd
from .bodies_cmd import bodies_cmd
from .breakup_cmd import breakup_cmd
from .grid_cmd import grid_cmd
from .plot_cmd import plot_cmd
from .resonance_cmd import resonance_cmd
from .trace_cmd import trace_cmd
from .walk_cmd import walk_cmd


class OneLineErrors(click.Group):
    """A group whose usage errors are one line ("Error: ...", exit code 2), like ours."""

    def main(self, *args, standalone_mode: bool = True, **kwargs):
        if not standalone_mode:
            return super().main(*args, standalone_mode=False, **kwargs)
        try:
            code = super().main(*args, standalone_mode=False, **kwargs)
        except click.UsageError as exc:  # no usage block, no "Try --help" line
            click.echo(f"Error: {exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        except click.ClickException as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("Aborted!", err=True)
            sys.exit(1)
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
cli.add_command(area_cmd)
cli.add_command(breakup_cmd)


def main() -> None:
    """Console-script entry point."""
    cli()

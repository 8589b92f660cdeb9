"""CLI reference for the docs, generated from the click commands.

Used two ways:

* as an mkdocs hook (``hooks: [docs/gen_cli.py]`` in mkdocs.yml): the marker
  ``<!-- cli-reference -->`` in ``docs/cli.md`` is replaced by the help text of every
  ``spinmodel`` command, and ``validation.md`` is put in the nav when it exists;
* as a script: ``python docs/gen_cli.py`` prints the same Markdown.
"""

from __future__ import annotations

from pathlib import Path

import click

MARKER = "<!-- cli-reference -->"
WIDTH = 96


def _commands():
    from spinmodel.cli.main import cli

    if "plot" not in cli.commands:  # until `plot` is registered in cli/main.py
        from spinmodel.cli.plot_cmd import plot_cmd

        cli = click.Group(
            name=cli.name,
            commands={**cli.commands, "plot": plot_cmd},
            help=cli.help,
            params=cli.params,
            context_settings=cli.context_settings,
        )
    return cli


def _walk(cmd: click.Command, name: str, parent: click.Context | None, level: int):
    settings = {"terminal_width": WIDTH, "max_content_width": WIDTH, **cmd.context_settings}
    ctx = click.Context(cmd, info_name=name, parent=parent, **settings)
    yield f"{'#' * level} `{ctx.command_path}`\n"
    yield "```text\n" + cmd.get_help(ctx) + "\n```\n"
    if isinstance(cmd, click.Group):
        for sub in cmd.list_commands(ctx):
            yield from _walk(cmd.get_command(ctx, sub), sub, ctx, min(level + 1, 4))


def cli_reference() -> str:
    """Markdown: the help of ``spinmodel`` and of each subcommand, in registration order."""
    cli = _commands()
    return "\n".join(_walk(cli, "spinmodel", None, 2))


# ---------------------------------------------------------------- mkdocs hooks
def on_config(config, **kwargs):
    docs = Path(config["docs_dir"])
    nav = config.get("nav")
    if nav is not None and (docs / "validation.md").exists():
        listed = any("validation.md" in str(v) for item in nav for v in item.values())
        if not listed:
            at = next(
                (i + 1 for i, item in enumerate(nav) if "resonance.md" in item.values()), len(nav)
            )
            nav.insert(at, {"Validation": "validation.md"})
    return config


def on_page_markdown(markdown, page, config, files, **kwargs):
    if MARKER in markdown:
        return markdown.replace(MARKER, cli_reference())
    return markdown


if __name__ == "__main__":
    print(cli_reference())

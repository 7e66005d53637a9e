"""The ``icegallop`` command group (every command module adds its commands to it).

The command modules are imported when their command is asked for, not when the group
is: ``icegallop modes ...`` imports what the modal analysis needs and nothing of the
time domain, the orbits or the web app (``--help`` imports them all, for their help
lines).
"""

from __future__ import annotations

from importlib import import_module

import click

#: every command and the module (under ``icegallop.cli``) that defines it
COMMANDS: dict[str, str] = {
    "animate": "simulate", "app": "app", "benchmark": "benchmark", "cases": "info",
    "clearance": "clearance", "conductors": "info", "design": "design", "energy": "energy",
    "glossary": "info", "modes": "modes", "orbits": "orbits", "report": "report",
    "simulate": "simulate", "stability": "stability", "static": "static", "sweep": "sweep",
}


class LazyGroup(click.Group):
    """A group whose commands' modules are imported on first use (:data:`COMMANDS`)."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        """Every command's name (those of the table and any added to the group)."""
        return sorted(set(COMMANDS) | set(self.commands))

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        """The command ``cmd_name``, its module imported first if it is not yet."""
        if cmd_name not in self.commands and cmd_name in COMMANDS:
            import_module(f"icegallop.cli.{COMMANDS[cmd_name]}")  # it adds its commands
        return self.commands.get(cmd_name)


def _version(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    """``--version``: the installed package's version (read only when asked for)."""
    if value and not ctx.resilient_parsing:
        from icegallop import __version__

        click.echo(f"icegallop, version {__version__}")
        ctx.exit()


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--version", is_flag=True, expose_value=False, is_eager=True,
              callback=_version, help="Show the version and exit.")
def main() -> None:
    """Galloping of iced bundled overhead-line conductors.

    CASE is a built-in case (benchmark, benchmark-plus10, ...; see `icegallop cases`)
    or the path of a TOML case file. The words of the outputs (Hopf point, Floquet
    multiplier, settled, ...) are explained by `icegallop glossary`; the conductor
    catalogue is listed by `icegallop conductors`. Every command takes --quiet (no
    progress on stderr).
    """

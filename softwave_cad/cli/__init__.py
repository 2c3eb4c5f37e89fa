"""`softwave-cad` command line. Each subcommand lives in its own module and is imported only
when invoked (cold start stays light; the CAD kernel is never imported here).

Exit codes: 0 success, 1 design check or proof failed, 2 unusable input.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys

import click

from ..foundation.errors import SoftwaveError

# subcommand name -> module under softwave_cad.cli exposing a click command named `command`
COMMANDS = {
    "build": "build",
    "check": "check",
    "new": "new",
    "analyze": "analyze",
    "calibrate": "calibrate",
    "bench": "bench",
    "schema": "schema",
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(n for n, m in COMMANDS.items()
                      if importlib.util.find_spec(f"{__name__}.{m}") is not None)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        mod = COMMANDS.get(name)
        if mod is None:
            return None
        return importlib.import_module(f"{__name__}.{mod}").command

    def invoke(self, ctx: click.Context) -> object:
        """Run the subcommand; an error of the tool becomes one line on stderr and its exit code
        (also under click's CliRunner, which tests use in-process)."""
        try:
            return super().invoke(ctx)
        except SoftwaveError as exc:
            click.echo(f"error: {exc}", err=True)
            raise click.exceptions.Exit(exc.exit_code) from None


@click.group(cls=_LazyGroup)
@click.version_option(package_name="softwave-cad")
def cli() -> None:
    """Design, fabricate and drive fluid-driven traveling-wave soft robots."""


def main(argv: list[str] | None = None) -> None:
    """Entry point: one-line errors on stderr, exit code from the error class."""
    try:
        # non-standalone click returns the code of a click Exit (our errors become one)
        code = cli.main(args=argv, prog_name="softwave-cad", standalone_mode=False)
    except SoftwaveError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("aborted", err=True)
        sys.exit(130)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.ClickException as exc:
        exc.show()
        sys.exit(2)
    sys.exit(code if isinstance(code, int) else 0)

"""`softwave-cad` command line. Each subcommand lives in its own module and is imported only
when invoked (cold start stays light; the CAD kernel is never imported here).

Exit codes: 0 success, 1 design check or proof failed, 2 unusable input.
"""

from __future__ import annotations

import os

# Every matrix of a build is small (a few hundred rows); OpenBLAS's worker threads only
# contend for the cores: a (49 x 281) @ (281 x 100) product of the wave identification took
# 32 ms threaded against 0.1 ms on one thread on the 2-core bench machine (prediction stage
# 1.26 s -> 0.17 s). Set before numpy loads; a value the user set wins.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import importlib  # noqa: E402
import importlib.util  # noqa: E402
import sys  # noqa: E402

import click  # noqa: E402

from ..foundation.errors import SoftwaveError  # noqa: E402

# subcommand name -> module under softwave_cad.cli exposing a click command named `command`
COMMANDS = {
    "build": "build",
    "check": "check",
    "new": "new",
    "analyze": "analyze",
    "calibrate": "calibrate",
    "bench": "bench",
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


@click.group(cls=_LazyGroup)
@click.version_option(package_name="softwave-cad")
def cli() -> None:
    """Design, fabricate and drive fluid-driven traveling-wave soft robots."""


def main(argv: list[str] | None = None) -> None:
    """Entry point: one-line errors on stderr, exit code from the error class."""
    try:
        cli.main(args=argv, prog_name="softwave-cad", standalone_mode=False)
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
    sys.exit(0)

"""Options shared by several subcommands."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import click

F = Callable[..., Any]


def set_option(fn: F) -> F:
    """``--set section.key=value`` (repeatable, TOML value): change a design field for this
    run; recorded in the manifest as ``overrides``."""
    return click.option(
        "--set", "sets", multiple=True, metavar="SECTION.KEY=VALUE",
        help="change a design field for this run, e.g. --set body.height_mm=8 "
             "(TOML value; repeatable; recorded in the manifest)")(fn)

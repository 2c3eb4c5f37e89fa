"""Helpers the tests share, imported by name (``from support import ...``); conftest.py only
holds the hypothesis profiles and fixtures.

- :func:`design_from`, :func:`template_data`, :func:`hand_layout`: designs and layouts;
- :func:`run_cli`: the CLI in-process (click's CliRunner), :func:`run_cli_subprocess`: the
  real console entry point in a subprocess, for the few end-to-end runs;
- :func:`examples`: a test's hypothesis example count scaled by the active profile;
- :func:`with_core_outputs`: the cores stage's outputs for tests that run a later stage alone.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import click
from click.testing import CliRunner
from hypothesis import settings

from softwave_cad.cli import main
from softwave_cad.design import parse_design
from softwave_cad.design.overrides import apply_overrides
from softwave_cad.kernels.mesh import build_mesh
from softwave_cad.layout.types import Channel, Layout
from softwave_cad.parts.cores import core_parts, sweeps_of
from softwave_cad.parts.description import Node, Union_
from softwave_cad.pipeline.context import BuildContext
from softwave_cad.routing import route_networks

ROOT = Path(__file__).resolve().parents[1]
TEMPLATES = ROOT / "templates"

# hypothesis's own default; a profile's max_examples relative to it scales every test
_DEFAULT_EXAMPLES = 100


def examples(n: int) -> int:
    """Examples for a property test that runs ``n`` under the default profile: ``n`` times
    the active profile's max_examples / 100 (profiles in conftest.py: dev and ci x1,
    thorough x20), at least 1."""
    return max(1, round(n * settings().max_examples / _DEFAULT_EXAMPLES))


def template_data(name: str) -> dict[str, Any]:
    return tomllib.loads((TEMPLATES / f"{name}.toml").read_text())


def design_from(name: str = "precurved", **overrides: Any):
    """A validated Design from a template with dotted-key overrides, e.g. body__height_mm=5."""
    return parse_design(apply_overrides(template_data(name), overrides, sep="__"))


# two channels per network, each pair one serpentine group (x mm, network)
TWO = [(60.0, 1), (66.0, 1), (120.0, 2), (126.0, 2)]


def hand_layout(pairs: list[tuple[float, int]]) -> Layout:
    """Layout from (x, network) pairs; groups are consecutive runs of one network."""
    chs, g, last = [], -1, None
    for x, n in sorted(pairs):
        if n != last:
            g, last = g + 1, n
        chs.append(Channel(n, 0, float(x), 0.0, 1, float(x), g))
    return Layout("hand", 0.1, tuple(chs), ())


@dataclass(frozen=True)
class CliRun:
    """Exit code and the two output streams of one CLI run (as subprocess.CompletedProcess)."""

    returncode: int
    stdout: str
    stderr: str


@click.command(context_settings={"ignore_unknown_options": True, "allow_extra_args": True,
                                 "help_option_names": []})
@click.argument("argv", nargs=-1, type=click.UNPROCESSED)
def _entry(argv: tuple[str, ...]) -> None:
    main(list(argv))


def run_cli(*args: str, cwd: Path | None = None) -> CliRun:
    """Run the CLI's entry point (``softwave_cad.cli.main``: its error handling and exit
    codes) in this process with click's CliRunner."""
    old = Path.cwd()
    os.chdir(cwd or ROOT)
    try:
        res = CliRunner().invoke(_entry, list(args), catch_exceptions=False)
    finally:
        os.chdir(old)
    return CliRun(res.exit_code, res.stdout, res.stderr)


def run_cli_subprocess(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run the real console entry point in a subprocess (exit codes and stderr as a user
    sees them)."""
    return subprocess.run([sys.executable, "-c", "from softwave_cad.cli import main; main()",
                           *args], capture_output=True, text=True, cwd=cwd or ROOT, check=False)


def _tubes(solid: Node) -> Node:
    tubes = sweeps_of(solid)
    return tubes[0] if len(tubes) == 1 else Union_(tuple(tubes))


def with_core_outputs(ctx: BuildContext) -> BuildContext:
    """What the cores stage hands on (paths, parts, meshes), without writing its files: for
    tests that run a later stage alone."""
    d = ctx.design
    paths = route_networks(d, ctx.layout)
    parts = core_parts(d, paths)
    tol = d.fabrication.core.chordal_tolerance_mm
    ctx.outputs.core_paths = paths
    ctx.outputs.core_parts = parts
    # the channel tubes only, as the cores stage hands them on (no legs, no socket boss)
    ctx.outputs.core_meshes = {p.name: build_mesh(_tubes(p.solid), tol) for p in parts}
    return ctx

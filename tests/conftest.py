"""Shared fixtures: templates, a design factory, the CLI runner."""

from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest

from softwave_cad.design.overrides import apply_overrides
from hypothesis import settings

# CI runs the property tests on fixed examples (a red CI must be reproducible); locally every
# run draws new ones. `SOFTWAVE_HYPOTHESIS=thorough` asks for many more examples.
# SOFTWAVE_NO_OCC=1 runs the suite as in a base install without the [step] extra: cadquery and
# OCP cannot be imported, tests marked `occ` skip (make test runs the fast files this way too).
if os.environ.get("SOFTWAVE_NO_OCC"):
    for _mod in ("cadquery", "OCP"):
        sys.modules[_mod] = None  # type: ignore[assignment]  # import fails, find_spec is None

settings.register_profile("ci", derandomize=True, print_blob=True)
settings.register_profile("thorough", max_examples=1000, print_blob=True)
if os.environ.get("SOFTWAVE_HYPOTHESIS"):
    settings.load_profile(os.environ["SOFTWAVE_HYPOTHESIS"])
elif os.environ.get("CI"):
    settings.load_profile("ci")

ROOT = Path(__file__).resolve().parents[1]


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests marked ``occ`` skip, with the reason, in an install without the [step] extra."""
    from softwave_cad.kernels.availability import STEP_INSTALL, occ_installed

    if occ_installed():
        return
    skip = pytest.mark.skip(reason=f"needs cadquery (OCC), not installed: {STEP_INSTALL}")
    for item in items:
        if "occ" in item.keywords:
            item.add_marker(skip)
TEMPLATES = ROOT / "templates"


def template_data(name: str) -> dict[str, Any]:
    return tomllib.loads((TEMPLATES / f"{name}.toml").read_text())


def design_from(name: str = "precurved", **overrides: Any):
    """A validated Design from a template with dotted-key overrides, e.g. body__height_mm=5."""
    from softwave_cad.design import parse_design

    return parse_design(apply_overrides(template_data(name), overrides, sep="__"))


def hand_layout(pairs: list[tuple[float, int]]):
    """Layout from (x, network) pairs; groups are consecutive runs of one network."""
    from softwave_cad.layout.types import Channel, Layout

    chs, g, last = [], -1, None
    for x, n in sorted(pairs):
        if n != last:
            g, last = g + 1, n
        chs.append(Channel(n, 0, float(x), 0.0, 1, float(x), g))
    return Layout("hand", 0.1, tuple(chs), ())


def run_cli(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """Run the real console entry point in a subprocess (exit codes and stderr as a user sees)."""
    return subprocess.run([sys.executable, "-c", "from softwave_cad.cli import main; main()",
                           *args], capture_output=True, text=True, cwd=cwd or ROOT)


@pytest.fixture
def precurved():
    return design_from("precurved")


@pytest.fixture
def straight():
    return design_from("straight")

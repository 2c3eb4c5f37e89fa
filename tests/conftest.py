"""Hypothesis profiles, the base-install switch and fixtures; shared helpers live in
support.py (imported by name)."""

from __future__ import annotations

import os
import sys

import pytest
from hypothesis import settings

# SOFTWAVE_NO_OCC=1 runs the suite as in a base install without the [step] extra: cadquery and
# OCP cannot be imported, tests marked `occ` skip (make test runs the fast files this way too).
if os.environ.get("SOFTWAVE_NO_OCC"):
    for _mod in ("cadquery", "OCP"):
        sys.modules[_mod] = None  # type: ignore[assignment]  # import fails, find_spec is None

from support import design_from  # noqa: E402  (after the base-install switch)

# Profiles scale every property test (support.examples): dev (local, new examples each run),
# ci (fixed examples: a red CI must be reproducible), thorough (20x the examples). CI runs
# "ci"; `SOFTWAVE_HYPOTHESIS=thorough` asks for the thorough run.
settings.register_profile("dev", max_examples=100)
settings.register_profile("ci", max_examples=100, derandomize=True, print_blob=True)
settings.register_profile("thorough", max_examples=2000, print_blob=True)
settings.load_profile(os.environ.get("SOFTWAVE_HYPOTHESIS")
                      or ("ci" if os.environ.get("CI") else "dev"))


@pytest.fixture
def precurved():
    return design_from("precurved")


@pytest.fixture
def straight():
    return design_from("straight")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests marked ``occ`` skip, with the reason, in an install without the [step] extra."""
    from softwave_cad.kernels.availability import STEP_INSTALL, occ_installed

    if occ_installed():
        return
    skip = pytest.mark.skip(reason=f"needs cadquery (OCC), not installed: {STEP_INSTALL}")
    for item in items:
        if "occ" in item.keywords:
            item.add_marker(skip)

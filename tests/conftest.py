"""Hypothesis profiles and fixtures; shared helpers live in support.py (imported by name)."""

from __future__ import annotations

import os

import pytest
from hypothesis import settings
from support import design_from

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

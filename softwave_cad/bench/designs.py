"""Designs the benches run on: a template with dotted-key overrides, e.g.
``template_design("straight", {"body.length_mm": 560.0})``."""

from __future__ import annotations

import tomllib
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import Any

from ..design.load import parse_design
from ..design.overrides import apply_overrides
from ..design.schema import Design
from ..foundation.errors import FieldError

TEMPLATES_DIR = Path(__file__).resolve().parents[2] / "templates"
TEMPLATES = ("precurved", "straight")


@cache
def _template_data(name: str) -> dict[str, Any]:
    path = TEMPLATES_DIR / f"{name}.toml"
    if not path.is_file():
        raise FieldError("template", name, f"must be one of {', '.join(TEMPLATES)}")
    return tomllib.loads(path.read_text())


def design_data(name: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Template mapping with ``overrides`` (dotted keys) applied; ``name`` key set when the
    overrides carry one."""
    return apply_overrides(_template_data(name), overrides)


def template_design(name: str, overrides: Mapping[str, Any] | None = None) -> Design:
    """Validated design from a template and overrides.

    Raises:
        FieldError: an override breaks a schema bound.
    """
    return parse_design(design_data(name, overrides), source=f"template {name}")

"""Designs the benches run on: a template with dotted-key overrides, e.g.
``template_design("straight", {"body.length_mm": 560.0})``."""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Mapping

from ..design.load import parse_design
from ..design.overrides import apply_overrides
from ..design.schema import Design
from ..design.templates import template_data

TEMPLATES = ("precurved", "straight")


@lru_cache(maxsize=None)
def _template_data(name: str) -> dict[str, Any]:
    return template_data(name)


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

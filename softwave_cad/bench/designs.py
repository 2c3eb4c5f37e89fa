"""Designs the benches run on: a template with dotted-key overrides, e.g.
``template_design("straight", {"body.length_mm": 560.0})``."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from functools import cache
from typing import Any

from ..design.load import parse_design
from ..design.overrides import apply_overrides
from ..design.schema import Design
from ..design.templates import template_data

TEMPLATES = ("precurved", "straight")
_BASE: dict[str, Any] = {}  # overrides under every bench design (bench --set), see below


@cache
def _template_data(name: str) -> dict[str, Any]:
    return template_data(name)


@contextmanager
def base_overrides(overrides: Mapping[str, Any] | None) -> Iterator[dict[str, Any]]:
    """Within the block, every design made here gets ``overrides`` first (a bench's own
    overrides still win): how ``bench --set`` reaches each bench."""
    old = dict(_BASE)
    _BASE.clear()
    _BASE.update(overrides or {})
    try:
        yield dict(_BASE)
    finally:
        _BASE.clear()
        _BASE.update(old)


def current_base_overrides() -> dict[str, Any]:
    """The overrides set by :func:`base_overrides` (empty outside it)."""
    return dict(_BASE)


def design_data(name: str, overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Template mapping with the base overrides, then ``overrides`` (dotted keys), applied;
    ``name`` key set when the overrides carry one."""
    return apply_overrides(apply_overrides(_template_data(name), _BASE), overrides)


def template_design(name: str, overrides: Mapping[str, Any] | None = None) -> Design:
    """Validated design from a template and overrides.

    Raises:
        FieldError: an override breaks a schema bound.
    """
    return parse_design(design_data(name, overrides), source=f"template {name}")

"""A changed copy of a validated design, validated like a design file."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .load import parse_design
from .overrides import apply_overrides, check_keys
from .schema import Design


def replace(design: Design, overrides: Mapping[str, Any] | None = None, /,
            **fields: Any) -> Design:
    """``replace(d, {"body.height_mm": 8})`` or ``replace(d, name="thin")``: a new design with
    the dotted-key fields changed; the original is untouched.

    Raises:
        FieldError: an unknown key (naming the closest) or a value outside its bound, with the
            field named as in a design file.
    """
    changes = {**(overrides or {}), **fields}
    check_keys(changes)
    return parse_design(apply_overrides(design.model_dump(mode="json"), changes),
                        source="replace")

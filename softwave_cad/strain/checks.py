"""Design checks of the limited-strain layers: every strip and guide piece fits the sheet."""

from __future__ import annotations

from ..design.schema import Design
from ..foundation.errors import FieldError
from ..foundation.results import CheckResult, check
from ..layout.types import Layout
from .nesting import Item, refuse_oversize
from .strips import strain_strips

GROUP = "strain_layers"


def strain_checks(design: Design, layout: Layout) -> list[CheckResult]:
    """``strain_strips_fit_sheet``: the largest strip (with the margin) against the sheet."""
    sl = design.fabrication.strain_layer
    try:
        strips = strain_strips(design, layout)
    except FieldError as exc:
        return [CheckResult("strain_strips", False, str(exc.value), exc.bound, "", "",
                            str(exc), GROUP)]
    longest = max(strips, key=lambda s: max(s.length_mm, s.width_mm))
    need = max(longest.length_mm, longest.width_mm) + 2 * sl.margin_mm
    try:
        for s in strips:
            refuse_oversize(Item(f"{s.side.upper()} S{s.segment}", s.length_mm, s.width_mm),
                            sl.sheet_x_mm, sl.sheet_y_mm, sl.margin_mm)
    except FieldError as exc:
        return [CheckResult("strain_strips_fit_sheet", False, need,
                            max(sl.sheet_x_mm, sl.sheet_y_mm), "<=", "mm", str(exc), GROUP)]
    return [check("strain_strips_fit_sheet", need, "<=", max(sl.sheet_x_mm, sl.sheet_y_mm),
                  "mm", group=GROUP)]

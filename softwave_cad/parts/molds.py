"""Two-part PLA casting mold: the public names of ``parts.mold`` (plan, solids, placement,
checks), so callers import one module."""

from __future__ import annotations

from .mold.checks import mold_checks
from .mold.placement import design_bounds, half_of, placed_bounds, print_transform
from .mold.plan import (
                        FLUSH_MM,
                        GROUP,
                        MAX_SECTIONS,
                        OVERLAP_MM,
                        Hole,
                        MoldPlan,
                        Seat,
                        Section,
                        mold_plan,
                        stub_lines,
)
from .mold.solids import _half_profile, first_layer_part, mold_parts, parts_of_plan, ridges

__all__ = ["FLUSH_MM", "GROUP", "MAX_SECTIONS", "OVERLAP_MM", "Hole", "MoldPlan", "Seat",
           "Section", "_half_profile", "design_bounds", "first_layer_part", "half_of",
           "mold_checks", "mold_parts", "mold_plan", "parts_of_plan", "placed_bounds",
           "print_transform", "ridges", "stub_lines"]

"""The layout rules by name (``channels.layout_rule``) and :func:`make_layout`.

Each rule is a function ``Design -> Layout`` in its own module; the rules do not import each
other: "optimal" refines the "windows" layout it is handed here.
"""

from __future__ import annotations

from collections.abc import Callable

from ..design.schema import Design
from .optimal import optimal_layout
from .paper import paper_layout
from .types import Layout
from .windows import window_layout

LAYOUT_RULES: dict[str, Callable[[Design], Layout]] = {
    "paper": paper_layout,
    "windows": window_layout,
    "optimal": lambda design: optimal_layout(design, window_layout(design)),
}


def make_layout(design: Design) -> Layout:
    """The layout the design asks for (``channels.layout_rule``)."""
    return LAYOUT_RULES[design.channels.layout_rule](design)

"""Which OCC volume integration rule fits a node (pure: no cadquery)."""

from __future__ import annotations

from ..geometry.profile import OffsetCurve2D
from ..parts.description import Difference, Intersection, Node, Prism, Union_


def _has_spline_prism(node: Node) -> bool:
    if isinstance(node, Prism):
        return any(isinstance(e, OffsetCurve2D) for e in node.profile.edges)
    if isinstance(node, (Union_, Intersection)):
        return any(_has_spline_prism(c) for c in node.children)
    if isinstance(node, Difference):
        return _has_spline_prism(node.base) or any(_has_spline_prism(c) for c in node.tools)
    return False


def volume_rule(node: Node) -> str:
    """Integration rule for a node's B-rep: "fixed" when it holds a prism of a spline profile,
    else "adaptive". Measured: OCC's fixed Gauss rule is off by 5e-6 on a 140 mm swept
    pre-curve; its adaptive rule is off by 1e-4 (with a tiny error estimate) on a prism whose
    planar end faces are bounded by splines."""
    return "fixed" if _has_spline_prism(node) else "adaptive"

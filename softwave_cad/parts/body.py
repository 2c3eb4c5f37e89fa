"""The cast silicone body as a kernel-neutral part (design coordinates, mm).

The body is the region between the faces of the mid-curve y0(x) offset by +h/2 (top) and
-h/2 (bottom), closed by end faces along the normals at x = 0 and x = l, extruded over
z in [-w/2, w/2]. For an offset region without cusps the area is h L_mid exactly (the
curvature terms of the two faces cancel), so the volume is w h L_mid with L_mid the
closed-form arc length of the mid-curve (`PreCurve.arc_length`, `FiberLength`).
"""

from __future__ import annotations

import numpy as np

from ..design.schema import Design
from ..foundation.errors import FieldError
from ..geometry.path import vec2
from ..geometry.profile import OffsetCurve2D, Polyline2D, Profile2D
from ..wave.body_curve import body_curve
from ..wave.precurve import PreCurve
from .description import Difference, Part, Prism
from .port_marks import mark_strokes, marks_volume_mm3, stroke_prism


def check_no_cusp(design: Design) -> None:
    """Refuse a pre-curve whose offset faces cusp (min radius of curvature <= h/2).

    Raises:
        FieldError: on ``wave.amplitude_mm`` with the largest amplitude allowed.
    """
    curve = body_curve(design)
    h = design.body.height_mm
    if curve.a0 > 0 and curve.min_radius_mm() <= h / 2.0:
        a_max = 2.0 / (h * np.sqrt(2.0) * curve.k**2)
        raise FieldError("wave.amplitude_mm", design.wave.amplitude_mm,
                         f"must be < {a_max:.4g} mm: the body faces at h/2 = {h / 2:g} mm "
                         f"cusp where the pre-curve radius {curve.min_radius_mm():.4g} mm "
                         f"<= h/2")


def body_profile(curve: PreCurve, length_mm: float, height_mm: float) -> Profile2D:
    """Counter-clockwise (x, y) outline: bottom face, end at l, top face back, end at 0."""
    d = height_mm / 2.0
    b0, b1 = curve.offset_points([0.0, length_mm], -d)
    t0, t1 = curve.offset_points([0.0, length_mm], +d)
    return Profile2D(edges=(
        OffsetCurve2D(curve, 0.0, length_mm, -d),
        Polyline2D((vec2(b1), vec2(t1))),
        OffsetCurve2D(curve, length_mm, 0.0, +d),
        Polyline2D((vec2(t0), vec2(b0))),
    ))


def mid_length_mm(design: Design) -> float:
    """Exact arc length L_mid of the mid-curve over [0, l], mm."""
    return float(body_curve(design).arc_length(0.0, design.body.length_mm))


def body_volume_mm3(design: Design) -> float:
    """Exact body volume w h L_mid, mm^3 (valid because the faces do not cusp)."""
    b = design.body
    return b.width_mm * b.height_mm * mid_length_mm(design)


def body_part(design: Design) -> Part:
    """The cast body (cavity of the mold, silicone before the cores are removed), with each
    network's port digit engraved in its bottom face beside the inlet (``port_marks``): the
    exact volume is w h L_mid minus the digits' strokes."""
    check_no_cusp(design)
    b = design.body
    prism = Prism(body_profile(body_curve(design), b.length_mm, b.height_mm),
                  -b.width_mm / 2.0, b.width_mm / 2.0)
    marks = tuple(stroke_prism(design, s) for v in mark_strokes(design).values() for s in v)
    return Part(name="body", role="cast body", material="silicone",
                solid=Difference(prism, marks) if marks else prism,
                exact_volume_mm3=body_volume_mm3(design) - marks_volume_mm3(design))

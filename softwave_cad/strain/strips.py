"""One flat strip per limited-strain segment, cut to the length of the face it covers.

A segment [x0, x1] on the ``top`` face covers the face offset by d = +h/2, a ``bottom``
segment the face at d = -h/2. The strip length is that face's length between the normals at
x0 and x1 (`FiberLength` generalised to the offset faces, `PreCurve.face_length`); for the
straight robot this is x1 - x0 (lambda/2, shorter at the ends). Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..design.schema import Design
from ..foundation.errors import FieldError
from ..layout.types import Layout
from ..parts.body import check_no_cusp
from ..wave.body_curve import body_curve
from ..wave.precurve import PreCurve

FACE_SIGN = {"top": 1.0, "bottom": -1.0}


@dataclass(frozen=True)
class Strip:
    """A rectangular strip ``length_mm`` x ``width_mm`` for segment ``segment`` of ``side``."""

    segment: int
    side: str
    x0_mm: float
    x1_mm: float
    length_mm: float
    width_mm: float
    face_s0_mm: float  # arc length along its face from x = 0 to x0 (placement mark)
    face_s1_mm: float  # ... to x1
    mid_length_mm: float = float("nan")  # `FiberLength` on the mid-surface over [x0, x1]

    @property
    def face_minus_mid_mm(self) -> float:
        """How much longer the glued face is than the paper's mid-surface `FiberLength`."""
        return self.length_mm - self.mid_length_mm

    @property
    def label(self) -> str:
        """Engraved text: face, segment, x range and length."""
        return (f"{self.side.upper()} S{self.segment} x {self.x0_mm:.1f}-{self.x1_mm:.1f} "
                f"L {self.length_mm:.2f}")


def face_offset_mm(height_mm: float, side: str) -> float:
    """Signed normal offset of a face: +h/2 for ``top``, -h/2 for ``bottom``."""
    if side not in FACE_SIGN:
        raise FieldError("StrainSegment.side", side, "must be 'top' or 'bottom'")
    return FACE_SIGN[side] * height_mm / 2.0


def face_length_mm(curve: PreCurve, x0: float, x1: float, d: float) -> float:
    """Closed-form length of the face at offset d between the normals at x0 and x1, mm."""
    return float(curve.face_length(x0, x1, d))


def strip_width_mm(design: Design) -> float:
    """Strip width: ``fabrication.strain_layer.width_mm``, default the body width."""
    w = design.fabrication.strain_layer.width_mm
    return float(design.body.width_mm if w is None else w)


def strain_strips(design: Design, layout: Layout) -> list[Strip]:
    """Strips of every ``layout.strain_segments`` entry, in segment order."""
    check_no_cusp(design)
    curve = body_curve(design)
    h, w = design.body.height_mm, strip_width_mm(design)
    out = []
    for seg in layout.strain_segments:
        if not seg.x1_mm > seg.x0_mm:
            raise FieldError(f"strain_segments[{seg.index}].x1_mm", seg.x1_mm,
                             f"must be > x0_mm = {seg.x0_mm}")
        d = face_offset_mm(h, seg.side)
        out.append(Strip(segment=seg.index, side=seg.side, x0_mm=seg.x0_mm, x1_mm=seg.x1_mm,
                         length_mm=face_length_mm(curve, seg.x0_mm, seg.x1_mm, d),
                         width_mm=w,
                         face_s0_mm=face_length_mm(curve, 0.0, seg.x0_mm, d),
                         face_s1_mm=face_length_mm(curve, 0.0, seg.x1_mm, d),
                         mid_length_mm=float(curve.arc_length(seg.x0_mm, seg.x1_mm))))
    return out

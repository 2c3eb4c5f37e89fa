"""Placement aid: guide strips with marks at the strain-segment boundaries, measured along
the face (arc length from the end x = 0), so each strip goes on the cast body at its x.

One guide per face that carries strips, split into equal pieces when the face is longer than
the sheet; the end of piece 1 is laid flush with the body's x = 0 end face, piece n+1 starts
where piece n ends. Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.schema import Design
from ..foundation.errors import FieldError
from ..foundation.tolerances import TOL
from ..wave.body_curve import body_curve
from .strips import Strip, face_length_mm, face_offset_mm

GUIDE_WIDTH_MM = 20.0


@dataclass(frozen=True)
class GuideMark:
    """A mark at arc length ``s_mm`` along the face (from x = 0), i.e. at body x ``x_mm``."""

    s_mm: float
    x_mm: float
    text: str


@dataclass(frozen=True)
class GuidePiece:
    """Piece ``piece`` of ``pieces`` of the ``side`` face guide, covering [s0, s1] of the face."""

    side: str
    piece: int
    pieces: int
    s0_mm: float
    s1_mm: float
    width_mm: float
    marks: tuple[GuideMark, ...]

    @property
    def key(self) -> str:
        return f"{self.side.upper()} GUIDE {self.piece}/{self.pieces}"

    @property
    def length_mm(self) -> float:
        return self.s1_mm - self.s0_mm

    @property
    def label(self) -> str:
        return f"{self.key} s {self.s0_mm:.1f}-{self.s1_mm:.1f} START at x=0 end"


def placement_guides(design: Design, strips: list[Strip], max_piece_mm: float,
                     width_mm: float = GUIDE_WIDTH_MM) -> list[GuidePiece]:
    """Guide pieces of every face with strips; each no longer than ``max_piece_mm``.

    Raises:
        FieldError: ``max_piece_mm`` too small to hold a guide piece.
    """
    if max_piece_mm <= 2 * width_mm:
        raise FieldError("fabrication.strain_layer.sheet_x_mm", max_piece_mm + 0.0,
                         f"usable sheet length must be > {2 * width_mm:g} mm for the "
                         f"placement guide")
    curve = body_curve(design)
    l, h = design.body.length_mm, design.body.height_mm
    out: list[GuidePiece] = []
    for side in ("top", "bottom"):
        mine = [s for s in strips if s.side == side]
        if not mine:
            continue
        d = face_offset_mm(h, side)
        total = face_length_mm(curve, 0.0, l, d)
        marks: dict[float, GuideMark] = {}
        for s in mine:
            for x, sv, tag in ((s.x0_mm, s.face_s0_mm, "["), (s.x1_mm, s.face_s1_mm, "]")):
                key = round(x, 6)
                old = marks.get(key)
                text = f"{tag}S{s.segment} x{x:.1f}"
                marks[key] = GuideMark(sv, x, text if old is None else old.text + " " + text)
        n = int(np.ceil(total / max_piece_mm - TOL.zero))
        cuts = np.linspace(0.0, total, n + 1)
        for i in range(n):
            a, b = float(cuts[i]), float(cuts[i + 1])
            inside = tuple(m for m in sorted(marks.values(), key=lambda m: m.s_mm)
                           if a + TOL.length_mm < m.s_mm < b - TOL.length_mm)
            out.append(GuidePiece(side, i + 1, n, a, b, width_mm, inside))
    return out

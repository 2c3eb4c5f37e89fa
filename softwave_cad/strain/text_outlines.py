"""Text as closed outline polygons (glyph contours), for laser front-ends that skip TEXT.

The glyphs come from the DejaVu Sans font bundled with matplotlib (no system font needed), so
the same label gives the same outlines on every machine. Lengths in mm.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

#: font size (mm) per mm of capital height in DejaVu Sans
_CAP_PER_SIZE = 0.729


@lru_cache(maxsize=512)
def _glyph_polygons(text: str) -> tuple[tuple[np.ndarray, ...], float, float]:
    """Closed contours of ``text`` at font size 1 and their x extent (x0, x1)."""
    from matplotlib.font_manager import FontProperties  # noqa: PLC0415  (matplotlib: heavy, on demand)
    from matplotlib.textpath import TextPath  # noqa: PLC0415

    path = TextPath((0.0, 0.0), text, size=1.0, prop=FontProperties(family="DejaVu Sans"))
    contours = [np.asarray(p, float) for p in path.to_polygons(closed_only=True)]
    polys = tuple(p for p in contours if len(p) > 3)
    if not polys:
        return (), 0.0, 0.0
    allp = np.vstack(polys)
    return polys, float(allp[:, 0].min()), float(allp[:, 0].max())


def text_width_mm(text: str, cap_height_mm: float) -> float:
    """Width of ``text`` set with capital height ``cap_height_mm``, mm."""
    polys, x0, x1 = _glyph_polygons(text)
    return (x1 - x0) * cap_height_mm / _CAP_PER_SIZE if polys else 0.0


def text_outlines(text: str, cap_height_mm: float, anchor: tuple[float, float],
                  rotation_deg: float = 0.0, align: str = "center") -> list[np.ndarray]:
    """Closed glyph contours (each an (n, 2) array, first point repeated at the end) of
    ``text`` with capital height ``cap_height_mm``, placed at ``anchor``.

    ``align`` "center": the anchor is the middle of the text's extent (capital height);
    "left": the anchor is the left end of its baseline-to-cap-height middle line.
    ``rotation_deg`` turns the text counter-clockwise about the anchor.
    """
    if align not in ("center", "left"):
        raise ValueError(f"align must be 'center' or 'left', not {align!r}")
    polys, x0, x1 = _glyph_polygons(text)
    s = cap_height_mm / _CAP_PER_SIZE
    dx = -0.5 * (x0 + x1) * s if align == "center" else -x0 * s
    dy = -0.5 * cap_height_mm
    a = np.radians(rotation_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    out = []
    for p in polys:
        q = p * s + np.array([dx, dy])
        out.append(q @ rot.T + np.asarray(anchor, float))
    return out

"""``strain_layers.dxf``: nested strips and placement guides, and their read-back proof.

Units are mm (``$INSUNITS`` = 4). Sheets lie side by side in model space, sheet j with its
lower-left corner at (j (sheet_x + SHEET_GAP_MM), 0) and its frame on layer SHEET (not cut).
Strips: closed LWPOLYLINE rectangles on layer CUT, labels (face, segment, x range, length)
as TEXT on ENGRAVE. Guides (on sheets of their own, after the strip sheets): outlines on
GUIDE_CUT, marks (LINE across the guide) and their texts on GUIDE_ENGRAVE; a guide's s0 end
is its left edge (bottom edge when turned). Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import ezdxf
import numpy as np
from ezdxf.enums import TextEntityAlignment

from ..design.schema import Design
from ..foundation.errors import ProofError
from .nesting import Item, Placement, nest, sheet_count
from .placement import GuidePiece, placement_guides
from .strips import Strip

SHEET_GAP_MM = 20.0
LAYERS = {"CUT": 1, "ENGRAVE": 5, "GUIDE_CUT": 6, "GUIDE_ENGRAVE": 3, "SHEET": 8}


@dataclass
class StrainDxfPlan:
    """What was written: placements of strips and guide pieces, sheet counts."""

    strips: list[Strip]
    guides: list[GuidePiece]
    strip_placements: list[Placement]
    guide_placements: list[Placement]
    strip_sheets: int
    guide_sheets: int
    sheet_x_mm: float
    sheet_y_mm: float
    kerf_mm: float
    margin_mm: float

    @property
    def sheets(self) -> int:
        return self.strip_sheets + self.guide_sheets


def _origin(sheet: int, sheet_x: float) -> np.ndarray:
    return np.array([sheet * (sheet_x + SHEET_GAP_MM), 0.0])


def _rect(msp, x0: float, y0: float, dx: float, dy: float, layer: str) -> None:
    msp.add_lwpolyline([(x0, y0), (x0 + dx, y0), (x0 + dx, y0 + dy), (x0, y0 + dy)],
                       close=True, dxfattribs={"layer": layer})


def _text_lines(msp, lines: list[str], x0: float, y0: float, dx: float, dy: float,
                layer: str) -> None:
    """Lines of text centred in the box, running along its longer side."""
    along, across = (dx, dy) if dx >= dy else (dy, dx)
    chars = max(len(t) for t in lines)
    height = min(4.0, 0.8 * across / (1.6 * len(lines)), 0.85 * along / (0.75 * chars))
    rot = 0.0 if dx >= dy else 90.0
    c = np.array([x0 + dx / 2.0, y0 + dy / 2.0])
    u_across = np.array([0.0, -1.0]) if dx >= dy else np.array([1.0, 0.0])
    for i, t in enumerate(lines):
        off = (i - (len(lines) - 1) / 2.0) * 1.6 * height
        p = c + off * u_across
        msp.add_text(t, height=height, rotation=rot, dxfattribs={"layer": layer}).set_placement(
            (float(p[0]), float(p[1])), align=TextEntityAlignment.MIDDLE_CENTER)


def _guide(msp, g: GuidePiece, p: Placement, org: np.ndarray) -> None:
    x0, y0 = org + np.array([p.x, p.y])
    _rect(msp, x0, y0, p.dx, p.dy, "GUIDE_CUT")
    w = g.width_mm
    for m in g.marks:   # mark lines over the lower half, their text above, the title on top
        s = m.s_mm - g.s0_mm
        th = min(2.5, 0.12 * w)
        est = 0.75 * th * len(m.text)           # text length estimate, mm
        st = s + 0.5 if s + 0.5 + est <= g.length_mm - 0.5 else s - 0.5 - est
        if p.rotated:
            a, b = (x0, y0 + s), (x0 + 0.5 * w, y0 + s)
            tpos, rot = (x0 + 0.55 * w + th, y0 + st), 90.0
        else:
            a, b = (x0 + s, y0), (x0 + s, y0 + 0.5 * w)
            tpos, rot = (x0 + st, y0 + 0.55 * w), 0.0
        msp.add_line(a, b, dxfattribs={"layer": "GUIDE_ENGRAVE"})
        msp.add_text(m.text, height=th, rotation=rot,
                     dxfattribs={"layer": "GUIDE_ENGRAVE", "insert": tpos})
    title_h = min(2.5, 0.12 * w)
    if p.rotated:
        tpos, rot = (x0 + 0.95 * w, y0 + 1.0), 90.0
    else:
        tpos, rot = (x0 + 1.0, y0 + 0.78 * w), 0.0
    msp.add_text(g.label, height=title_h, rotation=rot,
                 dxfattribs={"layer": "GUIDE_ENGRAVE", "insert": tpos})


def write_strain_dxf(path: str | Path, design: Design, strips: list[Strip]) -> StrainDxfPlan:
    """Nest the strips (and then the guides) on sheets and write the DXF.

    Raises:
        FieldError: a strip or guide piece larger than the sheet (names the field and size).
    """
    sl = design.fabrication.strain_layer
    sx, sy, kerf, margin = sl.sheet_x_mm, sl.sheet_y_mm, sl.kerf_mm, sl.margin_mm
    items = [Item(f"{s.side.upper()} S{s.segment}", s.length_mm, s.width_mm) for s in strips]
    sp = nest(items, sx, sy, kerf, margin)
    n_strip = sheet_count(sp)
    guides = placement_guides(design, strips, max(sx, sy) - 2 * margin)
    gp = nest([Item(g.key, g.length_mm, g.width_mm) for g in guides], sx, sy, kerf, margin)
    n_guide = sheet_count(gp)

    doc = ezdxf.new("R2010", setup=True)
    doc.units = ezdxf.units.MM
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    for name, color in LAYERS.items():
        doc.layers.add(name, color=color)
    msp = doc.modelspace()
    for j in range(n_strip + n_guide):
        o = _origin(j, sx)
        _rect(msp, o[0], o[1], sx, sy, "SHEET")
        kind = "strips" if j < n_strip else "placement guides"
        msp.add_text(f"sheet {j + 1}/{n_strip + n_guide}: {kind} ({design.name})",
                     height=min(3.0, 0.8 * margin) if margin > 0 else 1.0,
                     dxfattribs={"layer": "SHEET", "insert": (o[0] + 1.0, o[1] + sy + 1.0)})
    for s, p in zip(strips, sp):
        o = _origin(p.sheet, sx)
        x0, y0 = o[0] + p.x, o[1] + p.y
        _rect(msp, x0, y0, p.dx, p.dy, "CUT")
        _text_lines(msp, [f"{s.side.upper()} S{s.segment}",
                          f"x {s.x0_mm:.1f}->{s.x1_mm:.1f}", f"L {s.length_mm:.2f}"],
                    x0, y0, p.dx, p.dy, "ENGRAVE")
    for g, p in zip(guides, gp):
        _guide(msp, g, Placement(p.key, p.sheet + n_strip, p.x, p.y, p.dx, p.dy, p.rotated),
               _origin(p.sheet + n_strip, sx))
    doc.saveas(str(path))
    return StrainDxfPlan(strips, guides, sp, gp, n_strip, n_guide, sx, sy, kerf, margin)


@dataclass
class DxfContents:
    """What a DXF holds, as read back with ezdxf (model space only)."""

    insunits: int
    audit_errors: int
    audit_fixes: int
    outlines: dict[str, list[tuple[np.ndarray, bool]]] = field(default_factory=dict)
    texts: dict[str, list[tuple[str, np.ndarray]]] = field(default_factory=dict)
    lines: dict[str, list[tuple[np.ndarray, np.ndarray]]] = field(default_factory=dict)


def read_strain_dxf(path: str | Path) -> DxfContents:
    """Read a DXF back with ezdxf, audit it and collect polylines, texts and lines by layer."""
    try:
        doc = ezdxf.readfile(str(path))
    except (OSError, ezdxf.DXFStructureError) as exc:
        raise ProofError(f"{path}: cannot be read back as DXF ({exc})") from None
    aud = doc.audit()
    out = DxfContents(int(doc.header.get("$INSUNITS", 0)), len(aud.errors), len(aud.fixes))
    entities: Any = doc.modelspace()  # entity types are told apart by dxftype()
    for e in entities:
        layer = e.dxf.layer
        t = e.dxftype()
        if t == "LWPOLYLINE":
            pts = np.array([(v[0], v[1]) for v in e.get_points("xy")], dtype=float)
            out.outlines.setdefault(layer, []).append((pts, bool(e.closed)))
        elif t == "TEXT":
            align, p1, p2 = e.get_placement()
            p = p1 if align == TextEntityAlignment.LEFT or p2 is None else p2
            out.texts.setdefault(layer, []).append((e.dxf.text, np.array([p.x, p.y], float)))
        elif t == "LINE":
            out.lines.setdefault(layer, []).append(
                (np.array(e.dxf.start.vec2, float), np.array(e.dxf.end.vec2, float)))
    return out


def _rect_sides(pts: np.ndarray) -> tuple[float, float] | None:
    """Side lengths (a, b) of a 4-vertex axis-aligned rectangle, None otherwise."""
    if len(pts) != 4:
        return None
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    corners = {(round(x, 6), round(y, 6)) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])}
    if {(round(x, 6), round(y, 6)) for x, y in pts} != corners:
        return None
    return float(hi[0] - lo[0]), float(hi[1] - lo[1])


def _inside(p: np.ndarray, pts: np.ndarray) -> bool:
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return bool(np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9))


def prove_strain_dxf(path: str | Path, plan: StrainDxfPlan, tol_mm: float = 0.01) -> dict:
    """Read the file back and prove it: units mm, audit clean, every outline closed, one
    rectangle per strip with sides {length, width} equal to the closed form within ``tol_mm``,
    strips inside their sheet and apart by the kerf, guide marks at the face arc lengths.

    Returns: figures (max length error, sheets, strip lengths by key).
    Raises:
        ProofError: the first failed proof, in one line.
    """
    c = read_strain_dxf(path)
    name = Path(path).name
    if c.insunits != 4:
        raise ProofError(f"{name}: $INSUNITS = {c.insunits}, expected 4 (mm)")
    if c.audit_errors or c.audit_fixes:
        raise ProofError(f"{name}: ezdxf audit found {c.audit_errors} errors, "
                         f"{c.audit_fixes} fixes")
    for layer, outs in c.outlines.items():
        for pts, closed in outs:
            if not closed:
                raise ProofError(f"{name}: open polyline on layer {layer} at {pts[0].tolist()}")
    cut = c.outlines.get("CUT", [])
    if len(cut) != len(plan.strips):
        raise ProofError(f"{name}: {len(cut)} outlines on CUT, expected {len(plan.strips)}")
    labels = c.texts.get("ENGRAVE", [])
    want = {f"{s.side.upper()} S{s.segment}": s for s in plan.strips}
    found: dict[str, float] = {}
    max_err = 0.0
    boxes = []
    for pts, _ in cut:
        sides = _rect_sides(pts)
        if sides is None:
            raise ProofError(f"{name}: CUT outline at {pts[0].tolist()} is not a rectangle")
        keys = [t for t, p in labels if t in want and _inside(p, pts)]
        if len(keys) != 1:
            raise ProofError(f"{name}: CUT outline at {pts[0].tolist()} carries labels {keys}, "
                             f"expected exactly one strip label")
        s = want[keys[0]]
        a, b = sides
        err = min(max(abs(a - s.length_mm), abs(b - s.width_mm)),
                  max(abs(a - s.width_mm), abs(b - s.length_mm)))
        if err > tol_mm:
            raise ProofError(f"{name}: strip {keys[0]} is {a:.4f} x {b:.4f} mm, expected "
                             f"{s.length_mm:.4f} x {s.width_mm:.4f} mm (tolerance {tol_mm} mm)")
        max_err = max(max_err, err)
        found[keys[0]] = s.length_mm
        boxes.append((keys[0], pts.min(axis=0), pts.max(axis=0)))
    _prove_on_sheets(name, boxes, plan)
    gmax = _prove_guides(name, c, plan, tol_mm)
    return {"strip_length_max_error_mm": max_err, "guide_mark_max_error_mm": gmax,
            "strip_sheets": plan.strip_sheets, "guide_sheets": plan.guide_sheets,
            "strips_read_back": len(found)}


def _prove_on_sheets(name: str, boxes: list, plan: StrainDxfPlan) -> None:
    """Every strip inside the margin of one sheet; any two strips apart by >= the kerf."""
    sx, sy, m = plan.sheet_x_mm, plan.sheet_y_mm, plan.margin_mm
    sheet_of = []
    for key, lo, hi in boxes:
        j = int(np.floor(lo[0] / (sx + SHEET_GAP_MM)))
        o = _origin(j, sx)
        if (lo[0] < o[0] + m - 1e-6 or hi[0] > o[0] + sx - m + 1e-6 or lo[1] < m - 1e-6
                or hi[1] > sy - m + 1e-6):
            raise ProofError(f"{name}: strip {key} leaves the usable area of sheet {j + 1} "
                             f"({sx:g} x {sy:g} mm, margin {m:g} mm)")
        sheet_of.append(j)
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            if sheet_of[i] != sheet_of[j]:
                continue
            (ki, lo1, hi1), (kj, lo2, hi2) = boxes[i], boxes[j]
            gap = max(lo2[0] - hi1[0], lo1[0] - hi2[0], lo2[1] - hi1[1], lo1[1] - hi2[1])
            if gap < plan.kerf_mm - 1e-6:
                raise ProofError(f"{name}: strips {ki} and {kj} are {gap:.3f} mm apart, "
                                 f"less than the kerf {plan.kerf_mm:g} mm")


def _prove_guides(name: str, c: DxfContents, plan: StrainDxfPlan, tol: float) -> float:
    """Each guide piece: closed rectangle, marks at (s - s0) from its start edge."""
    outs = c.outlines.get("GUIDE_CUT", [])
    if len(outs) != len(plan.guides):
        raise ProofError(f"{name}: {len(outs)} guide outlines, expected {len(plan.guides)}")
    texts = c.texts.get("GUIDE_ENGRAVE", [])
    marks = c.lines.get("GUIDE_ENGRAVE", [])
    by_key = {g.key: g for g in plan.guides}
    worst = 0.0
    for pts, _ in outs:
        keys = [k for k in by_key for t, p in texts if t.startswith(k + " ") and _inside(p, pts)]
        if len(keys) != 1:
            raise ProofError(f"{name}: guide outline at {pts[0].tolist()} has labels {keys}")
        g = by_key[keys[0]]
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        rotated = (hi[1] - lo[1]) > (hi[0] - lo[0])
        length = (hi - lo)[1 if rotated else 0]
        if abs(length - g.length_mm) > tol:
            raise ProofError(f"{name}: {g.key} is {length:.4f} mm long, expected "
                             f"{g.length_mm:.4f}")
        got = sorted(float((a[1] if rotated else a[0]) - (lo[1] if rotated else lo[0]))
                     for a, b in marks if _inside(a, pts) and _inside(b, pts))
        exp = sorted(m.s_mm - g.s0_mm for m in g.marks)
        if len(got) != len(exp):
            raise ProofError(f"{name}: {g.key} has {len(got)} marks, expected {len(exp)}")
        if exp:
            err = float(np.max(np.abs(np.array(got) - np.array(exp))))
            if err > tol:
                raise ProofError(f"{name}: {g.key} mark off by {err:.4f} mm")
            worst = max(worst, err)
    return worst

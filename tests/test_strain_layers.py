"""Limited-strain strips, nesting, the DXF cut file and its read-back proof."""

from __future__ import annotations

from pathlib import Path

import ezdxf
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from support import design_from as design
from support import examples

from softwave_cad.foundation.errors import FieldError, ProofError
from softwave_cad.layout.strain_pattern import strain_segments
from softwave_cad.layout.types import Layout
from softwave_cad.pipeline import stage_strain_layers
from softwave_cad.pipeline.context import BuildContext
from softwave_cad.proof.cut_sheets import (
    prove_sheet_svg,
    prove_strain_dxf,
    read_svg_sheet,
)
from softwave_cad.strain.dxf_writer import strip_key, write_strain_dxf
from softwave_cad.strain.nesting import Item, nest, sheet_count
from softwave_cad.strain.strips import strain_strips
from softwave_cad.strain.svg_writer import write_sheet_svgs

ROOT = Path(__file__).resolve().parents[1]




def layout_of(d) -> Layout:
    return Layout("windows", 0.1, (), strain_segments(d.body.length_mm, d.wave.wavelength_mm))


def numeric_face_length(d, x0: float, x1: float, side: str) -> float:
    """Arc length of the offset face by quadrature of |d/dx (P(x) + s n(x))|."""
    a0 = np.sqrt(2) * d.wave.amplitude_mm if d.actuation.mode == "precurved" else 0.0
    k = 2 * np.pi / d.wave.wavelength_mm
    s = (1 if side == "top" else -1) * d.body.height_mm / 2

    def speed(x):
        yp = -a0 * k * np.cos(k * x + np.pi / 4)
        ypp = a0 * k**2 * np.sin(k * x + np.pi / 4)
        kappa = ypp / (1 + yp**2) ** 1.5
        return np.sqrt(1 + yp**2) * (1 - s * kappa)

    return quad(speed, x0, x1, epsabs=1e-12, epsrel=1e-12, limit=200)[0]


def test_straight_strips_are_half_wavelengths_with_shorter_ends():
    d = design("straight")
    strips = strain_strips(d, layout_of(d))
    lam = d.wave.wavelength_mm
    lengths = [s.length_mm for s in strips]
    assert lengths[0] == pytest.approx(3 * lam / 8)
    assert all(pytest.approx(lam / 2) == L for L in lengths[1:-1])
    assert sum(lengths) == pytest.approx(d.body.length_mm)
    assert [s.side for s in strips] == ["bottom", "top", "bottom", "top", "bottom"]
    assert all(s.width_mm == d.body.width_mm for s in strips)


def test_precurved_strips_match_fiber_length_and_quadrature():
    d = design("precurved")
    strips = strain_strips(d, layout_of(d))
    a0k = np.sqrt(2) * d.wave.amplitude_mm * 2 * np.pi / d.wave.wavelength_mm
    lam, h = d.wave.wavelength_mm, d.body.height_mm
    k = 2 * np.pi / lam
    # FiberLength: mid-curve length over lambda/2 (the paper's integral)
    l_f = quad(lambda x: np.sqrt(1 + (a0k * np.cos(k * x + np.pi / 4)) ** 2), 0, lam / 2)[0]
    for s in strips:
        assert s.length_mm == pytest.approx(numeric_face_length(d, s.x0_mm, s.x1_mm, s.side),
                                            abs=1e-6)
    # interior segments span zero to zero of y0: face = l_f +- h atan(a0 k)
    top = [s for s in strips[1:-1] if s.side == "top"]
    bottom = [s for s in strips[1:-1] if s.side == "bottom"]
    assert top and bottom
    for s in top:  # over a crest: the top face is the outer one
        assert s.length_mm == pytest.approx(l_f + h * np.arctan(a0k), abs=1e-9)
    for s in bottom:  # over a trough: the bottom face is the outer one
        assert s.length_mm == pytest.approx(l_f + h * np.arctan(a0k), abs=1e-9)


def test_width_setting_overrides_body_width():
    d = design("precurved", fabrication__strain_layer__width_mm=60.0)
    assert {s.width_mm for s in strain_strips(d, layout_of(d))} == {60.0}


def read_rectangles(path: Path, layer: str):
    doc = ezdxf.readfile(str(path))
    rects = []
    for e in doc.modelspace().query(f'LWPOLYLINE[layer=="{layer}"]'):
        pts = np.array([(p[0], p[1]) for p in e.get_points("xy")])
        rects.append((pts, e.closed))
    return doc, rects


@pytest.mark.parametrize("name,labels", [("precurved", "outlines"), ("straight", "text")])
def test_dxf_read_back_units_closed_lengths(tmp_path, name, labels):
    d = design(name, fabrication__strain_layer__labels=labels)
    strips = strain_strips(d, layout_of(d))
    path = tmp_path / "strain_layers.dxf"
    plan = write_strain_dxf(path, d, strips)
    doc, rects = read_rectangles(path, "CUT")
    assert doc.header["$INSUNITS"] == 4
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    for e in doc.modelspace().query("LWPOLYLINE"):
        assert e.closed
    got = sorted(sorted(np.ptp(p, axis=0)) for p, _ in rects)
    want = sorted(sorted([s.length_mm, s.width_mm]) for s in strips)
    assert len(got) == len(want)
    assert np.max(np.abs(np.array(got) - np.array(want))) < 0.01
    texts = [e.dxf.text for e in doc.modelspace().query('TEXT[layer=="ENGRAVE"]')]
    glyphs = [np.array([(p[0], p[1]) for p in e.get_points("xy")])
              for e in doc.modelspace().query('LWPOLYLINE[layer=="ENGRAVE"]')]
    if labels == "text":
        assert not glyphs
        for s in strips:
            assert f"{s.side.upper()} S{s.segment}" in texts
            assert f"x {s.x0_mm:.1f} to {s.x1_mm:.1f} mm" in texts
            assert f"length {s.length_mm:.2f} mm" in texts
    else:  # no TEXT a laser front-end could skip; glyph outlines inside every strip
        assert not texts and not list(doc.modelspace().query("TEXT[layer=='GUIDE_ENGRAVE']"))
        for pts, _ in rects:
            lo, hi = pts.min(axis=0), pts.max(axis=0)
            inside = [g for g in glyphs if np.all(g >= lo) and np.all(g <= hi)]
            assert len(inside) >= 10  # "TOP S2" alone has 6 glyphs with 7 contours
    assert [ln for ln in doc.layout_names() if ln != "Model"] == ["sheet 1", "sheet 2"]
    sx, sy, m = 297.0, 210.0, 5.0
    for pts, _ in rects:  # the templates fit on one A4 sheet, inside the margin
        assert pts[:, 0].min() >= m - 1e-9 and pts[:, 0].max() <= sx - m + 1e-9
        assert pts[:, 1].min() >= m - 1e-9 and pts[:, 1].max() <= sy - m + 1e-9
    proof = prove_strain_dxf(path, plan.expected())
    assert proof["strip_length_max_error_mm"] < 0.01 and proof["strips_read_back"] == len(strips)
    # guide marks at the face arc lengths of the segment boundaries
    guides = list(doc.modelspace().query('LWPOLYLINE[layer=="GUIDE_CUT"]'))
    assert len(guides) == 2
    marks = list(doc.modelspace().query('LINE[layer=="GUIDE_ENGRAVE"]'))
    top = [s for s in strips if s.side == "top"]
    want_s = sorted({round(v, 9) for s in top for v in (s.face_s0_mm, s.face_s1_mm)})
    g = [np.array([(p[0], p[1]) for p in e.get_points("xy")]) for e in guides]
    top_guide = next(p for p in g if any(
        abs(ln.dxf.start[0] - p[:, 0].min() - want_s[0]) < 1e-6 for ln in marks))
    x0 = top_guide[:, 0].min()
    got_s = sorted(ln.dxf.start[0] - x0 for ln in marks
                   if top_guide[:, 1].min() <= ln.dxf.start[1] <= top_guide[:, 1].max())
    assert np.allclose(got_s, want_s, atol=0.01)


def test_small_sheet_needs_several_sheets(tmp_path):
    d = design("precurved", fabrication__strain_layer__sheet_x_mm=150.0,
               fabrication__strain_layer__sheet_y_mm=90.0)
    strips = strain_strips(d, layout_of(d))
    plan = write_strain_dxf(tmp_path / "s.dxf", d, strips)
    # 150 - 10 usable holds one 71.4 strip and one 53.6 strip per row; one row per sheet
    assert plan.strip_sheets == 3
    assert plan.guide_sheets >= 2  # a 281 mm guide is split into pieces of <= 140 mm
    assert all(g.length_mm <= 140.0 + 1e-9 for g in plan.guides)
    # the top face over [0, l] = 2 wavelengths has the mid-curve length (t(l) = t(0))
    l_mid = numeric_face_length(d, 0.0, d.body.length_mm, "top")
    assert sum(g.length_mm for g in plan.guides if g.side == "top") == pytest.approx(l_mid)
    proof = prove_strain_dxf(tmp_path / "s.dxf", plan.expected())
    assert proof["strip_sheets"] == 3


@pytest.mark.parametrize("sx,sy,field,needed", [
    (60.0, 75.0, "sheet_x_mm", "81.42"),     # longest strip 71.42 + 2 x 5
    (297.0, 70.0, "sheet_y_mm", "80.00"),    # width 70 + 2 x 5, too long to turn
])
def test_sheet_smaller_than_a_strip_is_refused(tmp_path, sx, sy, field, needed):
    d = design("precurved", fabrication__strain_layer__sheet_x_mm=sx,
               fabrication__strain_layer__sheet_y_mm=sy)
    strips = strain_strips(d, layout_of(d))
    path = tmp_path / "never.dxf"
    with pytest.raises(FieldError) as exc:
        write_strain_dxf(path, d, strips)
    msg = str(exc.value)
    assert f"`fabrication.strain_layer.{field}` = {sx if field == 'sheet_x_mm' else sy}" in msg
    assert f"must be >= {needed} mm" in msg and "\n" not in msg
    assert not path.exists()


def test_sheet_smaller_than_strip_names_size_needed():
    with pytest.raises(FieldError, match=r"sheet_x_mm` = 60.0: must be >= 81.42"):
        nest([Item("TOP S2", 71.42, 70.0)], 60.0, 60.0, 2.0, 5.0)


@settings(max_examples=examples(40), deadline=None)
@given(st.lists(st.tuples(st.floats(5, 120), st.floats(5, 80)), min_size=1, max_size=25),
       st.floats(0, 5), st.floats(0, 10))
def test_nesting_keeps_kerf_and_margin(sizes, kerf, margin):
    sx, sy = 200.0, 150.0
    items = [Item(f"i{i}", a, b) for i, (a, b) in enumerate(sizes)]
    pl = nest(items, sx, sy, kerf, margin)
    assert len(pl) == len(items)
    for p, it in zip(pl, items):
        assert sorted([p.dx, p.dy]) == pytest.approx(sorted([it.length, it.width]))
        assert p.x >= margin - 1e-9 and p.x + p.dx <= sx - margin + 1e-9
        assert p.y >= margin - 1e-9 and p.y + p.dy <= sy - margin + 1e-9
    for i in range(len(pl)):
        for j in range(i + 1, len(pl)):
            a, b = pl[i], pl[j]
            if a.sheet != b.sheet:
                continue
            gap = max(b.x - (a.x + a.dx), a.x - (b.x + b.dx), b.y - (a.y + a.dy),
                      a.y - (b.y + b.dy))
            assert gap >= kerf - 1e-9
    # never more sheets than items, and fewer when the area allows it
    assert sheet_count(pl) <= len(items)


def test_precurve_near_cusp_limit_and_beyond():
    base = design("precurved")
    k = 2 * np.pi / base.wave.wavelength_mm
    a_max = 2 / (np.sqrt(2) * base.body.height_mm * k**2)  # min radius = h/2
    d = design("precurved", wave__amplitude_mm=0.97 * a_max)
    strips = strain_strips(d, layout_of(d))
    for s in strips:
        assert s.length_mm == pytest.approx(numeric_face_length(d, s.x0_mm, s.x1_mm, s.side),
                                            rel=1e-8)
    bad = design("precurved", wave__amplitude_mm=1.01 * a_max)
    with pytest.raises(FieldError, match=r"`wave.amplitude_mm` = .*must be < "):
        strain_strips(bad, layout_of(bad))


def test_proof_catches_a_tampered_file(tmp_path):
    d = design("precurved")
    strips = strain_strips(d, layout_of(d))
    path = tmp_path / "t.dxf"
    plan = write_strain_dxf(path, d, strips)
    doc = ezdxf.readfile(str(path))
    e = next(iter(doc.modelspace().query('LWPOLYLINE[layer=="CUT"]')))
    pts = [(p[0], p[1]) for p in e.get_points("xy")]
    pts[1] = (pts[1][0] + 0.05, pts[1][1])
    pts[2] = (pts[2][0] + 0.05, pts[2][1])
    e.set_points(pts, format="xy")
    doc.saveas(str(path))
    with pytest.raises(ProofError, match="expected"):
        prove_strain_dxf(path, plan.expected())
    e.closed = False
    doc.saveas(str(path))
    with pytest.raises(ProofError, match="open polyline"):
        prove_strain_dxf(path, plan.expected())


def test_stage_records_file_and_figures(tmp_path):
    d = design("precurved")
    ctx = BuildContext(design=d, layout=layout_of(d), out_dir=tmp_path, formats=("stl",))
    stage_strain_layers.run(ctx)
    rec = next(f for f in ctx.files if f["path"] == "strain_layers.dxf")
    assert rec["format"] == "dxf" and rec["size_bytes"] == (tmp_path / rec["path"]).stat().st_size
    lengths = [s["length_mm"] for s in ctx.figures["strain_strips"]]
    for s, L in zip(ctx.figures["strain_strips"], lengths):
        assert pytest.approx(numeric_face_length(d, s["x0_mm"], s["x1_mm"], s["side"]),
                                  abs=1e-4) == L
    doc = ezdxf.readfile(str(tmp_path / "strain_layers.dxf"))
    assert len(doc.modelspace().query('LWPOLYLINE[layer=="CUT"]')) == len(lengths) == 5
    assert ctx.figures["strain_length_max_error_mm"] < 0.01


def test_strain_check_figure_and_failure():
    from softwave_cad.strain.checks import strain_checks

    d = design("precurved")
    (ok,) = strain_checks(d, layout_of(d))
    longest = max(s.length_mm for s in strain_strips(d, layout_of(d)))
    assert ok.passed and ok.figure == pytest.approx(longest + 2 * 5.0)
    small = design("precurved", fabrication__strain_layer__sheet_x_mm=60.0,
                   fabrication__strain_layer__sheet_y_mm=60.0)
    (bad,) = strain_checks(small, layout_of(small))
    assert not bad.passed and "fabrication.strain_layer.sheet_x_mm" in bad.detail


def test_strip_reports_face_against_mid_surface_fiber_length():
    """Interior strips: face = FiberLength + h atan(sqrt(2) A k) (outer face of each half wave)."""
    import numpy as np

    from softwave_cad.layout.rules import make_layout
    from softwave_cad.strain.strips import strain_strips

    d = design("precurved")
    k = 2 * np.pi / d.wave.wavelength_mm
    a = np.sqrt(2) * d.wave.amplitude_mm * k
    for s in strain_strips(d, make_layout(d))[1:-1]:
        assert s.face_minus_mid_mm == pytest.approx(d.body.height_mm * np.arctan(a), abs=1e-9)
        assert s.mid_length_mm == pytest.approx(70.28114239, abs=1e-6)


@pytest.mark.parametrize("name", ["precurved", "straight"])
def test_sheet_svgs_at_true_scale(tmp_path, name):
    """One SVG per sheet, page = sheet in mm; the red rectangles read back from the XML have
    the quadrature face lengths, the magenta guide pieces the whole face length."""
    d = design(name)
    strips = strain_strips(d, layout_of(d))
    plan = write_strain_dxf(tmp_path / "s.dxf", d, strips)
    paths = write_sheet_svgs(tmp_path / "s.dxf", plan, tmp_path)
    assert [p.name for p in paths] == ["strain_sheet_1.svg", "strain_sheet_2.svg"]
    w, h, by_color = read_svg_sheet(paths[0])
    assert (w, h) == (297.0, 210.0)
    got = sorted(sorted(np.ptp(p, axis=0)) for p in by_color["#ff0000"])
    want = sorted(sorted([numeric_face_length(d, s.x0_mm, s.x1_mm, s.side), d.body.width_mm])
                  for s in strips)
    assert np.allclose(got, want, atol=0.01)
    # labels are outlines on the engrave colour, inside the sheet; nothing of the frame layer
    assert by_color["#0000ff"] and "#808080" not in by_color
    _, _, guide = read_svg_sheet(paths[1])
    faces = sorted(numeric_face_length(d, 0.0, d.body.length_mm, side)
                   for side in ("top", "bottom"))
    assert np.allclose(sorted(max(np.ptp(p, axis=0)) for p in guide["#ff00ff"]), faces,
                       atol=0.01)
    for j, p in enumerate(paths):
        r = prove_sheet_svg(p, plan.expected(), j)
        assert r["size_max_error_mm"] < 0.01


@pytest.mark.parametrize("sx, sy, page", [(480.974, 228.941, (481.0, 229.0)),
                                          (300.0, 210.05, (300.0, 210.1)),
                                          (297.0, 210.0, (297.0, 210.0))])
def test_sheet_of_any_size_on_a_page_at_true_scale(tmp_path, sx, sy, page):
    """ezdxf writes SVG pages to 0.1 mm: an odd sheet size (480.974 x 228.941 mm, found by
    the stability bench) gets the page rounded up and its strips still at 1:1."""
    from softwave_cad.proof.cut_sheets import svg_page_mm

    assert (svg_page_mm(sx), svg_page_mm(sy)) == page
    d = design("precurved", fabrication__strain_layer__sheet_x_mm=sx,
               fabrication__strain_layer__sheet_y_mm=sy)
    strips = strain_strips(d, layout_of(d))
    plan = write_strain_dxf(tmp_path / "s.dxf", d, strips)
    paths = write_sheet_svgs(tmp_path / "s.dxf", plan, tmp_path)
    for j, p in enumerate(paths):
        w, h, by_color = read_svg_sheet(p)
        assert (w, h) == page
        assert prove_sheet_svg(p, plan.expected(), j)["size_max_error_mm"] < 0.01
    got = sorted(sorted(np.ptp(q, axis=0)) for q in read_svg_sheet(paths[0])[2]["#ff0000"])
    on_first = plan.expected().on_sheet(0)[0]
    assert len(got) == len(on_first) > 0


def test_svg_proof_catches_a_tampered_sheet(tmp_path):
    d = design("precurved")
    strips = strain_strips(d, layout_of(d))
    plan = write_strain_dxf(tmp_path / "s.dxf", d, strips)
    (p1, _) = write_sheet_svgs(tmp_path / "s.dxf", plan, tmp_path)
    text = p1.read_text()
    p1.write_text(text.replace('width="297mm"', 'width="296mm"'))
    with pytest.raises(ProofError, match="page is 296 x 210 mm|scales x and y differently"):
        prove_sheet_svg(p1, plan.expected(), 0)
    # one strip 0.5 mm longer (a rectangle still): both of its x runs grow
    import re
    vb_w = float(re.search(r'viewBox="0 0 (\d+) \d+"', text).group(1))
    m = re.search(r'<path d="M \S+ \S+ l (\d+) 0 l 0 (-?\d+) l -(\d+) 0 l 0 -?\d+" '
                  r'class="C1"', text)
    assert m is not None and m.group(1) == m.group(3)
    grown = f"{float(m.group(1)) + 0.5 * vb_w / 297.0:.0f}"
    bad = text[:m.start(1)] + grown + text[m.end(1):m.start(3)] + grown + text[m.end(3):]
    p1.write_text(bad)
    with pytest.raises(ProofError, match="no strip outline of"):
        prove_sheet_svg(p1, plan.expected(), 0)
    p1.write_text(text)
    assert prove_sheet_svg(p1, plan.expected(), 0)["strips"] == len(strips)


def test_dxf_proof_needs_keys_and_labels(tmp_path):
    d = design("precurved")
    strips = strain_strips(d, layout_of(d))
    path = tmp_path / "k.dxf"
    plan = write_strain_dxf(path, d, strips)
    doc = ezdxf.readfile(str(path))
    cut = list(doc.modelspace().query('LWPOLYLINE[layer=="CUT"]'))
    assert sorted(e.get_xdata("SOFTWAVE_CAD")[0][1] for e in cut) == \
        sorted(strip_key(s) for s in strips)
    for e in doc.modelspace().query('LWPOLYLINE[layer=="ENGRAVE"]'):
        e.dxf.layer = "0"
    doc.saveas(str(path))
    with pytest.raises(ProofError, match="carries no label"):
        prove_strain_dxf(path, plan.expected())
    cut[0].discard_xdata("SOFTWAVE_CAD")
    doc.saveas(str(path))
    with pytest.raises(ProofError, match="carries key None"):
        prove_strain_dxf(path, plan.expected())


def test_text_outlines_are_closed_and_placed():
    from softwave_cad.strain.text_outlines import text_outlines, text_width_mm

    polys = text_outlines("TOP S2", 3.0, (10.0, 20.0))
    assert len(polys) == 7  # T O(2) P(2) S 2
    pts = np.vstack(polys)
    assert all(np.allclose(p[0], p[-1]) for p in polys)
    assert pts[:, 1].min() == pytest.approx(18.5, abs=0.1)  # capital height 3 about y = 20
    assert pts[:, 1].max() == pytest.approx(21.5, abs=0.1)
    assert 0.5 * (pts[:, 0].min() + pts[:, 0].max()) == pytest.approx(10.0, abs=1e-9)
    assert np.ptp(pts[:, 0]) == pytest.approx(text_width_mm("TOP S2", 3.0), rel=1e-9)
    turned = np.vstack(text_outlines("TOP S2", 3.0, (0.0, 0.0), rotation_deg=90.0))
    assert np.ptp(turned[:, 1]) == pytest.approx(np.ptp(pts[:, 0]), rel=1e-9)

"""Mold closure: clamping-bolt holes measured on the written STLs against the plan, coaxial in
design (assembly) coordinates, and each half's genus read back."""

from __future__ import annotations

import json

import numpy as np
import pytest
import trimesh
from support import design_from as design

from softwave_cad.layout.rules import make_layout
from softwave_cad.parts.molds import mold_checks, mold_plan
from softwave_cad.pipeline.pipeline import build
from softwave_cad.routing import route_networks


def _loops_at(tm: trimesh.Trimesh, z: float) -> list[np.ndarray]:
    """Closed outlines (n, 2) of the print-frame section at height z."""
    sec = tm.section(plane_origin=(0, 0, z), plane_normal=(0, 0, 1))
    assert sec is not None
    return [np.asarray(d)[:, :2] for d in sec.discrete]


def _circle_centre(loop: np.ndarray) -> np.ndarray:
    """Least-squares circle centre of the outline's vertices (Kasa fit)."""
    a = np.column_stack([2 * loop, np.ones(len(loop))])
    sol = np.linalg.lstsq(a, (loop**2).sum(axis=1), rcond=None)[0]
    return sol[:2]


@pytest.fixture(scope="module")
def straight_build(tmp_path_factory):
    d = design("straight")
    out = build(d, tmp_path_factory.mktemp("closure"), ("stl",))
    return d, out, json.loads((out / "manifest.json").read_text())


def test_bolt_holes_on_the_stls_match_the_plan_and_are_coaxial(straight_build):
    d, out, man = straight_build
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    r = d.fabrication.mold.bolt_diameter_mm / 2
    solids = {s["name"]: s for s in man["solids"]}
    found: dict[str, list[np.ndarray]] = {"mold_bottom": [], "mold_top": []}
    for name, rec in solids.items():
        if rec.get("role") not in found:
            continue
        tm = trimesh.load(out / f"{name}.stl")
        tm.merge_vertices()
        m = np.asarray(rec["transform_design_to_print"], float)
        inv = np.linalg.inv(m)
        z_mid = 0.5 * float(tm.bounds[1][2] - tm.bounds[0][2]) * 0.5  # inside the flange
        for loop in _loops_at(tm, z_mid):
            c = _circle_centre(loop)
            rad = np.linalg.norm(loop - c, axis=1)
            if rad.max() > 1.5 * r or abs(rad.mean() - r) > 0.05:
                continue   # the outline, the cavity, a pin hole, a vent or the pour
            # the hole's centre back in design coordinates (the print z is design y)
            p = inv @ np.array([c[0], c[1], z_mid, 1.0])
            found[rec["role"]].append(p[[0, 2]])
            # the outline is an inscribed polygon of the planned circle: within a chord of it
            chord = d.fabrication.core.chordal_tolerance_mm
            assert rad.max() <= r + 1e-3 and rad.min() >= r - chord - 1e-3
    want = np.array([[b.x, b.z] for b in plan.bolts])
    assert len(want) >= 8   # two sections of a 295 mm mold: at most 60 mm apart on each side
    for role, pts in found.items():
        got = np.array(pts)
        assert len(got) == len(want), role
        # every planned hole found, at its planned axis (a polygon centroid: within 0.05 mm)
        dist = np.linalg.norm(got[:, None, :] - want[None, :, :], axis=2)
        assert dist.min(axis=0).max() < 0.05, role
    bot, top = np.array(found["mold_bottom"]), np.array(found["mold_top"])
    pair = np.linalg.norm(bot[:, None, :] - top[None, :, :], axis=2).min(axis=1)
    assert pair.max() < 0.05   # coaxial: each bottom hole has its top hole on the same axis
    checks = {c.name: c for c in mold_checks(d, plan=plan)}
    assert checks["bolt_hole_wall"].passed and checks["bolt_hole_wall"].figure >= 4.0 - 1e-6
    assert checks["bolt_holes_aligned"].passed


def test_genus_of_each_section_read_back_counts_its_bolt_holes(straight_build):
    d, out, man = straight_build
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    for rec in man["solids"]:
        if rec.get("role") not in ("mold_bottom", "mold_top"):
            continue
        tm = trimesh.load(out / f"{rec['name']}.stl")
        tm.merge_vertices()
        genus = 1 - tm.euler_number // 2
        s = plan.sections[rec["section"] - 1]
        bolts = len(plan.bolts_in(s.x0, s.x1))
        assert bolts >= 4
        assert genus == rec["genus"]
        if rec["role"] == "mold_bottom":
            assert genus == bolts + sum(1 for h in plan.holes_first if s.x0 < h.x < s.x1)
        else:
            assert genus == bolts + 2 + sum(1 for h in plan.holes if s.x0 < h.x < s.x1)


def test_narrow_flange_is_widened_for_wide_bolts():
    d = design("straight", fabrication__mold__bolt_diameter_mm=8.0)
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    r_hole = d.fabrication.mold.pin_diameter_mm / 2 + d.fabrication.mold.pin_clearance_mm
    assert plan.flange_widened_mm == pytest.approx(2 * (4.0 - r_hole))
    assert plan.z_flange == pytest.approx(d.body.width_mm / 2 + d.fabrication.mold.wall_mm + 4.0)
    base = mold_plan(design("straight"), route_networks(d, make_layout(d)))
    assert plan.z_half - base.z_half == pytest.approx(plan.flange_widened_mm)
    checks = {c.name: c for c in mold_checks(d, plan=plan)}
    assert checks["bolt_hole_wall"].passed and checks["mold_min_wall"].passed


def test_joints_of_top_and_bottom_read_back_are_staggered(straight_build):
    d, out, man = straight_build
    off = d.fabrication.mold.joint_stagger_mm
    cuts: dict[str, list[float]] = {"mold_bottom": [], "mold_top": []}
    for rec in man["solids"]:
        if rec.get("role") not in cuts or rec["section"] == 1:
            continue
        tm = trimesh.load(out / f"{rec['name']}.stl")
        inv = np.linalg.inv(np.asarray(rec["transform_design_to_print"], float))
        v = tm.vertices @ inv[:3, :3].T + inv[:3, 3]
        # a later section starts at its cut plane (its groove opens there, its tongue is at
        # its other end): the smallest design x of the written file
        cuts[rec["role"]].append(float(v[:, 0].min()))
    assert cuts["mold_bottom"] and len(cuts["mold_bottom"]) == len(cuts["mold_top"])
    gap = min(abs(a - b) for a in cuts["mold_top"] for b in cuts["mold_bottom"])
    assert gap >= off - 1e-4   # float32 STL vertices
    recorded = {c["name"]: c for c in man["figures"]["mold_checks"]}
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    checks = {c.name: c for c in mold_checks(d, plan=plan)}
    assert checks["joints_staggered"].passed
    assert checks["joints_staggered"].figure == pytest.approx(gap, abs=1e-4)
    for name in ("joints_staggered", "bolt_hole_wall", "bolt_holes_aligned", "bolt_holes"):
        assert recorded[name]["passed"], name   # in the manifest, as built
    closure = man["figures"]["mold_closure"]
    assert closure["joints_top_x_mm"] == pytest.approx(sorted(cuts["mold_top"]), abs=1e-4)
    assert closure["joints_bottom_x_mm"] == pytest.approx(sorted(cuts["mold_bottom"]), abs=1e-4)
    # every planned pin keeps a wall clear of the top's joints (it stands in a top pin hole)
    wall = d.fabrication.mold.wall_mm
    for x, _ in plan.pin_xz:
        for a, b in plan.joints("top"):
            assert x + plan.r_hole + wall <= a + 1e-6 or x - plan.r_hole - wall >= b - 1e-6


def test_stagger_that_no_cut_can_keep_fails_its_check():
    d = design("straight", fabrication__mold__joint_stagger_mm=200.0)
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    checks = {c.name: c for c in mold_checks(d, plan=plan)}
    assert not plan.stagger_ok and not checks["joints_staggered"].passed
    assert checks["joints_staggered"].figure == pytest.approx(0.0)

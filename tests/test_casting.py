"""Casting pose, vents, pour and the air-trap check on the real mold meshes: a flat ceiling
with one end vent fails, the tilted pose with vents over every high point passes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from support import design_from as design

from softwave_cad.kernels.mesh import build_mesh
from softwave_cad.layout.rules import make_layout
from softwave_cad.parts.body import body_part
from softwave_cad.parts.mold.plan import Hole, fall_clearance
from softwave_cad.parts.mold.pose import casting_pose
from softwave_cad.parts.molds import mold_checks, mold_plan, parts_of_plan
from softwave_cad.proof.air_trap import air_pockets, fill_space
from softwave_cad.routing import route_networks

TOL = 0.02


def paths_of(d):
    return route_networks(d, make_layout(d))


def pockets(d, plan):
    """Air pockets of the last pour (the insert belongs to pour 1 of two)."""
    meshes = [build_mesh(p.solid, TOL) for p in parts_of_plan(d, plan)
              if p.role != "mold_insert"]
    cols = [build_mesh(c, TOL) for c in plan.opening_columns()]
    space = fill_space(build_mesh(body_part(d).solid, TOL), cols, meshes)
    return air_pockets(space, plan.pose.up, plan.y_ceil)


def test_pose_is_a_rotation_raising_the_far_end_and_the_plus_z_side():
    d = design("straight")
    pose = casting_pose(d, tilt_x_deg=2.0, tilt_z_deg=3.0)
    r = np.asarray(pose.rotation)
    assert r @ r.T == pytest.approx(np.eye(3), abs=1e-12) and np.linalg.det(r) == pytest.approx(1)
    up = pose.up
    # design y is up when level; the tilts give up = (sin 3 deg, ., cos 3 deg sin 2 deg)
    assert casting_pose(d, 0.0, 0.0).up == pytest.approx([0.0, 1.0, 0.0], abs=1e-12)
    assert up[0] == pytest.approx(np.sin(np.radians(3.0)), abs=1e-12)
    assert up[2] == pytest.approx(np.cos(np.radians(3.0)) * np.sin(np.radians(2.0)), abs=1e-12)
    assert pose.height(np.array([[280.0, 0, 0]]))[0] > pose.height(np.array([[0.0, 0, 0]]))[0]


def _old_straight_plan(d, plan):
    """The straight mold as it was: level, an 8 mm pour at x = 5 and one 3 mm vent at x = 278,
    both on the centre line."""
    y0 = d.body.height_mm / 2 - 1.0
    holes = (Hole("pour", 5.0, 0.0, 4.0, y0), Hole("vent", 278.0, 0.0, 1.5, y0))
    return replace(plan, holes=holes, riser=None, pose=casting_pose(d, 0.0, 0.0))


def test_flat_ceiling_with_one_end_vent_fails_air_trap_and_the_tilted_design_passes():
    d = design("straight", fabrication__printer__bed_x_mm=400.0)
    plan = mold_plan(d, paths_of(d))
    old = pockets(d, _old_straight_plan(d, plan))
    w, l = d.body.width_mm, d.body.length_mm
    assert old.pockets >= 1
    assert old.largest_mm2 > 0.9 * (l * w - np.pi * (4.0**2 + 1.5**2))   # nearly all ceiling
    # the same old vents in the tilted pose: the far top corner (280, 4.5, 35) is trapped
    tilted_old = pockets(d, replace(_old_straight_plan(d, plan), pose=plan.pose))
    assert tilted_old.pockets >= 1
    assert tilted_old.worst_point == pytest.approx((l, d.body.height_mm / 2, w / 2), abs=1e-6)
    # the design: vent over the high corner, pour at the low end
    new = pockets(d, plan)
    assert new.pockets == 0 and new.largest_mm2 == 0.0
    assert new.ceiling_mm2 > l * w                      # the walls that lean over count too


@pytest.mark.parametrize("name", ["precurved", "straight"])
def test_level_pose_traps_air_under_every_crest(name):
    d = design(name, fabrication__printer__bed_x_mm=400.0)
    plan = mold_plan(d, paths_of(d))
    level = pockets(d, replace(plan, pose=casting_pose(d, 0.0, 0.0)))
    assert level.pockets >= 1 and level.largest_mm2 > 1000.0
    assert pockets(d, plan).pockets == 0


def test_precurved_without_its_crest_vents_fails():
    d = design("precurved", fabrication__printer__bed_x_mm=400.0)
    plan = mold_plan(d, paths_of(d))
    vents = [h for h in plan.holes if h.kind == "vent"]
    assert len(vents) == 3
    for drop in vents:
        res = pockets(d, replace(plan, holes=tuple(h for h in plan.holes if h is not drop)))
        assert res.pockets == 1
        # the trapped high point is the one that vent covered
        assert np.hypot(res.worst_point[0] - drop.x, res.worst_point[2] - drop.z) < drop.radius


def test_old_pour_lands_on_network_1s_first_crossing_and_the_new_one_is_clear():
    d = design("straight")
    paths = paths_of(d)
    plan = mold_plan(d, paths)
    r = d.channels.radius_mm
    top = d.body.height_mm / 2
    old = fall_clearance(casting_pose(d, 0.0, 0.0), np.array([5.0, top, 0.0]), 4.0,
                         {1: paths[1]}, r)
    assert old < 0.0                       # the stream hits the crossing at x = 6
    res = {c.name: c for c in mold_checks(d, plan=plan)}
    assert res["pour_clear_of_cores"].passed and plan.pour_core_clearance >= 1.0
    bad = replace(plan, pour_core_clearance=old)
    assert not {c.name: c for c in mold_checks(d, plan=bad)}["pour_clear_of_cores"].passed


def test_riser_stands_above_every_vent_in_the_pose():
    for name in ("straight", "precurved"):
        d = design(name)
        plan = mold_plan(d, paths_of(d))
        up = plan.pose.up
        r = plan.riser
        top = np.array([r.x, r.y1, r.z]) @ up
        for v in (h for h in plan.holes if h.kind == "vent"):
            margin = d.fabrication.casting.riser_margin_mm
            assert top >= np.array([v.x, plan.y_ceil, v.z]) @ up + margin - 1e-9


# ---------------------------------------------------------------- two pours
def test_first_layer_volume_is_the_lower_half_minus_the_grooves_by_pappus():
    """Straight body: the cured first layer is w l h/2 minus, along every core inside the body,
    the circular segment of the lifted ridge below P (Pappus: the segment's centroid is offset
    only in y, so each line and arc in the plane sweeps area x length); the ends (seats, end
    cuts) differ by at most one ridge disk 1 mm long per stub end."""
    from softwave_cad.geometry.sweep import circle_segments
    from softwave_cad.parts.mold.plan import RIDGE_LIFT_MM
    from softwave_cad.parts.molds import first_layer_part

    d = design("straight", fabrication__printer__bed_x_mm=400.0,
               fabrication__core__support="two_pour")
    paths = paths_of(d)
    plan = mold_plan(d, paths)
    assert plan.two_pour
    rho, dl = plan.ridge_radius, RIDGE_LIFT_MM
    assert rho - dl == pytest.approx(d.channels.radius_mm + d.fabrication.mold.seat_clearance_mm
                                     + 0.05)
    seg = rho**2 * np.arccos(dl / rho) - dl * np.sqrt(rho**2 - dl**2)
    stub = d.fabrication.core.stub_length_mm
    inside = sum(p.length - 2 * stub for p in paths.values())
    b = d.body
    exact = b.width_mm * b.length_mm * b.height_mm / 2 - seg * inside
    layer = build_mesh(first_layer_part(d, plan).solid, TOL)
    n = circle_segments(rho, TOL)
    deficit = (np.pi * rho**2 - 0.5 * n * rho**2 * np.sin(2 * np.pi / n)) * inside
    ends = 4 * np.pi * rho**2 * 1.0
    assert abs(layer.volume - exact) <= deficit + ends
    assert deficit + ends < 0.1 * seg * inside   # the grooves' closed form decides, not slack


def test_first_pour_vents_are_needed_and_the_core_support_is_the_whole_groove():
    from softwave_cad.parts.mold.casting import core_support

    d = design("straight", fabrication__printer__bed_x_mm=400.0,
               fabrication__core__support="two_pour")
    paths = paths_of(d)
    plan = mold_plan(d, paths)
    parts = parts_of_plan(d, plan)
    first = [build_mesh(p.solid, TOL) for p in parts if p.role in ("mold_bottom", "mold_insert")]
    body = build_mesh(body_part(d).solid, TOL)

    def pour1(pl):
        cols = [build_mesh(c, TOL) for c in pl.opening_columns(first=True)]
        return air_pockets(fill_space(body, cols, first), pl.pose_first.up, pl.y_floor, -1)

    assert pour1(plan).pockets == 0
    # the bottom half's vent removed from the openings (the mold keeps its hole, so the air
    # would reach the hole but nothing lets it out): trapped at the corner it vented
    no_vent = replace(plan, holes_first=tuple(h for h in plan.holes_first if h.kind == "pour"))
    res = pour1(no_vent)
    assert res.pockets >= 1
    sup = core_support(plan, paths, d.body.length_mm)
    for n, p in paths.items():
        assert sup[n]["method"] == "two_pour" and sup[n]["continuous"]
        pts = np.asarray(sup[n]["support_points_design_mm"])
        # points every 5 mm along the whole centreline inside the body
        assert len(pts) >= 0.9 * (p.length - 2 * d.fabrication.core.stub_length_mm) / 5.0
        assert pts[:, 0].min() < 10 and pts[:, 0].max() > d.body.length_mm - 10


def test_seat_match_equals_allclose_over_every_row():
    """``near_any`` (one broadcast comparison) answers as ``any(np.allclose(p, q, atol))``
    over the rows q, on seeded random clouds with points placed at, just inside and just
    outside the tolerance (also relative to large coordinates)."""
    from softwave_cad.parts.mold.casting import near_any
    rng = np.random.default_rng(3)
    hits = 0
    for trial in range(300):
        scale = 10.0 ** rng.uniform(-1, 5)
        pts = rng.uniform(-scale, scale, size=(int(rng.integers(0, 40)), 3))
        p = rng.uniform(-scale, scale, size=3)
        if len(pts) and trial % 2:
            p = pts[rng.integers(len(pts))] + rng.choice([-1, 1], 3) * rng.uniform(0.9, 1.1, 3)
        want = any(np.allclose(p, q, atol=1.0) for q in pts)
        assert near_any(tuple(p), pts, 1.0) == want
        hits += want
    assert 20 < hits < 280        # both answers were exercised


def test_segment_points_equal_point_of_each_parameter():
    """``seg.points(s)`` / ``seg.tangents(s)`` equal ``seg.point(t)`` / ``seg.tangent(t)`` for
    each t, bit for bit, for the lines, arcs and pre-curve runs of the routed cores (so the
    sampled centrelines and the sweeps' rings are unchanged)."""
    for name in ("straight", "precurved"):
        d = design(name)
        kinds = set()
        for p in paths_of(d).values():
            for seg in p.segments:
                t = np.linspace(0.0, 1.0, 17)
                assert np.array_equal(seg.points(t), np.array([seg.point(v) for v in t]))
                assert np.array_equal(seg.tangents(t), np.array([seg.tangent(v) for v in t]))
                kinds.add(type(seg).__name__)
        assert kinds == {"Line", "Arc", "PrecurveRun"}


def test_fall_clearance_equals_brute_force_distance():
    """Fall clearance of the pour column: min over core points below the centre of the
    distance to the column axis, minus both radii; here against a plain loop."""
    from softwave_cad.parts.mold.plan import core_points, fall_clearance_of
    d = design("precurved")
    paths = paths_of(d)
    pose = casting_pose(d)
    pts = core_points(paths)
    up = np.asarray(pose.up)
    rng = np.random.default_rng(8)
    for _ in range(5):
        c = np.array([rng.uniform(0, d.body.length_mm), d.body.height_mm / 2,
                      rng.uniform(-5, 5)])
        best = np.inf
        for arr in pts.values():
            for q in arr:
                w = q - c
                if w @ up < 0.0:
                    best = min(best, float(np.linalg.norm(w - (w @ up) * up)) - 2.0 - 1.0)
        assert fall_clearance_of(pose, c, 2.0, pts, 1.0) == pytest.approx(best, abs=1e-12)
        assert fall_clearance(pose, c, 2.0, paths, 1.0) == fall_clearance_of(pose, c, 2.0,
                                                                             pts, 1.0)


def test_row_norms_equal_the_norm_of_each_row():
    """``row_norms`` (one batched product) equals ``np.linalg.norm`` of each row alone, on a
    seeded random set spanning six decades."""
    from softwave_cad.geometry.path import row_norms
    rng = np.random.default_rng(21)
    v = rng.normal(size=(5000, 3)) * 10.0 ** rng.uniform(-3, 3, size=(5000, 1))
    assert np.array_equal(row_norms(v), np.array([np.linalg.norm(r) for r in v]))

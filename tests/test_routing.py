"""Routing: exact path lengths, G1 joints, parity, clearance everywhere (fails on purpose-built
bad layouts), walls, stubs, and the issue's failure cases (refused before any kernel runs)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, event, given, settings
from hypothesis import strategies as st
from support import TWO, design_from, examples, hand_layout

from softwave_cad.foundation.errors import DesignCheckError
from softwave_cad.geometry.path import Arc, Line, PrecurveRun
from softwave_cad.layout.rules import make_layout
from softwave_cad.routing import route_networks, routing_checks
from softwave_cad.routing.checks import seg_seg_distance
from softwave_cad.routing.lanes import routing_frame


def by_name(checks):
    return {c.name: c for c in checks}




def test_two_channel_straight_length_by_hand(straight):
    d = straight
    p = route_networks(d, hand_layout(TWO))
    l, w, r = d.body.length_mm, d.body.width_mm, d.channels.radius_mm
    gap, side = d.channels.min_gap_mm, d.channels.side_wall_mm
    rb, stub = d.fabrication.core.bend_radius_mm, d.fabrication.core.stub_length_mm
    s = 6.0
    rho = s / 2
    lane_gap = w - 2 * (side + r)                     # z2 - z1
    crossing = lane_gap - (2 * r + gap) - rho - rb    # from the fillet to the far U-turn
    expect = (2 * stub + (l - s - 2 * rb) + 2 * (np.pi / 2) * rb + 2 * crossing
              + np.pi * rho)
    for n in (1, 2):
        assert p[n].length == pytest.approx(expect, rel=1e-14)
    kinds = [type(sg).__name__ for sg in p[1].segments]
    assert kinds == ["Line", "PrecurveRun", "Arc", "Line", "Arc", "Line", "Arc", "PrecurveRun",
                     "Line"]


def test_precurved_length_is_exact_against_dense_polyline(precurved):
    p = route_networks(precurved, hand_layout(TWO))
    for path in p.values():
        poly = 0.0
        for sg in path.segments:
            ss = np.linspace(0.0, 1.0, 20001)
            pts = np.array([sg.point(s) for s in ss])
            poly += np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        # a chord polyline of 20000 pieces is shorter by ~L/(24 R^2) h^2: far below 1e-6
        assert path.length == pytest.approx(poly, rel=1e-8)
        assert any(isinstance(sg, PrecurveRun) and np.isfinite(sg.min_bend_radius())
                   for sg in path.segments)


@pytest.mark.parametrize("name", ["precurved", "straight"])
def test_template_routes_pass_every_check(name):
    d = design_from(name)
    lay = make_layout(d)
    paths = route_networks(d, lay)
    res = by_name(routing_checks(d, lay, paths))
    assert all(c.passed for c in res.values()), [c for c in res.values() if not c.passed]
    fr = routing_frame(d)
    assert res["g1_joint_gap"].figure < 1e-9 and res["g1_joint_angle"].figure < 1e-9
    # the windows layout packs channels at 2 r + gap: clearance at the minimum, not below
    assert res["tube_clearance"].figure == pytest.approx(d.channels.min_gap_mm, abs=1e-6)
    # lanes at side_wall + r from the side faces
    assert res["side_wall"].figure == pytest.approx(d.channels.side_wall_mm, abs=1e-12)
    # every crossing of a network lies at a channel x; both ends of each path are stubs
    for n, path in paths.items():
        xs = sorted({round(sg.p0[0], 9) for sg in path.segments if isinstance(sg, Line)
                     and abs(sg.p0[0] - sg.p1[0]) < 1e-12 and abs(sg.p0[2] - sg.p1[2]) > 0})
        assert xs == pytest.approx(sorted(c.x_mm for c in lay.network(n)), abs=1e-9)
        assert path.start[0] < 0 and path.end[0] > fr.length


def test_odd_group_is_refused_naming_parity(straight):
    with pytest.raises(DesignCheckError) as ei:
        route_networks(straight, hand_layout([(60.0, 1), (66.0, 1), (72.0, 1), (120.0, 2),
                                              (126.0, 2)]))
    assert ei.value.checks == ["parity"]
    assert "network 1 group at x = 60.000" in str(ei.value)


@pytest.mark.parametrize("spacing, ok", [(4.0, True), (3.9, False)])
def test_clearance_at_and_below_the_minimum_spacing(straight, spacing, ok):
    # 2 r + gap = 4 mm: at the minimum the check passes with figure = gap exactly
    lay = hand_layout([(60.0, 1), (60.0 + spacing, 1), (120.0, 2), (124.0, 2)])
    res = by_name(routing_checks(straight, lay, route_networks(straight, lay)))
    c = res["tube_clearance"]
    assert c.passed is ok
    assert c.figure == pytest.approx(spacing - 2.0, abs=1e-9)


def test_clearance_across_networks_fails(straight):
    lay = hand_layout([(60.0, 1), (66.0, 1), (69.5, 2), (75.5, 2)])
    c = by_name(routing_checks(straight, lay, route_networks(straight, lay)))["tube_clearance"]
    assert not c.passed
    assert c.figure == pytest.approx(1.5, abs=1e-9)
    assert "network 1" in c.detail and "network 2" in c.detail


def test_clearance_is_checked_between_fillet_and_uturn_not_only_crossings():
    """Crossings 5 mm apart (3 mm of wall, > gap) but network 1's fillet of radius 8 sweeps
    round network 2's U-turn (centre 2.24 mm from the fillet centre): centreline distance
    8 - sqrt(5) - 2, i.e. 1.76 mm of wall."""
    d = design_from("straight", fabrication__core__bend_radius_mm=8.0)
    lay = hand_layout([(91.0, 2), (95.0, 2), (100.0, 1), (104.0, 1)])
    paths = route_networks(d, lay)
    c = by_name(routing_checks(d, lay, paths))["tube_clearance"]
    assert not c.passed
    assert c.figure == pytest.approx(8.0 - np.sqrt(5.0) - 2.0 - 2.0, abs=2e-3)
    cross = [sg for p in paths.values() for sg in p.segments if isinstance(sg, Line)
             and abs(sg.p0[2] - sg.p1[2]) > 0]
    xs = sorted(sg.p0[0] for sg in cross)
    assert min(np.diff(xs)) - 2.0 >= 2.0  # crossings alone would pass


def test_bend_radius_at_tube_radius_is_a_failed_check(straight):
    d = design_from("straight", fabrication__core__bend_radius_mm=1.0)
    res = by_name(routing_checks(d, hand_layout(TWO), route_networks(d, hand_layout(TWO))))
    assert not res["bend_radius"].passed
    assert res["bend_radius"].figure == pytest.approx(1.0)


def test_stub_flush_and_short_stubs():
    # pre-curved: the stub leaves along the tangent at x = 0, tilted by t0; its end cap clears
    # the end face by stub cos t0 - r |sin t0|; flush when stub = r tan|t0|
    d0 = design_from("precurved")
    t0 = abs(float(routing_frame(d0).curve.tangent_angle(0.0)))
    r = d0.channels.radius_mm
    flush = r * np.tan(t0)
    for stub, ok in ((flush, False), (flush + 0.05, True), (5.0, True)):
        d = design_from("precurved", fabrication__core__stub_length_mm=float(stub))
        res = by_name(routing_checks(d, hand_layout(TWO), route_networks(d, hand_layout(TWO))))
        c = res["stub_exit_start"]
        assert c.passed is ok
        assert c.figure == pytest.approx(stub * np.cos(t0) - r * np.sin(t0), abs=1e-9)
        assert res["stub_exit_end"].figure == pytest.approx(c.figure, abs=1e-9)
    # straight: a 0.05 mm stub still leaves the face by more than the chordal tolerance
    d = design_from("straight", fabrication__core__stub_length_mm=0.05)
    res = by_name(routing_checks(d, hand_layout(TWO), route_networks(d, hand_layout(TWO))))
    assert res["stub_exit_start"].passed and res["stub_exit_start"].figure == pytest.approx(0.05)


def test_face_and_end_walls_fail_on_thin_body():
    d = design_from("straight", body__height_mm=5.0)
    lay = hand_layout([(5.5, 1), (9.5, 1), (120.0, 2), (124.0, 2)])
    res = by_name(routing_checks(d, lay, route_networks(d, lay)))
    assert not res["face_wall"].passed and res["face_wall"].figure == pytest.approx(1.5)
    assert not res["end_wall"].passed and res["end_wall"].figure == pytest.approx(4.5)


def test_lane_room_refused_when_fillet_leaves_the_body(straight):
    with pytest.raises(DesignCheckError) as ei:
        route_networks(straight, hand_layout([(2.0, 1), (6.0, 1), (120.0, 2), (124.0, 2)]))
    assert ei.value.checks == ["lane_room"]


def test_segment_distance_closed_forms():
    p1, q1 = np.array([[0, 0, 0.0]]), np.array([[1, 0, 0.0]])
    p2, q2 = np.array([[0.5, 1, -1.0]]), np.array([[0.5, 1, 1.0]])
    assert seg_seg_distance(p1, q1, p2, q2)[0] == pytest.approx(1.0)
    p2, q2 = np.array([[2, 0, 3.0]]), np.array([[5, 0, 3.0]])      # parallel, offset
    assert seg_seg_distance(p1, q1, p2, q2)[0] == pytest.approx(np.hypot(1.0, 3.0))


def test_uturns_are_exact_semicircles_with_g1_joints(precurved):
    p = route_networks(precurved, hand_layout(TWO))[1]
    arcs = [sg for sg in p.segments if isinstance(sg, Arc)]
    assert [round(a.angle / np.pi, 12) for a in arcs] == [0.5, 1.0, 0.5]
    u = arcs[1]
    assert u.radius > 3.0  # chord sqrt(6^2 + dy^2) / 2
    for a, b in zip(p.segments[:-1], p.segments[1:]):
        assert np.linalg.norm(a.point(1.0) - b.point(0.0)) < 1e-12
        assert np.linalg.norm(a.tangent(1.0) - b.tangent(0.0)) < 1e-9


def test_comb_lanes_fingers_and_checks():
    from softwave_cad.routing.comb import comb_fingers

    d = design_from("straight", channels__topology="comb")
    odd = hand_layout([(60.0, 1), (66.0, 1), (72.0, 1), (120.0, 2)])   # no parity constraint
    lanes = route_networks(d, odd)
    fingers = comb_fingers(d, odd)
    l, w, r = d.body.length_mm, d.body.width_mm, d.channels.radius_mm
    stub = d.fabrication.core.stub_length_mm
    lane_gap = w - 2 * (d.channels.side_wall_mm + r)
    for n in (1, 2):
        assert lanes[n].length == pytest.approx(l + 2 * stub, rel=1e-14)
        for f in fingers[n]:
            assert f.length == pytest.approx(lane_gap - 2 * r - d.channels.min_gap_mm)
    assert [len(fingers[1]), len(fingers[2])] == [3, 1]
    res = by_name(routing_checks(d, odd, lanes))
    assert all(c.passed for c in res.values()), [c for c in res.values() if not c.passed]
    # fingers 6 mm apart: 4 mm of wall; finger ends 2 mm (the gap) from the other lane
    assert res["tube_clearance"].figure == pytest.approx(2.0, abs=1e-9)
    close = hand_layout([(60.0, 1), (63.5, 1), (120.0, 2)])
    c = by_name(routing_checks(d, close, route_networks(d, close)))["tube_clearance"]
    assert not c.passed and c.figure == pytest.approx(1.5, abs=1e-9)
    with pytest.raises(DesignCheckError) as ei:
        route_networks(design_from("straight", channels__topology="comb",
                                   fabrication__core__profile="teardrop"), odd)
    assert ei.value.checks == ["comb_profile"]


@settings(max_examples=examples(25), deadline=None)
@given(mode=st.sampled_from(["straight", "precurved"]), width=st.floats(30.0, 90.0),
       radius=st.floats(0.5, 1.5), gap=st.floats(0.5, 3.0), bend=st.floats(0.8, 6.0),
       stub=st.floats(0.05, 20.0), amp=st.floats(0.5, 4.0),
       topology=st.sampled_from(["serpentine", "comb"]))
def test_any_design_routes_to_passing_checks_or_names_the_failure(mode, width, radius, gap,
                                                                  bend, stub, amp, topology):
    """Random designs: the router either refuses with named checks, or every routing check
    has a figure and, when all pass, the mesh kernel builds one closed genus-0 tube per
    network within the volume bound."""
    from softwave_cad.kernels.mesh import build_mesh, to_manifold
    from softwave_cad.parts.cores import core_parts
    from softwave_cad.proof.mesh_proof import volume_bound
    from softwave_cad.routing.comb import comb_fingers

    try:
        d = design_from(mode, body__width_mm=width, channels__radius_mm=radius,
                        channels__min_gap_mm=gap, fabrication__core__bend_radius_mm=bend,
                        fabrication__core__stub_length_mm=stub, wave__amplitude_mm=amp,
                        channels__topology=topology)
        lay = make_layout(d)
    except DesignCheckError:
        assume(False)
    try:
        paths = route_networks(d, lay)
    except DesignCheckError as exc:
        assert exc.checks and str(exc).startswith("Check `")
        event(f"refused: {exc.checks[0]}")
        return
    res = routing_checks(d, lay, paths)
    event("all checks pass" if all(c.passed for c in res) else "a check fails")
    assert all(c.figure is not None for c in res)
    assert all(c.detail for c in res if not c.passed)
    if all(c.passed for c in res):
        fingers = comb_fingers(d, lay) if topology == "comb" else None
        for part in core_parts(d, paths, fingers):
            m = build_mesh(part.solid, d.fabrication.core.chordal_tolerance_mm)
            rel = abs(m.volume - part.exact_volume_mm3) / part.exact_volume_mm3
            assert rel <= volume_bound(part, d.fabrication.core.chordal_tolerance_mm)
            assert to_manifold(m).genus() == 0 and len(to_manifold(m).decompose()) == 1

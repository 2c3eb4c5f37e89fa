"""Serpentine centreline of each channel network in the body mid-surface (pure numpy).

Network 1 runs along its side lane near z = -w/2, network 2 near z = +w/2, each at
``side_wall + r`` from its side face. At a group of its channels a network turns off its lane
with a quarter-circle fillet of radius ``fabrication.core.bend_radius_mm`` into the first
crossing (straight, along z, at the channel's x on the mid-surface), U-turns as exact
semicircles between neighbours, alternately just short of the other network's lane (apex one
tube diameter plus the gap from it) and at its own lane, and turns back onto its lane after the
last crossing (so a group holds an even number of crossings). Stubs continue the lanes straight
out of both end faces by ``fabrication.core.stub_length_mm``. Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..geometry.path import Arc, Line, Path, PrecurveRun, Segment
from ..layout.types import Channel, Layout
from ..wave.body_curve import body_curve
from ..wave.precurve import PreCurve

Z = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Frame:
    """Body and core dimensions the router works with, and the lane z of each network (mm)."""

    curve: PreCurve
    length: float
    height: float
    width: float
    tube_radius: float
    gap: float
    bend_radius: float
    stub_length: float
    lane1_z: float
    lane2_z: float

    def lane_z(self, network: int) -> float:
        return self.lane1_z if network == 1 else self.lane2_z

    def direction(self, network: int) -> float:
        """+1 when the network's crossings leave its lane towards +z (network 1), else -1."""
        return 1.0 if network == 1 else -1.0


def routing_frame(design: Design) -> Frame:
    """Dimensions and lane positions of a design."""
    b, ch, core = design.body, design.channels, design.fabrication.core
    inset = ch.side_wall_mm + ch.radius_mm
    return Frame(curve=body_curve(design), length=b.length_mm, height=b.height_mm,
                 width=b.width_mm, tube_radius=ch.radius_mm, gap=ch.min_gap_mm,
                 bend_radius=core.bend_radius_mm, stub_length=core.stub_length_mm,
                 lane1_z=-b.width_mm / 2 + inset, lane2_z=b.width_mm / 2 - inset)


def _lane_point(curve: PreCurve, x: float, z: float) -> np.ndarray:
    return np.array([x, float(curve.y(x)), z])


def _lane_tangent(curve: PreCurve, x: float) -> np.ndarray:
    t = float(curve.tangent_angle(x))
    return np.array([np.cos(t), np.sin(t), 0.0])


def _solve_fillet_x(curve: PreCurve, x_c: float, rb: float, sign: float) -> float:
    """x of the lane point whose fillet of radius rb ends at x_c: x + sign rb cos(t(x)) = x_c
    (sign +1: fillet into a crossing, -1: out of one). Monotone; Newton to 1e-13 mm."""
    x = x_c - sign * rb
    for _ in range(50):
        t = float(curve.tangent_angle(x))
        f = x + sign * rb * np.cos(t) - x_c
        dt = float(curve.d2y(x)) / (1.0 + float(curve.dy(x)) ** 2)
        step = f / (1.0 - sign * rb * np.sin(t) * dt)
        x -= step
        if abs(step) < 1e-13:
            break
    return x


def _uturn(a: np.ndarray, b: np.ndarray, heading: np.ndarray) -> Arc:
    """Semicircle from crossing end a (moving along heading, +-z) to the next crossing's start
    b, in the plane of the chord a-b and the z axis."""
    c = 0.5 * (a + b)
    rho = 0.5 * float(np.linalg.norm(b - a))
    u = (a - c) / rho
    return Arc(tuple(c), rho, tuple(u), tuple(heading), float(np.pi))


def _group_segments(fr: Frame, network: int, group: list[Channel]
                    ) -> tuple[float, float, list[Segment]]:
    """Segments of one group: (lane x where it leaves, lane x where it returns, segments)."""
    name = f"network {network} group at x = {group[0].x_mm:.3f} mm ({len(group)} channels)"
    if len(group) % 2:
        raise DesignCheckError(
            f"Check `parity` failed: serpentine {name} holds an odd number of crossings; a "
            "group entered and left from the same lane needs an even count (or use "
            "channels.topology = \"comb\").", ["parity"])
    cv, rb, sg = fr.curve, fr.bend_radius, fr.direction(network)
    zl = fr.lane_z(network)
    z_apex_far = fr.lane_z(3 - network) - sg * (2 * fr.tube_radius + fr.gap)
    xs = [c.x_mm for c in group]
    x_f = _solve_fillet_x(cv, xs[0], rb, +1.0)
    x_g = _solve_fillet_x(cv, xs[-1], rb, -1.0)
    p_f, t_f = _lane_point(cv, x_f, zl), _lane_tangent(cv, x_f)
    p_g, t_g = _lane_point(cv, x_g, zl), _lane_tangent(cv, x_g)
    ys = [float(cv.y(x)) for x in xs]
    ys[0] = float(p_f[1] + rb * t_f[1])
    ys[-1] = float(p_g[1] - rb * t_g[1])
    m = len(xs)
    rho = [0.5 * float(np.hypot(xs[i + 1] - xs[i], ys[i + 1] - ys[i])) for i in range(m - 1)]
    segs: list[Segment] = [Arc(tuple(p_f + sg * rb * Z), rb, tuple(-sg * Z), tuple(t_f),
                               float(np.pi / 2))]
    for i in range(m):
        near_in = zl + sg * (rb if i == 0 else rho[i - 1])
        near_out = zl + sg * (rb if i == m - 1 else rho[i])
        far_in = z_apex_far - sg * rho[i - 1] if i > 0 else None
        far_out = z_apex_far - sg * rho[i] if i < m - 1 else None
        if i % 2 == 0:     # away from the lane
            z0, z1, heading = near_in, far_out, sg * Z
        else:              # back towards the lane
            z0, z1, heading = far_in, near_out, -sg * Z
        if sg * (z1 - z0) * (1 if i % 2 == 0 else -1) <= 0.0:
            raise DesignCheckError(
                f"Check `crossing_length` failed: crossing at x = {xs[i]:.3f} mm of {name} "
                f"has no room between the fillets/U-turns (span {abs(z1 - z0):.3f} mm, "
                "bend radius or channel spacing too large for the body width).",
                ["crossing_length"])
        a = np.array([xs[i], ys[i], z0])
        b = np.array([xs[i], ys[i], z1])
        segs.append(Line(tuple(a), tuple(b)))
        if i < m - 1:
            nxt = np.array([xs[i + 1], ys[i + 1], z1])
            segs.append(_uturn(b, nxt, heading))
    segs.append(Arc(tuple(p_g + sg * rb * Z), rb, tuple(-t_g), tuple(-sg * Z),
                    float(np.pi / 2)))
    return x_f, x_g, segs


def route_network(fr: Frame, network: int, groups: list[list[Channel]]) -> Path:
    """One continuous G1 path: stub, lane, groups, lane, stub (runs towards +x)."""
    cv, zl = fr.curve, fr.lane_z(network)
    p0, t0 = _lane_point(cv, 0.0, zl), _lane_tangent(cv, 0.0)
    segs: list[Segment] = [Line(tuple(p0 - fr.stub_length * t0), tuple(p0))]
    x_prev = 0.0
    for group in groups:
        x_f, x_g, gsegs = _group_segments(fr, network, sorted(group, key=lambda c: c.x_mm))
        if x_f < x_prev - 1e-12:
            where = "the end face x = 0" if x_prev == 0.0 else f"the lane at x = {x_prev:.3f}"
            raise DesignCheckError(
                f"Check `lane_room` failed: network {network} fillet into x = "
                f"{group[0].x_mm:.3f} mm starts at x = {x_f:.3f} mm, before {where}.",
                ["lane_room"])
        if x_f > x_prev:
            segs.append(PrecurveRun(cv, x_prev, x_f, zl))
        segs.extend(gsegs)
        x_prev = x_g
    if x_prev > fr.length:
        raise DesignCheckError(
            f"Check `lane_room` failed: network {network} fillet ends at x = {x_prev:.3f} mm "
            f"beyond the end face x = {fr.length} mm.", ["lane_room"])
    if fr.length > x_prev:
        segs.append(PrecurveRun(cv, x_prev, fr.length, zl))
    p1, t1 = _lane_point(cv, fr.length, zl), _lane_tangent(cv, fr.length)
    segs.append(Line(tuple(p1), tuple(p1 + fr.stub_length * t1)))
    return Path(tuple(segs))


def route_networks(design: Design, layout: Layout) -> dict[int, Path]:
    """Centreline of networks 1 and 2 (design coordinates, mm): the whole serpentine, or for
    the comb topology the lane with its stubs (fingers: ``routing.comb.comb_fingers``)."""
    other = [n for n in layout.networks if n not in (1, 2)]
    if other:
        raise DesignCheckError(
            f"Check `networks` failed: network(s) {other} cannot be routed in one layer with "
            "two side lanes (only networks 1 and 2 are).", ["networks"])
    if design.channels.topology == "comb":
        if design.fabrication.core.profile != "circle":
            raise DesignCheckError(
                "Check `comb_profile` failed: the comb topology is built with "
                "fabrication.core.profile = \"circle\" only (its exact volume is closed-form "
                "for circular fingers).", ["comb_profile"])
        from .comb import comb_lanes  # noqa: PLC0415

        return comb_lanes(design)
    fr = routing_frame(design)
    return {n: route_network(fr, n, layout.groups(n)) for n in (1, 2)}

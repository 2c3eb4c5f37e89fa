"""Serpentine topology (pure numpy): at a group of its channels a network turns off its lane
with a quarter-circle fillet of radius ``fabrication.core.bend_radius_mm`` into the first
crossing (straight, along z, at the channel's x on the mid-surface), U-turns as exact
semicircles between neighbours, alternately just short of the other network's lane (apex one
tube diameter plus the gap from it) and at its own lane, and turns back onto its lane after the
last crossing (so a group holds an even number of crossings). Lanes and stubs:
:mod:`.lanes`. Lengths in mm.
"""

from __future__ import annotations

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..geometry.path import Arc, Line, Path, Segment
from ..layout.types import Channel, Layout
from ..wave.precurve import PreCurve
from .lanes import Detour, Frame, Z, lane_point, lane_tangent, route_lane, routing_frame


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
        raise DesignCheckError.check_failed(
            "parity", f"serpentine {name} holds an odd number of crossings; a "
            "group entered and left from the same lane needs an even count (or use "
            "channels.topology = \"comb\").")
    cv, rb, sg = fr.curve, fr.bend_radius, fr.direction(network)
    zl = fr.lane_z(network)
    z_apex_far = fr.lane_z(3 - network) - sg * (2 * fr.tube_radius + fr.gap)
    xs = [c.x_mm for c in group]
    x_f = _solve_fillet_x(cv, xs[0], rb, +1.0)
    x_g = _solve_fillet_x(cv, xs[-1], rb, -1.0)
    p_f, t_f = lane_point(cv, x_f, zl), lane_tangent(cv, x_f)
    p_g, t_g = lane_point(cv, x_g, zl), lane_tangent(cv, x_g)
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
        far_in = z_apex_far - sg * rho[i - 1] if i > 0 else np.nan        # used for i odd
        far_out = z_apex_far - sg * rho[i] if i < m - 1 else np.nan   # used for i even
        if i % 2 == 0:     # away from the lane
            z0, z1, heading = near_in, far_out, sg * Z
        else:              # back towards the lane
            z0, z1, heading = far_in, near_out, -sg * Z
        if sg * (z1 - z0) * (1 if i % 2 == 0 else -1) <= 0.0:
            raise DesignCheckError.check_failed(
                "crossing_length", f"crossing at x = {xs[i]:.3f} mm of {name} "
                f"has no room between the fillets/U-turns (span {abs(z1 - z0):.3f} mm, "
                "bend radius or channel spacing too large for the body width).")
        a = np.array([xs[i], ys[i], z0])
        b = np.array([xs[i], ys[i], z1])
        segs.append(Line(tuple(a), tuple(b)))
        if i < m - 1:
            nxt = np.array([xs[i + 1], ys[i + 1], z1])
            segs.append(_uturn(b, nxt, heading))
    segs.append(Arc(tuple(p_g + sg * rb * Z), rb, tuple(-t_g), tuple(-sg * Z),
                    float(np.pi / 2)))
    return x_f, x_g, segs


def serpentine_detour(fr: Frame, network: int, group: list[Channel]) -> Detour:
    """The detour of one group of channels off its network's lane."""
    chans = sorted(group, key=lambda c: c.x_mm)
    x_f, x_g, segs = _group_segments(fr, network, chans)
    return Detour(chans[0].x_mm, x_f, x_g, tuple(segs))


def serpentine_networks(design: Design, layout: Layout) -> dict[int, Path]:
    """The whole serpentine path of networks 1 and 2."""
    fr = routing_frame(design)
    # a generator: each group is routed when the lane reaches it (its errors in x order)
    return {n: route_lane(fr, n, (serpentine_detour(fr, n, g) for g in layout.groups(n)))
            for n in (1, 2)}

"""Side lanes shared by every topology (pure numpy): the routing frame of a design (body and
core dimensions, the lane z of each network) and one network's continuous G1 path -- stub,
lane along the pre-curve, the topology's detours off the lane, lane, stub. Lengths in mm.

Network 1 runs along its side lane near z = -w/2, network 2 near z = +w/2, each at
``side_wall + r`` from its side face. Stubs continue the lanes straight out of both end faces
by ``fabrication.core.stub_length_mm``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..foundation.tolerances import TOL
from ..geometry.path import Line, Path, PrecurveRun, Segment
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


def lane_point(curve: PreCurve, x: float, z: float) -> np.ndarray:
    return np.array([x, float(curve.y(x)), z])


def lane_tangent(curve: PreCurve, x: float) -> np.ndarray:
    t = float(curve.tangent_angle(x))
    return np.array([np.cos(t), np.sin(t), 0.0])


@dataclass(frozen=True)
class Detour:
    """Segments that leave the lane at x = ``leave_x`` and return to it at ``return_x`` (mm),
    serving the channels from x = ``first_channel_x``."""

    first_channel_x: float
    leave_x: float
    return_x: float
    segments: tuple[Segment, ...]


def route_lane(fr: Frame, network: int, detours: Iterable[Detour] = ()) -> Path:
    """One continuous G1 path: stub, lane, detours (in x order), lane, stub (runs towards +x)."""
    cv, zl = fr.curve, fr.lane_z(network)
    p0, t0 = lane_point(cv, 0.0, zl), lane_tangent(cv, 0.0)
    segs: list[Segment] = [Line(tuple(p0 - fr.stub_length * t0), tuple(p0))]
    x_prev = 0.0
    for detour in detours:
        x_f, x_g, gsegs = detour.leave_x, detour.return_x, detour.segments
        if x_f < x_prev - TOL.round_off_mm:
            where = "the end face x = 0" if x_prev == 0.0 else f"the lane at x = {x_prev:.3f}"
            raise DesignCheckError.check_failed(
                "lane_room", f"network {network} fillet into x = "
                f"{detour.first_channel_x:.3f} mm starts at x = {x_f:.3f} mm, before {where}.")
        if x_f > x_prev:
            segs.append(PrecurveRun(cv, x_prev, x_f, zl))
        segs.extend(gsegs)
        x_prev = x_g
    if x_prev > fr.length:
        raise DesignCheckError.check_failed(
            "lane_room", f"network {network} fillet ends at x = {x_prev:.3f} mm "
            f"beyond the end face x = {fr.length} mm.")
    if fr.length > x_prev:
        segs.append(PrecurveRun(cv, x_prev, fr.length, zl))
    p1, t1 = lane_point(cv, fr.length, zl), lane_tangent(cv, fr.length)
    segs.append(Line(tuple(p1), tuple(p1 + fr.stub_length * t1)))
    return Path(tuple(segs))

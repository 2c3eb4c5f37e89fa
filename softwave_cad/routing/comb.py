"""Comb topology (pure numpy): each network's core is its side lane (stub, pre-curve run the
whole length, stub) plus one straight dead-end finger per channel, from the lane centreline
across the width to one tube diameter plus the gap short of the other network's lane. No
parity constraint; water reaches a finger only by diffusion while the PVA dissolves. mm.
"""

from __future__ import annotations

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..geometry.path import Line, Path
from ..layout.types import Layout
from .lanes import Frame, route_lane, routing_frame


def finger_end_z(fr: Frame, network: int) -> float:
    """z of a finger's flat end: 2 r + gap from the other lane's centreline."""
    return fr.lane_z(3 - network) - fr.direction(network) * (2 * fr.tube_radius + fr.gap)


def comb_fingers(design: Design, layout: Layout) -> dict[int, list[Path]]:
    """One straight finger per channel of networks 1 and 2, rooted on the lane centreline."""
    fr = routing_frame(design)
    out: dict[int, list[Path]] = {}
    for n in (1, 2):
        zl, ze = fr.lane_z(n), finger_end_z(fr, n)
        fingers = []
        for c in layout.network(n):
            y = float(fr.curve.y(c.x_mm))
            fingers.append(Path((Line((c.x_mm, y, zl), (c.x_mm, y, ze)),)))
        out[n] = fingers
    return out


def comb_lanes(design: Design) -> dict[int, Path]:
    """The lane of each network: stub, the pre-curve over the whole length, stub."""
    fr = routing_frame(design)
    return {n: route_lane(fr, n) for n in (1, 2)}


def comb_networks(design: Design, layout: Layout) -> dict[int, Path]:
    """The lanes of a comb (its fingers: :func:`comb_fingers`); circular profile only."""
    if design.fabrication.core.profile != "circle":
        raise DesignCheckError.check_failed(
            "comb_profile", "the comb topology is built with "
            "fabrication.core.profile = \"circle\" only (its exact volume is closed-form "
            "for circular fingers).")
    return comb_lanes(design)


def steinmetz_half(radius: float) -> float:
    """Volume shared by a tube and a perpendicular finger of the same radius starting on its
    axis: half the Steinmetz bicylinder, 8 r^3 / 3 (mm^3)."""
    return 8.0 * radius**3 / 3.0


def comb_volume(radius: float, lane: Path, fingers: list[Path]) -> float:
    """Exact volume of lane tube union fingers (flat-ended): pi r^2 (L_lane + sum L_f)
    - n 8 r^3 / 3 (the part of each finger inside the lane; the lane is straight within r
    of the junction to O((r / R)^2))."""
    a = np.pi * radius**2
    return float(a * (lane.length + sum(f.length for f in fingers))
                 - len(fingers) * steinmetz_half(radius))

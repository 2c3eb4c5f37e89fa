"""Shared pieces of every layout rule: channels put in x order with their groups and the
body curve's y, and the sign of a network's density at x."""

from __future__ import annotations

import numpy as np

from ..design.schema import Design
from ..foundation.tolerances import TOL
from ..wave.body_curve import body_curve
from ..wave.density import shape
from .strain_pattern import strain_segments
from .types import Channel, Layout


def assemble_layout(rule: str, design: Design, phi0: float, nets: list[int], xs: list[float],
              ideals: list[float], signs: list[int], notes: tuple[str, ...] = ()) -> Layout:
    """Layout of the channels (network, x, ideal x, sign) in x order; consecutive channels
    of one network form a group."""
    pc = body_curve(design)
    order = np.lexsort((nets, xs))
    chans: list[Channel] = []
    counters: dict[int, int] = {}
    group, prev = -1, None
    for i in order:
        n = nets[i]
        if n != prev:
            group += 1
            prev = n
        counters[n] = counters.get(n, 0) + 1
        chans.append(Channel(network=n, index=counters[n], x_mm=float(xs[i]),
                             y_mm=float(pc.y(xs[i])), sign=int(signs[i]),
                             ideal_x_mm=float(ideals[i]), group=group))
    segs = strain_segments(design.body.length_mm, design.wave.wavelength_mm)
    return Layout(rule=rule, phi0_per_mm=phi0, channels=tuple(chans), strain_segments=segs,
                  notes=notes)


def sign_at(network: int, k: float, x: float) -> int:
    v = float(shape(network, k, x))
    return 0 if abs(v) < TOL.density_zero else int(np.sign(v))



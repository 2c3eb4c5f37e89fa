"""Alternating top/bottom limited-strain layers of length lambda/2.

The face under x is set by the sign of phi1 + phi2 ~ sin(kx + pi/4): positive -> bottom
layer (phi > 0), negative -> top. Boundaries at x = 3 lambda/8 + n lambda/2, the zeros of the
pre-curve; end segments may be shorter.
"""

from __future__ import annotations

import numpy as np

from .types import StrainSegment


def strain_segments(length_mm: float, wavelength_mm: float) -> tuple[StrainSegment, ...]:
    """Segments covering [0, l] in order."""
    half = wavelength_mm / 2.0
    first = 3.0 * wavelength_mm / 8.0
    n_max = int(np.floor((length_mm - first) / half)) + 1
    cuts = [first + n * half for n in range(max(n_max, 0)) if first + n * half < length_mm]
    edges = [0.0] + [c for c in cuts if c > 0.0] + [float(length_mm)]
    k = 2.0 * np.pi / wavelength_mm
    segs = []
    for i, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
        mid = 0.5 * (a + b)
        side = "bottom" if np.sin(k * mid + np.pi / 4) > 0 else "top"
        segs.append(StrainSegment(index=i + 1, x0_mm=a, x1_mm=b, side=side))
    return tuple(segs)


def layer_sign(segments: tuple[StrainSegment, ...], x: float) -> int:
    """Bending sign a channel at x gets from the layer over it (+1 bottom, -1 top)."""
    for s in segments:
        if s.x0_mm <= x <= s.x1_mm:
            return 1 if s.side == "bottom" else -1
    raise ValueError(f"Argument `x` = {x} lies outside the body.")

"""Pre-curve y0(x) = -sqrt(2) A sin(kx + pi/4) (`PreCurvedShape`), its offset faces and
arc lengths in closed form (`FiberLength`, complete/incomplete elliptic integrals).

A straight body is the same curve with A = 0. Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import ellipeinc

PHASE = np.pi / 4


@dataclass(frozen=True)
class PreCurve:
    """Mid-surface curve y0(x) = -a0 sin(kx + pi/4) with a0 = sqrt(2) A (0 when straight)."""

    amplitude_mm: float  # A of the wave; a0 = sqrt(2) A
    k: float             # rad/mm

    @property
    def a0(self) -> float:
        """Peak height of the pre-curve, mm."""
        return np.sqrt(2.0) * self.amplitude_mm

    def y(self, x: ArrayLike) -> NDArray[np.float64]:
        return -self.a0 * np.sin(self.k * np.asarray(x, dtype=float) + PHASE)

    def dy(self, x: ArrayLike) -> NDArray[np.float64]:
        return -self.a0 * self.k * np.cos(self.k * np.asarray(x, dtype=float) + PHASE)

    def d2y(self, x: ArrayLike) -> NDArray[np.float64]:
        return self.a0 * self.k**2 * np.sin(self.k * np.asarray(x, dtype=float) + PHASE)

    def curvature(self, x: ArrayLike) -> NDArray[np.float64]:
        """Signed curvature y''/(1+y'^2)^(3/2), 1/mm (positive: centre above)."""
        return self.d2y(x) / (1.0 + self.dy(x) ** 2) ** 1.5

    def max_curvature(self) -> float:
        """Largest |curvature|, at the crests: a0 k^2 (1/mm)."""
        return self.a0 * self.k**2

    def min_radius_mm(self) -> float:
        """Smallest radius of curvature (inf when straight)."""
        c = self.max_curvature()
        return np.inf if c == 0 else 1.0 / c

    def tangent_angle(self, x: ArrayLike) -> NDArray[np.float64]:
        """atan(y0'(x)), rad."""
        return np.arctan(self.dy(x))

    def normal(self, x: ArrayLike) -> NDArray[np.float64]:
        """Unit left normal (-sin t, cos t) in the (x, y) plane, shape (n, 2)."""
        t = self.tangent_angle(x)
        return np.stack([-np.sin(t), np.cos(t)], axis=-1)

    def offset_points(self, x: ArrayLike, d: float) -> NDArray[np.float64]:
        """Points of the offset face at signed distance d along the normal (+: top), (n, 2)."""
        x = np.asarray(x, dtype=float)
        base = np.stack([x, self.y(x)], axis=-1)
        return base + d * self.normal(x)

    def arc_length(self, x0: ArrayLike, x1: ArrayLike) -> NDArray[np.float64]:
        """Mid-curve length from x0 to x1 (closed form, incomplete elliptic integral E)."""
        x0 = np.asarray(x0, dtype=float)
        x1 = np.asarray(x1, dtype=float)
        if self.a0 == 0.0:
            return x1 - x0
        c = self.a0 * self.k  # y0' = -c cos(u), u = kx + pi/4
        m = c * c / (1.0 + c * c)
        scale = np.sqrt(1.0 + c * c) / self.k
        # sqrt(1 + c^2 cos^2 u) = sqrt(1+c^2) sqrt(1 - m sin^2 u)
        u0, u1 = self.k * x0 + PHASE, self.k * x1 + PHASE
        return scale * (ellipeinc(u1, m) - ellipeinc(u0, m))

    def face_length(self, x0: ArrayLike, x1: ArrayLike, d: float) -> NDArray[np.float64]:
        """Length of the face offset by d (+ top, - bottom) between the normals at x0, x1.

        For an offset curve without cusps: L_d = L_mid - d (t(x1) - t(x0)), t = tangent angle.
        """
        dt = self.tangent_angle(x1) - self.tangent_angle(x0)
        return self.arc_length(x0, x1) - d * dt

    def cusps(self, height_mm: float) -> bool:
        """True when an offset face at h/2 would cusp (min radius of curvature < h/2)."""
        return self.min_radius_mm() < height_mm / 2.0

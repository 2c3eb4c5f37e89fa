"""Closed 2D profiles in the design (x, y) plane, made of exact edges, for prisms along z."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..foundation.tolerances import TOL
from ..wave.precurve import PreCurve


@dataclass(frozen=True)
class Polyline2D:
    """Straight edges through the points, in order."""

    points: tuple[tuple[float, float], ...]

    def sample(self, tol: float) -> NDArray[np.float64]:
        return np.asarray(self.points, dtype=float)


@dataclass(frozen=True)
class OffsetCurve2D:
    """Face of the pre-curve offset by d along its normal, from the normal at x0 to x1."""

    curve: PreCurve
    x0: float
    x1: float
    d: float

    def sample(self, tol: float) -> NDArray[np.float64]:
        r = self.curve.min_radius_mm()
        if not np.isfinite(r):
            xs = np.array([self.x0, self.x1])
        else:
            # past the radius of curvature the offset folds over itself: sample it no finer
            # than the tolerance itself (a bounded count on any accepted input)
            r_face = max(r - abs(self.d), tol)
            ds = np.sqrt(8.0 * tol * r_face)
            n = max(1, int(np.ceil(abs(self.x1 - self.x0) / ds)))
            xs = np.linspace(self.x0, self.x1, n + 1)
        return self.curve.offset_points(xs, self.d)


Edge2D = Polyline2D | OffsetCurve2D


@dataclass(frozen=True)
class Profile2D:
    """Closed loop of edges, counter-clockwise; consecutive edges share end points."""

    edges: tuple[Edge2D, ...]

    def sample(self, tol: float) -> NDArray[np.float64]:
        """Vertices of the closed polygon (last point not repeated)."""
        pts: list[NDArray[np.float64]] = []
        for e in self.edges:
            p = e.sample(tol)
            if pts and np.allclose(pts[-1], p[0], atol=TOL.length_mm):
                p = p[1:]
            pts.extend(p)
        if np.allclose(pts[0], pts[-1], atol=TOL.length_mm):
            pts = pts[:-1]
        return np.asarray(pts)

"""Exact 3D path segments (lines, circular arcs, runs of the pre-curve) and their sampling
to a chordal tolerance. Design coordinates: x along the body, y up, z across; mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..wave.precurve import PreCurve

Vec = NDArray[np.float64]


def _v(a) -> Vec:
    return np.asarray(a, dtype=float).reshape(3)


def row_norms(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """Euclidean length of each row of ``v`` (n, 3), each a dot product of the row with itself
    like ``np.linalg.norm`` of the row alone (so the two agree to the last bit)."""
    v = np.ascontiguousarray(v, dtype=float)
    return np.sqrt((v[:, None, :] @ v[:, :, None]).reshape(-1))


def _col(s) -> NDArray[np.float64]:
    """Parameters as a column (n, 1), to broadcast against 3-vectors."""
    return np.asarray(s, dtype=float).reshape(-1, 1)


def arc_steps(radius: float, angle: float, tol: float) -> int:
    """Segments for an arc so that the chord error R (1 - cos(d/2)) <= tol."""
    if radius <= tol:
        return max(3, int(np.ceil(abs(angle) / (np.pi / 2))))
    d = 2.0 * np.arccos(1.0 - tol / radius)
    return max(1, int(np.ceil(abs(angle) / d)))


def vec3(p) -> tuple[float, float, float]:
    """A point or vector (any sequence of 3 numbers) as a tuple of 3 floats."""
    x, y, z = (float(v) for v in p)
    return (x, y, z)


def vec2(p) -> tuple[float, float]:
    """A 2D point (any sequence of 2 numbers) as a tuple of 2 floats."""
    x, y = (float(v) for v in p)
    return (x, y)


@dataclass(frozen=True)
class Line:
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]

    @property
    def length(self) -> float:
        return float(np.linalg.norm(_v(self.p1) - _v(self.p0)))

    def point(self, s: float) -> Vec:
        """Point at parameter s in [0, 1]."""
        return _v(self.p0) + s * (_v(self.p1) - _v(self.p0))

    def points(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (n, 3) at the parameters ``s`` (n,): ``point`` of each, in one expression."""
        return _v(self.p0) + _col(s) * (_v(self.p1) - _v(self.p0))

    def tangent(self, s: float) -> Vec:
        d = _v(self.p1) - _v(self.p0)
        return d / np.linalg.norm(d)

    def tangents(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit tangents (n, 3) at the parameters ``s`` (n,): ``tangent`` of each."""
        return np.tile(self.tangent(0.0), (len(np.atleast_1d(s)), 1))

    def min_bend_radius(self) -> float:
        return np.inf

    def sample(self, tol: float) -> NDArray[np.float64]:
        """Parameters s in [0, 1] of the sample points (ends included)."""
        return np.array([0.0, 1.0])


@dataclass(frozen=True)
class Arc:
    """Circular arc c + R (cos a u + sin a v), a in [0, angle]; u, v orthonormal."""

    center: tuple[float, float, float]
    radius: float
    u: tuple[float, float, float]
    v: tuple[float, float, float]
    angle: float  # > 0, rad

    @property
    def length(self) -> float:
        return float(self.radius * self.angle)

    def point(self, s: float) -> Vec:
        a = s * self.angle
        return _v(self.center) + self.radius * (np.cos(a) * _v(self.u) + np.sin(a) * _v(self.v))

    def points(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (n, 3) at the parameters ``s`` (n,): ``point`` of each, in one expression."""
        a = _col(s) * self.angle
        return _v(self.center) + self.radius * (np.cos(a) * _v(self.u) + np.sin(a) * _v(self.v))

    def tangent(self, s: float) -> Vec:
        a = s * self.angle
        return -np.sin(a) * _v(self.u) + np.cos(a) * _v(self.v)

    def tangents(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit tangents (n, 3) at the parameters ``s`` (n,): ``tangent`` of each."""
        a = _col(s) * self.angle
        return -np.sin(a) * _v(self.u) + np.cos(a) * _v(self.v)

    @property
    def normal(self) -> Vec:
        """Axis of the arc's plane (u x v)."""
        return np.cross(_v(self.u), _v(self.v))

    def min_bend_radius(self) -> float:
        return float(self.radius)

    def sample(self, tol: float) -> NDArray[np.float64]:
        return np.linspace(0.0, 1.0, arc_steps(self.radius, self.angle, tol) + 1)


@dataclass(frozen=True)
class PrecurveRun:
    """(x, y0(x) + dy, z) for x from x0 to x1 (either order): a lane along the pre-curve."""

    curve: PreCurve
    x0: float
    x1: float
    z: float
    dy: float = 0.0

    @property
    def length(self) -> float:
        return float(abs(self.curve.arc_length(min(self.x0, self.x1), max(self.x0, self.x1))))

    def point(self, s: float) -> Vec:
        x = self.x0 + s * (self.x1 - self.x0)
        return np.array([x, float(self.curve.y(x)) + self.dy, self.z])

    def points(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Points (n, 3) at the parameters ``s`` (n,): ``point`` of each, in one expression."""
        x = self.x0 + np.asarray(s, dtype=float) * (self.x1 - self.x0)
        return np.stack([x, self.curve.y(x) + self.dy, np.full_like(x, self.z)], axis=1)

    def tangent(self, s: float) -> Vec:
        x = self.x0 + s * (self.x1 - self.x0)
        d = np.array([1.0, float(self.curve.dy(x)), 0.0]) * np.sign(self.x1 - self.x0)
        return d / np.linalg.norm(d)

    def tangents(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit tangents (n, 3) at the parameters ``s`` (n,): ``tangent`` of each."""
        x = self.x0 + np.asarray(s, dtype=float) * (self.x1 - self.x0)
        d = np.stack([np.ones_like(x), self.curve.dy(x), np.zeros_like(x)], axis=1) \
            * np.sign(self.x1 - self.x0)
        return d / row_norms(d)[:, None]

    def min_bend_radius(self) -> float:
        return float(self.curve.min_radius_mm())

    def sample(self, tol: float) -> NDArray[np.float64]:
        r = self.curve.min_radius_mm()
        span = abs(self.x1 - self.x0)
        if not np.isfinite(r):
            return np.array([0.0, 1.0])
        ds = np.sqrt(8.0 * tol * r)
        n = max(1, int(np.ceil(self.length / ds)))
        return np.linspace(0.0, 1.0, n + 1) if span > 0 else np.array([0.0, 1.0])


Segment = Line | Arc | PrecurveRun


@dataclass(frozen=True)
class Path:
    """A G1 chain of segments; ``length`` is exact (sum of the exact segment lengths)."""

    segments: tuple[Segment, ...]

    @property
    def length(self) -> float:
        return float(sum(s.length for s in self.segments))

    @property
    def start(self) -> Vec:
        return self.segments[0].point(0.0)

    @property
    def end(self) -> Vec:
        return self.segments[-1].point(1.0)

    def min_bend_radius(self) -> float:
        return float(min(s.min_bend_radius() for s in self.segments))

    def joint_errors(self) -> tuple[float, float]:
        """Largest position gap (mm) and tangent angle (rad) between consecutive segments."""
        gap, ang = 0.0, 0.0
        for a, b in zip(self.segments[:-1], self.segments[1:]):
            gap = max(gap, float(np.linalg.norm(a.point(1.0) - b.point(0.0))))
            c = float(np.clip(np.dot(a.tangent(1.0), b.tangent(0.0)), -1.0, 1.0))
            ang = max(ang, float(np.arccos(c)))
        return gap, ang

    def sample(self, tol: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Points (n, 3) and unit tangents (n, 3) along the path; joints appear once."""
        pts: list[NDArray[np.float64]] = []
        tans: list[NDArray[np.float64]] = []
        for i, seg in enumerate(self.segments):
            ss = seg.sample(tol)
            if i > 0:
                ss = ss[1:]
            pts.append(seg.points(ss))
            tans.append(seg.tangents(ss))
        return np.concatenate(pts), np.concatenate(tans)

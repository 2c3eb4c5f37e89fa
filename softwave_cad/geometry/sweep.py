"""A profile swept along a path as pure geometry (numpy): the :class:`Sweep`, segments per
circle from the chordal tolerance, path samples, rotation-minimising and tip frames, their
twist, and the profile's exact area and polygon.

The mesh kernel (``kernels.tube``, ``kernels.mesh``), the OCC kernel, the routing checks and
the volume bound (``proof.mesh_proof``) use these functions, so the tessellation is decided
in one place. Lengths in mm.

A sweep's chordal tolerance ``tol`` is a total: the ring mesh lies within ``tol`` of the exact
surface and the exact surface within ``tol`` of the mesh. Between two rings the mesh is the
profile polygon (sag s_ring inside the profile) moved towards the bend axis by at most the
outer fibre's chord sag s_path, so both distances are <= s_ring + s_path. The budget is split
here only: the profile polygon gets ``RING_SHARE * tol`` (``ring_segments``; its sides are
rounded up, so its real sag ``ring_sag`` is at most that) and the centreline's outer fibre gets
the rest, ``path_tolerance = tol - ring_sag``. Every function taking a ``Sweep`` takes the
sweep's total ``tol``; ``path_samples`` / ``segment_tolerance`` take the path's share.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import InternalError
from ..foundation.tolerances import TOL
from .path import Arc, Path, PrecurveRun

Vec3 = tuple[float, float, float]
TEARDROP_TIP: Vec3 = (0.0, 1.0, 0.0)  # teardrop tip up (design +y), i.e. up on the bed


@dataclass(frozen=True)
class Sweep:
    """Profile swept along a G1 path; circle of ``radius`` or a teardrop with that radius
    whose tip points +``tip`` (a unit vector normal to the path everywhere, e.g. +y)."""

    path: Path
    radius: float
    profile: Literal["circle", "teardrop"] = "circle"
    tip: Vec3 = (0.0, 1.0, 0.0)



MIN_SEGMENTS = 6
RING_SHARE = 0.5  # share of a sweep's chordal tolerance given to the profile polygon


def circle_segments(radius: float, tol: float) -> int:
    """Polygon sides of a circle so the chord error r (1 - cos(pi/n)) <= tol:
    n = ceil(pi / acos(1 - tol/r)), at least 6."""
    if tol <= 0:
        raise InternalError(f"Argument `tol` has to be greater than 0, not {tol!r}.")
    if tol >= radius:
        return MIN_SEGMENTS
    return max(MIN_SEGMENTS, int(np.ceil(np.pi / np.arccos(1.0 - tol / radius))))


def ring_segments(radius: float, tol: float) -> int:
    """Sides of a swept profile's polygon (a full circle's worth; a teardrop's arc uses its
    share of them) at the sweep's total tolerance ``tol``: circle_segments at RING_SHARE tol,
    rounded up to a multiple of 4 so that the polygon has vertices at +-a and +-b of its frame
    (a core lying flat touches the bed with a row of vertices; its bbox is the exact one)."""
    n = circle_segments(radius, RING_SHARE * tol)
    return int(4 * np.ceil(n / 4))


def ring_sag(radius: float, tol: float) -> float:
    """Largest distance between a swept profile and its polygon, r (1 - cos(pi/n)) with
    n = ring_segments(r, tol): <= RING_SHARE tol (teardrop arcs are split at least as finely,
    its tip edges are exact)."""
    return float(radius * (1.0 - np.cos(np.pi / ring_segments(radius, tol))))


def path_tolerance(tube_radius: float, tol: float) -> float:
    """Outer-fibre chord tolerance of a sweep's centreline: what the profile polygon's sag
    leaves of the sweep's total tolerance, tol - ring_sag >= (1 - RING_SHARE) tol."""
    return tol - ring_sag(tube_radius, tol)


def segment_tolerance(seg, tube_radius: float, tol: float) -> float:
    """Chordal tolerance for the centreline of one segment so that the outer fibre of the tube
    (bend radius R + r) keeps its chord error <= tol: tol R / (R + r). ``tol`` is the path's
    share (``path_tolerance``) when the samples carry a sweep's rings."""
    big_r = seg.min_bend_radius()
    if not np.isfinite(big_r):
        return tol
    return tol * big_r / (big_r + tube_radius)


def path_samples(path: Path, tube_radius: float, tol: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[tuple[int, float]]]:
    """Points (n, 3) and unit tangents (n, 3) along the path, joints once, and per segment
    (number of chords, chord angle in rad; 0 for lines); the outer fibre of a tube of radius
    ``tube_radius`` keeps its chord error <= ``tol`` (the path's own tolerance: a sweep's
    rings use ``sweep_path_samples``)."""
    pts: list[NDArray[np.float64]] = []
    tans: list[NDArray[np.float64]] = []
    info: list[tuple[int, float]] = []
    for i, seg in enumerate(path.segments):
        ss = seg.sample(segment_tolerance(seg, tube_radius, tol))
        if isinstance(seg, Arc):
            info.append((len(ss) - 1, seg.angle / (len(ss) - 1)))
        elif isinstance(seg, PrecurveRun) and np.isfinite(seg.min_bend_radius()):
            # largest turning per chord: chord length / min radius
            info.append((len(ss) - 1, seg.length / (len(ss) - 1) / seg.min_bend_radius()))
        else:
            info.append((len(ss) - 1, 0.0))
        if i > 0:
            ss = ss[1:]
        pts.append(seg.points(ss))
        tans.append(seg.tangents(ss))
    p = np.concatenate(pts).astype(np.float64)
    t = np.concatenate(tans).astype(np.float64)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return p, t, info


def sweep_path_samples(sweep: Sweep, tol: float) -> tuple[
        NDArray[np.float64], NDArray[np.float64], list[tuple[int, float]]]:
    """``path_samples`` at the ring positions of a sweep whose total tolerance is ``tol``: the
    path's share (``path_tolerance``) at the profile's farthest fibre (``profile_reach``)."""
    return path_samples(sweep.path, profile_reach(sweep), path_tolerance(sweep.radius, tol))


def _perpendicular(t: NDArray[np.float64]) -> NDArray[np.float64]:
    axis = np.eye(3)[int(np.argmin(np.abs(t)))]
    a = axis - np.dot(axis, t) * t
    return a / np.linalg.norm(a)


def rotation_minimising_frames(points: NDArray[np.float64], tangents: NDArray[np.float64],
                               first: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """First normal a_i of a rotation-minimising frame at each sample (double reflection,
    Wang et al. 2008), shape (n, 3)."""
    n = len(points)
    a = np.empty((n, 3))
    a[0] = _perpendicular(tangents[0]) if first is None else first
    for i in range(n - 1):
        a[i + 1] = _rmf_step(points[i], points[i + 1], tangents[i], tangents[i + 1], a[i])
    return a


def _rmf_step(p0, p1, t0, t1, a0) -> NDArray[np.float64]:
    """Double-reflection transport of the normal a0 at (p0, t0) to (p1, t1)."""
    v1 = p1 - p0
    c1 = float(v1 @ v1)
    if c1 == 0.0:
        return a0
    a_l = a0 - (2.0 / c1) * (v1 @ a0) * v1
    t_l = t0 - (2.0 / c1) * (v1 @ t0) * v1
    v2 = t1 - t_l
    c2 = float(v2 @ v2)
    nxt = a_l if c2 == 0.0 else a_l - (2.0 / c2) * (v2 @ a_l) * v2
    nxt = nxt - (nxt @ t1) * t1
    return nxt / np.linalg.norm(nxt)


def tip_frames(tangents: NDArray[np.float64], tip) -> NDArray[np.float64]:
    """First normal = the tip direction made normal to the tangent (teardrop profiles)."""
    tip = np.asarray(tip, dtype=float)
    a = tip[None, :] - (tangents @ tip)[:, None] * tangents
    norm = np.linalg.norm(a, axis=1)
    if np.any(norm < TOL.normal_min):
        raise InternalError("Argument `tip` has to be normal to the path; it is parallel to it "
                         f"at sample {int(np.argmin(norm))}.")
    return a / norm[:, None]


def tip_twist(sweep: Sweep, tol: float = 0.005) -> float:
    """Largest angle (rad) between the teardrop's tip frame and a twist-free frame started
    along the tip: 0 when the tip frame is twist-free (e.g. a plane path with the tip normal
    to its plane, or a plane curve with the tip in its plane). Measured at the rings of the
    sweep's mesh at chordal tolerance ``tol``."""
    pts, tans, _ = sweep_path_samples(sweep, tol)
    a = tip_frames(tans, sweep.tip)
    rmf = rotation_minimising_frames(pts, tans, a[0])
    return float(np.arccos(np.clip(np.einsum("ij,ij->i", a, rmf), -1.0, 1.0)).max())


def chord_twists(sweep: Sweep, tol: float) -> NDArray[np.float64]:
    """Per chord between consecutive rings of ``sweep_mesh`` at ``tol``: the angle (rad) the
    ring frame turns about the path against a twist-free (rotation-minimising) transport of
    the previous ring's frame. Zeros for a circle (its rings ride on such frames)."""
    pts, tans, _ = sweep_path_samples(sweep, tol)
    if sweep.profile == "circle":
        return np.zeros(len(pts) - 1)
    a = tip_frames(tans, sweep.tip)
    out = np.empty(len(pts) - 1)
    for i in range(len(pts) - 1):
        nxt = _rmf_step(pts[i], pts[i + 1], tans[i], tans[i + 1], a[i])
        out[i] = np.arccos(np.clip(nxt @ a[i + 1], -1.0, 1.0))
    return out


def teardrop_area(radius: float) -> float:
    """Circle of radius r with a 45-degree tip at sqrt(2) r: r^2 (3 pi / 4 + 1), mm^2."""
    return radius**2 * (0.75 * np.pi + 1.0)


def profile_reach(sweep: Sweep) -> float:
    """Largest distance of the profile from the path: r for a circle, sqrt(2) r (the tip) for
    a teardrop."""
    return float(sweep.radius if sweep.profile == "circle" else np.sqrt(2.0) * sweep.radius)


def profile_area(sweep: Sweep) -> float:
    """Exact area of the swept profile, mm^2."""
    if sweep.profile == "circle":
        return float(np.pi * sweep.radius**2)
    return float(teardrop_area(sweep.radius))


def profile_polygon(sweep: Sweep, tol: float) -> NDArray[np.float64]:
    """Counter-clockwise profile polygon (k, 2) in the frame (a, b = t x a); vertices on the
    exact profile; a teardrop tip points along +a. ``tol`` is the sweep's total tolerance
    (the polygon takes its share: ``ring_segments``)."""
    r = sweep.radius
    n = ring_segments(r, tol)
    if sweep.profile == "circle":
        ang = 2.0 * np.pi * np.arange(n) / n
        return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    span = 1.5 * np.pi  # arc from 45 deg to 315 deg
    m = max(2, int(np.ceil(n * span / (2.0 * np.pi))))
    # even: a vertex at 180 deg (the bottom, opposite the tip, on the bed); not a multiple of
    # 3, so no vertex at 90 / 270 deg: those would put the teardrop seat's side edges in the
    # mold's parting surface (tangent to it at the stub), a degenerate boolean (measured:
    # near-duplicate vertices 3e-9 mm apart, mold halves not watertight once welded)
    m += m % 2
    while m % 3 == 0:
        m += 2
    ang = np.pi / 4 + span * np.arange(m + 1) / m
    arc = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    return np.vstack([[np.sqrt(2.0) * r, 0.0], arc])


def polygon_area(poly: NDArray[np.float64]) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return float(0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)))

"""Tessellation decisions for a swept tube (pure numpy): segments per circle from the chordal
tolerance, path samples, rotation-minimising frames, and the ring mesh of a Sweep.

Both the mesh kernel (``kernels.mesh``) and the volume bound (``proof.mesh_proof``) use these
functions, so the tessellation is decided in one place. Lengths in mm.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError
from ..geometry.path import Arc, Path, PrecurveRun
from ..parts.description import Sweep
from .meshdata import MeshData

MIN_SEGMENTS = 6


def circle_segments(radius: float, tol: float) -> int:
    """Polygon sides of a circle so the chord error r (1 - cos(pi/n)) <= tol:
    n = ceil(pi / acos(1 - tol/r)), at least 6."""
    if tol <= 0:
        raise InputError(f"Argument `tol` has to be greater than 0, not {tol!r}.")
    if tol >= radius:
        return MIN_SEGMENTS
    return max(MIN_SEGMENTS, int(np.ceil(np.pi / np.arccos(1.0 - tol / radius))))


def segment_tolerance(seg, tube_radius: float, tol: float) -> float:
    """Chordal tolerance for the centreline of one segment so that the outer fibre of the tube
    (bend radius R + r) keeps its chord error <= tol: tol R / (R + r)."""
    big_r = seg.min_bend_radius()
    if not np.isfinite(big_r):
        return tol
    return tol * big_r / (big_r + tube_radius)


def path_samples(path: Path, tube_radius: float, tol: float
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64], list[tuple[int, float]]]:
    """Points (n, 3) and unit tangents (n, 3) along the path, joints once, and per segment
    (number of chords, chord angle in rad; 0 for lines)."""
    pts, tans, info = [], [], []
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
        pts.extend(seg.point(s) for s in ss)
        tans.extend(seg.tangent(s) for s in ss)
    p, t = np.array(pts, dtype=float), np.array(tans, dtype=float)
    t /= np.linalg.norm(t, axis=1, keepdims=True)
    return p, t, info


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
        v1 = points[i + 1] - points[i]
        c1 = float(v1 @ v1)
        if c1 == 0.0:
            a[i + 1] = a[i]
            continue
        a_l = a[i] - (2.0 / c1) * (v1 @ a[i]) * v1
        t_l = tangents[i] - (2.0 / c1) * (v1 @ tangents[i]) * v1
        v2 = tangents[i + 1] - t_l
        c2 = float(v2 @ v2)
        nxt = a_l if c2 == 0.0 else a_l - (2.0 / c2) * (v2 @ a_l) * v2
        nxt = nxt - (nxt @ tangents[i + 1]) * tangents[i + 1]
        a[i + 1] = nxt / np.linalg.norm(nxt)
    return a


def tip_frames(tangents: NDArray[np.float64], tip) -> NDArray[np.float64]:
    """First normal = the tip direction made normal to the tangent (teardrop profiles)."""
    tip = np.asarray(tip, dtype=float)
    a = tip[None, :] - (tangents @ tip)[:, None] * tangents
    norm = np.linalg.norm(a, axis=1)
    if np.any(norm < 1e-6):
        raise InputError("Argument `tip` has to be normal to the path; it is parallel to it "
                         f"at sample {int(np.argmin(norm))}.")
    return a / norm[:, None]


def tip_twist(sweep: Sweep, tol: float = 0.005) -> float:
    """Largest angle (rad) between the teardrop's tip frame and a twist-free frame started
    along the tip: 0 when the tip frame is twist-free (e.g. a plane path with the tip normal
    to its plane, or a plane curve with the tip in its plane)."""
    pts, tans, _ = path_samples(sweep.path, sweep.radius, tol)
    a = tip_frames(tans, sweep.tip)
    rmf = rotation_minimising_frames(pts, tans, a[0])
    return float(np.arccos(np.clip(np.einsum("ij,ij->i", a, rmf), -1.0, 1.0)).max())


def teardrop_area(radius: float) -> float:
    """Circle of radius r with a 45-degree tip at sqrt(2) r: r^2 (3 pi / 4 + 1), mm^2."""
    return radius**2 * (0.75 * np.pi + 1.0)


def profile_area(sweep: Sweep) -> float:
    """Exact area of the swept profile, mm^2."""
    if sweep.profile == "circle":
        return float(np.pi * sweep.radius**2)
    return float(teardrop_area(sweep.radius))


def profile_polygon(sweep: Sweep, tol: float) -> NDArray[np.float64]:
    """Counter-clockwise profile polygon (k, 2) in the frame (a, b = t x a); vertices on the
    exact profile; a teardrop tip points along +a."""
    r = sweep.radius
    n = circle_segments(r, tol)
    if sweep.profile == "circle":
        ang = 2.0 * np.pi * np.arange(n) / n
        return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    span = 1.5 * np.pi  # arc from 45 deg to 315 deg
    m = max(2, int(np.ceil(n * span / (2.0 * np.pi))))
    ang = np.pi / 4 + span * np.arange(m + 1) / m
    arc = np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)
    return np.vstack([[np.sqrt(2.0) * r, 0.0], arc])


def polygon_area(poly: NDArray[np.float64]) -> float:
    x, y = poly[:, 0], poly[:, 1]
    return float(0.5 * (x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def sweep_mesh(sweep: Sweep, tol: float) -> MeshData:
    """One closed, outward-wound tube mesh of the sweep: profile rings on the sampled path and
    flat end caps. A circle rides on rotation-minimising frames; a teardrop keeps its tip
    along ``Sweep.tip`` made normal to the path at every ring (tip up on the bed everywhere,
    so it prints without support; on a non-planar path this frame twists)."""
    pts, tans, _ = path_samples(sweep.path, sweep.radius, tol)
    if sweep.profile == "teardrop":
        a = tip_frames(tans, sweep.tip)
    else:
        a = rotation_minimising_frames(pts, tans)
    b = np.cross(tans, a)
    poly = profile_polygon(sweep, tol)
    k, m = len(poly), len(pts)
    verts = (pts[:, None, :] + poly[None, :, 0, None] * a[:, None, :]
             + poly[None, :, 1, None] * b[:, None, :]).reshape(-1, 3)
    i = np.arange(m - 1)[:, None]
    j = np.arange(k)[None, :]
    v00 = i * k + j
    v01 = i * k + (j + 1) % k
    v11 = (i + 1) * k + (j + 1) % k
    v10 = (i + 1) * k + j
    side = np.concatenate([np.stack([v00, v01, v11], -1).reshape(-1, 3),
                           np.stack([v00, v11, v10], -1).reshape(-1, 3)])
    c0, c1 = m * k, m * k + 1
    jj = np.arange(k)
    cap0 = np.stack([np.full(k, c0), (jj + 1) % k, jj], 1)
    cap1 = np.stack([np.full(k, c1), (m - 1) * k + jj, (m - 1) * k + (jj + 1) % k], 1)
    centre0 = pts[0] + poly.mean(axis=0)[0] * a[0] + poly.mean(axis=0)[1] * b[0]
    centre1 = pts[-1] + poly.mean(axis=0)[0] * a[-1] + poly.mean(axis=0)[1] * b[-1]
    verts = np.vstack([verts, centre0, centre1])
    return MeshData(verts, np.vstack([side, cap0, cap1]))

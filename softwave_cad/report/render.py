"""Headless pictures of meshes: orthographic, flat-shaded, painter-sorted triangles drawn by
matplotlib's Agg backend (no GPU, no display), and planar sections of meshes.

A :class:`Part` is a triangle mesh in mm with a colour. :func:`draw_parts` projects the
triangles facing the camera, sorts them far to near and fills them in one PolyCollection,
shaded by the angle between their normal and a fixed light. Meshes with more triangles than a
picture can show (about one per 4 px^2 of the part's image) are reduced by vertex
clustering first. :func:`section_loops` cuts meshes with a plane x = const.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..foundation.tolerances import TOL

#: light direction in camera coordinates (right, up, towards the viewer), normalised below
_LIGHT = np.array([-0.35, 0.55, 0.76])
_AMBIENT = 0.38


@dataclass(frozen=True)
class Part:
    """A triangle mesh: ``vertices`` (n, 3) mm, ``faces`` (m, 3) int, an RGB ``color``."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[float, float, float]
    alpha: float = 1.0

    def moved(self, offset: np.ndarray | tuple[float, float, float]) -> Part:
        """A copy translated by ``offset`` mm."""
        return Part(self.name, self.vertices + np.asarray(offset, float), self.faces,
                    self.color, self.alpha)

    def transformed(self, matrix: np.ndarray) -> Part:
        """A copy under the 4 x 4 affine ``matrix``."""
        m = np.asarray(matrix, float)
        return Part(self.name, self.vertices @ m[:3, :3].T + m[:3, 3], self.faces, self.color,
                    self.alpha)


def camera(azimuth_deg: float, elevation_deg: float, up_axis: int = 2) -> np.ndarray:
    """3 x 3 rotation whose rows are the camera's right, up and towards-viewer axes in world
    coordinates; ``up_axis`` is the world axis that points up in the picture (2 = z, 1 = y)."""
    az, el = np.radians(azimuth_deg), np.radians(elevation_deg)
    # viewer direction in a z-up frame, then permuted to the requested up axis
    view = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    up = np.array([0.0, 0.0, 1.0])
    if up_axis == 1:  # y up: world (x, y, z) <- frame (x, z, -y)
        perm = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
        view, up = perm @ view, perm @ up
    toward = view / np.linalg.norm(view)
    right = np.cross(up, toward)
    if np.linalg.norm(right) < TOL.length_mm:  # looking straight along the up axis
        right = np.cross(np.array([0.0, 1.0, 0.0]) if up_axis == 2 else
                         np.array([0.0, 0.0, 1.0]), toward)
    right /= np.linalg.norm(right)
    return np.vstack([right, np.cross(toward, right), toward])


def cluster(part: Part, cell_mm: float) -> Part:
    """Vertex clustering: vertices snapped to a grid of ``cell_mm`` and merged, degenerate
    triangles dropped. Keeps the silhouette within about one cell (for pictures only)."""
    if cell_mm <= 0:
        return part
    cell = np.floor(part.vertices / cell_mm).astype(np.int64)
    cell -= cell.min(axis=0)
    span = cell.max(axis=0) + 1
    key = (cell[:, 0] * span[1] + cell[:, 1]) * span[2] + cell[:, 2]
    uniq, inverse = np.unique(key, return_inverse=True)
    counts = np.bincount(inverse, minlength=len(uniq)).astype(float)
    verts = np.column_stack([np.bincount(inverse, weights=part.vertices[:, i],
                                         minlength=len(uniq)) / counts for i in range(3)])
    f = inverse[part.faces]
    keep = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return Part(part.name, verts, f[keep], part.color, part.alpha)


def projected(parts: list[Part], rot: np.ndarray, cull: bool = True
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangles of every part in camera coordinates: (k, 3, 2) picture xy in mm, their mean
    depth (k,) (larger = nearer) and RGBA face colours (k, 4), back faces removed."""
    light = _LIGHT / np.linalg.norm(_LIGHT)
    tris, depth, colors = [], [], []
    for p in parts:
        v = p.vertices @ rot.T
        t = v[p.faces]
        n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        norm = np.linalg.norm(n, axis=1)
        ok = norm > 0
        if cull:
            ok &= n[:, 2] > 0
        t, n = t[ok], n[ok] / norm[ok, None]
        shade = _AMBIENT + (1.0 - _AMBIENT) * np.clip(n @ light, 0.0, 1.0)
        rgb = np.clip(np.asarray(p.color)[None, :] * shade[:, None], 0.0, 1.0)
        tris.append(t[:, :, :2])
        depth.append(t[:, :, 2].mean(axis=1))
        colors.append(np.column_stack([rgb, np.full(len(t), p.alpha)]))
    if not tris:
        return np.zeros((0, 3, 2)), np.zeros(0), np.zeros((0, 4))
    return np.concatenate(tris), np.concatenate(depth), np.concatenate(colors)


def _triangle_collection(tris: np.ndarray, colors: np.ndarray) -> Any:
    """One collection of the (k, 3, 2) triangles ``tris`` (data coordinates) with RGBA
    ``colors`` (k, 4), edges in the face colour (closing the hairline seams between
    neighbours). Every triangle is the affine image of one unit-triangle path, so matplotlib
    builds no Path per triangle and Agg draws them in one call, in array order."""
    from matplotlib.collections import Collection  # noqa: PLC0415  (matplotlib: heavy, on demand)
    from matplotlib.path import Path as MplPath  # noqa: PLC0415

    rgba: Any = colors  # an (k, 4) array: matplotlib's stubs ask for a sequence

    class Triangles(Collection):
        def __init__(self) -> None:
            super().__init__(facecolors=rgba, edgecolors=rgba, linewidths=0.15,
                             antialiased=True)
            a = tris[:, 0]
            m = np.zeros((len(tris), 3, 3))
            m[:, :2, 0], m[:, :2, 1], m[:, :2, 2] = tris[:, 1] - a, tris[:, 2] - a, a
            m[:, 2, 2] = 1.0
            self._transforms = m  # unit triangle -> data; the backend applies transData
            self._paths = [MplPath(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]),
                                   closed=True)]
            self.set_offsets(np.zeros((len(tris), 2)))  # one drawn item per triangle

    return Triangles()


def draw_parts(ax, parts: list[Part], rot: np.ndarray, px_per_mm: float | None = None) -> None:
    """Fill the parts' triangles into ``ax`` (painter's order, equal aspect, no axes frame).

    ``px_per_mm``: the picture's scale; meshes are clustered to cells of ~2 px first."""
    if px_per_mm:
        parts = [cluster(p, 2.0 / px_per_mm) if len(p.faces) > 4000 else p for p in parts]
    tris, depth, colors = projected(parts, rot)
    order = np.argsort(depth, kind="stable")
    ax.add_collection(_triangle_collection(tris[order], colors[order]), autolim=False)
    lo, hi = tris.reshape(-1, 2).min(axis=0), tris.reshape(-1, 2).max(axis=0)
    pad = 0.03 * float(max(hi - lo))
    ax.set_xlim(lo[0] - pad, hi[0] + pad)
    ax.set_ylim(lo[1] - pad, hi[1] + pad)
    ax.set_aspect("equal")
    ax.set_axis_off()


def extent_mm(parts: list[Part], rot: np.ndarray) -> tuple[float, float]:
    """Width and height of the parts' picture, mm."""
    pts = np.vstack([p.vertices for p in parts]) @ np.ascontiguousarray(rot[:2].T)
    return float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1]))


def section_segments(part: Part, x_mm: float) -> np.ndarray:
    """Segments (k, 2, 2) of (z, y) where the plane x = ``x_mm`` cuts the mesh, mm."""
    v = part.vertices
    t = v[part.faces]
    s = t[:, :, 0] - x_mm
    s = np.where(s == 0.0, TOL.zero, s)  # a vertex on the plane counts as just above it
    sign = s > 0
    cross = sign.any(axis=1) & ~sign.all(axis=1)
    t, s, sign = t[cross], s[cross], sign[cross]
    segs = []
    for a, b in ((0, 1), (1, 2), (2, 0)):
        e = sign[:, a] != sign[:, b]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = s[:, a] / (s[:, a] - s[:, b])
        with np.errstate(invalid="ignore"):
            p = t[:, a] + u[:, None] * (t[:, b] - t[:, a])
        segs.append(np.where(e[:, None], p, np.nan))
    pts = np.stack(segs, axis=1)  # (k, 3, 3), exactly two finite per triangle
    finite = ~np.isnan(pts[:, :, 0])
    two = pts[finite].reshape(-1, 2, 3)
    return two[:, :, [2, 1]]


def section_loops(part: Part, x_mm: float, decimals: int = 6) -> list[np.ndarray]:
    """Closed loops (each (n, 2) of (z, y), mm) of the section of a closed mesh at x."""
    segs = section_segments(part, x_mm)
    if len(segs) == 0:
        return []
    keys = np.round(segs, decimals)
    nxt: dict[tuple, list[int]] = {}
    for i, (a, b) in enumerate(keys):
        nxt.setdefault((a[0], a[1]), []).append(i)
        nxt.setdefault((b[0], b[1]), []).append(i)
    used = np.zeros(len(segs), bool)
    loops = []
    for start in range(len(segs)):
        if used[start]:
            continue
        used[start] = True
        loop = [keys[start][0], keys[start][1]]
        cur = (keys[start][1][0], keys[start][1][1])
        while True:
            cand = [i for i in nxt.get(cur, []) if not used[i]]
            if not cand:
                break
            i = cand[0]
            used[i] = True
            a, b = keys[i]
            other = b if (a[0], a[1]) == cur else a
            loop.append(other)
            cur = (other[0], other[1])
        if len(loop) >= 4:
            loops.append(np.array(loop, float))
    return loops

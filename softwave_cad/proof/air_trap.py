"""Air trapped under the cavity ceiling in the casting pose, measured on the real mold meshes.

The space a pour fills is E = (cavity region ∪ opening columns) − every mold part of that pour.
Its boundary faces whose outward normal points up in the casting pose are the ceiling. A
bubble follows the boundary upwards (where a face leans away it rises freely beside it): a
vertex drains when it lies at an outlet (the opening columns above the mold's top face,
``open_y``) or has a neighbour along any boundary face strictly higher that drains;
vertices are visited from the highest down, so one pass decides all. A pocket is a connected
set of ceiling faces whose highest vertex does not drain (a flat ceiling in a level pose is
all pocket: no neighbour is strictly higher). Cores are not part of E: the underside of a
round core is convex, a bubble rolls round it. Units: mm, mm^2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..foundation.tolerances import TOL
from ..kernels.mesh import mesh_boolean
from ..kernels.meshdata import MeshData

SIDEWAYS = 1e-9       # faces with up-component above SIDEWAYS are ceiling
LEVEL = 1e-12         # a face whose up-component is within this of 1 is level
AREA_EPS_MM2 = 1e-6   # a "pocket" of slivers smaller than this has no area to hold air


@dataclass(frozen=True)
class AirTrap:
    """Pockets of one pour: count, largest and total area (mm^2), the ceiling area, the
    highest trapped point (design coordinates) and the vertex count of E."""

    pockets: int
    largest_mm2: float
    total_mm2: float
    ceiling_mm2: float
    worst_point: tuple[float, float, float] | None
    vertices: int

    def as_dict(self) -> dict[str, object]:
        return {"pockets": self.pockets, "largest_pocket_mm2": self.largest_mm2,
                "total_pocket_mm2": self.total_mm2, "ceiling_mm2": self.ceiling_mm2,
                "worst_point_design_mm": self.worst_point, "vertices": self.vertices}


def fill_space(cavity: MeshData, columns: list[MeshData], mold: list[MeshData]) -> MeshData:
    """E: cavity and opening columns united, every mold part of the pour taken away."""
    region = mesh_boolean([cavity, *columns], "union") if columns else cavity
    return mesh_boolean([region, *mold], "difference") if mold else region


def air_pockets(space: MeshData, up: NDArray[np.float64], open_y: float, side: int = 1,
                min_depth: float = 0.0) -> AirTrap:
    """Pockets of the fill space ``space`` (outward normals) with ``up`` (design coordinates)
    the casting pose's up; vertices at design y >= ``open_y`` (``side`` = -1: y <= open_y, a
    mold poured upside down) are open to the air. A pocket no deeper than ``min_depth`` (its
    highest trapped point above the lowest drained point it spills to) whose ceiling has no
    level face is a tessellation facet of a steep surface, not a pocket (pass the chordal
    tolerance); a level face traps air at any depth."""
    v = np.asarray(space.vertices, float)
    f = np.asarray(space.faces, np.int64)
    up = np.asarray(up, float) / np.linalg.norm(up)
    h = v @ up
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    area2 = np.linalg.norm(n, axis=1)
    nz = np.divide(n @ up, area2, out=np.zeros(len(f)), where=area2 > 0)
    ceiling = nz > SIDEWAYS
    cf = f
    a = np.concatenate([cf[:, 0], cf[:, 1], cf[:, 2], cf[:, 1], cf[:, 2], cf[:, 0]])
    b = np.concatenate([cf[:, 1], cf[:, 2], cf[:, 0], cf[:, 0], cf[:, 1], cf[:, 2]])
    adj = coo_matrix((np.ones(len(a)), (a, b)), shape=(len(v), len(v))).tocsr()
    drained = side * (v[:, 1] - open_y) >= -TOL.length_mm
    eps = TOL.length_mm
    indptr, indices = adj.indptr, adj.indices
    for i in np.argsort(-h, kind="stable"):
        if drained[i]:
            continue
        nb = indices[indptr[i]:indptr[i + 1]]
        if nb.size and np.any(drained[nb] & (h[nb] > h[i] + eps)):
            drained[i] = True
    # a ceiling face is trapped when a vertex at its top height does not drain
    fh = h[f]
    top = fh >= fh.max(axis=1, keepdims=True) - eps
    trapped = ceiling & np.any(top & ~drained[f], axis=1)
    ceiling_mm2 = float(0.5 * area2[ceiling].sum())
    if not trapped.any():
        return AirTrap(0, 0.0, 0.0, ceiling_mm2, None, len(v))
    tf = f[trapped]
    ids = np.flatnonzero(trapped)
    # faces joined through shared trapped vertices
    rows = np.repeat(np.arange(len(tf)), 3)
    cols = tf.ravel()
    keep = ~drained[cols]
    inc = coo_matrix((np.ones(int(keep.sum())), (rows[keep], cols[keep])),
                     shape=(len(tf), len(v))).tocsr()
    k, labels = connected_components(inc @ inc.T, directed=False)
    level = nz[ids] > 1.0 - LEVEL
    keep_pocket = np.zeros(k, dtype=bool)
    for j in range(k):
        pf = tf[labels == j]
        pv = np.unique(pf[~drained[pf]])
        top_h = float(h[pv].max())
        nb = np.unique(np.concatenate([indices[indptr[i]:indptr[i + 1]] for i in pv]))
        nb = nb[drained[nb]]
        spill = float(h[nb].min()) if nb.size else -np.inf
        area = float(0.5 * area2[ids][labels == j].sum())
        keep_pocket[j] = area > AREA_EPS_MM2 and (bool(level[labels == j].any())
                                                  or top_h - spill > min_depth)
    if not keep_pocket.any():
        return AirTrap(0, 0.0, 0.0, ceiling_mm2, None, len(v))
    sel = keep_pocket[labels]
    tf, ids, labels = tf[sel], ids[sel], np.searchsorted(np.flatnonzero(keep_pocket),
                                                          labels[sel])
    k = int(keep_pocket.sum())
    areas = np.bincount(labels, weights=0.5 * area2[ids], minlength=k)
    worst = int(np.argmax(areas))
    wf = tf[labels == worst].ravel()
    wv = wf[~drained[wf]]
    p = v[wv[np.argmax(h[wv])]]
    return AirTrap(int(k), float(areas.max()), float(areas.sum()), ceiling_mm2,
                   (float(p[0]), float(p[1]), float(p[2])), len(v))

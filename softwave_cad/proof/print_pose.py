"""Print-pose figures measured on a written mesh file (its triangles as read back; mm, mm^2).

- ``bed_contact_mm2``: area of the part's section at half the first-layer height, i.e. what
  the first layer lays on the bed (a flat face on the bed gives its area; a round tube lying
  on the bed gives its chord width there times its length);
- ``overhang_mm2``: area of faces whose outward normal points more than 45 deg below the
  horizontal (n_z < -sin 45 deg) and which are not on the bed: some part of the face lies
  above the first layer (faces wholly within the first layer are printed onto the bed);
- ``overhang_first_layer_mm2``: the same faces that do lie within the first layer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import ProofError

OVERHANG_SIN = np.sin(np.radians(45.0))


def read_triangles(path: Path) -> NDArray[np.float64]:
    """Triangles (n, 3, 3) of an STL or 3MF file, read back with trimesh."""
    # imported here like proof.mesh_proof does: trimesh's optional-dependency guards catch
    # BaseException, so a SIGINT landing during its first import would be swallowed
    import trimesh  # noqa: PLC0415

    try:
        mesh = trimesh.load(str(path), force="mesh", process=False)   # the file's own triangles
    except Exception as exc:  # noqa: BLE001 - any reader failure is a failed proof
        raise ProofError(f"{Path(path).name}: cannot be read back ({exc}).") from None
    return np.asarray(mesh.triangles, dtype=np.float64)  # type: ignore[attr-defined]


def _section_area(tri: NDArray[np.float64], z: float) -> float:
    """Area enclosed by the mesh's section at height z: the plane cuts each triangle in a
    segment; the enclosed area is |sum over segments of (a x b)_z| / 2 with segments oriented
    by the face normal (a closed, consistently oriented mesh)."""
    zs = tri[:, :, 2] - z
    tot = 0.0
    for k in range(3):
        a, b, c = tri[:, k], tri[:, (k + 1) % 3], tri[:, (k + 2) % 3]
        za, zb, zc = zs[:, k], zs[:, (k + 1) % 3], zs[:, (k + 2) % 3]
        # the vertex a is alone on its side: the segment joins the cuts of edges a-b and a-c
        m = (np.sign(za) != np.sign(zb)) & (np.sign(za) != np.sign(zc)) & (zb * zc > 0)
        if not m.any():
            continue
        p = a[m] + (b[m] - a[m]) * (za[m] / (za[m] - zb[m]))[:, None]
        q = a[m] + (c[m] - a[m]) * (za[m] / (za[m] - zc[m]))[:, None]
        n = np.cross(b[m] - a[m], c[m] - a[m])
        seg = q - p
        # orient each segment so that (segment x up) points along the face normal (outwards)
        flip = np.einsum("ij,ij->i", np.cross(seg, [0.0, 0.0, 1.0]), n) < 0
        p2 = np.where(flip[:, None], q, p)
        q2 = np.where(flip[:, None], p, q)
        tot += float(np.sum(p2[:, 0] * q2[:, 1] - p2[:, 1] * q2[:, 0]))
    return abs(tot) / 2.0


def print_pose_figures(tri: NDArray[np.float64], layer_mm: float) -> dict[str, float]:
    """Bed contact and overhang areas of a part in its print pose (lowest point at z = 0)."""
    if len(tri) == 0:
        raise ProofError("print pose: the mesh has no faces.")
    z0 = float(tri[:, :, 2].min())
    t = tri.copy()
    t[:, :, 2] -= z0
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    area2 = np.linalg.norm(n, axis=1)
    ok = area2 > 0
    nz = np.zeros(len(t))
    nz[ok] = n[ok, 2] / area2[ok]
    down = nz < -OVERHANG_SIN
    in_first = t[:, :, 2].max(axis=1) <= layer_mm
    return {"bed_contact_mm2": _section_area(t, 0.5 * layer_mm),
            "overhang_mm2": float(area2[down & ~in_first].sum() / 2.0),
            "overhang_first_layer_mm2": float(area2[down & in_first].sum() / 2.0),
            "lowest_z_mm": z0}

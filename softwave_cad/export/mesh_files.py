"""Binary STL (numpy) and 3MF (trimesh + lxml) writers. Units mm."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path as FsPath

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import InternalError
from ..kernels.meshdata import MeshData

_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])


def write_stl(path: str | FsPath, mesh: MeshData, name: str = "softwave-cad") -> FsPath:
    """Binary STL of the mesh (float32 vertices, unit normals), mm."""
    if mesh.triangles == 0:
        raise InternalError(f"Argument `mesh` has to have triangles; {name!r} has none.")
    tri = mesh.vertices[mesh.faces]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ln = np.linalg.norm(nrm, axis=1, keepdims=True)
    nrm = np.divide(nrm, ln, out=np.zeros_like(nrm), where=ln > 0)
    rec = np.zeros(len(tri), dtype=_STL_RECORD)
    rec["normal"] = nrm
    rec["v"] = tri
    header = f"binary STL, units mm: {name}".encode("ascii", "replace")[:80].ljust(80, b" ")
    p = FsPath(path)
    with open(p, "wb") as fh:
        fh.write(header)
        fh.write(np.uint32(len(rec)).tobytes())
        fh.write(rec.tobytes())
    return p


def write_3mf(path: str | FsPath,
              objects: Sequence[tuple[str, MeshData, NDArray[np.float64] | None]]) -> FsPath:
    """3MF (unit millimeter) with one named object per (name, mesh, 4x4 transform or None);
    the transform goes into the build item, the mesh stays in its own coordinates."""
    import trimesh  # noqa: PLC0415

    names = [o[0] for o in objects]
    if len(set(names)) != len(names) or not names:
        raise InternalError(f"Argument `objects` has to hold uniquely named meshes, not {names}.")
    scene = trimesh.Scene()
    for name, mesh, matrix in objects:
        tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
        scene.add_geometry(tm, geom_name=name, node_name=name,
                           transform=np.eye(4) if matrix is None else np.asarray(matrix, float))
    p = FsPath(path)
    p.write_bytes(trimesh.exchange.threemf.export_3MF(scene))
    return p

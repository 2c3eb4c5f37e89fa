"""Binary STL (numpy) and 3MF (3MF core 1.3 XML in an OPC zip, written directly) writers.

The 3MF holds one named object per part with its material as a 3MF base material (PLA, PVA,
silicone) and its role as object metadata; every namespace is declared once on <model>, as
lib3mf's strict reader asks. Units mm.
"""

from __future__ import annotations

import zipfile
from collections.abc import Sequence
from pathlib import Path as FsPath
from xml.sax.saxutils import quoteattr

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import InternalError
from ..kernels.meshdata import MeshData

_STL_RECORD = np.dtype([("normal", "<f4", (3,)), ("v", "<f4", (3, 3)), ("attr", "<u2")])

CORE_NS = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"
# display colours (sRGB + alpha) of the materials a build writes; others get grey
MATERIAL_COLOURS = {"PLA": "#D8D8D8FF", "PVA": "#E8D27AFF", "silicone": "#6FA8DCB3"}
_OTHER_COLOUR = "#A0A0A0FF"
# design coordinates (y up) -> z up, x kept: (x, y, z) -> (x, -z, y); det +1
Y_UP_TO_Z_UP = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])

_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
    '<Default Extension="rels" '
    'ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
    '<Default Extension="model" '
    'ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>\n')
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
    '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
    'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>\n')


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


def _transform_attr(m: NDArray[np.float64]) -> str:
    """3MF row-vector 3x4 matrix of a column-vector 4x4 transform (p' = M p)."""
    vals = np.concatenate([m[:3, :3].T.ravel(), m[:3, 3]])
    return " ".join(f"{v:.9g}" for v in vals)


def _mesh_xml(mesh: MeshData) -> str:
    """<mesh> with every vertex (6 decimals of a mm) and triangle, one C-level format each."""
    n_v, n_f = len(mesh.vertices), len(mesh.faces)
    verts = ('<vertex x="%.6f" y="%.6f" z="%.6f"/>' * n_v) % tuple(mesh.vertices.ravel())
    tris = ('<triangle v1="%d" v2="%d" v3="%d"/>' * n_f) % tuple(mesh.faces.ravel().tolist())
    return f"<mesh><vertices>{verts}</vertices><triangles>{tris}</triangles></mesh>"


def write_3mf(path: str | FsPath, objects: Sequence[tuple], *,
              orientation: NDArray[np.float64] | None = None) -> FsPath:
    """3MF (unit millimeter) with one object per ``(name, mesh, transform[, material[,
    role]])``: the mesh in its own coordinates, the 4x4 transform (or None) times
    ``orientation`` (e.g. :data:`Y_UP_TO_Z_UP`) in its build item; a transform that mirrors is
    applied to the vertices instead (3MF items must keep the winding). ``material`` becomes a
    named base material (PLA, PVA, silicone), ``role`` object metadata."""
    names = [o[0] for o in objects]
    if len(set(names)) != len(names) or not names:
        raise InternalError(f"Argument `objects` has to hold uniquely named meshes, not {names}.")
    mats = list(dict.fromkeys(o[3] for o in objects if len(o) > 3 and o[3]))
    res: list[str] = []
    if mats:
        res.append('<basematerials id="1">' + "".join(
            f'<base name={quoteattr(m)} displaycolor="{MATERIAL_COLOURS.get(m, _OTHER_COLOUR)}"/>'
            for m in mats) + "</basematerials>")
    items: list[str] = []
    orient = np.eye(4) if orientation is None else np.asarray(orientation, float)
    for i, obj in enumerate(objects):
        name, mesh = obj[0], obj[1]
        if mesh.triangles == 0:
            raise InternalError(f"Argument `objects` has to hold meshes with triangles; {name!r} "
                             "has none.")
        m = orient @ (np.eye(4) if obj[2] is None else np.asarray(obj[2], float).reshape(4, 4))
        if np.linalg.det(m[:3, :3]) < 0:
            mesh, m = mesh.transformed(m), np.eye(4)
        material = obj[3] if len(obj) > 3 else None
        role = obj[4] if len(obj) > 4 else None
        oid = i + 2
        prop = f' pid="1" pindex="{mats.index(material)}"' if material else ""
        meta = (f'<metadatagroup><metadata name="softwave:role" preserve="1">'
                f'{_text(role)}</metadata></metadatagroup>' if role else "")
        res.append(f'<object id="{oid}" name={quoteattr(name)} type="model"{prop}>{meta}'
                   f"{_mesh_xml(mesh)}</object>")
        items.append(f'<item objectid="{oid}" transform="{_transform_attr(m)}"/>')
    model = (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<model unit="millimeter" xml:lang="en-US" xmlns="{CORE_NS}" '
        'xmlns:softwave="https://github.com/softwave-cad/3mf/2026">'
        '<metadata name="Application">softwave-cad</metadata>'
        f"<resources>{''.join(res)}</resources><build>{''.join(items)}</build></model>\n")
    p = FsPath(path)
    with zipfile.ZipFile(p, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        z.writestr("[Content_Types].xml", _CONTENT_TYPES)
        z.writestr("_rels/.rels", _RELS)
        z.writestr("3D/3dmodel.model", model)
    return p


def _text(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")

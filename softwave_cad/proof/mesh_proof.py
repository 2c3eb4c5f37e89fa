"""Read-back proof of STL / 3MF files with trimesh (independent of the kernel that wrote them),
and the volume bound a chordal tolerance implies. Lengths in mm, volumes in mm^3.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np
import trimesh

from ..foundation.errors import InternalError, ProofError
from ..foundation.results import ProofCheck, ProofResult
from ..foundation.tolerances import TOL
from ..geometry.profile import OffsetCurve2D
from ..geometry.sweep import (
    chord_twists,
    circle_segments,
    polygon_area,
    profile_area,
    profile_polygon,
    sweep_path_samples,
)
from ..parts.description import (
    Box,
    Cylinder,
    Difference,
    Intersection,
    Node,
    Part,
    Prism,
    Sweep,
    Union_,
)

TWIST_SAFETY = 2.0  # factor on the first-order twist term of sweep_volume_deficit


@dataclass(frozen=True)
class MeshDiagnosis:
    """What trimesh finds in a file (all shells merged, transforms applied)."""

    path: str
    watertight: bool
    winding_consistent: bool
    shells: int
    euler: int
    genus: int
    volume_mm3: float
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    triangles: int
    objects: tuple[str, ...] = ()

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def diagnose_file(path: str | FsPath) -> MeshDiagnosis:
    """Load an STL or 3MF file with trimesh and measure it."""
    p = FsPath(path)
    try:
        # unprocessed: the one merge_vertices below is the only processing the figures need
        loaded = trimesh.load(str(p), force=None, process=False)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a failed proof
        raise ProofError(f"{p.name}: cannot be read back ({exc}).") from None
    names: tuple[str, ...] = ()
    if isinstance(loaded, trimesh.Scene):
        names = tuple(sorted(loaded.geometry))
        if not loaded.geometry:
            raise ProofError(f"{p.name}: read back empty.")
        mesh = loaded.to_mesh()
    else:
        mesh = loaded
    mesh.merge_vertices()
    shells = int(mesh.body_count)
    euler = int(mesh.euler_number)
    # genus of a closed orientable surface with `shells` components: chi = 2 (shells - g)
    genus = int(round(shells - euler / 2.0))
    lo, hi = mesh.bounds
    return MeshDiagnosis(
        path=p.name, watertight=bool(mesh.is_watertight),
        winding_consistent=bool(mesh.is_winding_consistent), shells=shells, euler=euler,
        genus=genus, volume_mm3=float(mesh.volume),
        bbox=(tuple(map(float, lo)), tuple(map(float, hi))),  # type: ignore[arg-type]
        triangles=int(len(mesh.faces)), objects=names)


def proof_checks(diag: MeshDiagnosis, expected_volume: float, volume_bound: float,
                 expected_bbox, bbox_tol: float, genus: int | None = None) -> ProofResult:
    """Pass/fail of every proof with its figure: watertight, winding, one shell, genus 0 (or,
    given ``genus``, that many through holes: a check named "genus" after the others),
    |V - V_exact| / V_exact <= volume_bound, every bbox coordinate within bbox_tol."""
    rel = abs(diag.volume_mm3 - expected_volume) / expected_volume
    lo = np.asarray(expected_bbox[0], float)
    hi = np.asarray(expected_bbox[1], float)
    dev = float(max(np.abs(np.asarray(diag.bbox[0]) - lo).max(),
                    np.abs(np.asarray(diag.bbox[1]) - hi).max()))
    checks = [
        ProofCheck("watertight", diag.watertight, diag.watertight),
        ProofCheck("winding_consistent", diag.winding_consistent, diag.winding_consistent),
        ProofCheck("one_shell", diag.shells == 1, diag.shells, 1),
        ProofCheck("genus_0", diag.genus == 0, diag.genus, 0),
        ProofCheck("volume", bool(rel <= volume_bound * (1 + TOL.volume_rel) + TOL.zero), rel,
                   volume_bound, "relative", {"volume_mm3": diag.volume_mm3,
                                "exact_volume_mm3": expected_volume}),
        ProofCheck("bbox", bool(dev <= bbox_tol), dev, bbox_tol, "mm",
                   {"bbox_mm": [list(diag.bbox[0]), list(diag.bbox[1])],
                    "expected_bbox_mm": [lo.tolist(), hi.tolist()]}),
    ]
    if genus is not None:
        checks = [c for c in checks if c.name != "genus_0"]
        checks.append(ProofCheck("genus", diag.genus == genus, diag.genus, genus))
    return ProofResult(tuple(checks), {"triangles": diag.triangles}, diag.as_dict())


def require(proof: ProofResult, filename: str) -> None:
    """Raise ProofError naming the file and every failed check."""
    bad = [f"{c.name} ({c.figure!r} vs {True if c.bound is None else c.bound!r})"
           for c in proof.failed]
    if bad:
        raise ProofError(f"{filename}: read-back proof failed: {', '.join(bad)}.")


def prove_file_of_mesh(path: FsPath, mesh_volume: float, bbox, genus: int) -> ProofResult:
    """Proof of a file written from a kernel mesh (a mold part, placed for printing): the
    reader's volume and bbox equal the mesh's to float32 STL rounding (``TOL.stl_volume_rel``,
    ``TOL.stl_bbox_mm``), and the file has ``genus`` through holes. Raises ProofError."""
    proof = proof_checks(diagnose_file(path), mesh_volume, TOL.stl_volume_rel, bbox,
                         TOL.stl_bbox_mm, genus=genus)
    require(proof, path.name)
    return proof


def sweep_volume_deficit(node: Sweep, tol: float) -> float:
    """Relative volume the ring mesh of a sweep loses against the exact solid, bounded above:
    inscribed profile polygon (1 - A_poly / A) plus, per curved stretch, the loft between rings
    a chord angle d apart, which keeps sin(d)/d of the volume (exact on circular arcs; the
    pre-curve uses its largest chord angle), plus, where the ring frame twists (a teardrop
    kept tip up on a non-planar path), the twist term. Profile polygon and rings as
    ``sweep_mesh`` makes them: the split of ``tol`` between the two is kernels.tube's.

    Twist term: a chord of length h whose end ring is turned by phi about the path makes its
    quads non-planar; their two triangles change the volume by h phi sum_j |e_j|^2 / 12
    (polygon edges e_j) to first order, of either sign. TWIST_SAFETY covers the higher-order
    terms (measured 0.78-1.07 of the first-order term on twisting fillets, tol 0.005-0.1)."""
    poly = profile_polygon(node, tol)
    d_prof = 1.0 - polygon_area(poly) / profile_area(node)
    pts, _, info = sweep_path_samples(node, tol)
    total = node.path.length
    d_path = 0.0
    for seg, (_n, d) in zip(node.path.segments, info):
        if d > 0:
            d_path += seg.length * (1.0 - np.sin(d) / d)
    twist = chord_twists(node, tol)
    d_twist = 0.0
    if twist.any():
        h = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        edges2 = float((np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1) ** 2).sum())
        d_twist = TWIST_SAFETY * float(h @ twist) * edges2 / 12.0 / profile_area(node)
    return float(d_prof + (d_path + d_twist) / total)


def _leaf_bound(node: Node, tol: float) -> tuple[float, float]:
    """(exact or near-exact volume, absolute volume error bound) of a primitive."""
    if isinstance(node, Box):
        v = float(np.prod(np.asarray(node.hi) - np.asarray(node.lo)))
        return v, 0.0
    if isinstance(node, Cylinder):
        h = float(np.linalg.norm(np.asarray(node.p1) - np.asarray(node.p0)))
        n = circle_segments(node.radius, tol)
        v = np.pi * node.radius**2 * h
        return v, v * (1.0 - n * np.sin(2 * np.pi / n) / (2 * np.pi))
    if isinstance(node, Sweep):
        v = profile_area(node) * node.path.length
        return v, v * sweep_volume_deficit(node, tol)
    if isinstance(node, Prism):
        pts = node.profile.sample(tol)
        h = node.z1 - node.z0
        curved = sum(float(np.linalg.norm(np.diff(e.sample(tol), axis=0), axis=1).sum())
                     for e in node.profile.edges if isinstance(e, OffsetCurve2D))
        return abs(polygon_area(pts)) * h, curved * tol * h
    raise InternalError(f"Argument `node` has to be a primitive, not {type(node).__name__}.")


def abs_volume_error_bound(node: Node, tol: float) -> float:
    """Bound on |V_mesh - V_exact| (mm^3) for any tree: sum of the leaves' bounds."""
    if isinstance(node, (Union_, Intersection)):
        return float(sum(abs_volume_error_bound(c, tol) for c in node.children))
    if isinstance(node, Difference):
        return float(abs_volume_error_bound(node.base, tol)
                     + sum(abs_volume_error_bound(c, tol) for c in node.tools))
    return _leaf_bound(node, tol)[1]


def volume_bound(part: Part, tol: float) -> float:
    """Relative bound |V_mesh - V_exact| / V_exact the chordal tolerance implies."""
    if isinstance(part.solid, Sweep):
        return sweep_volume_deficit(part.solid, tol)
    if part.exact_volume_mm3 is None:
        raise InternalError(f"Argument `part` {part.name!r} has to carry exact_volume_mm3 for a "
                         "relative volume bound.")
    return abs_volume_error_bound(part.solid, tol) / part.exact_volume_mm3

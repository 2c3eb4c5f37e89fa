"""Proof that a part placed for printing lies on the bed and prints without support (mm)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from ..design.schema import Printer
from ..foundation.errors import ProofError
from ..foundation.tolerances import TOL
from ..kernels.meshdata import MeshData


@dataclass(frozen=True)
class PlacementProof:
    """Figures of a placed part: lowest z, footprint (x, y), height, overhang area (mm, mm^2)."""

    bed_min_z_mm: float
    footprint_mm: list[float]
    height_mm: float
    overhang_area_mm2: float

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def overhang_area(mesh: MeshData, max_angle_deg: float = 45.0, bed_z: float = 0.0,
                  z_tol: float = TOL.fit_mm) -> float:
    """Area (mm^2) of downward faces steeper than ``max_angle_deg`` from vertical that do not
    lie on the bed (a mesh in print placement): what would need support."""
    a, b, c = (mesh.vertices[mesh.faces[:, i]] for i in range(3))
    n = np.cross(b - a, c - a)
    ar = 0.5 * np.linalg.norm(n, axis=1)
    nz = np.divide(n[:, 2], 2 * ar, out=np.zeros_like(ar), where=ar > 0)
    down = nz < -np.sin(np.radians(90.0 - max_angle_deg))
    on_bed = np.max(np.stack([a[:, 2], b[:, 2], c[:, 2]]), axis=0) <= bed_z + z_tol
    return float(ar[down & ~on_bed].sum())


def placement_proof(name: str, printed: MeshData, printer: Printer) -> PlacementProof:
    """On the bed: lowest point at Z = 0, footprint inside the bed, below the max height, and no
    downward face steeper than 45 degrees off the bed (prints without support).

    Raises:
        ProofError: naming the part and every rule it breaks.
    """
    pr = printer
    (x0, y0, z0), (x1, y1, z1) = printed.bbox
    over = overhang_area(printed)
    figs = PlacementProof(z0, [x1 - x0, y1 - y0], z1 - z0, over)
    bad = []
    if abs(z0) > TOL.fit_mm:
        bad.append(f"lowest point at Z = {z0:.6g} mm, not on the bed")
    if x0 < -TOL.fit_mm or y0 < -TOL.fit_mm or x1 > pr.bed_x_mm + TOL.fit_mm \
            or y1 > pr.bed_y_mm + TOL.fit_mm:
        bad.append(f"footprint [{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}] mm leaves the "
                   f"{pr.bed_x_mm:g} x {pr.bed_y_mm:g} mm bed")
    if z1 > pr.max_height_mm + TOL.fit_mm:
        bad.append(f"{z1:.2f} mm taller than max_height_mm = {pr.max_height_mm:g}")
    if over > TOL.area_mm2:
        bad.append(f"{over:.3g} mm2 of overhang would need support")
    if bad:
        raise ProofError(f"{name}: print placement proof failed: {'; '.join(bad)}.")
    return figs

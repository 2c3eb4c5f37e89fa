"""Triangle mesh as plain arrays (kernel-neutral, pure numpy). Coordinates in mm."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, eq=False)
class MeshData:
    """``vertices`` float64 (n, 3) in mm; ``faces`` int64 (m, 3), counter-clockwise seen from
    outside (outward normals)."""

    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]

    def __post_init__(self) -> None:
        v = np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3)
        f = np.ascontiguousarray(self.faces, dtype=np.int64).reshape(-1, 3)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)

    @property
    def triangles(self) -> int:
        return int(len(self.faces))

    @property
    def volume(self) -> float:
        """Signed volume (divergence theorem), mm^3; positive for outward normals."""
        a, b, c = (self.vertices[self.faces[:, i]] for i in range(3))
        return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)

    @property
    def area(self) -> float:
        """Surface area, mm^2."""
        a, b, c = (self.vertices[self.faces[:, i]] for i in range(3))
        return float(0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1).sum())

    @property
    def bbox(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(lo, hi) corners of the axis-aligned bounding box, mm."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        return tuple(map(float, lo)), tuple(map(float, hi))  # type: ignore[return-value]

    def transformed(self, matrix: NDArray[np.float64] | tuple) -> MeshData:
        """Copy moved by a 4x4 rigid (or mirror) transform; a mirror flips the winding back."""
        m = np.asarray(matrix, dtype=float).reshape(4, 4)
        v = self.vertices @ m[:3, :3].T + m[:3, 3]
        f = self.faces if np.linalg.det(m[:3, :3]) > 0 else self.faces[:, ::-1]
        return MeshData(v, f)

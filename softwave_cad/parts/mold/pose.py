"""Casting pose and where its air goes: the rotation design -> casting coordinates (gravity
along -Z), the high points of the cavity ceiling that need vents, the low end the pour stands
at, and the riser height that puts the pour above every vent (pure numpy, mm, deg).

Design coordinates: x along the body, y up through the faces, z across. Casting coordinates:
X = x, Y = -z, Z = y, then the mold tilted so the x = l end and the +z side rise
(``fabrication.casting.tilt_z_deg`` about z, ``tilt_x_deg`` about x). A flat ceiling in a level
pose is all high point; the tilt leaves one high point per crest of the top face along its +z
edge (the body's far top corner on a straight body).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...design.schema import Design
from ...geometry.profile import OffsetCurve2D
from ...wave.precurve import PreCurve


def _rot(axis: int, angle: float) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [k for k in range(3) if k != axis]
    m = np.eye(3)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


@dataclass(frozen=True)
class CastingPose:
    """``rotation`` takes design coordinates to casting coordinates (gravity along -Z)."""

    rotation: tuple[tuple[float, float, float], ...]
    tilt_x_deg: float
    tilt_z_deg: float

    @property
    def up(self) -> NDArray[np.float64]:
        """Unit vector, in design coordinates, pointing up in the casting pose."""
        return np.asarray(self.rotation, float).T @ np.array([0.0, 0.0, 1.0])

    def height(self, pts: NDArray[np.float64]) -> NDArray[np.float64]:
        """Height (mm) in the casting pose of design points (n, 3)."""
        return np.asarray(pts, float) @ self.up

    def as_dict(self) -> dict[str, object]:
        return {"rotation_design_to_casting": [list(r) for r in self.rotation],
                "gravity_casting": [0.0, 0.0, -1.0], "up_design": self.up.tolist(),
                "tilt_x_deg": self.tilt_x_deg, "tilt_z_deg": self.tilt_z_deg,
                "frame": "design coordinates: x along the body, y up through the faces, "
                         "z across (the frame of assembly.3mf's objects)"}


def _rows(r: np.ndarray) -> tuple[tuple[float, float, float], ...]:
    """A 3x3 rotation as a tuple of float rows."""
    return tuple((float(a), float(b), float(c)) for a, b, c in np.asarray(r, float))


def casting_pose(design: Design, tilt_x_deg: float | None = None,
                 tilt_z_deg: float | None = None) -> CastingPose:
    """The design's casting pose (tilts from ``fabrication.casting`` unless given)."""
    c = design.fabrication.casting
    ax = c.tilt_x_deg if tilt_x_deg is None else tilt_x_deg
    az = c.tilt_z_deg if tilt_z_deg is None else tilt_z_deg
    base = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])   # (x, y, z) -> (x, -z, y)
    # about casting Y (= -z) by +az raises +X; about casting X by -ax raises -Y (= +z)
    r = _rot(1, np.radians(az)) @ _rot(0, -np.radians(ax)) @ base
    return CastingPose(_rows(r), float(ax), float(az))


def flipped(pose: CastingPose) -> CastingPose:
    """The pose turned upside down about the body axis x (design y and z reversed): the pose
    of the first pour of the two-pour method, the bottom half on top of the insert."""
    r = np.asarray(pose.rotation, float) @ np.diag([1.0, -1.0, -1.0])
    return CastingPose(_rows(r), pose.tilt_x_deg,
                       pose.tilt_z_deg)


def ceiling_maxima(curve: PreCurve, length: float, face_offset: float, width: float,
                   pose: CastingPose, tol: float) -> list[NDArray[np.float64]]:
    """Design points of the local maxima in the pose of the body face at normal offset
    ``face_offset`` (+h/2 the top face, -h/2 the bottom face), along its high edge (z = +w/2
    when the +z side rises), ends included (mm). The face is taken as the kernels tessellate
    it (chordal tolerance ``tol``), so a vent covers the vertex the mesh actually peaks at, not
    only the exact crest (they differ by up to half a chord)."""
    up = pose.up
    zs = width / 2.0 if up[2] >= 0 else -width / 2.0
    top = OffsetCurve2D(curve, 0.0, length, face_offset).sample(tol)
    f = top @ up[:2]
    idx = [i for i in range(1, len(f) - 1) if f[i] > f[i - 1] and f[i] >= f[i + 1]]
    if f[0] > f[1]:
        idx.insert(0, 0)
    if f[-1] > f[-2]:
        idx.append(len(f) - 1)
    if not idx:   # level along x (no tilt about z): no single high point; vent the far end
        idx = [len(f) - 1]
    return [np.array([top[i, 0], top[i, 1], zs]) for i in idx]


def riser_top_y(pose: CastingPose, pour_xz: tuple[float, float],
                vent_tops: list[NDArray[np.float64]], margin: float) -> float:
    """Design y of the riser top at the pour (x, z) that stands ``margin`` above every vent
    top in the casting pose (mm; below the mold when the pose is upside down)."""
    up = pose.up
    need = max((float(pose.height(np.asarray(v)[None, :])[0]) for v in vent_tops),
               default=-np.inf) + margin
    return float((need - up[0] * pour_xz[0] - up[2] * pour_xz[1]) / up[1])

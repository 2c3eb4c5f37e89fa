"""CSG description of a solid part; kernel-neutral pure data (design coordinates, mm).

A part is described once here and built by ``softwave_cad.kernels.mesh`` (manifold3d) or
``softwave_cad.occ`` (cadquery/OCC). No geometry decision is made in a builder.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..foundation.errors import InternalError
from ..geometry.profile import Profile2D
from ..geometry.sweep import Sweep

Vec3 = tuple[float, float, float]

__all__ = ["Sweep"]  # a path swept by a profile: pure geometry (geometry.sweep), a CSG leaf here


@dataclass(frozen=True)
class Box:
    lo: Vec3
    hi: Vec3


@dataclass(frozen=True)
class Cylinder:
    """Solid cylinder from p0 to p1 (flat ends)."""

    p0: Vec3
    p1: Vec3
    radius: float


@dataclass(frozen=True)
class Prism:
    """Profile in the (x, y) plane extruded along z from z0 to z1."""

    profile: Profile2D
    z0: float
    z1: float


@dataclass(frozen=True)
class Union_:
    children: tuple[Node, ...]


@dataclass(frozen=True)
class Difference:
    base: Node
    tools: tuple[Node, ...]


@dataclass(frozen=True)
class Intersection:
    children: tuple[Node, ...]


Node = Box | Cylinder | Sweep | Prism | Union_ | Difference | Intersection


@dataclass(frozen=True)
class Part:
    """A named solid with its role and material, and its placement for printing.

    ``role`` is a key code may rely on ("core", "mold_bottom", "mold_top", "mold_insert",
    "silicone_first_pour", ...), never parsed from ``name``; ``section`` is the 1-based bed
    section of a split part (None when the part is whole); ``network`` the channel network a
    part belongs to (None when it serves both).

    ``print_transform`` is the 4x4 matrix taking design coordinates to the print bed
    (flat face down at z = 0, inside the bed). ``exact_volume_mm3`` is the closed-form volume
    when one is known (None otherwise).
    """

    name: str
    role: str
    material: str
    solid: Node
    print_transform: tuple[tuple[float, ...], ...] = field(
        default=tuple(tuple(r) for r in np.eye(4).tolist()))
    exact_volume_mm3: float | None = None
    section: int | None = None
    network: int | None = None
    # the solid written for printing when it differs from ``solid`` (e.g. a pre-curved core
    # printed developed flat and bent into place), with its own exact volume; None: ``solid``
    print_solid: Node | None = None
    print_exact_volume_mm3: float | None = None

    @property
    def printed(self) -> Part:
        """This part as printed: ``print_solid`` (when set) as its solid."""
        if self.print_solid is None:
            return self
        return Part(self.name, self.role, self.material, self.print_solid, self.print_transform,
                    self.print_exact_volume_mm3)

    def exact_volume(self) -> float:
        """The closed-form volume (mm^3); InternalError for a part that has none."""
        if self.exact_volume_mm3 is None:
            raise InternalError(f"Argument `part` {self.name!r} has to carry exact_volume_mm3.")
        return self.exact_volume_mm3

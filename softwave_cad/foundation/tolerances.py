"""One record of every epsilon the package compares with (trimesh's ``ToleranceMesh`` is the
model). Modules read ``TOL.<name>``; tests may swap in a stricter record with :func:`use`.

Lengths in mm, angles in rad, volumes relative unless the name says otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Tolerances:
    """Epsilons of comparisons, solvers and proofs.

    Attributes:
        check_abs: slack of a design check's figure against its bound (same unit as the figure).
        zero: a float treated as zero in closed forms (dimensionless, e.g. a density).
        length_mm: two positions this close are the same point (mm).
        solver_xtol_mm: root-finder tolerance on positions (mm).
        twist_rad: largest teardrop tip-frame twist the OCC sweep accepts (rad).
        stl_bbox_mm: float32 rounding of STL coordinates up to about 1 m (mm).
        stl_volume_rel: relative volume change allowed by float32 STL rounding.
        weld_mm: vertices closer than this are welded before export (mm).
    """

    check_abs: float = 1e-9
    zero: float = 1e-12
    length_mm: float = 1e-9
    solver_xtol_mm: float = 1e-10
    twist_rad: float = 1e-6
    stl_bbox_mm: float = 1e-3
    stl_volume_rel: float = 1e-5
    weld_mm: float = 1e-4


TOL = Tolerances()


def with_changes(**changes: float) -> Tolerances:
    """A copy of the record with some epsilons changed (for tests and benchmarks)."""
    return replace(TOL, **changes)

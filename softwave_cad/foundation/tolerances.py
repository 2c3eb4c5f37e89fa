"""One record of every epsilon the package compares with (trimesh's ``ToleranceMesh`` is the
model). Modules read ``TOL.<name>``; tests may swap in a stricter record with :func:`use`.

Lengths in mm, angles in rad, volumes relative unless the name says otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, replace


@dataclass(frozen=True)
class Tolerances:
    """Epsilons of comparisons, solvers and proofs; each field has one meaning.

    Attributes:
        check_abs: slack of a design check's figure against its bound (same unit as the figure).
        zero: a dimensionless float this close to 0 is 0 (round-off of counts, ratios, unit
            vector components, densities); also the relative slack of a floor/ceil of a count.
        angle_rad: two angles this close are equal (rad): joints, quarter circles.
        length_mm: two positions this close are the same point (mm).
        length_rel: relative slack of a length against a length bound (dimensionless).
        density_zero: a channel density (shape) value this close to 0 has no sign.
        round_off_mm: round-off of positions computed in closed form or by Newton's method
            (mm): convergence steps, the order of solved points.
        fit_mm: slack of placement and fit bounds (mm): on the bed, inside the bed and height,
            clearance corridors, a spacing an optimiser met; far below a printer's resolution.
        area_mm2: an area this small is none (mm^2), e.g. overhang needing support.
        volume_mm3: absolute slack of a volume against its bound (mm^3).
        volume_rel: relative slack of a volume against its bound (round-off of mesh booleans).
        normal_min: smallest component of a direction normal to a path (dimensionless) before
            the direction counts as parallel to it.
        solver_xtol_mm: root-finder tolerance on positions (mm).
        twist_rad: largest teardrop tip-frame twist the OCC sweep accepts (rad).
        step_volume_rel: relative volume error a STEP file of a core may read back with against
            the exact volume (OCC's Gauss integration).
        occ_volume_rel: relative accuracy of OCC's adaptive volume integration.
        occ_spline_mm: interpolation tolerance of OCC splines through sampled exact points (mm).
        stl_bbox_mm: float32 rounding of STL coordinates up to about 1 m (mm).
        stl_volume_rel: relative volume change allowed by float32 STL rounding.
        weld_mm: vertices closer than this are welded before export (mm).
    """

    check_abs: float = 1e-9
    zero: float = 1e-12
    angle_rad: float = 1e-9
    length_mm: float = 1e-9
    length_rel: float = 1e-9
    density_zero: float = 1e-9
    round_off_mm: float = 1e-12
    fit_mm: float = 1e-6
    area_mm2: float = 1e-6
    volume_mm3: float = 1e-6
    volume_rel: float = 1e-6
    normal_min: float = 1e-6
    solver_xtol_mm: float = 1e-10
    twist_rad: float = 1e-6
    step_volume_rel: float = 1e-6
    occ_volume_rel: float = 1e-9
    occ_spline_mm: float = 1e-9
    stl_bbox_mm: float = 1e-3
    stl_volume_rel: float = 1e-5
    weld_mm: float = 1e-4


TOL = Tolerances()


def with_changes(**changes: float) -> Tolerances:
    """A copy of the record with some epsilons changed (for tests and benchmarks)."""
    return replace(TOL, **changes)

"""Read-back proof of a STEP file: what a fresh OCC import measured (``occ.read_step``:
solids count, B-rep validity, volume, bounding box) against the exact part. Units mm."""

from __future__ import annotations

import numpy as np

from ..foundation.results import ProofCheck, ProofResult
from ..foundation.tolerances import TOL
from ..occ.diagnosis import StepDiagnosis


def step_bbox_tolerance(tol: float) -> float:
    """Allowed deviation of a STEP file's bounding box (the exact B-rep's, read back) from the
    part's reference box, for cores and molds alike (mm): the reference is the exact box or a
    mesh's box within the chordal tolerance ``tol`` of it, plus float32 rounding of
    coordinates and the exact box's sampling (``TOL.stl_bbox_mm``)."""
    return tol + TOL.stl_bbox_mm


def step_proof_checks(diag: StepDiagnosis, expected_volume: float, rel_tol: float,
                      expected_bbox, bbox_tol: float) -> ProofResult:
    """Pass/fail with figures: one solid, valid B-rep, mm units, volume to rel_tol of the exact
    one, bbox within bbox_tol."""
    rel = abs(diag.volume_mm3 - expected_volume) / expected_volume
    lo, hi = np.asarray(expected_bbox[0], float), np.asarray(expected_bbox[1], float)
    dev = float(max(np.abs(np.asarray(diag.bbox[0]) - lo).max(),
                    np.abs(np.asarray(diag.bbox[1]) - hi).max()))
    checks = (
        ProofCheck("one_solid", diag.solids == 1, diag.solids, 1),
        ProofCheck("valid_brep", diag.valid, diag.valid),
        ProofCheck("units_mm", diag.length_unit in ("mm", "millimetre", "millimeter"),
                   diag.length_unit),
        ProofCheck("volume", bool(rel <= rel_tol), rel, rel_tol, "relative",
                   {"volume_mm3": diag.volume_mm3, "exact_volume_mm3": expected_volume}),
        ProofCheck("bbox", bool(dev <= bbox_tol), dev, bbox_tol, "mm",
                   {"bbox_mm": [list(diag.bbox[0]), list(diag.bbox[1])]}),
    )
    return ProofResult(checks, diagnosis=diag.as_dict())

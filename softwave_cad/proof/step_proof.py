"""Read-back proof of a STEP file: what a fresh OCC import measured (``occ.read_step``:
solids count, B-rep validity, volume, bounding box) against the exact part. Units mm."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..occ.diagnosis import StepDiagnosis


def step_proof_checks(diag: StepDiagnosis, expected_volume: float, rel_tol: float,
                      expected_bbox, bbox_tol: float) -> dict[str, Any]:
    """Pass/fail with figures: one solid, valid B-rep, mm units, volume to rel_tol of the exact
    one, bbox within bbox_tol."""
    rel = abs(diag.volume_mm3 - expected_volume) / expected_volume
    lo, hi = np.asarray(expected_bbox[0], float), np.asarray(expected_bbox[1], float)
    dev = float(max(np.abs(np.asarray(diag.bbox[0]) - lo).max(),
                    np.abs(np.asarray(diag.bbox[1]) - hi).max()))
    checks = {
        "one_solid": {"passed": diag.solids == 1, "figure": diag.solids, "bound": 1},
        "valid_brep": {"passed": diag.valid, "figure": diag.valid},
        "units_mm": {"passed": diag.length_unit in ("mm", "millimetre", "millimeter"),
                     "figure": diag.length_unit},
        "volume": {"passed": bool(rel <= rel_tol), "figure": rel, "bound": rel_tol,
                   "unit": "relative", "volume_mm3": diag.volume_mm3,
                   "exact_volume_mm3": expected_volume},
        "bbox": {"passed": bool(dev <= bbox_tol), "figure": dev, "bound": bbox_tol,
                 "unit": "mm", "bbox_mm": [list(diag.bbox[0]), list(diag.bbox[1])]},
    }
    return {"passed": all(c["passed"] for c in checks.values()), "checks": checks}

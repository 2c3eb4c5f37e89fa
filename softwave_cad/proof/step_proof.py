"""Read-back proof of a STEP file: a fresh OCC import (new reader, nothing shared with the
writer) -> solids count, B-rep validity, volume, bounding box. Units mm."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path as FsPath
from typing import Any

import numpy as np

from ..foundation.errors import ProofError


@dataclass(frozen=True)
class StepDiagnosis:
    path: str
    solids: int
    valid: bool
    volume_mm3: float
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    length_unit: str

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def diagnose_step(path: str | FsPath, rule: str = "adaptive") -> StepDiagnosis:
    """Import a STEP file with a fresh STEPControl_Reader and measure it (volume by the given
    integration rule, see ``kernels.occ.volume_rule``)."""
    from OCP.BRepBndLib import BRepBndLib  # noqa: PLC0415
    from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: PLC0415
    from OCP.Bnd import Bnd_Box  # noqa: PLC0415
    from OCP.IFSelect import IFSelect_ReturnStatus  # noqa: PLC0415
    from OCP.STEPControl import STEPControl_Reader  # noqa: PLC0415
    from OCP.TopAbs import TopAbs_SOLID  # noqa: PLC0415
    from OCP.TopExp import TopExp_Explorer  # noqa: PLC0415
    from OCP.TColStd import TColStd_SequenceOfAsciiString  # noqa: PLC0415

    p = FsPath(path)
    reader = STEPControl_Reader()
    if reader.ReadFile(str(p)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise ProofError(f"{p.name}: STEP file cannot be read back.")
    units, names = TColStd_SequenceOfAsciiString(), TColStd_SequenceOfAsciiString()
    reader.FileUnits(units, names, TColStd_SequenceOfAsciiString())
    unit = units.Value(1).ToCString() if units.Length() else "?"
    reader.TransferRoots()
    shape = reader.OneShape()
    exp = TopExp_Explorer(shape, TopAbs_SOLID)
    solids = 0
    while exp.More():
        solids += 1
        exp.Next()
    valid = bool(BRepCheck_Analyzer(shape).IsValid())
    from ..kernels.occ import occ_volume  # noqa: PLC0415  (same integration rule, fresh shape)

    volume = occ_volume(shape, rule)
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    x0, y0, z0, x1, y1, z1 = box.Get()
    return StepDiagnosis(p.name, solids, valid, volume,
                         ((x0, y0, z0), (x1, y1, z1)), unit.lower())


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

"""Read a STEP file back: a fresh OCC import (new reader, nothing shared with the writer) ->
solids count, B-rep validity, volume, bounding box. Units mm. The pass/fail rules of the
proof: :mod:`softwave_cad.proof.step_proof`."""

from __future__ import annotations

from pathlib import Path as FsPath

from OCP.Bnd import Bnd_Box
from OCP.BRepBndLib import BRepBndLib
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.STEPControl import STEPControl_Reader
from OCP.TColStd import TColStd_SequenceOfAsciiString
from OCP.TopAbs import TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer

from ..foundation.errors import ProofError
from .diagnosis import StepDiagnosis
from .kernel import occ_volume


def diagnose_step(path: str | FsPath, rule: str = "adaptive") -> StepDiagnosis:
    """Import a STEP file with a fresh STEPControl_Reader and measure it (volume by the given
    integration rule, see :func:`~.volume_rule.volume_rule`)."""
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

    volume = occ_volume(shape, rule)
    box = Bnd_Box()
    BRepBndLib.AddOptimal_s(shape, box, False, False)
    x0, y0, z0, x1, y1, z1 = box.Get()
    return StepDiagnosis(p.name, solids, valid, volume,
                         ((x0, y0, z0), (x1, y1, z1)), unit.lower())

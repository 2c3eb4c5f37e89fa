"""STEP (AP214) writer for OCC shapes, units mm."""

from __future__ import annotations

from pathlib import Path as FsPath
from typing import Any

import cadquery as cq
import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
from OCP.gp import gp_Trsf
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Interface import Interface_Static
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer

from ..foundation.errors import ProofError


def write_step(path: str | FsPath, shape: Any, name: str = "softwave-cad") -> FsPath:
    """Write a cadquery Shape (or TopoDS_Shape) to a STEP file in millimetres."""
    topo = getattr(shape, "wrapped", shape)
    writer = STEPControl_Writer()
    Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    Interface_Static.SetCVal_s("write.step.product.name", name)
    if writer.Transfer(topo, STEPControl_AsIs) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise ProofError(f"STEP transfer of {name!r} failed.")
    p = FsPath(path)
    if writer.Write(str(p)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise ProofError(f"{p.name}: STEP write failed.")
    return p


def transformed(shape: Any, matrix) -> Any:
    """Copy of a cadquery Shape moved by a 4x4 rigid transform (design -> print)."""
    m = np.asarray(matrix, float).reshape(4, 4)
    trsf = gp_Trsf()
    trsf.SetValues(*map(float, m[:3].ravel()))
    topo = getattr(shape, "wrapped", shape)
    return cq.Shape.cast(BRepBuilderAPI_Transform(topo, trsf, True).Shape())

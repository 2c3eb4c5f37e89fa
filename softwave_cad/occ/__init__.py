"""The OCC fence: the only subpackage that imports cadquery or OCP (as CadQuery fences OCP in
``occ_impl/``).

``kernel`` (exact B-rep of a ``parts.description`` node, its volume and tessellation),
``step_export`` (STEP AP214 writer) and ``step_readback`` (a fresh STEP reader) import them at
module level. Everything else uses the functions below: importing this package imports
neither cadquery nor OCP, each function loads its module on first use, so an STL-only build
never imports cadquery. Lengths in mm, volumes in mm^3.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path as FsPath
from typing import Any

from ..kernels.meshdata import MeshData
from ..parts.description import Node
from .diagnosis import StepDiagnosis
from .volume_rule import volume_rule

__all__ = ["StepDiagnosis", "available", "build_occ", "diagnose_step", "occ_solids",
           "occ_volume", "tessellate", "transformed", "volume_rule", "write_step"]

# Late imports below load cadquery/OCP (the only reason a module of this package is imported
# inside a function; tests/test_import_graph.py holds everything else to module level).


def available() -> bool:
    """Whether cadquery (and its OCP) is installed."""
    return (importlib.util.find_spec("cadquery") is not None
            and importlib.util.find_spec("OCP") is not None)


def build_occ(node: Node) -> Any:
    """Exact OCC shape (cadquery Shape) of a description node, design coordinates, mm."""
    from .kernel import build_occ as build  # noqa: PLC0415  (imports cadquery)

    return build(node)


def occ_volume(shape: Any, rule: str = "adaptive") -> float:
    """Volume of the exact B-rep by OCC's Gauss integration, mm^3 (rule: :func:`volume_rule`)."""
    from .kernel import occ_volume as volume  # noqa: PLC0415  (imports cadquery)

    return volume(shape, rule)


def occ_solids(shape: Any) -> int:
    """Number of solids of a shape."""
    from .kernel import occ_solids as solids  # noqa: PLC0415  (imports cadquery)

    return solids(shape)


def tessellate(shape: Any, tol: float, angular_tol: float = 0.1,
               relative: bool = True) -> MeshData:
    """Triangle mesh of an OCC shape at the chordal tolerance (``occ.kernel.tessellate``)."""
    from .kernel import tessellate as mesh  # noqa: PLC0415  (imports cadquery)

    return mesh(shape, tol, angular_tol, relative)


def transformed(shape: Any, matrix: Any) -> Any:
    """Copy of a shape moved by a 4x4 rigid transform (design -> print)."""
    from .step_export import transformed as move  # noqa: PLC0415  (imports OCP)

    return move(shape, matrix)


def write_step(path: str | FsPath, shape: Any, name: str = "softwave-cad") -> FsPath:
    """Write a shape to a STEP (AP214) file in millimetres."""
    from .step_export import write_step as write  # noqa: PLC0415  (imports OCP)

    return write(path, shape, name)


def diagnose_step(path: str | FsPath, rule: str = "adaptive") -> StepDiagnosis:
    """Read a STEP file back with a fresh reader and measure it."""
    from .step_readback import diagnose_step as read  # noqa: PLC0415  (imports OCP)

    return read(path, rule)

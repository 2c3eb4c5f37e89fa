"""The OCC kernel (cadquery): exact B-rep of any node of ``parts.description``.

Imported only through :mod:`softwave_cad.occ` (the adapter loads it on first use). Sweeps
follow a wire of exact edges (lines, arcs through three points, the pre-curve as a dense
interpolating spline with exact end tangents); a teardrop keeps its tip towards
``Sweep.tip`` (constant binormal mode, the same frame as the mesh kernel). Lengths in mm.
"""

from __future__ import annotations

from typing import Any

import cadquery as cq
import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_TransitionMode
from OCP.BRepGProp import BRepGProp
from OCP.BRepMesh import BRepMesh_IncrementalMesh
from OCP.BRepOffsetAPI import BRepOffsetAPI_MakePipeShell
from OCP.GProp import GProp_GProps

from ..foundation.errors import InternalError, ProofError
from ..foundation.tolerances import TOL
from ..geometry.path import Arc, Line, Path, PrecurveRun
from ..geometry.profile import OffsetCurve2D, Polyline2D, Profile2D
from ..geometry.sweep import tip_frames, tip_twist
from ..kernels.meshdata import MeshData
from ..parts.description import Box, Cylinder, Difference, Intersection, Node, Prism, Sweep, Union_
from .volume_rule import volume_rule

SPLINE_STEP_MM = 2.0  # spacing of interpolation points on the pre-curve


def _vec(p) -> Any:
    return cq.Vector(*map(float, p))


def _edges(path: Path) -> list[Any]:
    out = []
    for seg in path.segments:
        if isinstance(seg, Line):
            out.append(cq.Edge.makeLine(_vec(seg.p0), _vec(seg.p1)))
        elif isinstance(seg, Arc):
            out.append(cq.Edge.makeThreePointArc(_vec(seg.point(0.0)), _vec(seg.point(0.5)),
                                                 _vec(seg.point(1.0))))
        elif isinstance(seg, PrecurveRun):
            n = max(2, int(np.ceil(abs(seg.x1 - seg.x0) / SPLINE_STEP_MM)))
            ss = np.linspace(0.0, 1.0, n + 1)
            pts = [_vec(seg.point(s)) for s in ss]
            if not np.isfinite(seg.min_bend_radius()):
                out.append(cq.Edge.makeLine(pts[0], pts[-1]))
                continue
            tans = [_vec(seg.tangent(0.0)), _vec(seg.tangent(1.0))]
            out.append(cq.Edge.makeSpline(pts, tangents=tans, scale=True, tol=TOL.occ_spline_mm))
        else:  # pragma: no cover - Segment is a closed union
            raise InternalError(f"Argument `segment` has an unknown type {type(seg).__name__}.")
    return out


def path_wire(path: Path) -> Any:
    """cadquery Wire of the exact path."""
    return cq.Wire.assembleEdges(_edges(path))


def _profile_wire(sw: Sweep) -> Any:
    """Profile at the path start in the plane normal to the tangent (frame as the mesh)."""
    p0 = sw.path.segments[0].point(0.0)
    t0 = sw.path.segments[0].tangent(0.0)
    if sw.profile == "circle":
        return cq.Wire.makeCircle(sw.radius, _vec(p0), _vec(t0))
    a = tip_frames(t0[None, :], sw.tip)[0]
    b = np.cross(t0, a)
    r = sw.radius
    tip = p0 + np.sqrt(2.0) * r * a
    q1 = p0 + r * (np.cos(np.pi / 4) * a + np.sin(np.pi / 4) * b)
    q2 = p0 + r * (np.cos(-np.pi / 4) * a + np.sin(-np.pi / 4) * b)
    mid = p0 - r * a
    e1 = cq.Edge.makeLine(_vec(tip), _vec(q1))
    e2 = cq.Edge.makeThreePointArc(_vec(q1), _vec(mid), _vec(q2))
    e3 = cq.Edge.makeLine(_vec(q2), _vec(tip))
    return cq.Wire.assembleEdges([e1, e2, e3])


def _sweep(sw: Sweep) -> Any:
    """Pipe shell of the profile along the path wire in corrected-Frenet mode (twist-free, as
    the mesh kernel's rotation-minimising rings). A teardrop keeps its tip normal to the path
    along ``Sweep.tip`` in the mesh kernel; OCC follows that only where the tip frame is
    twist-free, and refuses otherwise (its constant-binormal and auxiliary-spine modes tilt
    the section off the normal plane: measured 1 % off Pappus on a pre-curve run)."""
    if sw.path.min_bend_radius() <= sw.radius:
        raise InternalError(f"Argument `Sweep.radius` = {sw.radius} has to be less than the "
                         f"path's minimal bend radius {sw.path.min_bend_radius():.6g} mm.")
    if sw.profile == "teardrop":
        twist = tip_twist(sw)
        if twist > TOL.twist_rad:
            raise InternalError(
                f"Argument `Sweep` (teardrop) has a tip frame that twists by "
                f"{np.degrees(twist):.3g} deg along its path; OCC sweeps it only when the "
                f"twist is below {TOL.twist_rad:g} rad (use the mesh kernel, or a circle).")
    builder = BRepOffsetAPI_MakePipeShell(path_wire(sw.path).wrapped)
    builder.SetMode(False)
    builder.SetTransitionMode(BRepBuilderAPI_TransitionMode.BRepBuilderAPI_RightCorner)
    builder.Add(_profile_wire(sw).wrapped, False, False)
    builder.Build()
    if not builder.IsDone():
        raise ProofError("OCC operation `sweep` failed (pipe shell not built).")
    builder.MakeSolid()
    return cq.Shape.cast(builder.Shape())


def _profile_face(profile: Profile2D) -> Any:
    edges: list[Any] = []
    for e in profile.edges:
        if isinstance(e, Polyline2D):
            pts = [cq.Vector(float(x), float(y), 0.0) for x, y in e.points]
            edges.extend(cq.Edge.makeLine(a, b) for a, b in zip(pts[:-1], pts[1:])
                         if (a - b).Length > 0)
        elif isinstance(e, OffsetCurve2D):
            n = max(2, int(np.ceil(abs(e.x1 - e.x0) / SPLINE_STEP_MM)))
            xy = e.curve.offset_points(np.linspace(e.x0, e.x1, n + 1), e.d)
            pts = [cq.Vector(float(x), float(y), 0.0) for x, y in xy]
            if not np.isfinite(e.curve.min_radius_mm()):
                edges.append(cq.Edge.makeLine(pts[0], pts[-1]))
            else:
                edges.append(cq.Edge.makeSpline(pts, tol=TOL.occ_spline_mm))
        else:  # pragma: no cover
            raise InternalError(f"Argument `edge` has an unknown type {type(e).__name__}.")
    return cq.Face.makeFromWires(cq.Wire.assembleEdges(edges))


def _checked(shape: Any, op: str) -> Any:
    if shape is None or not shape.isValid():
        raise ProofError(f"OCC operation `{op}` produced an invalid shape.")
    return shape


def build_occ(node: Node) -> Any:
    """Exact OCC shape (cadquery Shape) of a description node, design coordinates, mm."""
    if isinstance(node, Box):
        lo, hi = np.asarray(node.lo, float), np.asarray(node.hi, float)
        d = hi - lo
        box = cq.Solid.makeBox(float(d[0]), float(d[1]), float(d[2]), pnt=_vec(lo))
        return _checked(box, "box")
    if isinstance(node, Cylinder):
        p0, p1 = np.asarray(node.p0, float), np.asarray(node.p1, float)
        h = float(np.linalg.norm(p1 - p0))
        return _checked(cq.Solid.makeCylinder(node.radius, h, _vec(p0), _vec((p1 - p0) / h)),
                        "cylinder")
    if isinstance(node, Prism):
        face = _profile_face(node.profile)
        solid = cq.Solid.extrudeLinear(face, cq.Vector(0, 0, node.z1 - node.z0))
        return _checked(solid.translate(cq.Vector(0, 0, node.z0)), "prism")
    if isinstance(node, Sweep):
        return _checked(_sweep(node), "sweep")
    if isinstance(node, Union_):
        kids = [build_occ(c) for c in node.children]
        out = kids[0].fuse(*kids[1:]).clean() if len(kids) > 1 else kids[0]
        return _checked(out, "union")
    if isinstance(node, Intersection):
        kids = [build_occ(c) for c in node.children]
        out = kids[0]
        for k in kids[1:]:
            out = out.intersect(k)
        return _checked(out.clean(), "intersection")
    if isinstance(node, Difference):
        base = build_occ(node.base)
        tools = [build_occ(c) for c in node.tools]
        out = base.cut(*tools).clean() if tools else base
        return _checked(out, "difference")
    raise InternalError(f"Argument `node` has to be a parts.description node, not "
                     f"{type(node).__name__}.")


def occ_volume(shape: Any, rule: str = "adaptive",
               eps: float = TOL.occ_volume_rel) -> float:
    """Volume of the exact B-rep by OCC's Gauss integration ("adaptive" to ``eps``, or
    "fixed"), mm^3. Choose the rule with :func:`~.volume_rule.volume_rule`."""
    topo = getattr(shape, "wrapped", shape)
    props = GProp_GProps()
    if rule == "fixed":
        BRepGProp.VolumeProperties_s(topo, props, True)
    elif rule == "adaptive":
        BRepGProp.VolumeProperties_s(topo, props, eps, True)
    else:
        raise InternalError(f"Argument `rule` has to be \"fixed\" or \"adaptive\", not {rule!r}.")
    return float(props.Mass())


def occ_solids(shape: Any) -> int:
    return len(shape.Solids())


def tessellate(shape: Any, tol: float, angular_tol: float = 0.1,
               relative: bool = True) -> MeshData:
    """Triangle mesh of an OCC shape at the chordal tolerance (vertices of shared edges
    merged), outward wound. ``relative`` (cadquery's default) scales ``tol`` by each edge's
    size; ``relative=False`` makes ``tol`` an absolute deflection in mm (added for the bench)."""
    if not relative:
        BRepMesh_IncrementalMesh(shape.wrapped, tol, False, angular_tol, False)
    verts, tris = shape.tessellate(tol, angular_tol)
    v = np.array([[p.x, p.y, p.z] for p in verts], dtype=float)
    f = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    key = np.round(v / (tol * 1e-4)).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    f = inv.reshape(-1)[f]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    return MeshData(v[first], f)


__all__ = ["build_occ", "tessellate", "occ_volume", "occ_solids", "path_wire", "volume_rule"]

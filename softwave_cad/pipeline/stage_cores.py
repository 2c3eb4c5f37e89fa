"""Build stage: route the networks, build each PVA core with manifold3d (and OCC for STEP),
write core_net1/2 .stl (and .3mf / .step when asked) placed on the bed, read every file back
and prove it. Routing checks run (and refuse) before any kernel does."""

from __future__ import annotations

import time

import numpy as np

from ..export.mesh_files import write_3mf, write_stl
from ..foundation.errors import DesignCheckError, ProofError
from ..foundation.results import ProofResult
from ..foundation.tolerances import TOL
from ..kernels.mesh import build_mesh
from ..occ import build_occ, diagnose_step, occ_volume, transformed, volume_rule, write_step
from ..parts.cores import core_fit_checks, core_length, core_parts, exact_bbox
from ..parts.description import Part
from ..proof.mesh_proof import diagnose_file, proof_checks, require, volume_bound
from ..proof.step_proof import step_bbox_tolerance, step_proof_checks
from ..routing import route_networks, routing_checks
from ..routing.comb import comb_fingers
from ..routing.step_refusals import refuse_step
from .context import BuildContext


def bbox_tolerance(tol: float) -> float:
    """Allowed bbox deviation of a mesh from the exact solid: profile sag + path sag (together
    <= tol, split in geometry.sweep) + float32 STL rounding and the exact bbox's sampling
    (``TOL.stl_bbox_mm``)."""
    return tol + TOL.stl_bbox_mm


def _prove_mesh_file(path, part: Part, bound: float, bbox, tol: float) -> ProofResult:
    proof = proof_checks(diagnose_file(path), part.exact_volume(), bound, bbox,
                         bbox_tolerance(tol))
    require(proof, path.name)
    return proof


def _step(ctx: BuildContext, part: Part, matrix: np.ndarray, bbox, tol: float
          ) -> tuple[ProofResult, float, float]:
    t0 = time.perf_counter()
    shape = build_occ(part.solid)
    t_occ = time.perf_counter() - t0
    rule = volume_rule(part.solid)
    vol = occ_volume(shape, rule)
    path = ctx.out_dir / f"{part.name}.step"
    write_step(path, transformed(shape, matrix), part.name)
    diag = diagnose_step(path, rule)
    proof = step_proof_checks(diag, part.exact_volume(), TOL.step_volume_rel, bbox,
                              step_bbox_tolerance(tol))
    if not proof.passed:
        raise ProofError(f"{path.name}: read-back proof failed: "
                         f"{', '.join(c.name for c in proof.failed)} "
                         f"({ {c.name: c.figure for c in proof.failed} }).")
    ctx.add_file(path, "core", "PVA", solid=part.name, proof=proof.as_dict(), kernel="occ")
    return proof, vol, t_occ


def run(ctx: BuildContext) -> None:
    """Route, build, write, read back and record both cores."""
    d = ctx.design
    tol = d.fabrication.core.chordal_tolerance_mm
    t0 = time.perf_counter()
    paths = route_networks(d, ctx.layout)
    done = [c for c in ctx.outputs.check_results or () if c.group == "routing"]
    checks = done or routing_checks(d, ctx.layout, paths)  # run_checks already measured them
    ctx.figures["routing_checks"] = [c.as_dict() for c in checks]
    failed = [c for c in checks if not c.passed]
    if failed:
        raise DesignCheckError(
            "routing check failed: " + "; ".join(f"{c.name} = {c.figure} (bound {c.relation} "
                                                 f"{c.bound}): {c.detail}" for c in failed),
            [c.name for c in failed])
    fingers = None
    refuse_step(d, paths, ctx.formats)
    if d.channels.topology == "comb":
        fingers = comb_fingers(d, ctx.layout)
    parts = core_parts(d, paths, fingers)
    fit = core_fit_checks(d, parts)
    ctx.figures["core_fit_checks"] = [c.as_dict() for c in fit]
    for c in fit:
        if not c.passed:
            ctx.messages.append(f"cores: {c.detail}")
    ctx.timings_s["cores_routing"] = time.perf_counter() - t0

    meshes = {}
    t_mesh_total, t_occ_total = 0.0, 0.0
    for part in parts:
        m = np.asarray(part.print_transform, float)
        ts = time.perf_counter()
        mesh = build_mesh(part.solid, tol)
        t_mesh = time.perf_counter() - ts
        t_mesh_total += t_mesh
        meshes[part.name] = mesh
        bound = volume_bound(part, tol)
        bbox_print = exact_bbox(part.solid, m)
        printed = mesh.transformed(m)
        proofs: dict[str, ProofResult] = {}

        stl = write_stl(ctx.out_dir / f"{part.name}.stl", printed, part.name)
        proofs["stl"] = _prove_mesh_file(stl, part, bound, bbox_print, tol)
        ctx.add_file(stl, "core", "PVA", solid=part.name, proof=proofs["stl"].as_dict(),
                     kernel="mesh")
        if "3mf" in ctx.formats:
            f3 = write_3mf(ctx.out_dir / f"{part.name}.3mf",
                           [(part.name, mesh, m, part.material, part.role)])
            proofs["3mf"] = _prove_mesh_file(f3, part, bound, bbox_print, tol)
            ctx.add_file(f3, "core", "PVA", solid=part.name, proof=proofs["3mf"].as_dict(),
                         kernel="mesh")
        occ_vol = None
        if "step" in ctx.formats:
            proofs["step"], occ_vol, t_occ = _step(ctx, part, m, bbox_print, tol)
            t_occ_total += t_occ
        lo, hi = mesh.bbox
        ctx.add_solid(
            part.name, role=part.role, material=part.material,
            volume_mm3=mesh.volume, exact_volume_mm3=part.exact_volume_mm3,
            occ_volume_mm3=occ_vol, volume_bound_rel=bound,
            path_length_mm=core_length(part), topology=d.channels.topology,
            profile=d.fabrication.core.profile, radius_mm=d.channels.radius_mm,
            triangles=mesh.triangles,
            bbox_mm=[list(b) for b in printed.bbox], bbox_design_mm=[list(lo), list(hi)],
            transform_design_to_print=m.tolist(), build_time_mesh_s=t_mesh,
            checks={fmt: pr.passes() for fmt, pr in proofs.items()},
            proofs={fmt: pr.as_dict() for fmt, pr in proofs.items()})
    ctx.timings_s["cores_mesh_kernel"] = t_mesh_total
    if "step" in ctx.formats:
        ctx.timings_s["cores_occ_kernel"] = t_occ_total
    ctx.outputs.core_paths = paths
    ctx.outputs.core_fingers = fingers
    ctx.outputs.core_parts = parts
    ctx.outputs.core_meshes = meshes

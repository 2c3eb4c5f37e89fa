"""Build stage: PLA mold halves (or bed-sized sections) around body and cores.

Writes ``mold_*.stl`` placed for printing (``.3mf`` / ``.step`` when asked) and
``assembly.3mf`` (every core and mold part in design coordinates turned z-up, one named object
each with its material),
reads every file back (trimesh, a fresh OCC import for STEP) and proves it, runs the assembly
proof, and records cavity volume vs exact, silicone mass, part sizes on the bed and each
part's design -> print transform. A failed mold check raises DesignCheckError, a failed proof
ProofError.
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..export.mesh_files import Y_UP_TO_Z_UP, write_3mf, write_stl
from ..foundation.errors import DesignCheckError, ProofError
from ..kernels.mesh import build_mesh
from ..kernels.meshdata import MeshData
from ..parts.cores import core_parts
from ..parts.description import Part
from ..parts.molds import MoldPlan, mold_checks, mold_plan, parts_of_plan
from ..proof.assembly_proof import assembly_proof, overhang_area
from ..proof.mesh_proof import (
    abs_volume_error_bound,
    diagnose_file,
    proof_checks,
    require,
)
from ..routing import route_networks
from .context import BuildContext
from .stage_cores import standoff_mold_overlap

STL_VOLUME_REL = 1e-5     # float32 STL rounding of a kernel mesh, relative volume
STL_BBOX_MM = 1e-3        # float32 rounding of coordinates up to ~1 m
ASSEMBLY = "assembly.3mf"


def expected_genus(plan: MoldPlan, part: Part) -> int:
    """Through holes of a part: pour, vents and pin holes of the top half in its x range."""
    if "top" not in part.name:
        return 0
    idx = int(part.name.rsplit("_", 1)[1]) if part.name[-1].isdigit() else None
    secs = [s for s in plan.sections if idx is None or s.index == idx]
    x0, x1 = min(s.x0 for s in secs), max(s.x1 for s in secs)
    holes = sum(1 for h in plan.holes if x0 < h.x < x1)
    return holes + 2 * len(secs)


def _mesh_proof(path, mesh_volume: float, bbox, genus: int) -> dict[str, Any]:
    diag = diagnose_file(path)
    proof = proof_checks(diag, mesh_volume, STL_VOLUME_REL, bbox, STL_BBOX_MM)
    proof["checks"].pop("genus_0", None)
    proof["checks"]["genus"] = {"passed": diag.genus == genus, "figure": diag.genus,
                                "bound": genus}
    proof["passed"] = all(c["passed"] for c in proof["checks"].values())
    require(proof, path.name)
    proof["diagnosis"] = diag.as_dict()
    return proof


def placement_proof(name: str, printed: MeshData, design) -> dict[str, Any]:
    """On the bed: lowest point at Z = 0, footprint inside the bed, below the max height, and no
    downward face steeper than 45 degrees off the bed (prints without support)."""
    pr = design.fabrication.printer
    (x0, y0, z0), (x1, y1, z1) = printed.bbox
    over = overhang_area(printed)
    figs = {"bed_min_z_mm": z0, "footprint_mm": [x1 - x0, y1 - y0], "height_mm": z1 - z0,
            "overhang_area_mm2": over}
    bad = []
    if abs(z0) > 1e-6:
        bad.append(f"lowest point at Z = {z0:.6g} mm, not on the bed")
    if x0 < -1e-6 or y0 < -1e-6 or x1 > pr.bed_x_mm + 1e-6 or y1 > pr.bed_y_mm + 1e-6:
        bad.append(f"footprint [{x0:.2f}, {x1:.2f}] x [{y0:.2f}, {y1:.2f}] mm leaves the "
                   f"{pr.bed_x_mm:g} x {pr.bed_y_mm:g} mm bed")
    if z1 > pr.max_height_mm + 1e-6:
        bad.append(f"{z1:.2f} mm taller than max_height_mm = {pr.max_height_mm:g}")
    if over > 1e-6:
        bad.append(f"{over:.3g} mm2 of overhang would need support")
    if bad:
        raise ProofError(f"{name}: print placement proof failed: {'; '.join(bad)}.")
    return figs


def _step(ctx: BuildContext, part: Part, matrix, bbox, mesh_volume: float, tol: float
          ) -> dict[str, Any]:
    from ..export.step_file import transformed, write_step
    from ..kernels.occ import build_occ
    from ..proof.step_proof import diagnose_step, step_proof_checks

    shape = build_occ(part.solid)
    path = ctx.out_dir / f"{part.name}.step"
    write_step(path, transformed(shape, matrix), part.name)
    diag = diagnose_step(path)
    rel = abs_volume_error_bound(part.solid, tol) / mesh_volume
    proof = step_proof_checks(diag, mesh_volume, rel, bbox, 2 * tol + STL_BBOX_MM)
    bad = [k for k, v in proof["checks"].items() if not v["passed"]]
    if bad:
        raise ProofError(f"{path.name}: read-back proof failed: {', '.join(bad)}.")
    proof["diagnosis"] = diag.as_dict()
    ctx.add_file(path, "mold", "PLA", solid=part.name, proof=proof, kernel="occ")
    return proof


def prove_assembly_file(path, objects: dict[str, MeshData],
                        orientation: np.ndarray | None = None) -> dict[str, Any]:
    """Read assembly.3mf back with trimesh: the same named objects, each watertight with the
    volume and bounding box of its mesh turned by ``orientation`` (design -> file, 4x4)."""
    import trimesh

    scene = trimesh.load(str(path), force="scene")
    got = set(scene.geometry)
    if got != set(objects):
        raise ProofError(f"{path.name}: objects {sorted(got)} read back, expected "
                         f"{sorted(objects)}.")
    placed = {scene.graph[n][1]: scene.graph[n][0] for n in scene.graph.nodes_geometry}
    orient = np.eye(4) if orientation is None else np.asarray(orientation, float)
    worst_v, worst_b = 0.0, 0.0
    for name, mesh in objects.items():
        tm = scene.geometry[name].copy()
        tm.apply_transform(placed.get(name, np.eye(4)))
        tm.merge_vertices()
        mesh = mesh.transformed(orient)
        if not tm.is_watertight:
            raise ProofError(f"{path.name}: object {name} is not watertight.")
        dv = abs(float(tm.volume) - mesh.volume) / mesh.volume
        db = float(np.abs(np.asarray(tm.bounds) - np.asarray(mesh.bbox)).max())
        if dv > STL_VOLUME_REL or db > STL_BBOX_MM:
            raise ProofError(f"{path.name}: object {name} reads back with volume off by "
                             f"{dv:.3g} (relative) and bbox off by {db:.3g} mm.")
        worst_v, worst_b = max(worst_v, dv), max(worst_b, db)
    return {"objects": sorted(got), "volume_rel_max": worst_v, "bbox_dev_max_mm": worst_b}


def run(ctx: BuildContext) -> None:
    """Plan, check, build, write and prove the mold; run the assembly proof."""
    d = ctx.design
    tol = d.fabrication.core.chordal_tolerance_mm
    t0 = time.perf_counter()
    paths = ctx.artifacts.get("core_paths") or route_networks(d, ctx.layout)
    core_meshes: dict[str, MeshData] = ctx.artifacts.get("core_meshes") or {
        p.name: build_mesh(p.solid, tol) for p in core_parts(d, paths)}
    plan = mold_plan(d, paths)
    parts = parts_of_plan(d, plan)
    checks = mold_checks(d, parts, plan=plan)
    ctx.figures["mold_checks"] = [c.as_dict() for c in checks]
    failed = [c for c in checks if not c.passed]
    if failed:
        raise DesignCheckError("mold check failed: " + "; ".join(
            f"{c.name} = {c.figure} (bound {c.relation} {c.bound}): {c.detail}" for c in failed),
            [c.name for c in failed])

    ctx.timings_s["molds_planning"] = time.perf_counter() - t0
    meshes: dict[str, MeshData] = {}
    sizes = []
    t_kernel, t_files = 0.0, time.perf_counter()
    for part in parts:
        ts = time.perf_counter()
        mesh = build_mesh(part.solid, tol)
        t_mesh = time.perf_counter() - ts
        t_kernel += t_mesh
        meshes[part.name] = mesh
        m = np.asarray(part.print_transform, float)
        printed = mesh.transformed(m)
        place = placement_proof(part.name, printed, d)
        genus = expected_genus(plan, part)
        proofs = {}
        stl = write_stl(ctx.out_dir / f"{part.name}.stl", printed, part.name)
        proofs["stl"] = _mesh_proof(stl, printed.volume, printed.bbox, genus)
        ctx.add_file(stl, "mold", "PLA", solid=part.name, proof=proofs["stl"], kernel="mesh")
        if "3mf" in ctx.formats:
            f3 = write_3mf(ctx.out_dir / f"{part.name}.3mf",
                           [(part.name, mesh, m, part.material, part.role)])
            proofs["3mf"] = _mesh_proof(f3, printed.volume, printed.bbox, genus)
            ctx.add_file(f3, "mold", "PLA", solid=part.name, proof=proofs["3mf"],
                         kernel="mesh")
        if "step" in ctx.formats:
            proofs["step"] = _step(ctx, part, m, printed.bbox, printed.volume, tol)
        lo, hi = mesh.bbox
        ctx.add_solid(part.name, role=part.role, material=part.material,
                      volume_mm3=mesh.volume, exact_volume_mm3=None, triangles=mesh.triangles,
                      genus=genus, bbox_mm=[list(b) for b in printed.bbox],
                      bbox_design_mm=[list(lo), list(hi)],
                      transform_design_to_print=m.tolist(), placement=place,
                      build_time_mesh_s=t_mesh,
                      checks={fmt: {k: v["passed"] for k, v in pr["checks"].items()}
                              for fmt, pr in proofs.items()}, proofs=proofs)
        sizes.append(f"{part.name} {place['footprint_mm'][0]:.1f} x "
                     f"{place['footprint_mm'][1]:.1f} x {place['height_mm']:.1f} mm")
    ctx.timings_s["molds_mesh_kernel"] = t_kernel
    ctx.timings_s["molds_files_and_proofs"] = time.perf_counter() - t_files - t_kernel

    ts = time.perf_counter()
    proof = assembly_proof(d, plan, meshes, {i + 1: core_meshes[k] for i, k in
                                             enumerate(sorted(core_meshes))}, tol)
    ctx.timings_s["molds_assembly_proof"] = time.perf_counter() - ts
    ctx.figures["assembly"] = {**proof.figures,
                               "checks": [c.as_dict() for c in proof.checks]}
    if not proof.passed:
        raise ProofError("assembly proof failed: " + "; ".join(
            f"{c.name} = {c.figure:.4g} (bound {c.relation} {c.bound:.4g}): {c.detail}"
            for c in proof.failed()))

    legs = ctx.artifacts.get("core_leg_meshes") or {}
    if legs:   # standoffs: their feet touch the cavity faces, never run into the mold
        ctx.figures["assembly"]["standoffs"] = standoff_mold_overlap(
            legs, meshes, ctx.artifacts["core_supports"], tol)
    objects = {**{k: core_meshes[k] for k in sorted(core_meshes)}, **legs, **meshes}
    cores = ctx.artifacts.get("core_parts") or core_parts(d, paths)
    roles = {p.name: (p.material, p.role) for p in [*cores, *parts]}
    roles.update({k: ("PVA", "core standoffs") for k in legs})
    asm = write_3mf(ctx.out_dir / ASSEMBLY,
                    [(k, v, None, *roles.get(k, (None, None))) for k, v in objects.items()],
                    orientation=Y_UP_TO_Z_UP)
    asm_proof = prove_assembly_file(asm, objects, Y_UP_TO_Z_UP)
    ctx.add_file(asm, "assembly (design coordinates turned z-up)", None, proof=asm_proof,
                 transform_design_to_file=Y_UP_TO_Z_UP.tolist(),
                 materials={k: roles.get(k, (None, None))[0] for k in objects},
                 transforms_design_to_print={p.name: [list(r) for r in p.print_transform]
                                             for p in parts})
    f = proof.figures
    ctx.figures["cavity_volume_mm3"] = f["cavity_volume_mm3"]
    ctx.figures["body_exact_volume_mm3"] = f["body_exact_volume_mm3"]
    ctx.figures["cavity_vs_exact_relative"] = f["cavity_vs_exact_relative"]
    ctx.figures["silicone_volume_mm3"] = f["silicone_volume_mm3"]
    ctx.figures["silicone_mass_g"] = f["silicone_mass_g"]
    ctx.figures["mold_parts"] = sizes
    ctx.messages.append("molds: " + "; ".join(sizes))
    ctx.messages.append(
        f"molds: cavity {f['cavity_volume_mm3']:.0f} mm3 vs exact "
        f"{f['body_exact_volume_mm3']:.0f} mm3 ({100 * f['cavity_vs_exact_relative']:+.4f} %); "
        f"silicone to mix {f['silicone_mass_g']:.1f} g "
        f"({f['silicone_volume_mm3']:.0f} mm3 at {d.body.density_kg_m3:g} kg/m3)")
    ctx.timings_s["molds"] = time.perf_counter() - t0

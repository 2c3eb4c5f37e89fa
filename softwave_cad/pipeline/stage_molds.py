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

import numpy as np

from ..export.mesh_files import Y_UP_TO_Z_UP, write_3mf, write_stl
from ..foundation.errors import DesignCheckError, ProofError
from ..foundation.results import ProofResult
from ..kernels.mesh import build_mesh
from ..kernels.meshdata import MeshData
from ..occ import build_occ, diagnose_step, transformed, write_step
from ..parts.description import Part
from ..parts.molds import MoldPlan, mold_checks, mold_plan, parts_of_plan
from ..proof.assembly_file import prove_assembly_file
from ..proof.assembly_proof import assembly_proof
from ..proof.mesh_proof import abs_volume_error_bound, prove_file_of_mesh
from ..proof.placement import placement_proof
from ..proof.step_proof import step_bbox_tolerance, step_proof_checks
from .context import BuildContext, required
from .stage_cores import standoff_mold_overlap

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


def _step(ctx: BuildContext, part: Part, matrix, bbox, mesh_volume: float, tol: float
          ) -> ProofResult:
    shape = build_occ(part.solid)
    path = ctx.out_dir / f"{part.name}.step"
    write_step(path, transformed(shape, matrix), part.name)
    diag = diagnose_step(path)
    rel = abs_volume_error_bound(part.solid, tol) / mesh_volume
    proof = step_proof_checks(diag, mesh_volume, rel, bbox, step_bbox_tolerance(tol))
    if not proof.passed:
        raise ProofError(f"{path.name}: read-back proof failed: "
                         f"{', '.join(c.name for c in proof.failed)}.")
    ctx.add_file(path, "mold", "PLA", solid=part.name, proof=proof.as_dict(), kernel="occ")
    return proof


def run(ctx: BuildContext) -> None:
    """Plan, check, build, write and prove the mold; run the assembly proof."""
    d = ctx.design
    tol = d.fabrication.core.chordal_tolerance_mm
    t0 = time.perf_counter()
    paths = required(ctx.outputs.core_paths, "core_paths")
    core_meshes = required(ctx.outputs.core_meshes, "core_meshes")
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
        place = placement_proof(part.name, printed, d.fabrication.printer)
        genus = expected_genus(plan, part)
        proofs: dict[str, ProofResult] = {}
        stl = write_stl(ctx.out_dir / f"{part.name}.stl", printed, part.name)
        proofs["stl"] = prove_file_of_mesh(stl, printed.volume, printed.bbox, genus)
        ctx.add_file(stl, "mold", "PLA", solid=part.name, proof=proofs["stl"].as_dict(),
                     kernel="mesh")
        if "3mf" in ctx.formats:
            f3 = write_3mf(ctx.out_dir / f"{part.name}.3mf",
                           [(part.name, mesh, m, part.material, part.role)])
            proofs["3mf"] = prove_file_of_mesh(f3, printed.volume, printed.bbox, genus)
            ctx.add_file(f3, "mold", "PLA", solid=part.name, proof=proofs["3mf"].as_dict(),
                         kernel="mesh")
        if "step" in ctx.formats:
            proofs["step"] = _step(ctx, part, m, printed.bbox, printed.volume, tol)
        lo, hi = mesh.bbox
        ctx.add_solid(part.name, role=part.role, material=part.material,
                      volume_mm3=mesh.volume, exact_volume_mm3=None, triangles=mesh.triangles,
                      genus=genus, bbox_mm=[list(b) for b in printed.bbox],
                      bbox_design_mm=[list(lo), list(hi)],
                      transform_design_to_print=m.tolist(), placement=place.as_dict(),
                      build_time_mesh_s=t_mesh,
                      checks={fmt: pr.passes() for fmt, pr in proofs.items()},
                      proofs={fmt: pr.as_dict() for fmt, pr in proofs.items()})
        sizes.append(f"{part.name} {place.footprint_mm[0]:.1f} x "
                     f"{place.footprint_mm[1]:.1f} x {place.height_mm:.1f} mm")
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

    legs = ctx.outputs.core_leg_meshes or {}
    if legs:   # standoffs: their feet touch the cavity faces, never run into the mold
        ctx.figures["assembly"]["standoffs"] = standoff_mold_overlap(
            legs, meshes, required(ctx.outputs.core_supports, "core_supports"), tol)
    objects = {**{k: core_meshes[k] for k in sorted(core_meshes)}, **legs, **meshes}
    cores = required(ctx.outputs.core_parts, "core_parts")
    roles = {p.name: (p.material, p.role) for p in [*cores, *parts]}
    roles.update({k: ("PVA", "core standoffs") for k in legs})
    asm = write_3mf(ctx.out_dir / ASSEMBLY,
                    [(k, v, None, *roles.get(k, (None, None))) for k, v in objects.items()],
                    orientation=Y_UP_TO_Z_UP)
    asm_proof = prove_assembly_file(asm, objects, Y_UP_TO_Z_UP)
    ctx.add_file(asm, "assembly (design coordinates turned z-up)", None, proof=asm_proof.as_dict(),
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

"""Build stage: ``strain_layers.dxf`` (strips nested on sheets, placement guides), proved by
reading it back; strip lengths and sheet counts go to ``ctx.figures``, the plan to
``ctx.outputs.strain_plan`` (the report stage renders and proves one SVG per sheet)."""

from __future__ import annotations

import time
from typing import Any

from ..proof.cut_sheets import prove_strain_dxf
from ..strain.dxf_writer import write_strain_dxf
from ..strain.strips import strain_strips
from .context import BuildContext

FILE_NAME = "strain_layers.dxf"


def run(ctx: BuildContext) -> None:
    """Write and prove the strain-layer cut file.

    Raises:
        FieldError: a strip larger than the sheet (exit 2, names the field and size needed).
        ProofError: the file failed its read-back proof.
    """
    t0 = time.perf_counter()
    strips = strain_strips(ctx.design, ctx.layout)
    path = ctx.out_dir / FILE_NAME
    plan = write_strain_dxf(path, ctx.design, strips)
    job = ctx.outputs.figure_job
    # with a worker, it proves the file and renders the sheets from one reading of it while
    # the kernels run; the report stage completes the proof figures (:func:`complete_proof`)
    proof = prove_strain_dxf(path, plan.expected()) if job is None else {}
    rec = ctx.add_file(path, role="strain layers (cut + engrave + placement guides)",
                       material="limited-strain sheet", units="mm", sheets=plan.sheets,
                       proof={"insunits": 4, "audit_clean": True, "outlines_closed": True,
                              **proof})
    ctx.outputs.strain_plan = plan  # the report shows one SVG per sheet of the DXF
    if job is not None:
        job.add_sheets(path, plan)
        ctx.outputs.strain_file = rec
    ctx.figures["strain_strips"] = [
        {"segment": s.segment, "side": s.side, "x0_mm": s.x0_mm, "x1_mm": s.x1_mm,
         "length_mm": round(s.length_mm, 4), "width_mm": s.width_mm,
         "face_s0_mm": round(s.face_s0_mm, 4), "face_s1_mm": round(s.face_s1_mm, 4),
         "mid_length_mm": round(s.mid_length_mm, 4),
         "face_minus_mid_mm": round(s.face_minus_mid_mm, 4)}
        for s in strips]
    ctx.figures["strain_sheets"] = plan.strip_sheets
    ctx.figures["strain_guide_sheets"] = plan.guide_sheets
    ctx.figures["strain_length_max_error_mm"] = proof.get("strip_length_max_error_mm")
    ctx.messages.append(
        f"strain layers: {len(strips)} strips on {plan.strip_sheets} sheet(s) + "
        f"{plan.guide_sheets} guide sheet(s); lengths "
        + ", ".join(f"{s.side[0].upper()}{s.segment} {s.length_mm:.2f}" for s in strips)
        + " mm")
    ctx.timings_s["strain_layers"] = time.perf_counter() - t0


def complete_proof(ctx: BuildContext, proof: dict[str, Any]) -> None:
    """Record the figures of the DXF's read-back proof made in the figure worker (the same
    manifest record and figure this stage fills when it proves the file itself)."""
    rec = ctx.outputs.strain_file
    if rec is None:
        return
    rec["proof"].update(proof)
    ctx.figures["strain_length_max_error_mm"] = proof["strip_length_max_error_mm"]
    ctx.outputs.strain_file = None

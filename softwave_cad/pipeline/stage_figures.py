"""Build stage: start drawing the report's figures and cut-sheet SVGs in a worker process
right after the prediction, so they are drawn while the mesh kernels run; the report stage
collects them (``ctx.artifacts["figure_job"]``)."""

from __future__ import annotations

from ..report import figure_job
from .context import BuildContext
from .stage_strain_layers import FILE_NAME as STRAIN_DXF


def run(ctx: BuildContext) -> None:
    """Start the worker; needs the prediction stage's artifacts (prediction, pressure_map,
    phase_sweep) and, when present, the strain stage's plan."""
    a = ctx.artifacts
    plan = a.get("strain_plan")
    dxf = ctx.out_dir / STRAIN_DXF if plan is not None else None
    job = figure_job.start(ctx.design, ctx.layout, a["prediction"], a["pressure_map"],
                           a["phase_sweep"], ctx.figures, dxf, plan)
    a["figure_job"] = job
    ctx.cleanups.append(job.cancel)

"""Build stage: start drawing the report's figures in a worker process right after the
prediction, so they are drawn while the strain layers and the mesh kernels are made; the strain
stage hands the cut sheets to the same worker, the report stage collects everything
(``ctx.outputs.figure_job``)."""

from __future__ import annotations

from ..report import figure_job
from .context import BuildContext, required


def run(ctx: BuildContext) -> None:
    """Start the worker; needs the prediction stage's outputs (prediction, pressure_map,
    phase_sweep)."""
    o = ctx.outputs
    try:
        job = figure_job.start(ctx.design, ctx.layout, required(o.prediction, "prediction"),
                               required(o.pressure_map, "pressure_map"),
                               required(o.phase_sweep, "phase_sweep"), ctx.figures)
    except OSError as exc:  # no process or semaphore to be had: the report draws them itself
        ctx.messages.append(f"figures drawn in the main process (no worker: {exc})")
        return
    o.figure_job = job
    ctx.cleanups.append(job.cancel)

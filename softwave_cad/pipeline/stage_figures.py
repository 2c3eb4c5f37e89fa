"""Build stage: start drawing the report's figures in a worker process as soon as the
prediction exists, so they are drawn while the strain layers and the mesh kernels are made; the
strain stage hands the cut sheets to the same worker, the report stage collects everything
(``ctx.outputs.figure_job``). The pipeline starts the worker earlier still, before the
fabrication checks (:func:`start`); then this stage has nothing left to do."""

from __future__ import annotations

from typing import Any

from ..design.schema import Design
from ..layout.types import Layout
from ..predict.discrete import Prediction
from ..predict.maps import PhaseSweep, PressureMap
from ..report import figure_job
from .context import BuildContext, required


def start(design: Design, layout: Layout, pred: Prediction, pmap: PressureMap,
          sweep: PhaseSweep, figures: dict[str, Any]) -> figure_job.FigureJob | OSError:
    """The worker drawing the figures, or why none could be started (no process or
    semaphore to be had: the report stage then draws them itself)."""
    try:
        return figure_job.start(design, layout, pred, pmap, sweep, figures)
    except OSError as exc:
        return exc


def run(ctx: BuildContext) -> None:
    """Start the worker unless the pipeline did; needs the prediction stage's outputs
    (prediction, pressure_map, phase_sweep)."""
    o = ctx.outputs
    if o.figure_job is not None:
        return
    job = start(ctx.design, ctx.layout, required(o.prediction, "prediction"),
                required(o.pressure_map, "pressure_map"),
                required(o.phase_sweep, "phase_sweep"), ctx.figures)
    if isinstance(job, OSError):
        ctx.messages.append(f"figures drawn in the main process (no worker: {job})")
        return
    o.figure_job = job
    ctx.cleanups.append(job.cancel)

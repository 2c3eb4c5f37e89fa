"""Build stage: predict the layout's wave, add its figures to the manifest and write
``predicted_wave.csv`` (the `analyze` CSV layout, so the prediction can be re-identified)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis.data_io import read_csv, write_csv
from ..design.schema import Design
from ..foundation.errors import ProofError
from ..layout.types import Layout
from ..predict.discrete import Prediction, predict
from ..predict.maps import PhaseSweep, PressureMap, phase_sweep, pressure_map, working_point
from .context import BuildContext


def predicted(design: Design, layout: Layout) -> tuple[Prediction, PressureMap, PhaseSweep,
                                                      dict[str, Any]]:
    """The prediction, its pressure map and phase sweep, and their manifest figures
    (predicted_twr, amplitude_mm, map_best_*, p_hat_min_deviation_mbar, ...).

    Raises:
        InputError: the predicted wave cannot be identified (a failed ``predicted_twr`` check
            of the same design says so first)."""
    pr = predict(design, layout)
    pmap = pressure_map(design, layout)
    sweep = phase_sweep(design, layout)
    figures: dict[str, Any] = dict(pr.figures())
    b1, b2, btwr = pmap.best()
    figures.update(map_best_p1_hat_mbar=b1, map_best_p2_hat_mbar=b2, map_best_twr=btwr,
                   predicted_twr_theta_max_error=float(np.max(np.abs(
                       sweep.twr - sweep.twr_analytic))))
    wp = working_point(design, layout)
    if wp is not None:
        figures.update(p_hat_min_deviation_mbar=wp[0], min_deviation_mm=wp[1])
    return pr, pmap, sweep, figures


def run(ctx: BuildContext) -> None:
    """Predict (or take what the pipeline predicted before its last checks); figures
    predicted_twr, amplitude_mm, speed_mm_per_cycle, deviation_mm, ...; outputs prediction,
    pressure_map, phase_sweep for the report stage."""
    d, lay, o = ctx.design, ctx.layout, ctx.outputs
    if o.prediction is None or o.pressure_map is None or o.phase_sweep is None \
            or o.prediction_figures is None:
        o.prediction, o.pressure_map, o.phase_sweep, o.prediction_figures = predicted(d, lay)
    pr = o.prediction
    ctx.figures.update(o.prediction_figures)

    path = ctx.out_dir / "predicted_wave.csv"
    write_csv(path, pr.t_s, pr.x_mm, pr.y_mm)
    back = read_csv(path)
    if back.y.shape != pr.y_mm.shape or not np.array_equal(back.y, pr.y_mm) \
            or not np.array_equal(back.x, pr.x_mm) or not np.array_equal(back.t, pr.t_s):
        raise ProofError(f"{path.name}: read-back differs from the predicted wave")
    ctx.add_file(path, role="predicted_wave", material=None,
                 columns="t_s then y (mm) at each x (mm) of the header")

"""Build stage: predict the layout's wave, add its figures to the manifest and write
``predicted_wave.csv`` (the `analyze` CSV layout, so the prediction can be re-identified)."""

from __future__ import annotations

import numpy as np

from ..analysis.data_io import read_csv, write_csv
from ..foundation.errors import ProofError
from ..predict.discrete import predict
from ..predict.maps import phase_sweep, pressure_map, working_point
from .context import BuildContext


def run(ctx: BuildContext) -> None:
    """Predict; figures predicted_twr, amplitude_mm, speed_mm_per_cycle, deviation_mm, ...;
    outputs prediction, pressure_map, phase_sweep for the report stage."""
    d, lay = ctx.design, ctx.layout
    pr = predict(d, lay)
    pmap = pressure_map(d, lay)
    sweep = phase_sweep(d, lay)
    ctx.figures.update(pr.figures())
    b1, b2, btwr = pmap.best()
    ctx.figures.update(map_best_p1_hat_mbar=b1, map_best_p2_hat_mbar=b2, map_best_twr=btwr,
                       predicted_twr_theta_max_error=float(np.max(np.abs(
                           sweep.twr - sweep.twr_analytic))))
    wp = working_point(d, lay)
    if wp is not None:
        ctx.figures.update(p_hat_min_deviation_mbar=wp[0], min_deviation_mm=wp[1])
    ctx.outputs.prediction, ctx.outputs.pressure_map, ctx.outputs.phase_sweep = pr, pmap, sweep

    path = ctx.out_dir / "predicted_wave.csv"
    write_csv(path, pr.t_s, pr.x_mm, pr.y_mm)
    back = read_csv(path)
    if back.y.shape != pr.y_mm.shape or not np.array_equal(back.y, pr.y_mm) \
            or not np.array_equal(back.x, pr.x_mm) or not np.array_equal(back.t, pr.t_s):
        raise ProofError(f"{path.name}: read-back differs from the predicted wave")
    ctx.add_file(path, role="predicted_wave", material=None,
                 columns="t_s then y (mm) at each x (mm) of the header")

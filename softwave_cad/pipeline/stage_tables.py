"""Build stage: `channels.csv`, `pressure_schedule.csv` (one loopable period per cycle, no
repeated end point) and `pressure_ramp_in.csv` (played once before it) (DESIGN-NOTES
section 5)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import ProofError
from ..predict.discrete import design_schedule, discrete_working_point
from ..wave.pressure import ramp_in_table, schedule_table
from ..wave.schedule_of import nominal_pressure_of
from .context import BuildContext

CHANNELS_HEADER = ["network", "index", "x_mm", "y_mm", "side", "ideal_x_mm", "shift_mm"]


def _write_pressures(path: Path, t: NDArray[np.float64], pr: NDArray[np.float64]) -> list[str]:
    """Write t_s, p1_mbar, p2_mbar[, p3_mbar] rows; read back and compare; return the header."""
    header = ["t_s", "p1_mbar", "p2_mbar"] + (["p3_mbar"] if pr.shape[1] == 3 else [])
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for ti, row in zip(t, pr):
            w.writerow([f"{ti:.6f}"] + [f"{v:.4f}" for v in row])
    with path.open(newline="") as f:
        back = list(csv.reader(f))
    vals = np.array(back[1:], dtype=float) if len(back) > 1 else np.zeros((0, len(header)))
    if back[0] != header or vals.shape != (len(t), len(header)) \
            or not np.allclose(vals[:, 0], t, rtol=0, atol=5e-7) \
            or not np.allclose(vals[:, 1:], pr, rtol=0, atol=5e-5):
        raise ProofError(f"{path.name}: read-back differs from the schedule written")
    return header


def run(ctx: BuildContext) -> None:
    """Write the channel table, the inlet schedule and its ramp-in; read them back."""
    d, lay = ctx.design, ctx.layout
    p = ctx.out_dir / "channels.csv"
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CHANNELS_HEADER)
        for c in lay.channels:
            w.writerow([c.network, c.index, f"{c.x_mm:.6f}", f"{c.y_mm:.6f}", c.side,
                        f"{c.ideal_x_mm:.6f}", f"{c.shift_mm:.6f}"])
    with p.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if len(rows) != len(lay.channels):
        raise ProofError(f"{p.name}: read back {len(rows)} rows, wrote {len(lay.channels)}")
    ctx.add_file(p, "channel_layout", None, rows=len(rows))

    a = d.actuation
    sched = design_schedule(d, lay)
    t, pr = schedule_table(sched, a.samples_per_cycle, a.cycles)
    q = ctx.out_dir / "pressure_schedule.csv"
    header = _write_pressures(q, t, pr)
    ctx.add_file(q, "pressure_schedule", None, rows=len(t), columns=header,
                 loop=True, period_s=1.0 / sched.frequency_hz,
                 sample_interval_s=1.0 / (sched.frequency_hz * a.samples_per_cycle))
    if a.ramp_in_cycles > 0:
        tr, prr = ramp_in_table(sched, a.samples_per_cycle, a.ramp_in_cycles)
        r = ctx.out_dir / "pressure_ramp_in.csv"
        _write_pressures(r, tr, prr)
        ctx.add_file(r, "pressure_ramp_in", None, rows=len(tr), columns=header, loop=False,
                     then="pressure_schedule.csv")
    lo, hi = sched.extremes()
    wp = discrete_working_point(d, lay)
    ctx.figures.update({
        "p0_mbar": nominal_pressure_of(d, lay),
        "p_hat_discrete_mbar": wp.p_hat_mbar if wp is not None else None,
        "working_point_criterion": wp.criterion if wp is not None else None,
        "working_point": a.working_point,
        "p1_hat_mbar": sched.p1_hat_mbar, "p2_hat_mbar": sched.p2_hat_mbar,
        "theta_rad": sched.signed_theta, "p3_mbar": sched.p3_mbar,
        "pressure_min_mbar": lo, "pressure_max_mbar": hi,
        "ramp_in_cycles": a.ramp_in_cycles,
    })

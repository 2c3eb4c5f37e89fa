"""Build stage: `channels.csv` and `pressure_schedule.csv` (DESIGN-NOTES section 5)."""

from __future__ import annotations

import csv

from ..foundation.errors import ProofError
from ..wave.pressure import schedule_table
from ..wave.schedule_of import nominal_pressure_of, schedule_of
from .context import BuildContext

CHANNELS_HEADER = ["network", "index", "x_mm", "y_mm", "side", "ideal_x_mm", "shift_mm"]


def run(ctx: BuildContext) -> None:
    """Write the channel table and the inlet schedule; read both back."""
    d, lay = ctx.design, ctx.layout
    p = ctx.out_dir / "channels.csv"
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CHANNELS_HEADER)
        for c in lay.channels:
            w.writerow([c.network, c.index, f"{c.x_mm:.6f}", f"{c.y_mm:.6f}", c.side,
                        f"{c.ideal_x_mm:.6f}", f"{c.shift_mm:.6f}"])
    rows = list(csv.DictReader(p.open()))
    if len(rows) != len(lay.channels):
        raise ProofError(f"{p.name}: read back {len(rows)} rows, wrote {len(lay.channels)}")
    ctx.add_file(p, "channel_layout", None, rows=len(rows))

    sched = schedule_of(d, lay)
    t, pr = schedule_table(sched, d.actuation.samples_per_cycle, d.actuation.cycles)
    header = ["t_s", "p1_mbar", "p2_mbar"] + (["p3_mbar"] if pr.shape[1] == 3 else [])
    q = ctx.out_dir / "pressure_schedule.csv"
    with q.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for ti, row in zip(t, pr):
            w.writerow([f"{ti:.6f}"] + [f"{v:.4f}" for v in row])
    back = list(csv.reader(q.open()))
    if back[0] != header or len(back) != len(t) + 1:
        raise ProofError(f"{q.name}: read-back mismatch")
    ctx.add_file(q, "pressure_schedule", None, rows=len(t), columns=header)
    lo, hi = sched.extremes()
    ctx.figures.update({
        "p0_mbar": nominal_pressure_of(d, lay),
        "p1_hat_mbar": sched.p1_hat_mbar, "p2_hat_mbar": sched.p2_hat_mbar,
        "theta_rad": sched.signed_theta, "p3_mbar": sched.p3_mbar,
        "pressure_min_mbar": lo, "pressure_max_mbar": hi,
    })

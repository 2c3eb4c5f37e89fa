"""PNG plots of a design, its layout and its predicted wave (matplotlib Agg, no global state).

Every function draws one figure of WIDTH_PX x HEIGHT_PX pixels into ``path`` and returns it.
Lengths mm, pressures mbar, time s.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..design.schema import Design
from ..layout.types import Layout
from ..predict.discrete import Prediction
from ..predict.maps import PhaseSweep, PressureMap
from ..wave.body_curve import body_curve
from ..wave.density import shape, wavenumber
from ..wave.locomotion import analytic_twr
from ..wave.pressure import InletSchedule, schedule_table

DPI = 100
WIDTH_PX, HEIGHT_PX = 900, 450
NET_COLOR = {1: "tab:blue", 2: "tab:red", 3: "tab:green"}


def _figure() -> tuple[Figure, Axes]:
    fig = Figure(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig, fig.add_subplot(1, 1, 1)


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=DPI, format="png")
    return path


def plot_densities(design: Design, layout: Layout, path: Path) -> Path:
    """phi1, phi2 (and phi3) with the channel positions and the strain-layer faces."""
    fig, ax = _figure()
    k = wavenumber(design.wave.wavelength_mm)
    length = design.body.length_mm
    x = np.linspace(0.0, length, 1001)
    phi0 = layout.phi0_per_mm
    nets = layout.networks or [1, 2]
    for n in nets:
        ax.plot(x, phi0 * shape(n, k, x), color=NET_COLOR.get(n, "k"), label=f"phi{n}")
    for seg in layout.strain_segments:
        ax.axvspan(seg.x0_mm, seg.x1_mm, color="0.85" if seg.side == "top" else "0.95",
                   zorder=0)
        ax.text(0.5 * (seg.x0_mm + seg.x1_mm), (1.32 if seg.side == "top" else -1.32) * phi0,
                seg.side, ha="center", va="center", fontsize=8, color="0.3")
    for c in layout.channels:
        mk = "^" if c.sign > 0 else ("v" if c.sign < 0 else "x")
        ax.plot(c.x_mm, phi0 * shape(c.network, k, c.x_mm), mk,
                color=NET_COLOR.get(c.network, "k"), ms=5)
        ax.axvline(c.x_mm, color=NET_COLOR.get(c.network, "k"), lw=0.4, alpha=0.5)
    ax.set_xlim(0.0, length)
    ax.set_ylim(-1.6 * phi0 * (np.sqrt(2) if 3 in nets else 1), 1.6 * phi0 *
                (np.sqrt(2) if 3 in nets else 1))
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("channel density phi (1/mm)")
    ax.set_title(f"{layout.rule} layout, {len(layout.channels)} channels: ^ bottom layer "
                 f"(phi > 0), v top layer, x no side; dark bands: top layers", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def plot_precurve(design: Design, layout: Layout, path: Path) -> Path:
    """Mid-surface y0(x), the body faces at +-h/2 and the channels on the mid-surface."""
    fig, ax = _figure()
    pc = body_curve(design)
    h = design.body.height_mm
    x = np.linspace(0.0, design.body.length_mm, 1001)
    ax.plot(x, pc.y(x), "k-", lw=1, label="mid-surface y0")
    for d, name in ((h / 2, "top face"), (-h / 2, "bottom face")):
        pts = pc.offset_points(x, d)
        ax.plot(pts[:, 0], pts[:, 1], "-", color="0.4", lw=1, label=name)
    for c in layout.channels:
        ax.plot(c.x_mm, c.y_mm, "o", color=NET_COLOR.get(c.network, "k"), ms=3)
    for seg in layout.strain_segments:
        xs = np.linspace(seg.x0_mm, seg.x1_mm, 50)
        pts = pc.offset_points(xs, (h / 2 if seg.side == "top" else -h / 2))
        ax.plot(pts[:, 0], pts[:, 1], "-", color="tab:orange", lw=3, alpha=0.7)
    lim = 1.3 * (pc.a0 + h / 2 + 1.0)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(f"body side view (y exaggerated): pre-curve amplitude {pc.a0:.2f} mm; "
                 f"strain layers orange")
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def plot_schedule(design: Design, schedule: InletSchedule, path: Path) -> Path:
    """Inlet pressures over two cycles."""
    fig, ax = _figure()
    t, p = schedule_table(schedule, 200, 2)
    for i in range(p.shape[1]):
        ax.plot(t, p[:, i], color=NET_COLOR[i + 1], label=f"p{i + 1}")
    a = design.actuation
    ax.axhline(a.controller_min_mbar, color="0.5", ls=":", lw=1, label="controller range")
    ax.axhline(a.controller_max_mbar, color="0.5", ls=":", lw=1)
    lo, hi = schedule.extremes()
    ax.set_ylim(min(lo, 0.0) - 0.1 * (hi - lo), hi + 0.15 * (hi - lo))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("pressure (mbar)")
    ax.set_title(f"inlet schedule ({schedule.mode}, theta = {schedule.signed_theta:.3f} rad, "
                 f"f = {schedule.frequency_hz:g} Hz)")
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def plot_wave_map(pred: Prediction, path: Path) -> Path:
    """Predicted y(x, t) (rigid-body terms removed) as a colour map."""
    fig, ax = _figure()
    m = ax.pcolormesh(pred.x_mm, pred.t_s, pred.y_mm, shading="auto", cmap="RdBu_r")
    fig.colorbar(m, ax=ax, label="y (mm)")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("t (s)")
    ax.set_title(f"predicted y(x,t): TWR {pred.twr:.3f} ({pred.direction}), |U+| "
                 f"{pred.fit.u_plus_abs:.2f} mm, |U-| {pred.fit.u_minus_abs:.2f} mm")
    return _save(fig, path)


def plot_pressure_map(pmap: PressureMap, path: Path, grid: PressureMap | None = None) -> Path:
    """TWR and deviation D over (p1_hat, p2_hat) at fixed theta, side by side; ``grid`` (e.g.
    the paper's 11 x 11 points) is marked with dots when given."""
    fig = Figure(figsize=(WIDTH_PX / DPI, HEIGHT_PX / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    for i, (data, label, cmap) in enumerate(((pmap.twr, "TWR", "coolwarm"),
                                             (pmap.deviation_mm, "D (mm)", "viridis"))):
        ax = fig.add_subplot(1, 2, i + 1)
        top = max(float(np.max(data)), 1e-3)  # D of a straight body is round-off only
        cs = ax.contourf(pmap.p2_hat_mbar, pmap.p1_hat_mbar, data,
                         levels=np.linspace(0.0, top * 1.0001, 21), cmap=cmap)
        fig.colorbar(cs, ax=ax, label=label)
        if grid is not None:
            g1, g2 = np.meshgrid(grid.p1_hat_mbar, grid.p2_hat_mbar, indexing="ij")
            ax.plot(g2.ravel(), g1.ravel(), ".", color="0.2", ms=2)
        ax.plot(pmap.p0_mbar, pmap.p0_mbar, "k+", ms=12)
        b1, b2, _ = pmap.best()
        ax.plot(b2, b1, "wx", ms=8)
        ax.set_xlabel("p2_hat (mbar)")
        ax.set_ylabel("p1_hat (mbar)")
        ax.set_title(f"{label}, theta = {pmap.theta_rad:.2f}: + p0, x lowest TWR",
                     fontsize=9)
    return _save(fig, path)


def plot_phase_sweep(sweep: PhaseSweep, path: Path) -> Path:
    """Predicted TWR over theta with `analytic_TWR_vs_phase`, and the crawling distance."""
    fig, ax = _figure()
    ax.plot(sweep.theta_rad, sweep.twr, "o", color="tab:red", label="predicted (layout)")
    th = np.linspace(0.0, np.pi, 200)
    ax.plot(th, analytic_twr(th), "k--", label="analytic TWR(theta)")
    ax.set_xlabel("theta (rad)")
    ax.set_ylabel("TWR")
    ax.set_ylim(-0.02, 1.05)
    ax2 = ax.twinx()
    ax2.plot(sweep.theta_rad, sweep.speed_mm_per_cycle, "s-", color="tab:green", ms=3,
             label="speed")
    ax2.set_ylabel("crawling distance (mm per cycle)", color="tab:green")
    ax.set_title("TWR and crawling speed over the inlet phase theta")
    ax.legend(loc="center left", fontsize=8)
    return _save(fig, path)


def plot_snapshots(pred: Prediction, path: Path) -> Path:
    """Predicted shapes at t = 0, T/4, T/2, 3T/4 with the target A cos(wt - kx) dashed."""
    fig, ax = _figure()
    n = pred.t_s.size - 1
    k = pred.fit.wavenumber_per_mm
    w = 2 * np.pi * pred.fit.frequency_hz
    sgn = 1.0 if pred.schedule.direction == "forward" else -1.0
    for q, col in zip(range(4), ("tab:blue", "tab:orange", "tab:green", "tab:purple")):
        j = q * n // 4
        ax.plot(pred.x_mm, pred.y_mm[j], color=col, label=f"t = {q}/4 T")
        ax.plot(pred.x_mm, pred.target_amplitude_mm * np.cos(w * pred.t_s[j] - sgn * k
                                                             * pred.x_mm),
                "--", color=col, lw=0.8)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title("predicted shapes (solid, rigid-body terms removed) and target wave (dashed)")
    ax.legend(loc="upper right", fontsize=8)
    return _save(fig, path)


def plot_crawling(pred: Prediction, path: Path) -> Path:
    """Contact point x_c(t) (`instantaneous_contact_point_location`) and the lab-frame x of the
    lower-face point at x = 0 (`point_position_lab_frame`) of the equivalent mixed wave."""
    fig, ax = _figure()
    lam = 2 * np.pi / pred.fit.wavenumber_per_mm
    ax.plot(pred.traj_t_s, np.mod(pred.contact_x_mm, lam), ".", ms=2, color="tab:blue",
            label="contact point x_c(t) mod lambda (robot frame)")
    ax.plot(pred.traj_t_s, pred.point_lab_x_mm, color="tab:red",
            label="lab x of lower-face point at x = 0")
    ax.plot(pred.traj_t_s, pred.speed_mm_s * pred.traj_t_s, "k--", lw=0.8,
            label=f"mean speed {pred.speed_mm_s:.3f} mm/s")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("x (mm)")
    ax.set_title(f"crawling: {pred.speed_mm_per_cycle:.3f} mm per cycle (A = "
                 f"{pred.amplitude_equivalent_mm:.2f} mm, theta = "
                 f"{pred.theta_equivalent_rad:.3f} rad equivalent)")
    ax.legend(loc="upper left", fontsize=8)
    return _save(fig, path)

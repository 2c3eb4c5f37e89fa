"""Plots of `analyze` (measured y(x,t), the fitted U+ and U-, the residual) and of `calibrate`
(the regression of the angle per channel on p/E), each as PNG (DPI dots per inch) and SVG.

matplotlib is imported inside the functions (Agg canvas, no pyplot state); every file goes
through :func:`softwave_cad.foundation.files.write_new` (never over a file unless forced).
Lengths mm, time s, angles rad.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..analysis.calibrate import Calibration
from ..analysis.identify import WaveFit
from ..foundation.files import write_new

DPI = 150
SIZE_IN = (8.0, 4.5)
MAX_IMAGE_ROWS = 2000   # frames drawn in an image (longer records are drawn every n-th frame)


def _figure(ncols: int = 1) -> tuple[Any, list[Any]]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415  (heavy)
    from matplotlib.figure import Figure  # noqa: PLC0415

    fig = Figure(figsize=SIZE_IN, dpi=DPI)
    FigureCanvasAgg(fig)
    return fig, [fig.add_subplot(1, ncols, i + 1) for i in range(ncols)]


def _save(fig: Any, out_dir: Path, stem: str, force: bool) -> list[Path]:
    """PNG at DPI and SVG of fig, written as new files ``stem.png`` and ``stem.svg``."""
    fig.tight_layout()
    paths = []
    for fmt in ("png", "svg"):
        buf = io.BytesIO()
        fig.savefig(buf, format=fmt, dpi=DPI)
        paths.append(write_new(Path(out_dir) / f"{stem}.{fmt}", buf.getvalue(), force=force))
    return paths


def _image(ax: Any, fig: Any, t: NDArray[np.float64], x: NDArray[np.float64],
           z: NDArray[np.float64], label: str, cmap: str, symmetric: bool) -> None:
    step = max(1, int(np.ceil(t.size / MAX_IMAGE_ROWS)))
    tt, zz = t[::step], z[::step]
    lim = float(np.nanmax(np.abs(zz))) if np.isfinite(zz).any() else 1.0
    lim = lim if lim > 0 else 1.0
    kw = {"vmin": -lim, "vmax": lim} if symmetric else {}
    order = np.argsort(x, kind="stable")
    mesh = ax.pcolormesh(x[order], tt, zz[:, order], shading="nearest", cmap=cmap,
                         rasterized=True, **kw)
    ax.set_xlabel("position along the body x (mm)")
    ax.set_ylabel("time t (s)")
    fig.colorbar(mesh, ax=ax, label=label)


def plot_wave_fit(fit: WaveFit, t: NDArray[np.float64], x: NDArray[np.float64],
                  y: NDArray[np.float64], out_dir: Path, force: bool = False) -> list[Path]:
    """analysis_measured, analysis_components and analysis_residual (PNG + SVG each)."""
    out_dir = Path(out_dir)
    paths: list[Path] = []

    fig, (ax,) = _figure()
    _image(ax, fig, t, x, y, "deflection y (mm)", "RdBu_r", True)
    ax.set_title("Measured deflection y(x, t)")
    paths += _save(fig, out_dir, "analysis_measured", force)

    fig, (a1, a2) = _figure(2)
    xs = np.linspace(float(np.min(x)), float(np.max(x)), 400)
    k = fit.wavenumber_per_mm
    fwd = np.real(fit.u_plus * np.exp(-1j * k * xs))
    bwd = np.real(fit.u_minus * np.exp(1j * k * xs))
    env = np.abs(fit.u_plus * np.exp(-1j * k * xs) + fit.u_minus * np.exp(1j * k * xs))
    a1.plot(xs, fwd, color="tab:blue", label=f"forward, |U+| = {fit.u_plus_abs:.3g} mm")
    a1.plot(xs, bwd, color="tab:red", label=f"backward, |U-| = {fit.u_minus_abs:.3g} mm")
    a1.plot(xs, env, color="0.4", ls="--", lw=0.8, label="envelope of the sum")
    a1.plot(xs, -env, color="0.4", ls="--", lw=0.8)
    a1.set_xlabel("position along the body x (mm)")
    a1.set_ylabel("deflection at t = 0 (mm)")
    a1.set_title(f"Fitted waves at t = 0 (wave ratio {fit.twr:.3f})")
    a1.legend(fontsize=7, loc="upper right")
    lim = 1.15 * max(fit.u_plus_abs, fit.u_minus_abs, 1e-12)
    for u, color, name in ((fit.u_plus, "tab:blue", "U+"), (fit.u_minus, "tab:red", "U-")):
        a2.annotate("", xy=(u.real, u.imag), xytext=(0.0, 0.0),
                    arrowprops={"arrowstyle": "->", "color": color, "lw": 1.6})
        a2.plot([u.real], [u.imag], "o", color=color, label=name)
    a2.set_xlim(-lim, lim)
    a2.set_ylim(-lim, lim)
    a2.set_aspect("equal")
    a2.axhline(0.0, color="0.8", lw=0.6)
    a2.axvline(0.0, color="0.8", lw=0.6)
    a2.set_xlabel("real part (mm)")
    a2.set_ylabel("imaginary part (mm)")
    a2.set_title("Complex amplitudes")
    a2.legend(fontsize=7)
    paths += _save(fig, out_dir, "analysis_components", force)

    used = np.isin(t, fit.t_used)
    resid = np.full_like(y, np.nan)
    resid[used] = y[used] - fit.model_mm(x)
    fig, (ax,) = _figure()
    _image(ax, fig, t, x, resid, "measured minus model (mm)", "PuOr_r", True)
    ax.set_title(f"Residual of the fit (rms {fit.residual_rms_mm:.3g} mm)")
    paths += _save(fig, out_dir, "analysis_residual", force)
    return paths


def plot_calibration(cal: Calibration, p_mbar: NDArray[np.float64],
                     angle_rad: NDArray[np.float64], out_dir: Path,
                     force: bool = False) -> list[Path]:
    """calibration_regression (PNG + SVG): psi per channel against p/E with both lines."""
    u = np.asarray(p_mbar, dtype=float) / (1e4 * cal.youngs_modulus_mpa)
    psi = np.asarray(angle_rad, dtype=float) / cal.channels
    fig, (ax,) = _figure()
    ax.plot(u, psi, "o", color="0.2", ms=4, label="measured")
    fits = [(cal.positive, u > 0, "tab:blue", "positive pressure")]
    if cal.negative is not None:
        fits.append((cal.negative, u < 0, "tab:red", "negative pressure"))
    for f, sel, color, name in fits:
        uu = np.linspace(0.0, float(u[sel][np.argmax(np.abs(u[sel]))]), 50)
        ax.plot(uu, f.gamma * uu, color=color,
                label=f"{name}: slope {f.gamma:.4g}, R\u00b2 {f.r2:.4f}")
    ax.axhline(0.0, color="0.8", lw=0.6)
    ax.axvline(0.0, color="0.8", lw=0.6)
    ax.set_xlabel("pressure over Young's modulus p/E (dimensionless)")
    ax.set_ylabel("angle per channel (rad)")
    ratio = "" if cal.gamma_ratio is None else f", ratio {cal.gamma_ratio:.3f}"
    ax.set_title(f"Calibration: angle per channel against p/E ({cal.channels} channels{ratio})")
    ax.legend(fontsize=8)
    return _save(fig, Path(out_dir), "calibration_regression", force)

"""Analyze bench: wall time of `identify` (wavenumber and frequency searched) against the
number of frames, 12 positions sampled at 1 kHz with noise, and the accuracy of the
recovered U+, U-, k and f against the synthetic truth. Times in s, lengths in mm."""

from __future__ import annotations

from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.identify import identify, synthetic_wave
from .chart import save_chart
from .timing import loglog_exponent, measure, write_csv

FRAMES = (1_000, 3_000, 10_000, 30_000, 100_000, 300_000)
QUICK_FRAMES = (1_000, 3_000, 10_000)
POSITIONS = 12
RATE_HZ = 1000.0
LENGTH_MM = 280.0
WAVELENGTH_MM = 140.0
CYCLES = 9.0            # periods in every record (f = CYCLES * rate / frames)
U_PLUS, U_MINUS = 1.5 * np.exp(0.3j), 0.4 * np.exp(-1.1j)
NOISE_MM = 0.02
COLUMNS = ("frames", "positions", "median_s", "min_s", "u_plus_error_mm", "u_minus_error_mm",
           "k_rel_error", "f_rel_error")


def record(frames: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(t, x, y, f): a noisy mixed wave of known U+, U- over ``frames`` frames at 1 kHz."""
    t = np.arange(frames) / RATE_HZ
    x = np.linspace(0.0, LENGTH_MM, POSITIONS)
    f = CYCLES * RATE_HZ / frames
    y = synthetic_wave(t, x, U_PLUS, U_MINUS, 2 * np.pi / WAVELENGTH_MM, 2 * np.pi * f)
    y += np.random.default_rng(seed).normal(0.0, NOISE_MM, y.shape)
    return t, x, y, f


def bench_frames(frames: tuple[int, ...], repeat: int = 1) -> list[dict[str, Any]]:
    """One row per record length: identify time and its errors against the truth."""
    rows = []
    for n in frames:
        t, x, y, f = record(n)
        tm = measure(partial(identify, t, x, y), repeat=repeat)
        fit = tm.value
        k = 2 * np.pi / WAVELENGTH_MM
        rows.append({"frames": n, "positions": POSITIONS, "median_s": tm.median_s,
                     "min_s": tm.min_s, "u_plus_error_mm": abs(fit.u_plus - U_PLUS),
                     "u_minus_error_mm": abs(fit.u_minus - U_MINUS),
                     "k_rel_error": abs(fit.wavenumber_per_mm / k - 1),
                     "f_rel_error": abs(fit.frequency_hz / f - 1)})
    return rows


def plot(rows: list[dict[str, Any]], path: Path) -> Path:
    """Time against frames, log-log, with the fitted exponent."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: PLC0415  (heavy)
    from matplotlib.figure import Figure  # noqa: PLC0415

    n = [r["frames"] for r in rows]
    s = [r["median_s"] for r in rows]
    b = loglog_exponent(n, s)[0] if len(rows) >= 2 else float("nan")
    fig = Figure(figsize=(6, 4))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.loglog(n, s, "o-", label=f"identify, k and f searched (n^{b:.2f})")
    ax.set_xlabel(f"frames ({POSITIONS} positions at {RATE_HZ:g} Hz)")
    ax.set_ylabel("median time, s")
    ax.set_title("Analyze time against record length")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return save_chart(fig, path, dpi=150)


def run(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Write analysis.csv and analysis.png; summary with the time exponent."""
    out_dir = Path(out_dir)
    rows = bench_frames(QUICK_FRAMES if quick else FRAMES, repeat=1 if quick else 3)
    write_csv(out_dir / "analysis.csv", rows, COLUMNS)
    plot(rows, out_dir / "analysis.png")
    return {"rows": rows,
            "time_exponent": loglog_exponent([r["frames"] for r in rows],
                                             [r["median_s"] for r in rows])[0],
            "largest_frames": rows[-1]["frames"], "largest_s": rows[-1]["median_s"],
            "max_u_error_mm": max(max(r["u_plus_error_mm"], r["u_minus_error_mm"])
                                  for r in rows),
            "files": ["analysis.csv", "analysis.png"]}

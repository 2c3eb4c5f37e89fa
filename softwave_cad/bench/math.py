"""Math bench: closed-form against numeric channel positions (`discrete_locations`) and the
elliptic against quadrature arc length of the pre-curve (`FiberLength`): time against error.

References are independent of the code under test: positions are checked by integrating
|phi| with composite Gauss-Legendre quadrature split at the zeros of phi; arc lengths by
composite Gauss-Legendre (64 panels x 64 nodes, error ~1e-13 mm) of sqrt(1 + y0'^2).
Lengths in mm, times in s.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.integrate import quad

from ..layout.discrete import numeric_positions, paper_positions, phi0_from_count
from ..wave.density import shape, wavenumber
from ..wave.precurve import PreCurve
from .chart import save_chart
from .timing import measure, write_csv

COLUMNS = ("problem", "method", "setting", "median_s", "max_abs_error_mm")


def gauss_integral(f, a: float, b: float, panels: int = 64, nodes: int = 64) -> float:
    """Composite Gauss-Legendre integral of a vectorised f over [a, b]."""
    t, w = np.polynomial.legendre.leggauss(nodes)
    edges = np.linspace(a, b, panels + 1)
    half = 0.5 * np.diff(edges)
    mid = 0.5 * (edges[:-1] + edges[1:])
    x = mid[:, None] + half[:, None] * t[None, :]
    return float(np.sum(half[:, None] * w[None, :] * f(x)))


def rule_residual(network: int, k: float, phi0: float, xs: np.ndarray) -> float:
    """max_j |int_0^{x_j} |phi| dx - (j - 1/2)| in channels, by quadrature split at the zeros
    of phi (an independent check of any position solver)."""
    lam = 2 * np.pi / k
    zeros_off = lam / 4 if network == 1 else 0.0
    out = 0.0
    for j, x in enumerate(xs, start=1):
        cuts = np.arange(zeros_off, x, lam / 2)
        pts = np.concatenate([[0.0], cuts[cuts > 0], [x]])
        tot = sum(gauss_integral(lambda s: phi0 * np.abs(shape(network, k, s)), a, b, 8, 32)
                  for a, b in zip(pts[:-1], pts[1:]) if b > a)
        out = max(out, abs(tot - (j - 0.5)))
    return out


def bench_positions(length_mm: float = 280.0, wavelength_mm: float = 140.0, count: int = 16,
                    xtols: tuple[float, ...] = (1e-3, 1e-6, 1e-10), repeat: int = 3
                    ) -> list[dict[str, Any]]:
    """Rows: closed form and numeric (per xtol) positions of network 1; error against the
    closed form (numeric) and the rule residual / phi (closed form), mm."""
    k = wavenumber(wavelength_mm)
    phi0 = phi0_from_count(count, k, length_mm)
    cf = measure(lambda: paper_positions(1, k, phi0, length_mm), repeat=repeat, warmup=1)
    x_ref = cf.value
    # residual in channels / peak density -> a position error bound in mm
    res_mm = rule_residual(1, k, phi0, x_ref) / phi0
    rows = [dict(problem="positions", method="closed form", setting="", median_s=cf.median_s,
                 max_abs_error_mm=res_mm)]
    dens = lambda x: phi0 * np.cos(k * x)  # noqa: E731
    for xt in xtols:
        t = measure(lambda: numeric_positions(dens, length_mm, xtol=xt), repeat=repeat)
        err = float(np.max(np.abs(np.asarray(t.value) - x_ref)))
        rows.append(dict(problem="positions", method="quadrature + Brent", setting=f"xtol={xt:g}",
                         median_s=t.median_s, max_abs_error_mm=err))
    return rows


def arc_length_reference(curve: PreCurve, x0: float, x1: float) -> float:
    """Composite Gauss-Legendre length of the pre-curve over [x0, x1], mm."""
    return gauss_integral(lambda x: np.sqrt(1.0 + curve.dy(x) ** 2), x0, x1, 64, 64)


def bench_arc_length(amplitude_mm: float = 2.0, wavelength_mm: float = 140.0,
                     x0: float = 0.0, x1: float = 280.0,
                     quad_tols: tuple[float, ...] = (1e-4, 1e-8, 1e-11),
                     gauss_nodes: tuple[int, ...] = (4, 8, 16, 32), repeat: int = 5
                     ) -> list[dict[str, Any]]:
    """Rows: elliptic closed form, adaptive quadrature (scipy quad at each tolerance) and fixed
    Gauss-Legendre (one panel per half wavelength, n nodes) against the reference, mm."""
    curve = PreCurve(amplitude_mm, wavenumber(wavelength_mm))
    ref = arc_length_reference(curve, x0, x1)
    f = lambda x: np.sqrt(1.0 + curve.dy(x) ** 2)  # noqa: E731
    rows = []
    el = measure(lambda: float(curve.arc_length(x0, x1)), repeat=repeat, warmup=1)
    rows.append(dict(problem="arc length", method="elliptic E(phi, m)", setting="",
                     median_s=el.median_s, max_abs_error_mm=abs(el.value - ref)))
    for tol in quad_tols:
        t = measure(lambda: quad(f, x0, x1, epsabs=tol, epsrel=0, limit=500)[0], repeat=repeat)
        rows.append(dict(problem="arc length", method="adaptive quad", setting=f"epsabs={tol:g}",
                         median_s=t.median_s, max_abs_error_mm=abs(t.value - ref)))
    panels = max(1, int(round(2 * (x1 - x0) / wavelength_mm)))
    for n in gauss_nodes:
        t = measure(lambda: gauss_integral(f, x0, x1, panels, n), repeat=repeat)
        rows.append(dict(problem="arc length", method="Gauss-Legendre", setting=f"n={n}",
                         median_s=t.median_s, max_abs_error_mm=abs(t.value - ref)))
    return rows


def plot(rows: list[dict[str, Any]], path: Path) -> Path:
    """Time against error, one marker set per method, one panel per problem."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    probs = list(dict.fromkeys(r["problem"] for r in rows))
    fig, axes = plt.subplots(1, len(probs), figsize=(4.2 * len(probs), 3.4), squeeze=False)
    for ax, prob in zip(axes[0], probs):
        sub = [r for r in rows if r["problem"] == prob]
        for meth in dict.fromkeys(r["method"] for r in sub):
            pts = [r for r in sub if r["method"] == meth]
            e = [max(r["max_abs_error_mm"], 1e-17) for r in pts]
            ax.loglog([r["median_s"] * 1e3 for r in pts], e, "o-", label=meth)
        ax.set_xlabel("median time, ms")
        ax.set_ylabel("max |error|, mm")
        ax.set_title(prob)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    return save_chart(fig, path)


def run(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Write math.csv and math.png; summary of the closed-form speed-ups."""
    out_dir = Path(out_dir)
    rep = 3 if quick else 7
    rows = bench_positions(repeat=rep) + bench_arc_length(repeat=rep)
    write_csv(out_dir / "math.csv", rows, COLUMNS)
    plot(rows, out_dir / "math.png")
    pos = [r for r in rows if r["problem"] == "positions"]
    arc = [r for r in rows if r["problem"] == "arc length"]
    fine_num = [r for r in pos if r["method"] != "closed form"][-1]
    fine_quad = [r for r in arc if r["method"] == "adaptive quad"][-1]
    return {
        "positions_closed_form_s": pos[0]["median_s"],
        "positions_closed_form_error_mm": pos[0]["max_abs_error_mm"],
        "positions_numeric_s": fine_num["median_s"],
        "positions_numeric_error_mm": fine_num["max_abs_error_mm"],
        "positions_speedup": fine_num["median_s"] / pos[0]["median_s"],
        "arc_elliptic_s": arc[0]["median_s"],
        "arc_elliptic_error_mm": arc[0]["max_abs_error_mm"],
        "arc_quad_s": fine_quad["median_s"],
        "arc_quad_error_mm": fine_quad["max_abs_error_mm"],
        "files": ["math.csv", "math.png"],
    }

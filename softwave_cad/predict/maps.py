"""Maps like the paper's identification figures, from the discrete-layout prediction.

TWR and deviation D over an 11 x 11 grid of p1_hat, p2_hat at theta = pi/2 (range around p0),
and TWR over theta with the analytic curve `analytic_TWR_vs_phase` beside it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..design.schema import Design
from ..layout.types import Layout
from ..wave.locomotion import analytic_twr
from ..wave.locomotion import twr as twr_of
from ..wave.schedule_of import nominal_pressure_of
from .discrete import design_schedule, discrete_working_point, first_harmonic, predict


@dataclass(frozen=True)
class PressureMap:
    """twr[i, j], deviation_mm[i, j], amplitude_mm[i, j] at p1_hat[i], p2_hat[j] (mbar)."""

    p1_hat_mbar: NDArray[np.float64]
    p2_hat_mbar: NDArray[np.float64]
    twr: NDArray[np.float64]
    deviation_mm: NDArray[np.float64]
    amplitude_mm: NDArray[np.float64]
    theta_rad: float
    p0_mbar: float

    def best(self) -> tuple[float, float, float]:
        """(p1_hat, p2_hat, twr) of the grid point with the lowest TWR; TWR is constant along
        rays p1/p2 = const, so ties (within 1e-6) go to the least D, then the point nearest
        p0."""
        n1, n2 = self.twr.shape
        i1, i2 = np.meshgrid(np.arange(n1), np.arange(n2), indexing="ij")
        dist = np.abs(self.p1_hat_mbar[i1] - self.p0_mbar) + np.abs(self.p2_hat_mbar[i2]
                                                                    - self.p0_mbar)
        order = np.lexsort((dist.ravel(), np.round(self.deviation_mm.ravel(), 6),
                            np.round(self.twr.ravel(), 6)))
        i, j = np.unravel_index(int(order[0]), self.twr.shape)
        return float(self.p1_hat_mbar[i]), float(self.p2_hat_mbar[j]), float(self.twr[i, j])


@dataclass(frozen=True)
class PhaseSweep:
    theta_rad: NDArray[np.float64]
    twr: NDArray[np.float64]
    twr_analytic: NDArray[np.float64]
    speed_mm_per_cycle: NDArray[np.float64]


def pressure_map(design: Design, layout: Layout, lo: float = 0.6, hi: float = 1.2,
                 n: int = 11, theta_rad: float = np.pi / 2) -> PressureMap:
    """Predicted TWR, D and amplitude over p_hat in [lo, hi] p0 (n x n grid) at theta.

    y(x,t) is affine in (p1_hat, p2_hat) (the effective pressures are p_hat times a fixed
    waveform in every mode) and the identification at fixed k, f is linear in y, so U+-, d1
    are affine in (p1_hat, p2_hat): three identifications give the whole grid exactly.
    """
    p0 = nominal_pressure_of(design, layout)
    p = np.linspace(lo, hi, n) * p0

    def coeffs(p1: float, p2: float) -> NDArray[np.float64]:
        return first_harmonic(predict(design, layout, p1_hat_mbar=p1, p2_hat_mbar=p2,
                                       theta_rad=theta_rad, trajectory_cycles=1))

    c0 = coeffs(0.0, 0.0)
    c1 = coeffs(p0, 0.0) - c0
    c2 = coeffs(0.0, p0) - c0
    r1, r2 = p[:, None, None] / p0, p[None, :, None] / p0
    c = c0 + r1 * c1 + r2 * c2                  # (n, n, 6)
    up = np.hypot(c[..., 0], c[..., 1])
    um = np.hypot(c[..., 2], c[..., 3])
    with np.errstate(invalid="ignore", divide="ignore"):
        twr = np.where(up + um > 0, twr_of(up, um), 1.0)
    dev = np.hypot(c[..., 4], c[..., 5])
    return PressureMap(p, p.copy(), twr, dev, up + um, theta_rad, p0)


def phase_sweep(design: Design, layout: Layout, n: int = 19) -> PhaseSweep:
    """Predicted TWR and speed over theta in [0, pi] (n points) at the written p_hat, with
    the analytic TWR."""
    th = np.linspace(0.0, np.pi, n)
    twr = np.empty(n)
    spd = np.empty(n)
    s = design_schedule(design, layout)
    for i, t in enumerate(th):
        pr = predict(design, layout, p1_hat_mbar=s.p1_hat_mbar, p2_hat_mbar=s.p2_hat_mbar,
                     theta_rad=float(t), trajectory_cycles=1)
        twr[i], spd[i] = pr.twr, pr.speed_mm_per_cycle
    return PhaseSweep(th, twr, analytic_twr(th), spd)


def working_point(design: Design, layout: Layout,
                  theta_rad: float = np.pi / 2) -> tuple[float, float] | None:
    """Common p1_hat = p2_hat (mbar) with the least deviation D, and that D (mm); None when
    the body is straight (D does not depend on p_hat). See :func:`discrete_working_point`."""
    if design.actuation.mode != "precurved":
        return None
    wp = discrete_working_point(design, layout, theta_rad)
    return None if wp is None else (wp.p_hat_mbar, wp.deviation_mm)

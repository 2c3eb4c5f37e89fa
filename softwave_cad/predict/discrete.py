"""Wave the built (discrete) layout makes, and what it is worth.

Each channel k (network n_k, sign s_k, at x_k) is a slope kink of -gamma s_k p_n(t) / E at x_k
(`d2ydx2` with phi = sum_k s_k delta(x - x_k): phi > 0 and p > 0 give y'' < 0), with p the
gamma-weighted pressure of :meth:`InletSchedule.effective` (negative gauge pressure divided by
gamma+/gamma-); a channel with an undefined side (sign 0, at a zero of phi) bends nothing.
Integrated twice and added to the pre-curve y0(x):

    y_raw(x, t) = y0(x) - (gamma / E) sum_k s_k p_{n_k}(t) (x - x_k)_+     (y_raw - y0 = 0 at x = 0)

The beam is free, so its offset and tilt a(t) + b(t) x are not set by the model; they are the
nuisance terms of the SI identification (:func:`~softwave_cad.analysis.identify.identify`),
which are fitted, reported (``rigid_*``) and removed from the displayed shape ``y_mm``.
Lengths mm, pressures mbar, time s.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from ..analysis.identify import WaveFit, identify
from ..design.schema import Design
from ..foundation.errors import InputError
from ..foundation.tolerances import TOL
from ..layout.types import Layout
from ..wave.body_curve import body_curve
from ..wave.density import wavenumber
from ..wave.locomotion import average_velocity, contact_point_x, point_position_lab_x
from ..wave.pressure import MBAR_PER_MPA, InletSchedule
from ..wave.schedule_of import nominal_pressure_of, schedule_of

FRAMES_PER_CYCLE = 48


@dataclass(frozen=True)
class Prediction:
    """Predicted wave of a layout under one inlet schedule (mm, s, mbar)."""

    schedule: InletSchedule
    p0_mbar: float
    target_amplitude_mm: float
    t_s: NDArray[np.float64] = field(repr=False)
    x_mm: NDArray[np.float64] = field(repr=False)
    y_raw_mm: NDArray[np.float64] = field(repr=False)   # (n_t, n_x), gauge y - y0 = 0 at x=0
    y_mm: NDArray[np.float64] = field(repr=False)       # y_raw minus the fitted a(t) + b(t) x
    fit: WaveFit = field(repr=False)
    speed_mm_s: float
    speed_mm_per_cycle: float
    theta_equivalent_rad: float     # theta of the mixed wave with the same |U+|, |U-|
    amplitude_equivalent_mm: float  # A of that mixed wave, sqrt(|U+|^2 + |U-|^2)
    traj_t_s: NDArray[np.float64] = field(repr=False)
    contact_x_mm: NDArray[np.float64] = field(repr=False)    # x_c(t) in the robot frame
    point_lab_x_mm: NDArray[np.float64] = field(repr=False)  # lab x of the lower-face point x=0

    @property
    def twr(self) -> float:
        return self.fit.twr

    @property
    def direction(self) -> str:
        return self.fit.direction

    @property
    def u_plus(self) -> complex:
        return self.fit.u_plus

    @property
    def u_minus(self) -> complex:
        return self.fit.u_minus

    @property
    def amplitude_mm(self) -> float:
        """Peak of the predicted first-harmonic envelope, |U+| + |U-|."""
        return self.fit.amplitude_mm

    @property
    def deviation_mm(self) -> float:
        return self.fit.deviation_mm

    def figures(self) -> dict[str, Any]:
        """Scalars for the build manifest."""
        f = self.fit
        return {
            "predicted_twr": f.twr,
            "predicted_direction": f.direction,
            "amplitude_mm": f.amplitude_mm,
            "target_amplitude_mm": self.target_amplitude_mm,
            "u_plus_abs_mm": f.u_plus_abs,
            "u_minus_abs_mm": f.u_minus_abs,
            "deviation_mm": f.deviation_mm,
            "speed_mm_per_cycle": self.speed_mm_per_cycle,
            "speed_mm_s": self.speed_mm_s,
            "fit_residual_rms_mm": f.residual_rms_mm,
            "fit_nx": f.nx,
            "rigid_offset_std_mm": float(np.std(f.rigid_offset_mm)),
            "rigid_slope_std": float(np.std(f.rigid_slope)),
            "p0_mbar": self.p0_mbar,
            "p1_hat_mbar": self.schedule.p1_hat_mbar,
            "p2_hat_mbar": self.schedule.p2_hat_mbar,
            "theta_rad": self.schedule.theta_rad,
        }


def kink_matrix(layout: Layout, x: NDArray[np.float64],
                networks: tuple[int, ...]) -> NDArray[np.float64]:
    """G[i, :] = sum over channels of networks[i] of s_k (x - x_k)_+, shape (n_net, n_x), mm."""
    g = np.zeros((len(networks), x.size))
    for i, n in enumerate(networks):
        for c in layout.network(n):
            g[i] += c.sign * np.maximum(x - c.x_mm, 0.0)
    return g


def deflection(design: Design, layout: Layout, schedule: InletSchedule,
               t: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    """y_raw(x, t) of the discrete layout (see module docstring), shape (n_t, n_x), mm."""
    p = schedule.effective(t)                        # (n_t, 2 or 3), mbar
    nets = (1, 2, 3)[: p.shape[1]]
    g = kink_matrix(layout, x, nets)
    scale = design.actuation.gamma / (design.body.youngs_modulus_mpa * MBAR_PER_MPA)
    y0 = body_curve(design).y(x)
    return y0[None, :] - scale * (p @ g)


def schedule_for(design: Design, layout: Layout, p1_hat_mbar: float | None = None,
                 p2_hat_mbar: float | None = None,
                 theta_rad: float | None = None) -> InletSchedule:
    """The design's schedule (:func:`design_schedule`) with optional overrides of p1_hat,
    p2_hat and theta; with both p_hat given, the continuous schedule is the base (p3 = p0)."""
    both = p1_hat_mbar is not None and p2_hat_mbar is not None
    s = schedule_of(design, layout) if both else design_schedule(design, layout)
    upd: dict[str, Any] = {}
    if p1_hat_mbar is not None:
        upd["p1_hat_mbar"] = p1_hat_mbar
    if p2_hat_mbar is not None:
        upd["p2_hat_mbar"] = p2_hat_mbar
    if theta_rad is not None:
        upd["theta_rad"] = theta_rad
    return dataclasses.replace(s, **upd) if upd else s


@dataclass(frozen=True)
class WorkingPoint:
    """Common p1_hat = p2_hat (mbar) at which the discrete layout makes the designed wave.

    ``criterion`` is "amplitude" (straight body: first-harmonic amplitude |U+| + |U-| = A)
    or "least_deviation" (pre-curved body: least D); amplitude and D (mm) at that point.
    """

    p_hat_mbar: float
    criterion: str
    amplitude_mm: float
    deviation_mm: float


def first_harmonic(pr: Prediction) -> NDArray[np.float64]:
    """[Re U+, Im U+, Re U-, Im U-, d1^c, d1^s] of a prediction's identification, mm."""
    f = pr.fit
    return np.array([f.u_plus.real, f.u_plus.imag, f.u_minus.real, f.u_minus.imag,
                     f.q_cos[0, -1], f.q_sin[0, -1]])


def _amplitude(c: NDArray[np.float64]) -> float:
    return float(np.hypot(c[0], c[1]) + np.hypot(c[2], c[3]))


def discrete_working_point(design: Design, layout: Layout,
                           theta_rad: float | None = None) -> WorkingPoint | None:
    """Working point of the discrete layout at theta (default the design's), or None when
    there is none; memoised per (design, layout, theta): checks, tables, prediction and
    report all ask for it and both inputs are frozen."""
    return _working_point(design, layout, theta_rad)


@lru_cache(maxsize=32)
def _working_point(design: Design, layout: Layout,
                   theta_rad: float | None = None) -> WorkingPoint | None:
    """The working point, or None (amplitude A unreachable, or D independent of p_hat).

    y is affine in a common p_hat (effective pressures are p_hat times a fixed waveform) and
    the identification is linear in y, so c(r) = c0 + r c1 with r = p_hat / p0 from two
    identifications. Pre-curved: D = |d1(r)| is least at the closed-form 1-D least squares r.
    Straight: |U+(r)| + |U-(r)| is convex in r and below A at r = 0, so it crosses A once on
    r > 0 (brentq on a doubling bracket).
    """
    th = design.actuation.theta_rad if theta_rad is None else theta_rad
    p0 = nominal_pressure_of(design, layout)

    def coeffs(p: float) -> NDArray[np.float64]:
        return first_harmonic(predict(design, layout, p1_hat_mbar=p, p2_hat_mbar=p,
                                      theta_rad=th, trajectory_cycles=1))

    c0 = coeffs(0.0)
    c1 = coeffs(p0) - c0
    if design.actuation.mode == "precurved":
        d0, sl = c0[4:], c1[4:]
        if not float(np.dot(sl, sl)) > 0:
            return None
        r = -float(np.dot(d0, sl) / np.dot(sl, sl))
        crit = "least_deviation"
    else:
        target = design.wave.amplitude_mm
        if _amplitude(c0) >= target or not _amplitude(c1) > 0:
            return None
        hi = 1.0
        while _amplitude(c0 + hi * c1) < target:
            hi *= 2.0
        r = brentq(lambda q: _amplitude(c0 + q * c1) - target, 0.0, hi,
                   xtol=TOL.solver_xtol_mm, rtol=4 * np.finfo(float).eps)
        crit = "amplitude"
    c = c0 + r * c1
    return WorkingPoint(r * p0, crit, _amplitude(c), float(np.hypot(c[4], c[5])))


def design_schedule(design: Design, layout: Layout) -> InletSchedule:
    """The schedule ``build`` writes: explicit p1_hat/p2_hat win; else actuation.working_point
    "discrete" (default) takes the :func:`discrete_working_point` (p0 when there is none),
    "continuous" takes p0."""
    a = design.actuation
    if a.working_point == "continuous" or (a.p1_hat_mbar is not None
                                           and a.p2_hat_mbar is not None):
        return schedule_of(design, layout)
    wp = discrete_working_point(design, layout)
    return schedule_of(design, layout, wp.p_hat_mbar if wp is not None else None)


def sample_grid(design: Design, frames_per_cycle: int = FRAMES_PER_CYCLE,
                dx_mm: float = 1.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """One full cycle (end point included) and x every ~dx_mm over [0, l] (at most 2001)."""
    period = 1.0 / design.wave.frequency_hz
    t = np.linspace(0.0, period, frames_per_cycle + 1)
    length = design.body.length_mm
    n = int(min(max(np.ceil(length / dx_mm), 40), 2000)) + 1
    return t, np.linspace(0.0, length, n)


def equivalent_mixed_wave(u_plus_abs: float, u_minus_abs: float) -> tuple[float, float]:
    """(A, theta) of A(cos kx sin(wt+theta) + sin kx sin wt) with the same |U+|, |U-|:
    |U+-| = A sqrt((1 +- sin theta)/2), theta in [-pi/2, pi/2]."""
    a2 = u_plus_abs**2 + u_minus_abs**2
    if a2 == 0:
        return 0.0, 0.0
    s = (u_plus_abs**2 - u_minus_abs**2) / a2
    return float(np.sqrt(a2)), float(np.arcsin(np.clip(s, -1.0, 1.0)))


def _identify_predicted(t: NDArray[np.float64], x: NDArray[np.float64],
                        y: NDArray[np.float64], f: float, k: float) -> WaveFit:
    """The SI fit with N_x = 4, N_t = 3; on a body much shorter than a wavelength the higher
    spatial harmonics are not separable (ill-conditioned), so N_x steps down (reported)."""
    for nx in (4, 3, 2):
        try:
            return identify(t, x, y, frequency_hz=f, wavenumber_per_mm=k, nx=nx)
        except InputError:
            continue
    return identify(t, x, y, frequency_hz=f, wavenumber_per_mm=k, nx=1)


def predict(design: Design, layout: Layout, *, p1_hat_mbar: float | None = None,
            p2_hat_mbar: float | None = None, theta_rad: float | None = None,
            frames_per_cycle: int = FRAMES_PER_CYCLE, trajectory_cycles: int = 3) -> Prediction:
    """Predict the wave of ``layout`` and identify it like a measurement (k, f of the design).

    Crawling: `instantaneous_robot_velocity` / `average_velocity` of the equivalent mixed wave
    (A, theta) on a body of height h; for a pure traveling wave pi A h k mm per cycle.
    """
    sched = schedule_for(design, layout, p1_hat_mbar, p2_hat_mbar, theta_rad)
    t, x = sample_grid(design, frames_per_cycle)
    y_raw = deflection(design, layout, sched, t, x)
    k = wavenumber(design.wave.wavelength_mm)
    f = design.wave.frequency_hz
    fit = _identify_predicted(t, x, y_raw, f, k)
    y = y_raw - fit.rigid_offset_mm[:, None] - fit.rigid_slope[:, None] * x[None, :]
    a_eq, th_eq = equivalent_mixed_wave(fit.u_plus_abs, fit.u_minus_abs)
    w = 2.0 * np.pi * f
    h = design.body.height_mm
    # a standing wave (cos theta rounds to 1) crawls 0; K(m -> 1) would overflow
    v = 0.0 if abs(np.cos(th_eq)) >= 1.0 else average_velocity(a_eq, h, k, w, th_eq)
    tt = np.linspace(0.0, trajectory_cycles / f, 60 * trajectory_cycles + 1)
    xc = contact_point_x(tt, k, w, th_eq) if th_eq != 0 else np.zeros_like(tt)
    lab = point_position_lab_x(0.0, tt, a_eq, h, k, w) * (1.0 if th_eq >= 0 else -1.0)
    return Prediction(
        schedule=sched, p0_mbar=nominal_pressure_of(design, layout),
        target_amplitude_mm=design.wave.amplitude_mm, t_s=t, x_mm=x, y_raw_mm=y_raw, y_mm=y,
        fit=fit, speed_mm_s=float(v), speed_mm_per_cycle=float(v / f),
        theta_equivalent_rad=th_eq, amplitude_equivalent_mm=a_eq,
        traj_t_s=tt, contact_x_mm=np.asarray(xc), point_lab_x_mm=np.asarray(lab),
    )

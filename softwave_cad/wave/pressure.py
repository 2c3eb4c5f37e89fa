"""Nominal pressure p0 and inlet schedules (`p1p2_straight`, `PressureCompensation`,
`p1p2_positive`, `ThirdChannel`, `p1p2_straight_general_wave`,
`p1p2_precurved_general_wave`). Pressures in mbar, time in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..foundation.errors import InputError

MBAR_PER_MPA = 1.0e4


def nominal_pressure_mbar(amplitude_mm: float, k: float, phi0_per_mm: float, gamma: float,
                          youngs_modulus_mpa: float) -> float:
    """p0 = E A k^2 / (phi0 gamma), mbar."""
    return youngs_modulus_mpa * MBAR_PER_MPA * amplitude_mm * k**2 / (phi0_per_mm * gamma)


def auxiliary_pressure_mbar(p0_mbar: float) -> float:
    """Constant p3 of the auxiliary network when phi3 = -phi0 (sin kx + cos kx): p3 = p0."""
    return p0_mbar


@dataclass(frozen=True)
class InletSchedule:
    """General two-inlet schedule with optional auxiliary third inlet.

    p1 = p1_hat (sin(w t + theta') + bias), p2 = p2_hat (sin(w t) + bias), theta' = +/-theta
    for forward/backward, bias 1 for positive-only modes; negative parts of the straight mode
    are scaled by gamma_ratio (`PressureCompensation`).
    """

    mode: str
    p1_hat_mbar: float
    p2_hat_mbar: float
    theta_rad: float
    frequency_hz: float
    direction: str = "forward"
    gamma_ratio: float = 1.0
    p3_mbar: float | None = None

    @property
    def signed_theta(self) -> float:
        """Phase actually applied: theta forward, -theta backward (wave reversal)."""
        return self.theta_rad if self.direction == "forward" else -self.theta_rad

    def pressures(self, t: ArrayLike) -> NDArray[np.float64]:
        """Inlet pressures at times t (s): array (n, 2) or (n, 3) with the auxiliary inlet."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        w = 2.0 * np.pi * self.frequency_hz
        s1 = np.sin(w * t + self.signed_theta)
        s2 = np.sin(w * t)
        if self.mode == "straight":
            p1 = self.p1_hat_mbar * np.where(s1 < 0, self.gamma_ratio * s1, s1)
            p2 = self.p2_hat_mbar * np.where(s2 < 0, self.gamma_ratio * s2, s2)
        else:
            p1 = self.p1_hat_mbar * (s1 + 1.0)
            p2 = self.p2_hat_mbar * (s2 + 1.0)
        cols = [p1, p2]
        if self.mode == "auxiliary":
            cols.append(np.full_like(t, self.p3_mbar if self.p3_mbar is not None else 0.0))
        return np.stack(cols, axis=1)

    def effective(self, t: ArrayLike) -> NDArray[np.float64]:
        """gamma-weighted pressures gamma(p) p / gamma+ (negative side divided by the ratio),
        i.e. what the beam responds to; same shape as :meth:`pressures`."""
        p = self.pressures(t)
        return np.where(p < 0, p / self.gamma_ratio, p)

    def extremes(self) -> tuple[float, float]:
        """(min, max) of every inlet over a cycle, mbar (closed form of the sinusoids)."""
        if self.mode == "straight":
            lo = -self.gamma_ratio * max(self.p1_hat_mbar, self.p2_hat_mbar)
            hi = max(self.p1_hat_mbar, self.p2_hat_mbar)
            return lo, hi
        lo = 0.0
        hi = 2.0 * max(self.p1_hat_mbar, self.p2_hat_mbar)
        if self.mode == "auxiliary" and self.p3_mbar is not None:
            lo, hi = min(lo, self.p3_mbar), max(hi, self.p3_mbar)
        return lo, hi


def schedule_table(schedule: InletSchedule, samples_per_cycle: int,
                   cycles: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Times (s) and pressures over whole cycles, end point excluded: t_i = i T / n for
    i < n cycles, so a controller looping the table never plays one phase twice."""
    period = 1.0 / schedule.frequency_hz
    n = samples_per_cycle * cycles
    t: NDArray[np.float64] = np.arange(n, dtype=np.float64) * (period / samples_per_cycle)
    return t, schedule.pressures(t)


def ramp_weight(t: ArrayLike, ramp_s: float) -> NDArray[np.float64]:
    """Smooth start w(t) = sin^2(pi t / (2 T_r)) on [0, T_r], 1 after: w(0) = 0, w(T_r) = 1,
    w' = 0 at both ends (no pressure step, no slope step)."""
    t = np.asarray(t, dtype=float)
    return np.where(t >= ramp_s, 1.0, np.sin(0.5 * np.pi * np.clip(t, 0.0, ramp_s)
                                             / ramp_s) ** 2)


def ramp_in_table(schedule: InletSchedule, samples_per_cycle: int,
                  ramp_cycles: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ramp-in played once before the looped schedule: w(t) times the schedule's
    pressures (every inlet from 0 mbar, the body at rest, to full), over ramp_cycles whole
    periods, end point excluded: its next sample is the schedule's first row."""
    if ramp_cycles < 1:
        raise InputError(f"Argument `ramp_cycles` has to be >= 1, not {ramp_cycles}.")
    period = 1.0 / schedule.frequency_hz
    t: NDArray[np.float64] = (np.arange(samples_per_cycle * ramp_cycles, dtype=np.float64)
                              * (period / samples_per_cycle))
    return t, ramp_weight(t, ramp_cycles * period)[:, None] * schedule.pressures(t)

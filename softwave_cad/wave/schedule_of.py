"""The inlet schedule a design asks for (defaults p1_hat = p2_hat = p0)."""

from __future__ import annotations

from typing import Protocol

from ..design.schema import Design
from .density import wavenumber
from .pressure import InletSchedule, auxiliary_pressure_mbar, nominal_pressure_mbar


class LayoutDensity(Protocol):
    """What a schedule needs of a layout (``layout.types.Layout`` has it; wave sits below
    layout, so it names the attribute, not the class)."""

    @property
    def phi0_per_mm(self) -> float:
        """Channel density scale phi0 of the layout (channels per mm)."""
        ...


def nominal_pressure_of(design: Design, layout: LayoutDensity) -> float:
    """p0 = E A k^2 / (phi0 gamma) of the design's layout density, mbar."""
    k = wavenumber(design.wave.wavelength_mm)
    return nominal_pressure_mbar(design.wave.amplitude_mm, k, layout.phi0_per_mm,
                                 design.actuation.gamma, design.body.youngs_modulus_mpa)


def schedule_of(design: Design, layout: LayoutDensity) -> InletSchedule:
    """InletSchedule of the design: mode, p_hat (default p0), theta, direction, ratio."""
    a = design.actuation
    p0 = nominal_pressure_of(design, layout)
    return InletSchedule(
        mode=a.mode,
        p1_hat_mbar=a.p1_hat_mbar if a.p1_hat_mbar is not None else p0,
        p2_hat_mbar=a.p2_hat_mbar if a.p2_hat_mbar is not None else p0,
        theta_rad=a.theta_rad,
        frequency_hz=design.wave.frequency_hz,
        direction=design.wave.direction,
        gamma_ratio=a.gamma_ratio if a.mode == "straight" else 1.0,
        p3_mbar=auxiliary_pressure_mbar(p0) if a.mode == "auxiliary" else None,
    )

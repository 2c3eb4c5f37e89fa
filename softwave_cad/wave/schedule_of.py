"""The inlet schedule a design asks for: explicit p1_hat/p2_hat win, else a given common
p_hat (the discrete working point, see :mod:`softwave_cad.predict.discrete`), else p0."""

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


def schedule_of(design: Design, layout: LayoutDensity,
                p_hat_mbar: float | None = None) -> InletSchedule:
    """InletSchedule of the design: mode, p_hat, theta, direction, ratio.

    p1_hat/p2_hat: the design's explicit fields, else ``p_hat_mbar`` (mbar), else p0. The
    auxiliary p3 equals that common p_hat (it cancels the static part of p1 + p2).
    """
    a = design.actuation
    common = p_hat_mbar if p_hat_mbar is not None else nominal_pressure_of(design, layout)
    return InletSchedule(
        mode=a.mode,
        p1_hat_mbar=a.p1_hat_mbar if a.p1_hat_mbar is not None else common,
        p2_hat_mbar=a.p2_hat_mbar if a.p2_hat_mbar is not None else common,
        theta_rad=a.theta_rad,
        frequency_hz=design.wave.frequency_hz,
        direction=design.wave.direction,
        gamma_ratio=a.gamma_ratio if a.mode == "straight" else 1.0,
        p3_mbar=auxiliary_pressure_mbar(common) if a.mode == "auxiliary" else None,
    )

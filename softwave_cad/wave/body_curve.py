"""The body's mid-surface curve a design implies."""

from __future__ import annotations

from ..design.schema import Design
from .density import wavenumber
from .precurve import PreCurve


def body_curve(design: Design) -> PreCurve:
    """Mid-surface y0(x): the pre-curve (`PreCurveShape`) in precurved mode, flat otherwise."""
    amp = design.wave.amplitude_mm if design.actuation.mode == "precurved" else 0.0
    return PreCurve(amp, wavenumber(design.wave.wavelength_mm))

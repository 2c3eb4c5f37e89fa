"""What the OCC kernel cannot sweep or fuse, refused before any kernel runs (one home for the
STEP refusals: the routing checks report them, the cores stage raises them for the formats
of the build). Pure numpy; lengths in mm.

- ``comb_step``: on a pre-curved body each comb finger meets its lane as two equal-radius
  tubes with crossing axes whose surfaces touch tangentially at two points; OCC's fuse of such
  junctions on the pre-curve's spline faces gives invalid solids (measured).
- ``teardrop_step``: OCC sweeps only twist-free frames; a teardrop whose tip is kept up on a
  non-planar path twists (more than ``TOL.twist_rad``).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..foundation.results import CheckResult, check
from ..foundation.tolerances import TOL
from ..geometry.path import Path
from ..geometry.sweep import TEARDROP_TIP, Sweep, tip_twist
from .lanes import routing_frame

GROUP = "routing"

COMB_STEP_DETAIL = (
    "STEP of comb cores on a pre-curved body is refused: each finger meets its lane as two "
    "equal-radius tubes with crossing axes, whose surfaces touch tangentially at two points, "
    "and OCC's fuse of such junctions on the pre-curve's spline faces gives invalid solids "
    "(measured). Write STL/3MF, or use channels.topology = \"serpentine\".")


def _teardrop_detail(twist_rad: float) -> str:
    return (f"the teardrop's tip frame twists by {np.degrees(twist_rad):.3g} deg along the "
            "core (tip kept up on a non-planar path); OCC sweeps only twist-free frames. "
            "Write STL/3MF, or use fabrication.core.profile = \"circle\".")


def step_refusals(design: Design, paths: dict[int, Path],
                  formats: Iterable[str]) -> list[CheckResult]:
    """``comb_step`` (a comb on a pre-curved body; passes unless ``formats`` holds "step")
    and ``teardrop_step`` (a teardrop core, when ``formats`` holds "step")."""
    step = "step" in tuple(formats)
    out = []
    if design.channels.topology == "comb" and np.isfinite(
            routing_frame(design).curve.min_radius_mm()):
        out.append(CheckResult("comb_step", not step, "step" if step else "no step", "no step",
                               "==", "", COMB_STEP_DETAIL if step else "", GROUP))
    if step and design.fabrication.core.profile == "teardrop":
        r = design.channels.radius_mm
        tw = max(tip_twist(Sweep(p, r, "teardrop", TEARDROP_TIP)) for p in paths.values())
        out.append(check("teardrop_step", float(np.degrees(tw)), "<=",
                         float(np.degrees(TOL.twist_rad)), "deg", _teardrop_detail(tw),
                         GROUP))
    return out


def refuse_step(design: Design, paths: dict[int, Path], formats: Iterable[str]) -> None:
    """Raise the first failed STEP refusal as a DesignCheckError naming it."""
    for c in step_refusals(design, paths, formats):
        if not c.passed:
            raise DesignCheckError.check_failed(c.name, c.detail)

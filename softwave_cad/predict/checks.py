"""Checks on the predicted wave (group "prediction")."""

from __future__ import annotations

from ..design.schema import Design
from ..foundation.errors import InputError
from ..foundation.results import CheckResult, check
from ..layout.types import Layout
from .discrete import Prediction, predict


def prediction_checks(design: Design, layout: Layout,
                      prediction: Prediction | None = None) -> list[CheckResult]:
    """predicted_twr <= actuation.max_predicted_twr, and the wave runs the asked direction."""
    bound = design.actuation.max_predicted_twr
    if prediction is None:
        try:
            prediction = predict(design, layout)
        except InputError as exc:  # e.g. a body too short to separate the wave from a + b x
            return [CheckResult("predicted_twr", False, None, bound, "<=", "",
                                f"predicted wave not identifiable: {exc}", "prediction")]
    pr = prediction
    out = [check("predicted_twr", pr.twr, "<=", bound, "",
                 f"predicted TWR {pr.twr:.4g} of the {layout.rule} layout exceeds "
                 f"actuation.max_predicted_twr = {bound:g} (|U+| = {pr.fit.u_plus_abs:.3f}, "
                 f"|U-| = {pr.fit.u_minus_abs:.3f} mm)", group="prediction")]
    want = design.wave.direction
    ok = pr.direction == want
    out.append(CheckResult("predicted_direction", ok, pr.direction, want, "==", "",
                           "" if ok else f"predicted wave runs {pr.direction}, design asks "
                           f"{want}", "prediction"))
    return out

"""Discrete-layout prediction against closed forms of the continuous model."""

from __future__ import annotations

import numpy as np
import pytest
from support import design_from

from softwave_cad.layout.paper import paper_layout
from softwave_cad.layout.rules import make_layout
from softwave_cad.layout.types import Channel, Layout
from softwave_cad.predict.checks import prediction_checks
from softwave_cad.predict.discrete import deflection, equivalent_mixed_wave, predict
from softwave_cad.predict.maps import phase_sweep, pressure_map
from softwave_cad.wave.locomotion import analytic_twr
from softwave_cad.wave.pressure import InletSchedule


def _design(template: str, **over):
    return design_from(template, **over)


def _dense(template: str, mode: str | None = None, **over):
    """Paper rule with 400 channels per network: the discrete model tends to the continuous."""
    kw = {"channels__layout_rule": "paper", "channels__count_per_network": 400, **over}
    if mode:
        kw["actuation__mode"] = mode
    d = _design(template, **kw)
    return d, paper_layout(d)


def test_single_channel_kink_sign():
    """phi > 0 (bottom layer) and p > 0 give y'' < 0: slope drops by gamma p / E at x_k."""
    d = _design("straight")
    lay = Layout("hand", 0.1, (Channel(1, 1, 100.0, 0.0, +1, 100.0, 0),
                               Channel(2, 1, 200.0, 0.0, -1, 200.0, 1)), ())
    sch = InletSchedule("straight", 400.0, 300.0, np.pi / 2, 0.25)
    t = np.array([0.0, 1.0])   # p1 = 400 (cos 0), p2 = 0; then p1 = 0, p2 = 300
    x = np.linspace(0.0, 280.0, 281)
    y = deflection(d, lay, sch, t, x)
    e = d.body.youngs_modulus_mpa * 1e4
    g = d.actuation.gamma
    assert np.allclose(y[0], -g * 400.0 / e * np.maximum(x - 100.0, 0.0), atol=1e-12)
    assert np.allclose(y[1], +g * 300.0 / e * np.maximum(x - 200.0, 0.0), atol=1e-12)
    assert y[0, -1] < 0 < y[1, -1]


@pytest.mark.parametrize("template,mode", [("straight", None), ("precurved", None),
                                           ("straight", "auxiliary")])
def test_dense_layout_is_the_continuous_wave(template, mode):
    d, lay = _dense(template, mode)
    pr = predict(d, lay)
    a = d.wave.amplitude_mm
    assert pr.twr < 2e-3 and pr.direction == "forward"
    assert pr.amplitude_mm == pytest.approx(a, rel=2e-3)
    # auxiliary: the last network-3 channel carries a partial cell (end effect ~ 1/N)
    assert pr.deviation_mm < (1e-2 if mode == "auxiliary" else 2e-3) * a
    # crawling: pi A h k mm per cycle at theta = pi/2
    k = 2 * np.pi / d.wave.wavelength_mm
    assert pr.speed_mm_per_cycle == pytest.approx(np.pi * a * d.body.height_mm * k, rel=4e-3)
    assert pr.speed_mm_s == pytest.approx(pr.speed_mm_per_cycle * d.wave.frequency_hz)
    # the predicted motion is the target wave A cos(wt - kx) up to the rigid-body terms
    t = pr.t_s[:-1, None]  # one cycle without the repeated end frame
    target = a * np.cos(2 * np.pi * d.wave.frequency_hz * t - k * pr.x_mm[None, :])
    osc = pr.y_mm[:-1] - pr.y_mm[:-1].mean(axis=0)
    assert np.max(np.abs(osc - target)) < 0.02 * a


def test_rigid_body_terms_are_reported_not_dropped():
    d, lay = _dense("precurved")
    pr = predict(d, lay)
    diff = pr.y_raw_mm - pr.y_mm
    line = pr.fit.rigid_offset_mm[:, None] + pr.fit.rigid_slope[:, None] * pr.x_mm[None, :]
    assert np.allclose(diff, line, atol=1e-12)
    # the left-end gauge of y_raw needs a real tilt every cycle: it is fitted and reported
    assert pr.figures()["rigid_slope_std"] > 0.01
    assert pr.figures()["rigid_offset_std_mm"] > 0.1


def test_backward_direction_and_theta_sweep():
    d, lay = _dense("straight", wave__direction="backward")
    pr = predict(d, lay)
    assert pr.direction == "backward" and pr.twr < 2e-3
    assert pr.speed_mm_per_cycle < 0
    sw = phase_sweep(d, lay, n=7)
    assert np.allclose(sw.twr, analytic_twr(sw.theta_rad), atol=2e-3)
    assert np.allclose(sw.twr_analytic, analytic_twr(sw.theta_rad))
    assert abs(sw.speed_mm_per_cycle[0]) < 1e-3 and abs(sw.speed_mm_per_cycle[-1]) < 1e-3


def test_pressure_map_closed_forms():
    """p_hat = (0.8, 1.2) p0: TWR = 1 - min/max = 1/3; the pre-curve is left over by 0.2 y0."""
    d, lay = _dense("precurved")
    m = pressure_map(d, lay, lo=0.8, hi=1.2, n=3)
    a = d.wave.amplitude_mm
    assert np.allclose(np.diag(m.twr), 0.0, atol=2e-3)
    assert m.twr[0, 2] == pytest.approx(1 / 3, abs=2e-3)
    assert m.twr[2, 0] == pytest.approx(1 / 3, abs=2e-3)
    assert m.deviation_mm[1, 1] < 2e-3 * a
    assert m.deviation_mm[0, 0] == pytest.approx(0.2 * np.sqrt(2) * a, rel=5e-3)
    assert m.deviation_mm[2, 2] == pytest.approx(0.2 * np.sqrt(2) * a, rel=5e-3)
    assert m.amplitude_mm[2, 2] == pytest.approx(1.2 * a, rel=5e-3)
    # lowest TWR (ties within 1e-6 along the diagonal) with the least D: the centre, p0
    assert m.best() == pytest.approx((m.p0_mbar, m.p0_mbar, m.twr.min()), abs=1e-6)


def test_equivalent_mixed_wave():
    for th in (0.0, 0.4, np.pi / 2, -1.0):
        up, um = np.sqrt((1 + np.sin(th)) / 2) * 3, np.sqrt((1 - np.sin(th)) / 2) * 3
        a, t = equivalent_mixed_wave(up, um)
        assert a == pytest.approx(3.0) and t == pytest.approx(th, abs=1e-7)


def test_prediction_checks_bound_twr():
    d = _design("straight", channels__layout_rule="paper", channels__count_per_network=13,
                actuation__max_predicted_twr=0.05)
    lay = make_layout(d)
    res = prediction_checks(d, lay)
    twr = next(r for r in res if r.name == "predicted_twr")
    assert twr.group == "prediction" and not twr.passed and twr.figure > 0.05
    assert "max_predicted_twr" in twr.detail
    ok = prediction_checks(_design("straight"), make_layout(_design("straight")))
    assert all(r.passed for r in ok)


def test_pressure_map_equals_direct_predictions():
    """The affine shortcut of the map is exact: compare with predict() off the diagonal."""
    d = _design("precurved")
    lay = make_layout(d)
    m = pressure_map(d, lay, n=4)
    for i, j in ((0, 3), (2, 1), (3, 3)):
        pr = predict(d, lay, p1_hat_mbar=float(m.p1_hat_mbar[i]),
                     p2_hat_mbar=float(m.p2_hat_mbar[j]))
        assert m.twr[i, j] == pytest.approx(pr.twr, abs=1e-9)
        assert m.deviation_mm[i, j] == pytest.approx(pr.deviation_mm, abs=1e-9)
        assert m.amplitude_mm[i, j] == pytest.approx(pr.amplitude_mm, abs=1e-9)


def test_optimal_layout_lowers_shape_error_under_window_constraints():
    from softwave_cad.checks.design_checks import layout_checks
    from softwave_cad.layout.optimal import ShapeError
    from softwave_cad.layout.window_problem import window_problem

    d = _design("precurved", channels__layout_rule="optimal")
    opt = make_layout(d)
    win = make_layout(_design("precurved"))
    assert opt.rule == "optimal" and win.rule == "windows"
    items, s = window_problem(d)
    xo = np.array([c.x_mm for c in opt.channels])
    xw = np.array([c.x_mm for c in win.channels])
    # same channels, networks and sides; window boxes, spacing and end walls kept
    assert [(c.network, c.sign) for c in opt.channels] == [(c.network, c.sign)
                                                           for c in win.channels]
    assert np.all(np.diff(xo) >= s - 1e-6)
    assert np.all(xo >= np.array([i["lo"] for i in items]) - 1e-9)
    assert np.all(xo <= np.array([i["hi"] for i in items]) + 1e-9)
    assert all(r.passed for r in layout_checks(d, opt))
    err = ShapeError(d, win.phi0_per_mm, np.array([c.network for c in win.channels]),
                     np.array([c.sign for c in win.channels], dtype=float))
    assert err.rms_mm(xo) < 0.8 * err.rms_mm(xw)
    # exact gradient of the quadrature objective
    h = 1e-5
    num = [(err.value(xw + h * e) - err.value(xw - h * e)) / (2 * h) for e in np.eye(xw.size)]
    assert np.allclose(err.gradient(xw), num, atol=1e-2 * np.max(np.abs(num)))
    # the gain shows in the predicted wave at the continuous p0 (the discrete working point
    # would tune each layout's p_hat to its own least D): amplitude and deviation closer
    p0 = _design("precurved", actuation__working_point="continuous")
    po, pw = predict(p0, opt), predict(p0, win)
    a = d.wave.amplitude_mm
    assert abs(po.amplitude_mm - a) < abs(pw.amplitude_mm - a)
    assert po.deviation_mm < pw.deviation_mm
    assert "shape error rms" in opt.notes[-1]


def test_working_point_of_the_precurved_body():
    """Dense layout: D vanishes at p_hat = p0; the window layout over-drives by its first-
    harmonic gain, so its working point sits at p0 * A / amplitude(p0)."""
    from softwave_cad.predict.maps import working_point

    d, lay = _dense("precurved")
    p, dmin = working_point(d, lay)
    pr = predict(d, lay)
    assert p == pytest.approx(pr.p0_mbar, rel=2e-3) and dmin < 2e-3
    dw = _design("precurved")
    lw = make_layout(dw)
    pw, dminw = working_point(dw, lw)
    at = predict(dw, lw, p1_hat_mbar=pw, p2_hat_mbar=pw)
    assert at.deviation_mm == pytest.approx(dminw, abs=1e-9)
    for q in (0.95 * pw, 1.05 * pw):
        assert predict(dw, lw, p1_hat_mbar=q, p2_hat_mbar=q).deviation_mm > dminw
    assert working_point(_design("straight"), make_layout(_design("straight"))) is None


def test_prediction_check_fails_cleanly_when_not_identifiable(monkeypatch):
    import softwave_cad.predict.checks as pc
    from softwave_cad.foundation.errors import InputError

    def boom(design, layout):
        raise InputError("ill-conditioned spatial model matrix: condition number 1e+09")

    monkeypatch.setattr(pc, "predict", boom)
    d = _design("straight")
    (res,) = pc.prediction_checks(d, make_layout(d))
    assert res.name == "predicted_twr" and not res.passed and res.group == "prediction"
    assert "not identifiable" in res.detail and "ill-conditioned" in res.detail

"""Wave model against closed forms and quadrature."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from support import examples

from softwave_cad.wave.density import cumulative_abs, cumulative_abs_inverse, shape, wavenumber
from softwave_cad.wave.locomotion import (
    analytic_twr,
    average_velocity,
    distance_per_cycle,
    instantaneous_velocity,
    twr,
)
from softwave_cad.wave.precurve import PreCurve
from softwave_cad.wave.pressure import InletSchedule, nominal_pressure_mbar


@pytest.mark.parametrize("net", [1, 2, 3])
@pytest.mark.parametrize("lam", [40.0, 140.0, 333.0])
def test_cumulative_density_closed_form_matches_quadrature(net, lam):
    k = wavenumber(lam)
    for x in np.linspace(0.0, 2.7 * lam, 9):
        zeros = [z for z in np.arange(-1, 12) * np.pi / (2 * k) if 0 < z < x]  # kinks of |phi|
        exact = quad(lambda s: abs(shape(net, k, s)), 0.0, x, limit=400, points=zeros or None,
                     epsabs=1e-13, epsrel=1e-13)[0]
        assert cumulative_abs(net, k, x) == pytest.approx(exact, rel=1e-10, abs=1e-10)
        back = cumulative_abs_inverse(net, k, cumulative_abs(net, k, x))
        assert back == pytest.approx(x, abs=1e-9)


def test_phi3_cancels_constant_curvature():
    k = wavenumber(140.0)
    x = np.linspace(0, 280, 50)
    assert np.allclose(shape(3, k, x), -(shape(1, k, x) + shape(2, k, x)))


def test_nominal_pressure_value():
    # p0 = E A k^2 / (phi0 gamma): E = 0.97 MPa = 9700 mbar
    k = 2 * np.pi / 140
    p0 = nominal_pressure_mbar(2.0, k, 0.1, 0.85, 0.97)
    assert p0 == pytest.approx(9700 * 2 * k**2 / (0.1 * 0.85), rel=1e-12)
    assert p0 == pytest.approx(459.712, rel=1e-5)


def test_straight_schedule_with_compensation_and_reversal():
    s = InletSchedule("straight", 500.0, 400.0, np.pi / 2, 0.5, "forward", gamma_ratio=1.27)
    # t = 0: p1 = 500 sin(pi/2) = 500, p2 = 0
    assert s.pressures(0.0)[0] == pytest.approx([500.0, 0.0], abs=1e-9)
    # t = T/2 = 1 s: p1 = 500 sin(pi + pi/2) = -500 -> compensated to -635
    assert s.pressures(1.0)[0, 0] == pytest.approx(-635.0, abs=1e-9)
    # t = 3T/4: p2 = 400 sin(3pi/2) = -400 -> -508
    assert s.pressures(1.5)[0, 1] == pytest.approx(-508.0, abs=1e-9)
    assert s.effective(1.5)[0, 1] == pytest.approx(-400.0, abs=1e-9)
    assert s.extremes() == pytest.approx((-635.0, 500.0))
    b = InletSchedule("straight", 500.0, 400.0, np.pi / 2, 0.5, "backward", gamma_ratio=1.27)
    assert b.signed_theta == pytest.approx(-np.pi / 2)
    assert b.pressures(0.0)[0, 0] == pytest.approx(-635.0)


def test_precurved_and_auxiliary_schedules():
    s = InletSchedule("precurved", 540.0, 480.0, np.pi / 2, 0.25)
    t = np.array([0.0, 1.0, 2.0, 3.0])  # quarter periods
    p = s.pressures(t)
    assert p[:, 0] == pytest.approx([1080.0, 540.0, 0.0, 540.0], abs=1e-9)
    assert p[:, 1] == pytest.approx([480.0, 960.0, 480.0, 0.0], abs=1e-9)
    a = InletSchedule("auxiliary", 300.0, 300.0, np.pi / 2, 1.0, p3_mbar=300.0)
    assert a.pressures([0.1, 0.7]).shape == (2, 3)
    assert np.all(a.pressures([0.1, 0.7])[:, 2] == 300.0)


def test_schedule_superposition_gives_traveling_wave():
    """gamma (phi1 p1 + phi2 p2) with p1 = p0 cos wt, p2 = p0 sin wt is A k^2 cos(wt - kx)."""
    k, A, phi0, gamma, E = wavenumber(140), 2.0, 0.09, 0.85, 0.97
    p0 = nominal_pressure_mbar(A, k, phi0, gamma, E)
    s = InletSchedule("straight", p0, p0, np.pi / 2, 0.25)
    x = np.linspace(0, 280, 29)
    for t in (0.0, 0.3, 1.7):
        p = s.effective(t)[0] / (E * 1e4)
        curv = gamma * phi0 * (np.cos(k * x) * p[0] + np.sin(k * x) * p[1])
        assert np.allclose(curv, A * k**2 * np.cos(2 * np.pi * 0.25 * t - k * x), atol=1e-12)


def test_analytic_twr_special_values_and_definition():
    assert analytic_twr(np.pi / 2) == pytest.approx(0.0, abs=1e-12)
    assert analytic_twr(0.0) == pytest.approx(1.0)
    assert analytic_twr(np.pi) == pytest.approx(1.0, abs=1e-12)
    # TWR(theta) from |U+|, |U-| of y = A (cos kx sin(wt + th) + sin kx sin wt):
    # |U+| = A/2 |1 + e^{i th}|... -> |U+| = A sqrt((1+sin th)/2), |U-| = A sqrt((1-sin th)/2)
    for th in np.linspace(0.1, 3.0, 7):
        up, um = np.sqrt((1 + np.sin(th)) / 2), np.sqrt((1 - np.sin(th)) / 2)
        assert twr(up, um) == pytest.approx(analytic_twr(th), abs=1e-12)


@pytest.mark.parametrize("theta", [0.2, 0.9, np.pi / 2, 2.4, 3.0])
def test_average_velocity_closed_form_matches_quadrature(theta):
    A, h, k, w = 2.0, 9.0, wavenumber(140), 2 * np.pi * 0.25
    T = 2 * np.pi / w
    num = quad(lambda t: instantaneous_velocity(t, A, h, k, w, theta), 0, T, limit=500)[0] / T
    assert average_velocity(A, h, k, w, theta) == pytest.approx(num, rel=1e-9)


def test_crawling_distance_per_cycle_is_pi_A_h_k():
    A, h, k = 2.0, 9.0, wavenumber(140)
    assert distance_per_cycle(A, h, k, np.pi / 2) == pytest.approx(np.pi * A * h * k, rel=1e-12)
    assert distance_per_cycle(A, h, k, np.pi / 2) == pytest.approx(2.5379, rel=1e-4)
    assert distance_per_cycle(A, h, k, 0.0) == 0.0


def test_precurve_is_the_negated_constant_deflection():
    """y0'' = -(A k^2)(... ) cancels the constant part of p1p2_positive:
    y0'' = A k^2 (cos + sin)."""
    pc = PreCurve(2.0, wavenumber(140))
    x = np.linspace(0, 280, 41)
    k = pc.k
    assert np.allclose(pc.d2y(x), 2.0 * k**2 * (np.cos(k * x) + np.sin(k * x)), atol=1e-14)


@settings(max_examples=examples(40), deadline=None)
@given(A=st.floats(0.0, 8.0), lam=st.floats(30.0, 400.0), x0=st.floats(0.0, 300.0),
       span=st.floats(0.0, 300.0))
def test_elliptic_arc_length_matches_adaptive_quadrature(A, lam, x0, span):
    pc = PreCurve(A, wavenumber(lam))
    x1 = x0 + span
    exact = quad(lambda x: np.sqrt(1 + pc.dy(x) ** 2), x0, x1, limit=1000, epsabs=1e-12)[0]
    assert pc.arc_length(x0, x1) == pytest.approx(exact, rel=1e-10, abs=1e-9)


def test_fiber_length_half_wave_complete_elliptic():
    """FiberLength over lambda/2 between zeros: 2 sqrt(1 + c^2) E(m) / k; lambda/2 if straight."""
    from scipy.special import ellipe

    lam = 140.0
    k = wavenumber(lam)
    pc = PreCurve(2.0, k)
    c = pc.a0 * k
    closed = 2 * np.sqrt(1 + c * c) * ellipe(c * c / (1 + c * c)) / k
    x0 = 3 * lam / 8
    assert pc.arc_length(x0, x0 + lam / 2) == pytest.approx(closed, rel=1e-13)
    assert PreCurve(0.0, k).arc_length(x0, x0 + lam / 2) == pytest.approx(lam / 2)


@pytest.mark.parametrize("d", [4.5, -4.5, 2.0])
def test_face_length_matches_dense_offset_polyline(d):
    pc = PreCurve(2.0, wavenumber(140))
    xs = np.linspace(20.0, 190.0, 200001)
    pts = pc.offset_points(xs, d)
    poly = np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    assert pc.face_length(20.0, 190.0, d) == pytest.approx(poly, abs=1e-6)


def test_cusp_limit():
    k = wavenumber(140)
    # min radius 1/(sqrt2 A k^2) = h/2  <=>  A = 2/(h sqrt2 k^2)
    h = 9.0
    a_lim = 2.0 / (h * np.sqrt(2) * k**2)
    assert not PreCurve(a_lim * 0.999, k).cusps(h)
    assert PreCurve(a_lim * 1.001, k).cusps(h)

"""Spectral searches of `analyze`: the non-uniform FFT against the direct sum, the periodograms
against the least-squares residual they stand for, and long records against their truth."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from support import examples

from softwave_cad.analysis.identify import (
    identify,
    search_frequency,
    search_wavenumber,
    spatial_matrix,
    synthetic_wave,
    temporal_matrix,
)
from softwave_cad.analysis.spectrum import harmonic_power, nufft_grid, spatial_power
from softwave_cad.bench import analysis as bench_analysis
from softwave_cad.bench.runner import key_figures


@settings(max_examples=examples(25), deadline=None)
@given(n=st.integers(1, 400), count=st.integers(1, 700), origin=st.floats(-1e3, 1e3),
       span=st.floats(1e-3, 1e3), seed=st.integers(0, 2**16))
def test_nufft_matches_direct_sum(n, count, origin, span, seed):
    rng = np.random.default_rng(seed)
    p = origin + np.sort(rng.uniform(0.0, span, n))
    w = rng.normal(size=(2, n)) + 1j * rng.normal(size=(2, n))
    step = 1.0 / (span * 8.0)
    got = nufft_grid(p, w, step, count)
    direct = w @ np.exp(-2j * np.pi * step * np.outer(p, np.arange(count)))
    assert got.shape == (2, count)
    assert np.max(np.abs(got - direct)) <= 1e-7 * np.abs(w).sum()


def _lstsq_residual(a, y):
    c, *_ = np.linalg.lstsq(a, y, rcond=None)
    return float(np.sum((y - a @ c) ** 2))


def test_harmonic_power_is_the_least_squares_residual_drop():
    rng = np.random.default_rng(2)
    t = np.sort(rng.uniform(0.0, 5.0, 150))           # uneven frames
    s = rng.normal(size=(150, 2)) + np.cos(2 * np.pi * 1.3 * t)[:, None]
    step = 1.0 / (np.ptp(t) * 8)
    power = harmonic_power(t, s, step, 3, 60)
    energy = np.sum((s - s.mean(axis=0)) ** 2)
    for i, m in enumerate(range(3, 60)):
        q = temporal_matrix(t, 2 * np.pi * m * step, 1)
        direct = sum(_lstsq_residual(q, s[:, c]) for c in range(2))
        assert energy - power[i] == pytest.approx(direct, rel=1e-6, abs=1e-9)


def test_spatial_power_is_the_least_squares_residual_drop():
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0.0, 280.0, 30))
    y = rng.normal(size=(5, 30)) + np.sin(0.05 * x)[None, :]
    valid = rng.uniform(size=y.shape) > 0.2
    xc, xs = 140.0, 140.0
    step = 1.0 / (np.ptp(x) * 8)
    power = spatial_power(x, y, valid, xc, xs, step, 2, 40)
    for i, m in enumerate(range(2, 40)):
        a = spatial_matrix(x, 2 * np.pi * m * step, 1, xc, xs)
        direct = sum(_lstsq_residual(a[valid[j]], y[j, valid[j]]) for j in range(5))
        energy = float(np.sum(np.where(valid, y, 0.0) ** 2))
        assert energy - power[i] == pytest.approx(direct, rel=1e-6, abs=1e-9)


def test_long_record_searched_against_truth():
    """40,000 frames at 1 kHz (12 positions, noise 0.02 mm, 20 % frames missing): k, f, U+,
    U- found to the accuracy the noise allows."""
    rng = np.random.default_rng(5)
    t = np.arange(40_000) / 1000.0
    t = t[rng.uniform(size=t.size) > 0.2]
    x = np.linspace(0.0, 280.0, 12)
    k, f = 2 * np.pi / 140.0, 0.37
    up, um = 1.5 * np.exp(0.3j), 0.4 * np.exp(-1.1j)
    y = synthetic_wave(t, x, up, um, k, 2 * np.pi * f) + rng.normal(0.0, 0.02, (t.size, 12))
    fit = identify(t, x, y)
    assert fit.frequency_hz == pytest.approx(f, rel=1e-4)
    assert fit.wavenumber_per_mm == pytest.approx(k, rel=1e-3)
    assert abs(fit.u_plus - up) < 2e-3 and abs(fit.u_minus - um) < 2e-3


def test_searches_find_the_exact_minimum_of_a_clean_wave():
    t = np.arange(0.0, 12.0, 1 / 30.0)
    x = np.linspace(0.0, 300.0, 25)
    y = synthetic_wave(t, x, 1.0, 0.25, 2 * np.pi / 120.0, 2 * np.pi * 0.8)
    valid = np.ones_like(y, dtype=bool)
    assert search_wavenumber(x, y, valid) == pytest.approx(2 * np.pi / 120.0, rel=1e-7)
    series = np.stack([np.cos(2 * np.pi * 0.8 * t), np.sin(2 * np.pi * 0.8 * t)], 1)
    assert search_frequency(t, series) == pytest.approx(0.8, rel=1e-8)


def test_bench_rows_against_truth(tmp_path):
    rows = bench_analysis.bench_frames((1_000, 2_000))
    assert [r["frames"] for r in rows] == [1_000, 2_000]
    for r in rows:
        assert r["u_plus_error_mm"] < 5e-3 and r["u_minus_error_mm"] < 5e-3
        assert r["f_rel_error"] < 1e-3 and r["k_rel_error"] < 1e-3
        assert r["median_s"] > 0
    _, _, y, f = bench_analysis.record(1_000)
    assert y.shape == (1_000, 12) and f == pytest.approx(9.0)
    png = bench_analysis.plot(rows, tmp_path / "a.png")
    import matplotlib.image as mpimg
    img = mpimg.imread(png)
    assert img.shape[0] >= 500 and np.mean(img[..., :3] < 0.9) > 0.01
    summary = {"machine": {}, "benches": {"analysis": {
        "rows": rows, "time_exponent": 1.0, "max_u_error_mm": 1e-4}}}
    figures = {row[1]: row[2] for row in key_figures(summary)}
    assert figures["identify time vs frames (n^1.00)"].startswith("1000: ")


@pytest.mark.parametrize("n", [1_000, 1_000_000])
def test_periodogram_peak_does_not_depend_on_the_record_length(n):
    """A clean sinusoid of 9 cycles: the power at its grid frequency is its whole energy for a
    thousand frames and for a million (a determinant guard once scaled with n^4 and silenced
    every frequency of records past about 300,000 frames)."""
    t = np.arange(n) / 1000.0
    f = 9.0 / np.ptp(t)
    s = np.stack([np.cos(2 * np.pi * f * t), np.sin(2 * np.pi * f * t)], 1)
    step = 1.0 / (np.ptp(t) * 8)
    power = harmonic_power(t, s, step, 6, 200)
    energy = np.sum((s - s.mean(axis=0)) ** 2)
    assert int(np.argmax(power)) + 6 == 72
    assert power[72 - 6] == pytest.approx(energy, rel=1e-6)


@pytest.mark.parametrize("n, count", [(7, 40), (1000, 9000), (1001, 20000)])
def test_evenly_spaced_samples_take_the_exact_fft(n, count):
    """Evenly spaced samples with step * spacing = 1 / (8 (n - 1)): the zero-padded FFT path,
    equal to the direct sum to rounding, beyond the FFT length too (m wraps)."""
    p = 3.0 + np.arange(n) * 0.001
    step = 1.0 / (8 * np.ptp(p))
    from softwave_cad.analysis.spectrum import _uniform_fft_length
    assert _uniform_fft_length(p, step) == 8 * (n - 1)
    w = np.random.default_rng(n).normal(size=(2, n))
    got = nufft_grid(p, w, step, count)
    m = np.arange(count)
    direct = w @ np.exp(-2j * np.pi * step * np.outer(p, m))
    assert np.max(np.abs(got - direct)) <= 1e-9 * np.abs(w).sum()
    jitter = p + np.r_[0.0, 1e-7, np.zeros(n - 2)]          # not evenly spaced: the NUFFT
    assert _uniform_fft_length(jitter, step) == 0
    direct_j = w @ np.exp(-2j * np.pi * step * np.outer(jitter, m))
    assert np.max(np.abs(nufft_grid(jitter, w, step, count) - direct_j)) <= 1e-7 * np.abs(w).sum()

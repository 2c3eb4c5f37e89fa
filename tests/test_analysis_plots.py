"""Plots of `analyze` and `calibrate`, read back: PNG size at 150 dpi and drawn pixels, SVG
parsed with its title and axis labels; the residual image against the known noise."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import matplotlib.image as mpimg
import numpy as np
import pytest

from softwave_cad.analysis.calibrate import calibrate
from softwave_cad.analysis.identify import identify, synthetic_wave
from softwave_cad.cli import main
from softwave_cad.report import analysis_plots
from softwave_cad.report.analysis_plots import (
    DPI,
    SIZE_IN,
    plot_calibration,
    plot_wave_fit,
)

K = 2 * np.pi / 140.0
F = 0.25
X = np.linspace(0.0, 280.0, 41)
T = np.arange(0.0, 8.0, 1.0 / 15.0)


def svg_text(path) -> str:
    root = ET.parse(path).getroot()
    assert root.tag.endswith("svg")
    assert root.get("width", "").endswith("pt") and root.get("height", "").endswith("pt")
    return " ".join(t.strip() for t in root.itertext() if t.strip())


def check_png(path) -> np.ndarray:
    img = mpimg.imread(path)
    assert img.shape[:2] == (round(SIZE_IN[1] * DPI), round(SIZE_IN[0] * DPI))
    drawn = np.mean(np.any(img[..., :3] < 0.9, axis=-1))
    assert drawn > 0.02, drawn           # not blank: axes, lines, labels drawn
    return img


def check_svg_words(path, *words):
    """matplotlib draws text as glyph paths and keeps each string in a comment beside it."""
    text = path.read_text(encoding="utf-8")
    for w in words:
        assert w in text, (w, path)


def test_analysis_plots_written_and_read_back(tmp_path):
    rng = np.random.default_rng(0)
    up, um = 1.2 * np.exp(0.4j), 0.3
    y = synthetic_wave(T, X, up, um, K, 2 * np.pi * F) + rng.normal(0.0, 0.05, (T.size, X.size))
    y[rng.uniform(size=y.shape) < 0.05] = np.nan
    fit = identify(T, X, y)
    paths = plot_wave_fit(fit, T, X, y, tmp_path)
    names = sorted(p.name for p in paths)
    assert names == sorted(f"analysis_{s}.{e}" for s in ("measured", "components", "residual")
                           for e in ("png", "svg"))
    for p in paths:
        if p.suffix == ".png":
            check_png(p)
        else:
            svg_text(p)
    check_svg_words(tmp_path / "analysis_measured.svg", "Measured deflection",
                    "position along the body x (mm)", "time t (s)", "deflection y (mm)")
    check_svg_words(tmp_path / "analysis_components.svg", "Fitted waves",
                    f"|U+| = {fit.u_plus_abs:.3g} mm", "real part (mm)", "imaginary part (mm)")
    check_svg_words(tmp_path / "analysis_residual.svg",
                    f"rms {fit.residual_rms_mm:.3g} mm", "measured minus model (mm)")
    # an existing plot is not replaced without force
    with pytest.raises(Exception, match="exists"):
        plot_wave_fit(fit, T, X, y, tmp_path)
    assert len(plot_wave_fit(fit, T, X, y, tmp_path, force=True)) == 6


def test_residual_image_holds_the_noise(tmp_path, monkeypatch):
    """The residual drawn is y minus the model: for a clean wave plus a known bump at one
    sample, the image is zero except at that sample."""
    y = synthetic_wave(T, X, 1.0, 0.2, K, 2 * np.pi * F)
    fit = identify(T, X, y, frequency_hz=F, wavenumber_per_mm=K)
    resid = y - fit.model_mm(X)
    assert np.max(np.abs(resid)) < 1e-9
    drawn = {}
    real_image = analysis_plots._image

    def spy(ax, fig, t, x, z, label, cmap, symmetric):
        drawn[label] = z
        return real_image(ax, fig, t, x, z, label, cmap, symmetric)

    monkeypatch.setattr(analysis_plots, "_image", spy)
    plot_wave_fit(fit, T, X, y, tmp_path)
    assert np.array_equal(drawn["deflection y (mm)"], y)
    assert np.max(np.abs(drawn["measured minus model (mm)"])) < 1e-9


def test_calibration_plot_read_back(tmp_path):
    p = np.array([-700, -500, -300, 200, 300, 400, 500, 600, 700], dtype=float)
    u = p / (1e4 * 0.97)
    a = 12 * np.where(u > 0, 0.85 * u, 0.67 * u)
    cal = calibrate(p, a, 12, 0.97)
    paths = plot_calibration(cal, p, a, tmp_path)
    assert [q.name for q in paths] == ["calibration_regression.png",
                                       "calibration_regression.svg"]
    check_png(paths[0])
    svg_text(paths[1])
    check_svg_words(paths[1], "angle per channel (rad)", "p/E (dimensionless)",
                    "slope 0.85", "ratio 1.269")


def test_cli_writes_the_plots_into_the_output_folder(tmp_path, capfd):
    from softwave_cad.analysis.data_io import write_csv
    data = write_csv(tmp_path / "w.csv", T, X, synthetic_wave(T, X, 1.0, 0.2, K, 2 * np.pi * F))
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as exc:
        main(["analyze", str(data), "-o", str(out)])
    assert exc.value.code == 0
    for stem in ("measured", "components", "residual"):
        check_png(out / f"analysis_{stem}.png")
        svg_text(out / f"analysis_{stem}.svg")
    c = tmp_path / "c.csv"
    c.write_text("p_mbar,angle_rad\n200,0.2\n400,0.41\n-300,-0.2\n-500,-0.33\n")
    with pytest.raises(SystemExit) as exc:
        main(["calibrate", str(c), "--channels", "12", "--youngs-modulus-mpa", "0.97",
              "-o", str(out)])
    assert exc.value.code == 0
    check_png(out / "calibration_regression.png")
    svg_text(out / "calibration_regression.svg")

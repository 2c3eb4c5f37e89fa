"""Prediction and report build stages: every written file read back."""

from __future__ import annotations

import hashlib
import re

import numpy as np
import pytest
from matplotlib.image import imread

from softwave_cad.analysis.data_io import read_csv
from softwave_cad.analysis.identify import identify
from softwave_cad.design.load import load_design
from softwave_cad.foundation.errors import ProofError
from softwave_cad.layout.rules import make_layout
from softwave_cad.pipeline import stage_prediction, stage_report
from softwave_cad.pipeline.context import BuildContext
from softwave_cad.report import plots
from softwave_cad.report.html import referenced_files


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    d = load_design("templates/precurved.toml")
    out = tmp_path_factory.mktemp("build")
    ctx = BuildContext(design=d, layout=make_layout(d), out_dir=out, formats=("stl",))
    stage_prediction.run(ctx)
    stage_report.run(ctx)
    return ctx


def test_figures_for_the_manifest(built):
    f = built.figures
    for key in ("predicted_twr", "amplitude_mm", "speed_mm_per_cycle", "deviation_mm",
                "u_plus_abs_mm", "u_minus_abs_mm", "map_best_twr", "p0_mbar"):
        assert isinstance(f[key], float), key
    assert 0.0 <= f["predicted_twr"] <= 1.0
    assert f["predicted_direction"] == "forward"
    # amplitude and speed agree with the crawling formula of the equivalent mixed wave
    d = built.design
    pr = built.outputs.prediction
    k = 2 * np.pi / d.wave.wavelength_mm
    th = pr.theta_equivalent_rad
    assert abs(th - np.pi / 2) < 0.1
    assert f["speed_mm_per_cycle"] > 0.9 * np.pi * pr.amplitude_equivalent_mm * \
        d.body.height_mm * k * np.sin(th)


def test_every_file_recorded_with_its_hash(built):
    for rec in built.files:
        data = (built.out_dir / rec["path"]).read_bytes()
        assert rec["size_bytes"] == len(data)
        assert rec["sha256"] == hashlib.sha256(data).hexdigest()
    roles = sorted({r["role"] for r in built.files})
    assert roles == ["plot", "predicted_wave", "report"]


def test_pngs_decode_at_size(built):
    pngs = [r for r in built.files if r["format"] == "png"]
    assert len(pngs) == 8
    for rec in pngs:
        img = imread(built.out_dir / rec["path"])
        assert img.shape[:2] == (plots.HEIGHT_PX, plots.WIDTH_PX)
        assert np.ptp(img[..., :3]) > 0.5  # drawn, not blank


def test_html_references_existing_files_and_summary(built):
    html_path = built.out_dir / "report.html"
    refs = referenced_files(html_path)
    pngs = sorted(r["path"] for r in built.files if r["format"] == "png")
    assert sorted(refs) == pngs
    for ref in refs:
        assert (built.out_dir / ref).is_file()
    text = html_path.read_text()
    assert f"{built.figures['predicted_twr']:.4g}" in text
    assert f"{built.figures['speed_mm_per_cycle']:.4g}" in text
    assert "predicted_twr" in text and "<table>" in text
    assert not re.search(r"https?://", text)  # self-contained
    # one channel row per channel
    assert text.count("<tr><td>1</td>") + text.count("<tr><td>2</td>") >= \
        len(built.layout.channels)


def test_predicted_wave_csv_reidentifies_to_the_same_wave(built):
    rec = read_csv(built.out_dir / "predicted_wave.csv")
    pr = built.outputs.prediction
    assert np.array_equal(rec.y, pr.y_mm)
    d = built.design
    fit = identify(rec.t, rec.x, rec.y, frequency_hz=d.wave.frequency_hz,
                   wavenumber_per_mm=2 * np.pi / d.wave.wavelength_mm)
    assert fit.twr == pytest.approx(built.figures["predicted_twr"], abs=1e-9)
    assert fit.amplitude_mm == pytest.approx(built.figures["amplitude_mm"], abs=1e-9)
    # rigid-body terms were already removed from y_mm: nothing left to fit
    assert np.max(np.abs(fit.rigid_slope)) < 1e-9


def test_html_and_png_proofs_fail_loudly(tmp_path):
    (tmp_path / "a.png").write_bytes(b"not a png")
    with pytest.raises(ProofError, match="does not decode"):
        stage_report._check_png(tmp_path / "a.png")
    from matplotlib.figure import Figure
    fig = Figure(figsize=(2, 2), dpi=50)
    fig.add_subplot(1, 1, 1).plot([0, 1])
    fig.savefig(tmp_path / "small.png")
    with pytest.raises(ProofError, match="expected 900 x 450"):
        stage_report._check_png(tmp_path / "small.png")
    page = tmp_path / "r.html"
    page.write_text("<img src='plots/none.png'>")
    with pytest.raises(ProofError, match="missing file"):
        stage_report.check_html(page)
    page.write_text("<img src='https://example.org/x.png'>")
    with pytest.raises(ProofError, match="not a relative path"):
        stage_report.check_html(page)
    page.write_text("<img src='small.png'>")
    assert stage_report.check_html(page) == ["small.png"]

"""build: channels.csv, pressure_schedule.csv, manifest.json read back; atomic on failure."""

from __future__ import annotations

import csv
import hashlib
import json

import numpy as np
import pytest
from support import design_from, run_cli

from softwave_cad.foundation.errors import InputError, SoftwaveError
from softwave_cad.layout.rules import make_layout
from softwave_cad.pipeline.pipeline import build
from softwave_cad.predict.discrete import discrete_working_point
from softwave_cad.wave.schedule_of import nominal_pressure_of

TABLES_ONLY = [("tables", "stage_tables")]


def test_tables_read_back(tmp_path, straight):
    out = build(straight, tmp_path, stages=TABLES_ONLY)
    assert out == tmp_path / "straight"
    rows = list(csv.DictReader((out / "channels.csv").open()))
    assert list(rows[0]) == ["network", "index", "x_mm", "y_mm", "side", "ideal_x_mm", "shift_mm"]
    lay = make_layout(straight)
    assert len(rows) == len(lay.channels) == 32
    for row, c in zip(rows, lay.channels):
        assert float(row["x_mm"]) == pytest.approx(c.x_mm, abs=1e-6)
        assert row["side"] in ("top", "bottom")
        shift = float(row["x_mm"]) - float(row["ideal_x_mm"])
        assert float(row["shift_mm"]) == pytest.approx(shift, abs=2e-6)
    sched = np.genfromtxt(out / "pressure_schedule.csv", delimiter=",", names=True)
    assert sched.dtype.names == ("t_s", "p1_mbar", "p2_mbar")
    p0 = nominal_pressure_of(straight, lay)
    p_hat = discrete_working_point(straight, lay).p_hat_mbar
    f = straight.wave.frequency_hz
    t = sched["t_s"]
    assert len(t) == 100 and t[-1] == pytest.approx(0.99 / f)   # end point not repeated
    s1 = np.sin(2 * np.pi * f * t + np.pi / 2)
    expect = p_hat * np.where(s1 < 0, 1.27 * s1, s1)
    assert np.allclose(sched["p1_mbar"], expect, atol=1e-3)
    man = json.loads((out / "manifest.json").read_text())
    for rec in man["files"]:
        data = (out / rec["path"]).read_bytes()
        assert rec["size_bytes"] == len(data)
        assert rec["sha256"] == hashlib.sha256(data).hexdigest()
    assert man["figures"]["p0_mbar"] == pytest.approx(p0)


def test_auxiliary_schedule_has_p3(tmp_path):
    d = design_from("precurved", actuation__mode="auxiliary")
    from softwave_cad.checks.run import run_checks

    rep = run_checks(d)
    # network 3 needs the opposite strain-layer face everywhere: named failure, nothing built
    assert "sign_conflict" in {r.name for r in rep.failed}
    with pytest.raises(SoftwaveError):
        build(d, tmp_path / "o", stages=TABLES_ONLY)
    assert not (tmp_path / "o").exists()


def test_failed_stage_leaves_nothing(tmp_path, precurved, monkeypatch):
    import softwave_cad.pipeline.stage_tables as st

    def boom(ctx):
        (ctx.out_dir / "half.csv").write_text("x")
        raise SoftwaveError("stage failed on purpose")

    monkeypatch.setattr(st, "run", boom)
    root = tmp_path / "new_root"
    with pytest.raises(SoftwaveError):
        build(precurved, root, stages=TABLES_ONLY)
    assert not root.exists()
    # an existing root keeps only what it had
    root.mkdir()
    (root / "keep.txt").write_text("k")
    with pytest.raises(SoftwaveError):
        build(precurved, root, stages=TABLES_ONLY)
    assert sorted(p.name for p in root.iterdir()) == ["keep.txt"]


def test_rebuild_replaces_previous(tmp_path, precurved):
    """An earlier build is replaced; a file the user saved into it is never deleted: the
    rebuild refuses naming it (issue 13), and replaces the build once the file is moved."""
    a = build(precurved, tmp_path, stages=TABLES_ONLY)
    first = (a / "manifest.json").read_text()
    (a / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="notes.txt: was not written by the earlier build"):
        build(precurved, tmp_path, stages=TABLES_ONLY)
    assert (a / "notes.txt").read_text() == "mine" and (a / "manifest.json").read_text() == first
    (a / "notes.txt").unlink()
    b = build(precurved, tmp_path, stages=TABLES_ONLY)
    assert a == b and (b / "manifest.json").read_text() != first  # new timings: a new build
    assert sorted(p.name for p in tmp_path.iterdir()) == ["precurved"]


def test_new_from_template(tmp_path):
    dst = tmp_path / "my robot.toml"
    r = run_cli("new", "straight", str(dst))
    assert r.returncode == 0, r.stderr
    c = run_cli("check", str(dst), "--json")
    assert c.returncode == 0 and json.loads(c.stdout)["design"] == "my_robot"
    again = run_cli("new", "straight", str(dst))
    assert again.returncode == 2 and "exists" in again.stderr
    bad = run_cli("new", "nope", str(tmp_path / "x.toml"))
    assert bad.returncode == 2 and "`TEMPLATE`" in bad.stderr

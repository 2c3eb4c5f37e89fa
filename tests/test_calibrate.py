"""Clamped-beam calibration (SI): known slopes and ratio recovered; snippet loads."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from support import run_cli

from softwave_cad.analysis.calibrate import calibrate, fit_through_origin, read_calibration_csv
from softwave_cad.cli import cli
from softwave_cad.design.load import parse_design
from softwave_cad.foundation.errors import FieldError, InputError

P_SI = np.array([-700, -500, -300, 200, 300, 400, 500, 600, 700], dtype=float)  # SI pressures
E = 0.97
N = 12


def _angles(gp: float, gm: float, noise: float = 0.0, seed: int = 0) -> np.ndarray:
    u = P_SI / (1e4 * E)
    psi = np.where(u > 0, gp * u, gm * u)
    return N * psi + np.random.default_rng(seed).normal(0.0, noise, u.size)


def test_exact_slopes_and_ratio():
    cal = calibrate(P_SI, _angles(0.85, 0.85 / 1.27), N, E)
    assert cal.gamma == pytest.approx(0.85, rel=1e-12)
    assert cal.negative.gamma == pytest.approx(0.85 / 1.27, rel=1e-12)
    assert cal.gamma_ratio == pytest.approx(1.27, rel=1e-12)
    assert cal.positive.r2 == pytest.approx(1.0) and cal.negative.r2 == pytest.approx(1.0)
    assert (cal.positive.points, cal.negative.points) == (6, 3)


def test_noisy_slopes_and_r2():
    cal = calibrate(P_SI, _angles(0.85, 0.67, noise=0.01, seed=4), N, E)
    assert cal.gamma == pytest.approx(0.85, rel=0.03)
    assert cal.negative.gamma == pytest.approx(0.67, rel=0.03)
    assert 0.9 < cal.positive.r2 < 1.0 and 0.9 < cal.negative.r2 < 1.0


def test_fit_through_origin_closed_form():
    u = np.array([1.0, 2.0, 3.0])
    v = np.array([1.0, 2.0, 2.0])
    f = fit_through_origin(u, v)
    assert f.gamma == pytest.approx(11.0 / 14.0)
    ss_res = np.sum((v - 11 / 14 * u) ** 2)
    assert f.r2 == pytest.approx(1 - ss_res / np.sum((v - v.mean()) ** 2))


def test_snippet_is_taken_by_a_design(tmp_path):
    cal = calibrate(P_SI, _angles(0.9, 0.6), N, E)
    snippet = tomllib.loads(cal.toml_snippet())
    assert snippet["gamma"] == pytest.approx(0.9, rel=1e-5)
    assert snippet["gamma_ratio"] == pytest.approx(1.5, rel=1e-5)
    with open("templates/straight.toml", "rb") as fh:
        raw = tomllib.load(fh)
    raw["actuation"].update(snippet)
    d = parse_design(raw)
    assert d.actuation.gamma == snippet["gamma"]


def test_positive_only_has_no_ratio():
    pos = P_SI > 0
    cal = calibrate(P_SI[pos], _angles(0.8, 0.5)[pos], N, E)
    assert cal.negative is None and cal.gamma_ratio is None
    assert "gamma_ratio" not in tomllib.loads(cal.toml_snippet())


def test_bad_calibration_inputs(tmp_path):
    with pytest.raises(FieldError, match="channels"):
        calibrate(P_SI, _angles(0.8, 0.6), 0, E)
    with pytest.raises(FieldError, match="positive pressures"):
        calibrate(np.array([-300.0, 200.0]), np.array([-0.1, 0.1]), N, E)
    with pytest.raises(FieldError, match="gamma_ratio"):
        calibrate(P_SI, _angles(0.6, 0.8), N, E)
    (tmp_path / "h.csv").write_text("pressure,angle\n1,2\n")
    with pytest.raises(InputError, match="header"):
        read_calibration_csv(tmp_path / "h.csv")
    (tmp_path / "v.csv").write_text("p_mbar,angle_rad\n100,abc\n")
    with pytest.raises(InputError, match="row 2"):
        read_calibration_csv(tmp_path / "v.csv")


def _csv(path, p, angle, deg=False):
    col = "angle_deg" if deg else "angle_rad"
    vals = np.degrees(angle) if deg else angle
    rows = "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(p, vals))
    path.write_text(f"p_mbar,{col}\n" + rows)
    return path


def test_cli_calibrate_json_degrees_and_snippet(tmp_path):
    data = _csv(tmp_path / "c.csv", P_SI, _angles(0.85, 0.85 / 1.27), deg=True)
    out = tmp_path / "cal"
    res = CliRunner().invoke(cli, ["calibrate", str(data), "--channels", "12",
                                   "--youngs-modulus-mpa", "0.97", "-o", str(out), "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert d["gamma_plus"] == pytest.approx(0.85, rel=1e-9)
    assert d["gamma_ratio"] == pytest.approx(1.27, rel=1e-9)
    assert d["r2_plus"] == pytest.approx(1.0)
    snip = tomllib.loads((out / "calibration.toml").read_text())
    assert snip["gamma_ratio"] == pytest.approx(1.27, rel=1e-5)


def test_cli_calibrate_bad_input_exit_2(tmp_path):
    bad = [
        (_csv(tmp_path / "one.csv", np.array([300.0]), np.array([0.1])), "positive pressures"),
        ((tmp_path / "none.csv"), "no such file"),
    ]
    (tmp_path / "hdr.csv").write_text("p,a\n1,2\n")
    bad.append((tmp_path / "hdr.csv", "header"))
    for path, words in bad:
        proc = run_cli("calibrate", str(path), "--channels", "12",
                       "--youngs-modulus-mpa", "0.97")
        assert proc.returncode == 2, proc.stderr
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0]


# --- E from the design, --apply in place, the snippet in use (issue 10) ----------------------

def _design_with_e(tmp_path, e_mpa: float):
    text = Path("templates/straight.toml").read_text(encoding="utf-8")
    import re
    new, n = re.subn(r"(?m)^(youngs_modulus_mpa\s*=\s*)[0-9.eE+-]+", rf"\g<1>{e_mpa}", text)
    assert n == 1
    path = tmp_path / "body.toml"
    path.write_text(new, encoding="utf-8")
    return path


def _main(*args):
    from softwave_cad.cli import main
    try:
        main(list(args))
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def test_design_supplies_e_and_apply_keeps_every_other_line(tmp_path, capfd):
    from softwave_cad.design.load import load_design
    e = 1.5
    design = _design_with_e(tmp_path, e)
    before = design.read_text(encoding="utf-8")
    u = P_SI / (1e4 * e)
    angles = N * np.where(u > 0, 0.9 * u, 0.6 * u)   # gamma+ 0.9, gamma- 0.6 at E = 1.5
    data = _csv(tmp_path / "c.csv", P_SI, angles)
    assert _main("calibrate", str(data), "--channels", str(N), "--design", str(design),
                 "--apply", "--json") == 0
    d = json.loads(capfd.readouterr().out)
    assert d["youngs_modulus_mpa"] == e
    assert d["gamma_plus"] == pytest.approx(0.9, rel=1e-12)
    assert d["gamma_ratio"] == pytest.approx(1.5, rel=1e-12)
    backup = tmp_path / "body.toml.bak"
    assert d["backup"] == str(backup) and backup.read_text(encoding="utf-8") == before
    after = design.read_text(encoding="utf-8")
    old_lines, new_lines = before.splitlines(), after.splitlines()
    assert len(old_lines) == len(new_lines)
    changed = [(a, b) for a, b in zip(old_lines, new_lines) if a != b]
    assert [b.split("=")[0].strip() for _, b in changed] == ["gamma", "gamma_ratio"]
    for a, b in changed:   # the comment stays, in its column
        assert a[a.index("#"):] == b[b.index("#"):] and a.index("#") == b.index("#")
    got = load_design(design)
    assert got.actuation.gamma == pytest.approx(0.9, rel=1e-6)
    assert got.actuation.gamma_ratio == pytest.approx(1.5, rel=1e-6)
    assert got.body.youngs_modulus_mpa == e
    # a second apply keeps the first backup and numbers the next one
    assert _main("calibrate", str(data), "--channels", str(N), "--design", str(design),
                 "--apply") == 0
    assert backup.read_text(encoding="utf-8") == before
    assert (tmp_path / "body.toml.bak1").read_text(encoding="utf-8") == after


def test_design_and_modulus_together_or_apply_alone_are_refused(tmp_path, capfd):
    design = _design_with_e(tmp_path, 0.97)
    data = _csv(tmp_path / "c.csv", P_SI, _angles(0.85, 0.67))
    assert _main("calibrate", str(data), "--channels", "12", "--design", str(design),
                 "--youngs-modulus-mpa", "0.97") == 2
    assert _main("calibrate", str(data), "--channels", "12", "--apply",
                 "--youngs-modulus-mpa", "0.97") == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "not with --design" in err[0] and "--apply" in err[1]
    assert not (tmp_path / "body.toml.bak").exists()


def test_calibrated_copy_in_the_output_folder_is_a_design(tmp_path, capfd):
    from softwave_cad.design.load import load_design
    design = _design_with_e(tmp_path, E)
    before = design.read_bytes()
    data = _csv(tmp_path / "c.csv", P_SI, _angles(0.8, 0.5))
    out = tmp_path / "out"
    assert _main("calibrate", str(data), "--channels", str(N), "--design", str(design),
                 "-o", str(out)) == 0
    assert design.read_bytes() == before        # no --apply: the design is untouched
    copy = load_design(out / "body.toml")
    assert copy.actuation.gamma == pytest.approx(0.8, rel=1e-6)
    assert copy.actuation.gamma_ratio == pytest.approx(1.6, rel=1e-6)


def test_snippet_pasted_into_the_actuation_table_is_taken(tmp_path):
    cal = calibrate(P_SI, _angles(0.9, 0.6), N, E)
    snippet = cal.toml_snippet()
    assert "[actuation]" not in snippet.replace("[actuation] table", "")
    lines = Path("templates/precurved.toml").read_text(encoding="utf-8").splitlines()
    keys = {ln.split("=")[0].strip() for ln in snippet.splitlines()
            if ln and not ln.startswith("#")}
    i = lines.index("[actuation]")
    j = next(n for n in range(i + 1, len(lines)) if lines[n].startswith("["))
    body = [ln for ln in lines[i + 1:j] if ln.split("=")[0].strip() not in keys]
    text = "\n".join(lines[:i + 1] + snippet.splitlines() + body + lines[j:]) + "\n"
    d = parse_design(tomllib.loads(text))
    assert d.actuation.gamma == pytest.approx(0.9, rel=1e-5)
    assert d.actuation.gamma_ratio == pytest.approx(1.5, rel=1e-5)

"""`calibrate --apply --design D` changes only D's own file, through the backup-then-replace
path: a symlink is written through (the link stays, the backup goes beside the target); a
hard link, a read-only file or folder are refused with one line, exit 2, nothing written."""

from __future__ import annotations

import errno
import os
import tomllib
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from support import TEMPLATES

from softwave_cad.cli import cli

E = 0.97
N = 12
P_SI = np.array([-700, -500, -300, 200, 300, 400, 500, 600, 700], dtype=float)
GAMMA_PLUS, GAMMA_MINUS = 0.8, 0.5


def _data(folder: Path) -> Path:
    u = P_SI / (1e4 * E)
    angles = N * np.where(u > 0, GAMMA_PLUS * u, GAMMA_MINUS * u)
    path = folder / "beam.csv"
    path.write_text("p_mbar,angle_rad\n" + "".join(f"{float(p)!r},{float(a)!r}\n"
                                                   for p, a in zip(P_SI, angles)))
    return path


def _design(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "body.toml"
    path.write_text((TEMPLATES / "straight.toml").read_text(encoding="utf-8"),
                    encoding="utf-8")
    assert tomllib.loads(path.read_text())["body"]["youngs_modulus_mpa"] == E
    return path


def _apply(data: Path, design: Path):
    return CliRunner().invoke(cli, ["calibrate", str(data), "--channels", str(N), "--design",
                                    str(design), "--apply"])


def _listing(*folders: Path) -> dict[str, bytes]:
    """Every entry of the folders (links not followed) -> its bytes or link target."""
    out = {}
    for f in folders:
        for p in sorted(f.iterdir()):
            out[str(p)] = (b"->" + os.readlink(p).encode()) if p.is_symlink() \
                else p.read_bytes()
    return out


def _refused(res, *words: str) -> None:
    assert res.exit_code == 2, res.output
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: `--design` = "), res.stderr
    assert "Traceback" not in res.output
    for w in words:
        assert w in lines[0], lines[0]


def test_symlink_is_written_through_and_survives(tmp_path):
    real = _design(tmp_path / "designs")
    links = tmp_path / "work"
    links.mkdir()
    link = links / "mine.toml"
    link.symlink_to(real)
    before = real.read_bytes()
    res = _apply(_data(tmp_path), link)
    assert res.exit_code == 0, res.output
    assert link.is_symlink() and os.readlink(link) == str(real)     # the link survives
    got = tomllib.loads(real.read_text(encoding="utf-8"))["actuation"]
    assert got["gamma"] == pytest.approx(GAMMA_PLUS, rel=1e-6)
    assert got["gamma_ratio"] == pytest.approx(GAMMA_PLUS / GAMMA_MINUS, rel=1e-6)
    # the backup is beside the target; nothing else appeared in either folder
    assert _listing(real.parent) == {str(real): real.read_bytes(),
                                     str(real) + ".bak": before}
    assert _listing(links) == {str(link): b"->" + str(real).encode()}
    assert f"into {real} (backup {real}.bak)" in res.stdout


def test_mode_of_the_design_is_kept(tmp_path):
    design = _design(tmp_path / "d")
    design.chmod(0o600)
    assert _apply(_data(tmp_path), design).exit_code == 0
    assert design.stat().st_mode & 0o777 == 0o600


def test_hard_link_is_refused_and_nothing_changes(tmp_path):
    design = _design(tmp_path / "d")
    other = tmp_path / "d" / "same.toml"
    os.link(design, other)
    before = _listing(tmp_path / "d")
    _refused(_apply(_data(tmp_path), design), "2 hard links", "body.toml")
    assert _listing(tmp_path / "d") == before
    assert os.path.samefile(design, other)


def test_read_only_design_is_refused(tmp_path):
    design = _design(tmp_path / "d")
    design.chmod(0o444)
    before = _listing(tmp_path / "d")
    _refused(_apply(_data(tmp_path), design), "read-only", "body.toml")
    assert _listing(tmp_path / "d") == before


def test_design_in_a_read_only_folder_is_refused(tmp_path):
    design = _design(tmp_path / "d")
    before = _listing(tmp_path / "d")
    (tmp_path / "d").chmod(0o555)
    try:
        res = _apply(_data(tmp_path), design)
    finally:
        (tmp_path / "d").chmod(0o755)
    _refused(res, "its folder", "read-only")
    assert _listing(tmp_path / "d") == before


def test_refused_apply_writes_no_output_folder_either(tmp_path):
    design = _design(tmp_path / "d")
    design.chmod(0o444)
    res = CliRunner().invoke(cli, ["calibrate", str(_data(tmp_path)), "--channels", str(N),
                                   "--design", str(design), "--apply", "-o",
                                   str(tmp_path / "out")])
    _refused(res, "read-only")
    assert not (tmp_path / "out").exists()


def test_disk_full_at_the_replace_leaves_the_design_and_no_temp_file(tmp_path, monkeypatch):
    import softwave_cad.foundation.files as files

    design = _design(tmp_path / "d")
    before = design.read_bytes()

    def full(src, dst):
        raise OSError(errno.ENOSPC, "No space left on device", str(dst))

    monkeypatch.setattr(files.os, "replace", full)
    res = _apply(_data(tmp_path), design)
    assert res.exit_code == 2 and "the disk is full" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1
    assert design.read_bytes() == before
    # the backup (a plain copy, written first) may stay; no temporary file does
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["body.toml", "body.toml.bak"]

"""foundation.files: exclusive, no-clobber writes that leave nothing behind."""

from __future__ import annotations

import os

import pytest

from softwave_cad.foundation.errors import InputError
from softwave_cad.foundation.files import backup_of, require_regular_file, short, write_new


def test_write_new_refuses_existing_and_leaves_it(tmp_path):
    p = tmp_path / "mine.toml"
    p.write_text("precious")
    with pytest.raises(InputError, match="exists; pass --force"):
        write_new(p, "new")
    assert p.read_text() == "precious"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["mine.toml"]


def test_write_new_force_replaces_a_symlink_not_its_target(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("keep")
    link = tmp_path / "out.toml"
    link.symlink_to(target)
    write_new(link, "fresh", force=True)
    assert not link.is_symlink() and link.read_text() == "fresh"
    assert target.read_text() == "keep"


def test_write_new_refuses_dangling_symlink(tmp_path):
    link = tmp_path / "x.toml"
    link.symlink_to(tmp_path / "nowhere")
    with pytest.raises(InputError, match="exists"):
        write_new(link, "a")
    assert not (tmp_path / "nowhere").exists()


def test_write_new_ignores_a_planted_fixed_temp_name(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("keep")
    (tmp_path / ".x.toml.tmp").symlink_to(victim)
    write_new(tmp_path / "x.toml", "data")
    assert victim.read_text() == "keep"
    assert (tmp_path / "x.toml").read_text() == "data"


def test_write_new_missing_folder_one_line(tmp_path):
    with pytest.raises(InputError, match="does not exist") as ei:
        write_new(tmp_path / "no" / "such" / "f.txt", "a")
    assert "\n" not in str(ei.value)


def test_require_regular_file_refuses_fifo_and_folder(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="not a regular file"):
        require_regular_file(fifo, "DESIGN")
    with pytest.raises(InputError, match="a folder"):
        require_regular_file(tmp_path, "DESIGN")
    with pytest.raises(InputError, match="no such file"):
        require_regular_file(tmp_path / "nope", "DESIGN")


def test_backup_numbers_and_never_overwrites(tmp_path):
    p = tmp_path / "d.toml"
    p.write_text("v1")
    b1 = backup_of(p)
    p.write_text("v2")
    b2 = backup_of(p)
    assert (b1.name, b2.name) == ("d.toml.bak", "d.toml.bak1")
    assert (b1.read_text(), b2.read_text()) == ("v1", "v2")


def test_short_cuts_long_values():
    s = short("x" * 50_000_000)
    assert len(s) <= 80 and "50000002 chars" in s
    assert short("abc") == "'abc'"

"""The test helpers themselves: hypothesis profiles scale the examples, the in-process CLI
runner reports what the console entry point does."""

from __future__ import annotations

import os

from hypothesis import settings
from support import TEMPLATES, examples, run_cli, run_cli_subprocess


def _active_profile() -> str:
    return os.environ.get("SOFTWAVE_HYPOTHESIS") or ("ci" if os.environ.get("CI") else "dev")


def test_profiles_scale_every_property_test():
    try:
        for name, want in (("dev", 25), ("ci", 25), ("thorough", 500)):
            settings.load_profile(name)
            assert examples(25) == want, name
        assert examples(0) == 1
    finally:
        settings.load_profile(_active_profile())


def test_in_process_run_matches_the_subprocess_run(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text((TEMPLATES / "straight.toml").read_text()
                   .replace("height_mm = 9.0", "height_mm = -1.0"))
    inproc, sub = run_cli("check", str(bad)), run_cli_subprocess("check", str(bad))
    assert (inproc.returncode, inproc.stderr) == (sub.returncode, sub.stderr)
    assert inproc.returncode == 2 and inproc.stdout == sub.stdout == ""

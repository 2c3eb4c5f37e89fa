"""SIGINT / SIGTERM landing while a library is being imported inside a build (trimesh's
``try: from networkx import Graph / except BaseException`` guard) still stops the build:
exit 130 / 143, one line, no temporary folder and no output left (it was swallowed and the
build ran on to exit 0)."""

from __future__ import annotations

import signal
import subprocess
import sys

import pytest
from support import ROOT, TEMPLATES

# sends the signal to itself the moment `networkx` starts being imported (the handler runs at
# the next bytecode: inside the import, under trimesh's guard), then runs the CLI build
KICK = """
import importlib.abc, os, signal, sys
sig, out = int(sys.argv[1]), sys.argv[2]
class Kick(importlib.abc.MetaPathFinder):
    fired = False
    def find_spec(self, name, path, target=None):
        if name == "networkx" and not Kick.fired and "trimesh" in sys.modules:
            Kick.fired = True
            print("kick: signal sent inside the networkx import", file=sys.stderr, flush=True)
            os.kill(os.getpid(), sig)
        return None
sys.meta_path.insert(0, Kick())
from softwave_cad.cli import main
main(["build", sys.argv[3], "-o", out, "-q", "--formats", "stl"])
"""


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_signal_inside_a_guarded_import_stops_the_build(tmp_path, sig, code):
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-c", KICK, str(int(sig)), str(out),
                          str(TEMPLATES / "straight.toml")],
                         capture_output=True, text=True, cwd=ROOT, timeout=300, check=False)
    lines = res.stderr.strip().splitlines()
    assert lines and lines[0].startswith("kick:"), \
        f"networkx is no longer first imported under trimesh's guard: {res.stderr}"
    assert res.returncode == code, res.stderr
    assert lines[1:] == [f"error: interrupted by {sig.name}; temporary files removed"]
    assert not out.exists()                                # root it created removed, no tmp
    assert list(tmp_path.iterdir()) == []

"""Speed baseline bench: the generated bare programs build and write the same solids (volumes
against closed forms and the mesh kernel), never a clock assertion."""

from __future__ import annotations

import math
import pickle
import shutil
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from softwave_cad.bench import baseline
from softwave_cad.bench.runner import key_figures
from softwave_cad.geometry.path import Line
from softwave_cad.geometry.path import Path as GPath
from softwave_cad.kernels.mesh import build_mesh
from softwave_cad.parts.description import (
    Box,
    Cylinder,
    Difference,
    Part,
    Sweep,
    Union_,
)

TOL = 0.02
R = 3.0


def _parts() -> list[Part]:
    """A drilled block (closed form 40*30*20 - pi r^2 20) lifted by 5 mm for printing, and a
    straight tube (pi r^2 L) in a union with a box (disjoint: volumes add)."""
    lift = ((1.0, 0, 0, 0), (0, 1.0, 0, 0), (0, 0, 1.0, 5.0), (0, 0, 0, 1.0))
    block = Difference(Box((0, 0, 0), (40, 30, 20)), (Cylinder((20, 15, -1), (20, 15, 21), R),))
    tube = Sweep(GPath((Line((0.0, 0.0, 0.0), (50.0, 0.0, 0.0)),)), 1.0)
    both = Union_((tube, Box((0, 10, 0), (5, 15, 5))))
    return [Part("block", "test block", "PLA", block, lift),
            Part("tube", "test tube", "PVA", both)]


def _closed_forms() -> dict[str, float]:
    return {"block": 40 * 30 * 20 - math.pi * R**2 * 20, "tube": math.pi * 50 + 125.0}


def _bound(name: str) -> float:
    """Relative volume bound of the inscribed polygons at TOL (cylinder and tube walls)."""
    return 0.03 if name == "tube" else 0.002


def test_bare_script_writes_the_same_solids(tmp_path):
    parts = _parts()
    folder = tmp_path / "baseline" / "t"
    folder.mkdir(parents=True)
    spec = baseline.export_parts(parts, TOL, folder / "parts")
    (tmp_path / "baseline" / "bare_manifold.py").write_text(baseline.BARE_SCRIPT)
    # the bare program imports no softwave_cad module
    assert "softwave_cad" not in baseline.BARE_SCRIPT.split('"""', 2)[2]
    assert len(spec["leaves"]) == 4
    out = tmp_path / "out"
    run = baseline.run_case([[sys.executable, str(tmp_path / "baseline" / "bare_manifold.py"),
                              str(folder / "parts.json"), str(out)]])
    assert run.exit_code == 0, run.error
    assert run.cpu_s > 0 and run.wall_s > 0
    vols = baseline.stl_volumes(out)
    exact = _closed_forms()
    for p in parts:
        mine = build_mesh(p.solid, TOL)
        assert vols[p.name] == pytest.approx(mine.volume, rel=1e-5)      # float32 STL
        assert abs(vols[p.name] - exact[p.name]) / exact[p.name] < _bound(p.name)
    # written in the print pose: the block lifted 5 mm
    lo, hi = trimesh.load(out / "block.stl").bounds
    assert lo == pytest.approx([0, 0, 5], abs=1e-4) and hi == pytest.approx([40, 30, 25],
                                                                             abs=1e-4)


@pytest.mark.skipif(shutil.which("openscad") is None, reason="openscad not installed")
def test_openscad_source_builds_the_same_solids(tmp_path):
    parts = _parts()
    spec = baseline.export_parts(parts, TOL, tmp_path / "parts")
    exact = _closed_forms()
    for p, s in zip(parts, spec["parts"]):
        src = tmp_path / f"{p.name}.scad"
        src.write_text(baseline.scad_text(s["solid"], spec["leaves"], p.print_transform))
        stl = tmp_path / f"{p.name}.stl"
        r = subprocess.run(["openscad", "-o", str(stl), str(src)], capture_output=True,
                           text=True, timeout=300, check=False)
        assert r.returncode == 0, r.stderr[-500:]
        m = trimesh.load(stl)
        # clockwise faces as OpenSCAD wants: a correct solid, positive volume, no CGAL repair
        assert m.is_watertight and m.volume > 0
        assert m.volume == pytest.approx(build_mesh(p.solid, TOL).volume, rel=1e-4)
        assert abs(m.volume - exact[p.name]) / exact[p.name] < _bound(p.name)
    lo, _ = trimesh.load(tmp_path / "block.stl").bounds
    assert lo == pytest.approx([0, 0, 5], abs=1e-4)


@pytest.mark.occ
def test_plain_cadquery_script_writes_the_same_solids(tmp_path):
    pytest.importorskip("cadquery")
    parts = _parts()
    (tmp_path / "plain_cadquery.py").write_text(baseline.CADQUERY_SCRIPT)
    (tmp_path / "parts.pickle").write_bytes(pickle.dumps({"tol": TOL, "radius": 1.0,
                                                          "parts": parts}))
    run = baseline.run_case([[sys.executable, str(tmp_path / "plain_cadquery.py"),
                              str(tmp_path / "parts.pickle"), str(tmp_path / "out")]])
    assert run.exit_code == 0, run.error
    vols = baseline.stl_volumes(tmp_path / "out")
    for name, v in _closed_forms().items():
        assert abs(vols[name] - v) / v < _bound(name)


def test_ratios_failures_and_table():
    assert baseline.ratios({"full": 6.0, "bare": 1.5, "cadquery": 9.0}) == {
        "full_over_bare": 4.0, "cadquery_over_full": 1.5}
    assert baseline.ratios({"bare": 1.0}) == {}
    run = baseline.run_case([[sys.executable, "-c", "import sys; sys.exit('boom on purpose')"]])
    assert run.exit_code == 1 and "boom on purpose" in run.error
    # CPU time of the children: a process that spins ~0.3 s of CPU reports at least that
    spin_src = "import time\nt = time.process_time()\nwhile time.process_time() - t < 0.3: pass"
    spin = baseline.run_case([[sys.executable, "-c", spin_src]])
    assert spin.exit_code == 0 and spin.cpu_s >= 0.3 and spin.wall_s >= spin.cpu_s * 0.5
    summary = {"benches": {"baseline": {"templates": {"straight": {
        "medians_s": {"full": 6.0, "bare": 1.5, "openscad": 30.0},
        "ratios": baseline.ratios({"full": 6.0, "bare": 1.5, "openscad": 30.0}),
        "cpu_ratios": {"full_over_bare": 3.0},
        "solids": []}}}}}
    rows = {r[1]: r[2] for r in key_figures(summary)}
    assert rows["straight full build / bare manifold3d script"] == "x4.00 (CPU time x3.00)"
    assert rows["straight openscad / full build"] == "x5.00"
    assert "full 6.00 s / bare 1.50 s / openscad 30.00 s" in rows[
        "straight whole processes (median)"]


def test_write_inputs_of_a_template_exports_every_solid(tmp_path):
    from softwave_cad.bench.designs import template_design

    d = template_design("straight")
    inp = baseline.write_inputs(d, tmp_path / "baseline" / "straight")
    names = [p.name for p in inp["parts"]]
    assert names[:2] == ["core_net1", "core_net2"] and any(n.startswith("mold_") for n in names)
    assert sorted(p.stem for p in inp["scad"]) == sorted(names)
    data = np.load(tmp_path / "baseline" / "straight" / "parts.npz")
    assert len(data.files) == 2 * inp["leaves"]
    for f in ("bare_manifold.py", "plain_cadquery.py"):
        assert (tmp_path / "baseline" / f).is_file()

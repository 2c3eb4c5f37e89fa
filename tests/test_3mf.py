"""Every 3MF the tool writes reads in lib3mf strict mode and in trimesh; parts named, with
their material as a 3MF base material; assembly.3mf z-up (issue 9 item 8)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from support import design_from

from softwave_cad.export.mesh_files import Y_UP_TO_Z_UP, write_3mf
from softwave_cad.foundation.errors import InternalError
from softwave_cad.kernels.meshdata import MeshData
from softwave_cad.pipeline.pipeline import build

lib3mf = pytest.importorskip("lib3mf")
trimesh = pytest.importorskip("trimesh")

SOLIDS = [("tables", "stage_tables"), ("cores", "stage_cores"), ("molds", "stage_molds")]
ROLE_NS = "https://github.com/softwave-cad/3mf/2026"


def read_strict(path):
    """{name: (material, role, vertices (n,3) placed by the build item)} via strict lib3mf."""
    w = lib3mf.get_wrapper()
    model = w.CreateModel()
    reader = model.QueryReader("3mf")
    reader.SetStrictModeActive(True)
    reader.ReadFromFile(str(path))      # raises on any strict-mode violation
    assert reader.GetWarningCount() == 0
    assert model.GetUnit() == lib3mf.ModelUnit.MilliMeter
    objs = {}
    it = model.GetMeshObjects()
    while it.MoveNext():
        o = it.GetCurrentMeshObject()
        rid, pid, has = o.GetObjectLevelProperty()
        mat = model.GetBaseMaterialGroupByID(rid).GetName(pid) if has else None
        g = o.GetMetaDataGroup()
        role = g.GetMetaDataByKey(ROLE_NS, "role").GetValue() if g.GetMetaDataCount() else None
        v = np.array([[p.Coordinates[0], p.Coordinates[1], p.Coordinates[2]]
                      for p in o.GetVertices()])
        objs[o.GetResourceID()] = (o.GetName(), mat, role, v)
    out = {}
    items = model.GetBuildItems()
    while items.MoveNext():
        item = items.GetCurrent()
        f = item.GetObjectTransform().Fields
        m = np.array([[f[r][c] for c in range(3)] for r in range(4)])   # row-vector 4x3
        name, mat, role, v = objs[item.GetObjectResourceID()]
        out[name] = (mat, role, v @ m[:3] + m[3])
    return out


def _bbox(v):
    return np.array([v.min(axis=0), v.max(axis=0)])


@pytest.mark.parametrize("template", ["straight", "precurved"])
def test_every_3mf_reads_strict_named_with_materials(tmp_path, template):
    d = design_from(template)
    out = build(d, tmp_path, formats=("stl", "3mf"), stages=SOLIDS)
    man = json.loads((out / "manifest.json").read_text())
    solids = {s["name"]: s for s in man["solids"]}
    files = [f for f in man["files"] if f["format"] == "3mf"]
    assert {f["path"] for f in files} == {f"{n}.3mf" for n in solids} | {"assembly.3mf"}
    want_mat = {n: ("PVA" if n.startswith("core_") else "PLA") for n in solids}
    for rec in files:
        path = out / rec["path"]
        objs = read_strict(path)
        scene = trimesh.load(path, force="scene")
        assert set(objs) == set(scene.geometry)
        if rec["path"] == "assembly.3mf":
            continue
        name = rec["path"][:-4]
        assert list(objs) == [name]
        mat, role, v = objs[name]
        assert mat == want_mat[name] == rec["material"] and role == solids[name]["role"]
        # the part file is the print pose: the same box as its STL, on the bed
        stl = trimesh.load(out / f"{name}.stl")
        assert np.allclose(_bbox(v), stl.bounds, atol=1e-3)
        assert np.allclose(scene.bounds, stl.bounds, atol=1e-3)
        assert _bbox(v)[0][2] == pytest.approx(0.0, abs=1e-4)


@pytest.mark.parametrize("template", ["straight", "precurved"])
def test_assembly_is_z_up(tmp_path, template):
    d = design_from(template)
    out = build(d, tmp_path, formats=("stl",), stages=SOLIDS)
    man = json.loads((out / "manifest.json").read_text())
    solids = {s["name"]: s for s in man["solids"]}
    objs = read_strict(out / "assembly.3mf")
    legs = {n for n in objs if n.endswith("_standoffs")}   # standoff legs: assembly only
    socks = {n for n in objs if n.startswith("port_inlet_")}   # inlet bosses: assembly only
    assert set(objs) - legs - socks == set(solids)
    assert legs == ({"core_net1_standoffs", "core_net2_standoffs"}
                    if d.fabrication.core.support == "standoffs" else set())
    assert socks == {"port_inlet_net1", "port_inlet_net2"}
    for n in legs | socks:
        assert objs.pop(n)[0] == "PVA"
    rec = {f["path"]: f for f in man["files"]}["assembly.3mf"]
    assert np.allclose(rec["transform_design_to_file"], Y_UP_TO_Z_UP)
    for name, (mat, _role, v) in objs.items():
        assert mat == ("PVA" if name.startswith("core_") else "PLA") == rec["materials"][name]
        # (x, y, z) design -> (x, -z, y): x kept, design height becomes z
        lo, hi = np.array(solids[name]["bbox_design_mm"])
        expect = np.array([[lo[0], -hi[2], lo[1]], [hi[0], -lo[2], hi[1]]])
        assert np.allclose(_bbox(v), expect, atol=1e-4)
    every = np.vstack([v for _, _, v in objs.values()])
    ext = np.ptp(every, axis=0)
    length, width = d.body.length_mm, d.body.width_mm
    # lying flat as cast: long along x, the width across y, the stack height along z
    assert ext[0] > length and width < ext[1] < ext[0] and ext[2] < width
    # up is up: the top halves above the bottom halves, the cores between their floors/lids
    z = {n: _bbox(v)[:, 2] for n, (_, _, v) in objs.items()}
    bottom = [z[n] for n in z if n.startswith("mold_bottom")]
    top = [z[n] for n in z if n.startswith("mold_top")]
    assert min(t[0] for t in top) >= max(b[0] for b in bottom)
    assert np.mean([t.mean() for t in top]) > np.mean([b.mean() for b in bottom])
    for n in (k for k in z if k.startswith("core_")):
        assert z[n][0] > min(b[0] for b in bottom) and z[n][1] < max(t[1] for t in top)
    scene = trimesh.load(out / "assembly.3mf", force="scene")
    assert np.allclose(scene.bounds, _bbox(every), atol=1e-4)


def test_writer_transform_mirror_and_refusals(tmp_path):
    box = trimesh.creation.box((10.0, 20.0, 30.0))
    mesh = MeshData(box.vertices + [5.0, 10.0, 15.0], box.faces)
    move = np.eye(4)
    move[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]   # 90 deg about z
    move[:3, 3] = [100.0, 0.0, 7.0]
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    p = write_3mf(tmp_path / "t.3mf", [("moved", mesh, move, "PLA", "test part"),
                                       ("mirrored", mesh, mirror, "silicone"),
                                       ("plain", mesh, None)])
    objs = read_strict(p)
    assert np.allclose(_bbox(objs["moved"][2]), [[80.0, 0.0, 7.0], [100.0, 10.0, 37.0]])
    assert np.allclose(_bbox(objs["mirrored"][2]), [[-10.0, 0.0, 0.0], [0.0, 20.0, 30.0]])
    assert objs["moved"][:2] == ("PLA", "test part") and objs["mirrored"][0] == "silicone"
    assert objs["plain"][:2] == (None, None)
    scene = trimesh.load(p, force="scene")
    for n in scene.graph.nodes_geometry:
        tm = scene.geometry[scene.graph[n][1]].copy()
        tm.apply_transform(scene.graph[n][0])
        assert tm.volume == pytest.approx(6000.0, rel=1e-9)   # mirror keeps outward normals
    with pytest.raises(InternalError, match="uniquely named"):
        write_3mf(tmp_path / "u.3mf", [("a", mesh, None), ("a", mesh, None)])
    with pytest.raises(InternalError, match="has none"):
        write_3mf(tmp_path / "e.3mf", [("e", MeshData(np.zeros((0, 3)), np.zeros((0, 3))),
                                        None)])

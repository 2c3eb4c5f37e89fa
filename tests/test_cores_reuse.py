"""The cores stage reuses what the design checks built (routed paths, sag solves, core parts,
their fit checks) and records the same figures as when it builds them itself."""

from __future__ import annotations

import json

from support import design_from

from softwave_cad.checks.run import run_checks
from softwave_cad.pipeline import stage_cores
from softwave_cad.pipeline.context import BuildContext


def _cores_stage(d, layout, tmp_path, checked):
    ctx = BuildContext(design=d, layout=layout, out_dir=tmp_path, formats=("stl",))
    ctx.outputs.checked_cores = checked
    stage_cores.run(ctx)
    return ctx


def test_cores_stage_with_and_without_the_checks_products_agree(tmp_path):
    d = design_from("straight")
    rep = run_checks(d)
    assert rep.passed and rep.cores.supports is not None and rep.cores.parts is not None
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    reused = _cores_stage(d, rep.layout, tmp_path / "a", rep.cores)
    alone = _cores_stage(d, rep.layout, tmp_path / "b", None)
    # the reusing stage hands on the very objects the checks built
    assert reused.outputs.core_supports is rep.cores.supports
    assert reused.outputs.core_parts is rep.cores.parts
    assert alone.outputs.core_supports is not rep.cores.supports
    for key in ("core_sag_checks", "core_fit_checks", "routing_checks"):
        assert json.dumps(reused.figures[key]) == json.dumps(alone.figures[key])
    a = {v["name"]: v["support"] for v in reused.solids}
    b = {v["name"]: v["support"] for v in alone.solids}
    assert json.dumps(a, sort_keys=True) == json.dumps(b, sort_keys=True)
    sags = [v["sag_mm"] for v in a.values()]
    assert len(sags) == 2 and all(0.0 < s <= d.fabrication.core.max_sag_mm for s in sags)
    for name in ("core_net1.stl", "core_net2.stl"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()

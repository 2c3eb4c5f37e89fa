"""The casting plan (`casting.steps`): every printed part, the silicone per pour, the bolts,
laying the cores, dissolving and the ports, with the design's own numbers."""

from __future__ import annotations

import pytest
from support import design_from

from softwave_cad.layout.rules import make_layout
from softwave_cad.parts.mold.casting import casting_steps, silicone_per_pour
from softwave_cad.parts.molds import mold_plan, parts_of_plan
from softwave_cad.routing import route_networks


def _steps(d, pours):
    plan = mold_plan(d, route_networks(d, make_layout(d)))
    parts = parts_of_plan(d, plan)
    sil = [silicone_per_pour(d, label, cav, sprue) for label, cav, sprue in pours]
    return plan, parts, sil, casting_steps(d, plan, parts, sil)


@pytest.mark.parametrize("template", ["straight", "precurved"])
def test_one_pour_steps_name_every_part_the_silicone_and_the_bolts(template):
    d = design_from(template)
    plan, parts, sil, steps = _steps(d, [("pour", 170000.0, 2000.0)])
    text = "\n".join(steps)
    for p in parts:
        assert p.name in steps[0]                          # the print list
    assert "core_net1 and core_net2 in PVA" in steps[0]
    lay = next(s for s in steps if s.startswith("Lay each PVA core"))
    assert "standoff legs" in lay                           # the default support
    assert steps.index(lay) < next(i for i, s in enumerate(steps) if s.startswith("Pour:"))
    assert f"{len(plan.bolts)} flange holes of 4.5 mm" in text and len(plan.bolts) >= 4
    # silicone: cavity + sprue and vents + 10 %, 1:1 by weight at 1.08 g/cm^3
    mix = (170000.0 + 2000.0) * 1.1 * d.body.density_kg_m3 * 1e-6
    assert sil[0]["mix_g"] == pytest.approx(mix, rel=1e-12)
    assert f"Mix {mix / 2:.1f} g part A + {mix / 2:.1f} g part B" in text
    c = d.fabrication.casting
    assert f"{c.dissolve_water_c:g} C" in text
    assert f"socket {c.tube_outer_diameter_mm:g} mm wide and {c.socket_depth_mm:g} mm deep" in text
    assert "engraved" in text


def test_two_pour_steps_pour_twice_and_lay_the_cores_in_the_groove():
    d = design_from("straight", fabrication__core__support="two_pour")
    plan, _parts, sil, steps = _steps(d, [("pour 1 (first layer)", 80000.0, 900.0),
                                          ("pour 2 (second layer)", 90000.0, 1000.0)])
    text = "\n".join(steps)
    assert plan.two_pour and "Pour 1 (first layer)" in text and "Pour 2 (second layer)" in text
    for s in sil:
        assert f"{s['part_a_g']:.1f} g part A" in text
    assert "into its groove" in text and "standoff legs" not in text


def test_digits_off_says_mark_by_hand():
    d = design_from("straight", fabrication__casting__port_digits=False)
    text = "\n".join(_steps(d, [("pour", 1000.0, 10.0)])[3])
    assert "mark each inlet's network number by hand" in text and "engraved" not in text

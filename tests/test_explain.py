"""Every check name the tool can report has a plain-language meaning (checks/explain.py)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from support import TEMPLATES, design_from

from softwave_cad.checks.explain import closest, meaning
from softwave_cad.checks.run import run_checks
from softwave_cad.cli import cli as main

PKG = Path(__file__).resolve().parents[1] / "softwave_cad"

# designs that fail in different places: layout, body, routing refusals, strain, mold, STEP
FAILING = [
    ("straight", {"channels__count_per_network": 40}),
    ("precurved", {"fabrication__core__bend_radius_mm": 0.8}),
    ("precurved", {"body__height_mm": 3.0}),
    ("precurved", {"body__width_mm": 12.0}),
    ("straight", {"channels__topology": "comb", "fabrication__core__profile": "teardrop"}),
    ("precurved", {"channels__topology": "comb", "fabrication__formats": ["stl", "step"]}),
    ("precurved", {"fabrication__core__profile": "teardrop",
                   "fabrication__formats": ["stl", "step"]}),
    ("precurved", {"fabrication__printer__bed_x_mm": 60.0, "fabrication__printer__bed_y_mm": 60.0}),
    ("precurved", {"fabrication__printer__max_height_mm": 8.0}),
    ("precurved", {"fabrication__strain_layer__sheet_x_mm": 40.0,
                   "fabrication__strain_layer__sheet_y_mm": 40.0}),
    ("precurved", {"actuation__controller_max_mbar": 50.0}),
    ("precurved", {"actuation__max_predicted_twr": 1e-4}),
]


def _names_from_cli(path: Path) -> list[str]:
    res = CliRunner().invoke(main, ["check", "--json", str(path)])
    assert res.exit_code in (0, 1), res.output
    return [c["name"] for c in json.loads(res.output)["checks"]]


@pytest.mark.parametrize("template", ["precurved", "straight"])
def test_template_checks_have_meanings(template: str) -> None:
    names = _names_from_cli(TEMPLATES / f"{template}.toml")
    assert len(names) > 30
    for n in names:
        assert len(meaning(n)) > 20, n


@pytest.mark.parametrize("template, overrides", FAILING)
def test_failing_design_checks_have_meanings(template: str, overrides: dict) -> None:
    d = design_from(template, **overrides)
    rep = run_checks(d)
    assert not rep.passed, overrides
    for r in rep.results:
        assert len(meaning(r.name)) > 20, r.name


def test_every_literal_check_name_in_the_source_has_a_meaning() -> None:
    """Names written in the code (check("x", ...), CheckResult("x", ...), DesignCheckError(...,
    ["x"])) and the f-string patterns, each filled with a sample value."""
    rx = re.compile(r'(?:\bcheck|CheckResult)\(\s*f?"([^"]+)"|, \["([a-z0-9_]+)"\]\)')
    found: set[str] = set()
    for f in PKG.rglob("*.py"):
        for a, b in rx.findall(f.read_text()):
            found.add(a or b)
    samples = {"{'start' if idx == 0 else 'end'}": "start", "{n}": "1", "{s.index}": "2",
               "{p.name}": None, "{k}": "face_wall_mm"}
    checked = 0
    for pattern in sorted(found):
        name = pattern
        for k, v in samples.items():
            if k in name:
                if v is None:  # part names: cores and mold parts
                    name = name.replace(k, "core_net1" if "print_height" in name or
                                        "fits_bed" in name else "mold_top_1")
                else:
                    name = name.replace(k, v)
        assert "{" not in name, name
        assert len(meaning(name)) > 20, name
        checked += 1
    assert checked > 40


def test_unknown_name_names_the_closest() -> None:
    with pytest.raises(KeyError, match="undefined_side"):
        meaning("undefined_sides")
    assert closest("tube_clearence") == "tube_clearance"
    assert closest("zzzz") is None

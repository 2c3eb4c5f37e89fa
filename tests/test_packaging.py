"""Packaging (issue 10): templates from the one top-level source via importlib.resources, no
checkout paths in the package, the [step] extra, LICENSE, one version, `python -m`, schema."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
from importlib import metadata
from typing import Any

import pytest
from click.testing import CliRunner
from support import ROOT, TEMPLATES, template_data

import softwave_cad
from softwave_cad.cli import cli
from softwave_cad.design.templates import template_names, template_text

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_templates_come_from_the_one_top_level_folder():
    assert template_names() == sorted(p.stem for p in TEMPLATES.glob("*.toml"))
    for name in template_names():
        assert template_text(name) == (TEMPLATES / f"{name}.toml").read_text()
    link = ROOT / "softwave_cad" / "templates"
    assert link.is_symlink() and link.resolve() == TEMPLATES.resolve()   # no second copy
    data = PYPROJECT["tool"]["setuptools"]["package-data"]["softwave_cad"]
    assert "templates/*.toml" in data


def test_no_code_path_depends_on_the_checkout():
    for f in (ROOT / "softwave_cad").rglob("*.py"):
        text = f.read_text()
        assert "parents[" not in text, f
        assert not re.search(r"\"tests\"|'tests'", text) or f.name == "pin.py", f


def test_new_works_from_any_folder(tmp_path, monkeypatch):
    runner = CliRunner()
    monkeypatch.chdir(tmp_path)
    res = runner.invoke(cli, ["new", "straight", "my robot.toml"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "my robot.toml").read_text()
    want = template_text("straight").splitlines()
    got = text.splitlines()
    diff = [(a, b) for a, b in zip(want, got) if a != b]
    assert len(want) == len(got) and len(diff) == 1
    assert diff[0][1].startswith('name = "my_robot"')
    bad = runner.invoke(cli, ["new", "nope", str(tmp_path / "x.toml")])
    assert bad.exit_code == 2 and "must be one of precurved, straight" in bad.stderr


def test_step_is_an_extra():
    deps = PYPROJECT["project"]["dependencies"]
    assert not any(d.startswith("cadquery") for d in deps)
    assert any(d.startswith("cadquery") for d in PYPROJECT["project"]["optional-dependencies"][
        "step"])


def test_license_and_one_version():
    lic = (ROOT / "LICENSE").read_text()
    assert lic.startswith("MIT License") and "WITHOUT WARRANTY OF ANY KIND" in lic
    assert PYPROJECT["project"]["license"] == "MIT"
    assert softwave_cad.__version__ == metadata.version("softwave-cad")
    literals = [f for f in (ROOT / "softwave_cad").rglob("*.py")
                if re.search(r"__version__\s*=\s*[\"']", f.read_text())]
    assert literals == []


def test_python_dash_m_is_the_cli():
    out = subprocess.run([sys.executable, "-m", "softwave_cad", "--version"],
                         capture_output=True, text=True, cwd=ROOT, check=False)
    assert out.returncode == 0 and metadata.version("softwave-cad") in out.stdout
    bad = subprocess.run([sys.executable, "-m", "softwave_cad", "check", "missing.toml"],
                         capture_output=True, text=True, cwd=ROOT, check=False)
    assert bad.returncode == 2 and bad.stderr.strip() == \
        "error: missing.toml: design file not found"


# ---------------------------------------------------------------- JSON Schema
def _resolve(schema: dict, root: dict) -> dict:
    while "$ref" in schema:
        ref = schema["$ref"].removeprefix("#/$defs/")
        schema = root["$defs"][ref]
    return schema


def violations(value: Any, schema: dict, root: dict, path: str = "") -> list[str]:
    """A small JSON Schema check (the keywords pydantic writes: type, enum, const, bounds,
    properties, required, additionalProperties, items, anyOf, pattern, length)."""
    schema = _resolve(schema, root)
    if "anyOf" in schema:
        subs = [violations(value, s, root, path) for s in schema["anyOf"]]
        return [] if any(not s for s in subs) else [f"{path}: matches no anyOf branch"]
    out = []
    typ = schema.get("type")
    kinds = {"object": dict, "array": (list, tuple), "string": str, "boolean": bool,
             "null": type(None)}
    if typ == "number":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
    elif typ == "integer":
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = typ is None or isinstance(value, kinds[typ])
    if not ok:
        return [f"{path}: {value!r} is not {typ}"]
    if "enum" in schema and value not in schema["enum"]:
        out.append(f"{path}: {value!r} not in {schema['enum']}")
    if "const" in schema and value != schema["const"]:
        out.append(f"{path}: {value!r} != {schema['const']!r}")
    for key, test in (("minimum", lambda v, b: v >= b), ("maximum", lambda v, b: v <= b),
                      ("exclusiveMinimum", lambda v, b: v > b),
                      ("exclusiveMaximum", lambda v, b: v < b)):
        if key in schema and not test(value, schema[key]):
            out.append(f"{path}: {value!r} breaks {key} {schema[key]}")
    if isinstance(value, str):
        if "pattern" in schema and not re.search(schema["pattern"], value):
            out.append(f"{path}: {value!r} does not match {schema['pattern']}")
        if len(value) < schema.get("minLength", 0) or len(value) > schema.get("maxLength", 1e9):
            out.append(f"{path}: length of {value!r}")
    if isinstance(value, dict):
        props = schema.get("properties", {})
        for req in schema.get("required", []):
            if req not in value:
                out.append(f"{path}.{req}: required")
        for k, v in value.items():
            if k in props:
                out += violations(v, props[k], root, f"{path}.{k}")
            elif schema.get("additionalProperties") is False:
                out.append(f"{path}.{k}: not allowed")
    if isinstance(value, (list, tuple)) and "items" in schema:
        for i, v in enumerate(value):
            out += violations(v, schema["items"], root, f"{path}[{i}]")
    return out


@pytest.fixture(scope="module")
def written_schema(tmp_path_factory) -> dict:
    p = tmp_path_factory.mktemp("schema") / "design.schema.json"
    res = CliRunner().invoke(cli, ["schema", "-o", str(p)])
    assert res.exit_code == 0, res.output
    return json.loads(p.read_text())


@pytest.mark.parametrize("name", ["precurved", "straight"])
def test_templates_validate_against_the_written_schema(written_schema, name):
    assert written_schema["$schema"].endswith("2020-12/schema")
    assert violations(template_data(name), written_schema, written_schema) == []


@pytest.mark.parametrize("key, value, words", [
    (("body", "height_mm"), -1.0, "minimum"),
    (("body", "heigth_mm"), 9.0, "not allowed"),
    (("channels", "topology"), "spiral", "not in"),
    (("fabrication", "formats"), ["stl", "obj"], "not in"),
    (("name",), "a b", "does not match"),
])
def test_the_schema_refuses_what_the_loader_refuses(written_schema, key, value, words):
    from softwave_cad.design.load import parse_design
    from softwave_cad.foundation.errors import FieldError

    data = template_data("precurved")
    node = data
    for k in key[:-1]:
        node = node[k]
    node[key[-1]] = value
    v = violations(data, written_schema, written_schema)
    assert len(v) == 1 and words in v[0], v
    with pytest.raises(FieldError):
        parse_design(data)


def test_schema_prints_without_o():
    res = CliRunner().invoke(cli, ["schema"])
    assert res.exit_code == 0
    assert json.loads(res.stdout)["properties"].keys() >= {"name", "body", "wave", "channels",
                                                          "actuation", "fabrication"}

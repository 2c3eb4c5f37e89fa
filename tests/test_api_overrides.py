"""A design loaded with ``overrides`` (and changed with ``replace``) through the Python API is
recorded in manifest.json like ``softwave-cad build FILE --set KEY=VALUE``: ``source`` the
design file, ``overrides`` the changed dotted keys with the values the design holds."""

from __future__ import annotations

import gc
import json

import pytest
from support import TEMPLATES

import softwave_cad as sw
from softwave_cad import api
from softwave_cad.pipeline import output_folder

STRAIGHT = TEMPLATES / "straight.toml"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("api_overrides")
    d = sw.load(STRAIGHT, overrides={"body.height_mm": 8.5})
    d = sw.replace(d, {"wave.amplitude_mm": d.wave.amplitude_mm * 0.9}, name="api_ov")
    return d, sw.build(d, out, formats=("stl",))


def test_manifest_records_the_file_and_every_override(built):
    d, res = built
    man = json.loads((res.folder / "manifest.json").read_text())
    assert man["source"] == str(STRAIGHT.resolve())
    assert man["overrides"] == {"body.height_mm": 8.5,
                                "wave.amplitude_mm": d.wave.amplitude_mm, "name": "api_ov"}
    assert man["design"]["body"]["height_mm"] == 8.5 and man["design"]["name"] == "api_ov"
    assert res.manifest["overrides"] == man["overrides"]


def test_the_cli_may_replace_the_api_build_of_the_same_file(built):
    _, res = built
    output_folder.check_replaceable(res.folder, str(STRAIGHT.resolve()), force=False)
    with pytest.raises(sw.InputError, match="not of"):
        output_folder.check_replaceable(res.folder, None, force=False)


def test_origin_follows_template_and_replace_not_equal_values():
    t = sw.template("straight", {"body.height_mm": 8.0})
    assert api._origin(t) == (None, {"body.height_mm": 8.0})
    r = sw.replace(t, name="x")
    assert api._origin(r) == (None, {"body.height_mm": 8.0, "name": "x"})
    assert api._origin(t) == (None, {"body.height_mm": 8.0})      # the original unchanged
    same_values = sw.Design.model_validate(t.model_dump())       # equal, not made by the API
    assert same_values == t and api._origin(same_values) == (None, {})
    loaded = sw.load(STRAIGHT)
    assert api._origin(loaded) == (STRAIGHT.resolve(), {})


def test_origins_are_not_kept_alive():
    before = len(api._ORIGINS)
    for _ in range(20):
        sw.replace(sw.template("straight"), name="tmp")
    gc.collect()
    assert len(api._ORIGINS) <= before

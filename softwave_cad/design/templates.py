"""The design templates shipped inside the package (``softwave_cad/templates/*.toml``).

The top-level ``templates/`` folder of the repository is their one source: the package folder
``softwave_cad/templates`` links to it and the wheel carries the files as package data, so
they are read with :mod:`importlib.resources` in a checkout, an editable and a normal install.
"""

from __future__ import annotations

import tomllib
from importlib.resources import files
from importlib.resources.abc import Traversable
from typing import Any

from ..foundation.errors import FieldError


def _folder() -> Traversable:
    return files("softwave_cad").joinpath("templates")


def template_names() -> list[str]:
    """Names of the shipped templates, e.g. ``["precurved", "straight"]``."""
    return sorted(p.name[:-5] for p in _folder().iterdir() if p.name.endswith(".toml"))


def template_text(name: str) -> str:
    """TOML text of template ``name`` (comments kept).

    Raises:
        FieldError: no template of that name (the message lists the known ones).
    """
    names = template_names()
    if name not in names:
        raise FieldError("template", name, f"must be one of {', '.join(names)}")
    return _folder().joinpath(f"{name}.toml").read_text(encoding="utf-8")


def template_data(name: str) -> dict[str, Any]:
    """Template ``name`` as the mapping a design file is read into."""
    return tomllib.loads(template_text(name))

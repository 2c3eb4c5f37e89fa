"""softwave-cad: from traveling-wave parameters to a buildable fluid-driven soft robot.

Units: millimetres, seconds and millibar at every interface; radians for angles.

The Python API (imported on first use, so ``import softwave_cad`` stays light)::

    import softwave_cad as sw
    d = sw.load("my.toml", overrides={"body.height_mm": 8.0})
    sw.check(d).passed
    res = sw.build(sw.replace(d, {"channels.count_per_network": 12}), "out")
"""

from __future__ import annotations

import importlib
from typing import Any

# public name -> module (relative to this package) that defines it
_API = {
    "load": "api", "check": "api", "build": "api", "replace": "api", "template": "api",
    "template_names": "api", "meaning": "api", "read_build": "api", "BuildResult": "api",
    "Design": "design.schema", "CheckReport": "checks.run", "CheckResult": "foundation.results",
    "SoftwaveError": "foundation.errors", "InputError": "foundation.errors",
    "FieldError": "foundation.errors", "DesignCheckError": "foundation.errors",
    "ProofError": "foundation.errors",
}

__all__ = ["BuildResult", "CheckReport", "CheckResult", "Design", "DesignCheckError",
           "FieldError", "InputError", "ProofError", "SoftwaveError", "__version__", "build",
           "check", "load", "meaning", "read_build", "replace", "template", "template_names"]


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version  # noqa: PLC0415

    try:
        return version("softwave-cad")
    except PackageNotFoundError:  # a checkout on sys.path, not installed
        return "0+unknown"


def __getattr__(name: str) -> Any:
    if name == "__version__":
        return _version()
    if name in _API:
        value = getattr(importlib.import_module(f".{_API[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    dunders = {n for n in globals() if n.startswith("__") and n.endswith("__")}
    return sorted(dunders | set(__all__))

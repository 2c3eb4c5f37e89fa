"""Read a TOML design file into a validated :class:`Design`; one-line errors."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Mapping

from pydantic import ValidationError

from ..foundation.errors import FieldError, InputError
from .overrides import apply_overrides, check_keys
from .schema import Design

_BOUND_WORDS = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}


def _bound_text(err: dict[str, Any]) -> str:
    """Turn one pydantic error into the rule broken, e.g. ``must be > 0``."""
    ctx = err.get("ctx") or {}
    for key, sym in _BOUND_WORDS.items():
        if key in ctx:
            return f"must be {sym} {ctx[key]}"
    typ = err["type"]
    if typ == "missing":
        return "is required but missing"
    if typ == "extra_forbidden":
        return "is not a known field (check the spelling)"
    if typ == "finite_number":
        return "must be a finite number"
    if typ == "literal_error":
        return f"must be one of {ctx.get('expected')}"
    if typ.endswith(("_type", "_parsing", "_from_float")):
        return f"has the wrong type ({err['msg'].lower()})"
    return err["msg"]


def _first_nan(data: Any, path: str = "") -> tuple[str, float] | None:
    if isinstance(data, dict):
        for k, v in data.items():
            hit = _first_nan(v, f"{path}.{k}" if path else str(k))
            if hit:
                return hit
    elif isinstance(data, list):
        for i, v in enumerate(data):
            hit = _first_nan(v, f"{path}[{i}]")
            if hit:
                return hit
    elif isinstance(data, float) and not math.isfinite(data):
        return path, data
    return None


def parse_design(data: dict[str, Any], source: str | None = None) -> Design:
    """Validate a mapping (as read from TOML) into a :class:`Design`.

    Raises:
        FieldError: the first offending field, its value and its bound.
    """
    nan = _first_nan(data)
    if nan:
        raise FieldError(nan[0], nan[1], "must be a finite number", source)
    try:
        return Design.model_validate(data)
    except FieldError as exc:  # raised inside a model validator
        raise FieldError(exc.field, exc.value, exc.bound, source) from None
    except ValidationError as exc:
        errs = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")  # typos first
        err = errs[0]
        field = ""
        for part in err["loc"]:
            field += f"[{part}]" if isinstance(part, int) else (f".{part}" if field else str(part))
        field = field or "<design>"
        value = err.get("input")
        if err["type"] == "missing":
            value = None
        if isinstance(value, dict):
            value = "{...}"
        inner = (err.get("ctx") or {}).get("error")
        if isinstance(inner, FieldError):
            raise FieldError(inner.field, inner.value, inner.bound, source) from None
        raise FieldError(field, value, _bound_text(err), source) from None


def load_design(path: str | Path, overrides: Mapping[str, Any] | None = None) -> Design:
    """Load and validate a TOML design file, with dotted-key ``overrides`` applied first
    (``{"body.height_mm": 8.0}``, see :mod:`.overrides`).

    Raises:
        InputError: the file is missing, unreadable or not TOML.
        FieldError: a field is missing, unknown, mistyped or out of bounds (an override key
            that is no field names the closest one).
    """
    if overrides:
        check_keys(overrides)
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{p}: design file not found") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read design file ({exc.strerror})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise InputError(f"{p}: design file is not UTF-8 text") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: TOML syntax error: {exc}") from None
    return parse_design(apply_overrides(data, overrides), source=str(p))

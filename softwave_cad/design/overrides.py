"""Apply dotted-key overrides (``"wave.amplitude_mm": 3.0``) to a design mapping."""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any


def apply_overrides(data: Mapping[str, Any], overrides: Mapping[str, Any] | None,
                    sep: str = ".") -> dict[str, Any]:
    """A deep copy of ``data`` with each ``section<sep>field`` key set (sections created)."""
    out = copy.deepcopy(dict(data))
    for key, val in (overrides or {}).items():
        *path, last = key.split(sep)
        node = out
        for p in path:
            node = node.setdefault(p, {})
        node[last] = val
    return out

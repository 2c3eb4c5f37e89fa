"""Result of one design check."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class CheckResult:
    """One check: ``figure`` compared with ``bound`` (``relation`` e.g. ">=", "<=", "==").

    ``detail`` says where it fails (which channels, which x) in one line.
    """

    name: str
    passed: bool
    figure: float | int | str | None
    bound: float | int | str | None
    relation: str
    unit: str = ""
    detail: str = ""
    group: str = "layout"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def check(name: str, figure: float, relation: str, bound: float, unit: str = "",
          detail: str = "", group: str = "layout", eps: float = 1e-9) -> CheckResult:
    """Build a :class:`CheckResult` by comparing figure with bound (with a small tolerance)."""
    ok = {
        ">=": figure >= bound - eps,
        ">": figure > bound + eps,
        "<=": figure <= bound + eps,
        "<": figure < bound - eps,
        "==": abs(figure - bound) <= eps,
    }[relation]
    return CheckResult(name, bool(ok), figure, bound, relation, unit, "" if ok else detail, group)

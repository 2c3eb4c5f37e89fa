"""Results of design checks (:class:`CheckResult`) and of file read-back proofs
(:class:`ProofResult`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from .tolerances import TOL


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
          detail: str = "", group: str = "layout", eps: float = TOL.check_abs) -> CheckResult:
    """Build a :class:`CheckResult` by comparing figure with bound (with a small tolerance)."""
    ok = {
        ">=": figure >= bound - eps,
        ">": figure > bound + eps,
        "<=": figure <= bound + eps,
        "<": figure < bound - eps,
        "==": abs(figure - bound) <= eps,
    }[relation]
    return CheckResult(name, bool(ok), figure, bound, relation, unit, "" if ok else detail, group)


@dataclass(frozen=True)
class ProofCheck:
    """One check of a file's read-back proof: ``figure`` against ``bound``.

    ``extra`` holds further figures of the check recorded with it (e.g. the volumes or the
    boxes compared); ``bound``/``unit`` left at None are not recorded.
    """

    name: str
    passed: bool
    figure: Any
    bound: Any = None
    unit: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"passed": self.passed, "figure": self.figure}
        if self.bound is not None:
            out["bound"] = self.bound
        if self.unit is not None:
            out["unit"] = self.unit
        out.update(self.extra)
        return out


@dataclass(frozen=True)
class ProofResult:
    """Read-back proof of one file: its checks, figures of the whole file (e.g. triangles) and
    what the reader measured (``diagnosis``)."""

    checks: tuple[ProofCheck, ...]
    figures: dict[str, Any] = field(default_factory=dict)
    diagnosis: dict[str, Any] | None = None

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def failed(self) -> list[ProofCheck]:
        return [c for c in self.checks if not c.passed]

    def check(self, name: str) -> ProofCheck:
        return next(c for c in self.checks if c.name == name)

    def passes(self) -> dict[str, bool]:
        """check name -> passed."""
        return {c.name: c.passed for c in self.checks}

    def as_dict(self) -> dict[str, Any]:
        """The manifest's record: passed, checks by name, figures, diagnosis."""
        out: dict[str, Any] = {"passed": self.passed,
                               "checks": {c.name: c.as_dict() for c in self.checks}}
        out.update(self.figures)
        if self.diagnosis is not None:
            out["diagnosis"] = self.diagnosis
        return out

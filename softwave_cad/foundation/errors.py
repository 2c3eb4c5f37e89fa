"""One exception family; every member is also a ``ValueError``.

Exit codes of the CLI follow the class: :class:`InputError` -> 2 (the input itself is
unusable), :class:`DesignCheckError` and :class:`ProofError` -> 1 (the design or a
produced file failed a check).
"""

from __future__ import annotations


class SoftwaveError(ValueError):
    """Base of all errors raised on purpose by softwave-cad."""

    exit_code = 1


class InputError(SoftwaveError):
    """Unusable input: unreadable file, bad TOML/CSV, schema violation (exit 2)."""

    exit_code = 2


MESSAGE_VALUE_CHARS = 80  # a value is echoed in a message up to this many characters


def short_repr(value: object, limit: int = MESSAGE_VALUE_CHARS) -> str:
    """``repr(value)`` cut to ``limit`` characters, saying how long it was (huge inputs)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(text)} characters)"


class FieldError(InputError):
    """A named field holds a value outside its bound.

    Args:
        field: dotted field name, e.g. ``body.height_mm``.
        value: the offending value.
        bound: the rule it breaks, e.g. ``must be > 0``.
    """

    def __init__(self, field: str, value: object, bound: str, source: str | None = None):
        self.field, self.value, self.bound = field, value, bound
        prefix = f"{source}: " if source else ""
        super().__init__(f"{prefix}`{field}` = {short_repr(value)}: {bound}")


class DesignCheckError(SoftwaveError):
    """Each field is fine but the design is not buildable; names the failed check(s).

    Args:
        message: the whole sentence a user reads.
        checks: names of the failed checks.
        detail: where and why, without the check's name (a failed check's ``detail``);
            the message when not given.
    """

    exit_code = 1

    def __init__(self, message: str, checks: list[str] | None = None,
                 detail: str | None = None):
        self.checks = checks or []
        self.detail = message if detail is None else detail
        super().__init__(message)

    @classmethod
    def check_failed(cls, name: str, detail: str) -> DesignCheckError:
        """"Check `name` failed: detail", naming the check."""
        return cls(f"Check `{name}` failed: {detail}", [name], detail)


class InternalError(SoftwaveError):
    """A contract inside the package was broken: a bug, not bad input (exit 1)."""

    exit_code = 1


class ProofError(SoftwaveError):
    """A produced file failed its read-back proof (exit 1)."""

    exit_code = 1

"""Whether the optional OCC kernel (cadquery, the ``[step]`` extra) is installed, without
importing it."""

from __future__ import annotations

import importlib.util

from ..foundation.errors import InputError

STEP_INSTALL = "pip install 'softwave-cad[step]'"


def occ_installed() -> bool:
    """True when cadquery and its OCP bindings can be imported."""
    return all(importlib.util.find_spec(m) is not None for m in ("cadquery", "OCP"))


def require_occ(what: str = "STEP output") -> None:
    """Refuse ``what`` in one line when cadquery is missing.

    Raises:
        InputError: cadquery is not installed (exit 2); the message says how to install it.
    """
    if not occ_installed():
        raise InputError(f"{what} needs cadquery, which is not installed: {STEP_INSTALL}")

"""Checks contributed by the routing, core, mold, strain-layer and prediction modules.

Each contributor is a function (design, layout) -> list[CheckResult]; a contributor that
refuses the design outright raises DesignCheckError, reported as its named failed check.
"""

from __future__ import annotations

from typing import Callable

from ..design.schema import Design
from ..errors import DesignCheckError
from ..layout.types import Layout
from .result import CheckResult

Contributor = Callable[[Design, Layout], list[CheckResult]]


def _routing(design: Design, layout: Layout) -> list[CheckResult]:
    from ..routing.checks import routing_checks  # noqa: PLC0415
    from ..routing.serpentine import route_networks  # noqa: PLC0415

    return routing_checks(design, layout, route_networks(design, layout))


def _cores(design: Design, layout: Layout) -> list[CheckResult]:
    """Each PVA core on the bed (best in-plane rotation) and under the print height (issue 3)."""
    from ..parts.cores import core_fit_checks, core_parts  # noqa: PLC0415
    from ..routing.comb import comb_fingers  # noqa: PLC0415
    from ..routing.serpentine import route_networks  # noqa: PLC0415

    fingers = comb_fingers(design, layout) if design.channels.topology == "comb" else None
    return core_fit_checks(design, core_parts(design, route_networks(design, layout), fingers))


def _mold(design: Design, layout: Layout) -> list[CheckResult]:
    from ..parts.molds import mold_checks  # noqa: PLC0415  (issue 4)
    from ..routing.serpentine import route_networks  # noqa: PLC0415

    return mold_checks(design, core_paths=route_networks(design, layout))


def _strain(design: Design, layout: Layout) -> list[CheckResult]:
    from ..strain.checks import strain_checks  # noqa: PLC0415  (issue 4)

    return strain_checks(design, layout)


def _contributors() -> list[tuple[str, Contributor]]:
    return [("routing", _routing), ("cores", _cores), ("mold", _mold),
            ("strain_layers", _strain)]


def fabrication_checks(design: Design, layout: Layout) -> list[CheckResult]:
    """Run every contributor; a refusal becomes a failed check named by the error."""
    out: list[CheckResult] = []
    for group, fn in _contributors():
        try:
            out += fn(design, layout)
        except DesignCheckError as exc:
            name = exc.checks[0] if exc.checks else group
            out.append(CheckResult(name, False, None, None, "", "",
                                   str(exc).split(": ", 1)[-1], group))
    return out

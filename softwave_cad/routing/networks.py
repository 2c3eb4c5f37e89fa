"""The routing topologies by name (``channels.topology``) and :func:`route_networks`.

Each topology is a function ``(Design, Layout) -> {network: Path}`` in its own module; the
topologies do not import each other (their shared lanes: :mod:`.lanes`).
"""

from __future__ import annotations

from collections.abc import Callable

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..geometry.path import Path
from ..layout.types import Layout
from .comb import comb_networks
from .serpentine import serpentine_networks

TOPOLOGIES: dict[str, Callable[[Design, Layout], dict[int, Path]]] = {
    "serpentine": serpentine_networks,
    "comb": comb_networks,
}


def route_networks(design: Design, layout: Layout) -> dict[int, Path]:
    """Centreline of networks 1 and 2 (design coordinates, mm): the whole serpentine, or for
    the comb topology the lane with its stubs (fingers: ``routing.comb.comb_fingers``)."""
    other = [n for n in layout.networks if n not in (1, 2)]
    if other:
        raise DesignCheckError.check_failed(
            "networks", f"network(s) {other} cannot be routed in one layer with "
            "two side lanes (only networks 1 and 2 are).")
    return TOPOLOGIES[design.channels.topology](design, layout)

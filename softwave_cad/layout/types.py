"""Data of a channel layout (pure data, mm)."""

from __future__ import annotations

from dataclasses import dataclass, field

SIDE_BY_SIGN = {1: "bottom", -1: "top", 0: "undefined"}


@dataclass(frozen=True)
class Channel:
    """One channel crossing of a network.

    ``sign`` is the sign of phi at the channel: +1 bends as if above the neutral surface, made
    by a strain layer on the ``bottom`` face; -1 by a ``top`` layer; 0 at a zero of phi.
    """

    network: int
    index: int            # 1-based along x within the network
    x_mm: float
    y_mm: float           # mid-surface height y0(x)
    sign: int
    ideal_x_mm: float
    group: int            # 0-based group id (consecutive run of one network)

    @property
    def side(self) -> str:
        return SIDE_BY_SIGN[self.sign]

    @property
    def shift_mm(self) -> float:
        return self.x_mm - self.ideal_x_mm


@dataclass(frozen=True)
class StrainSegment:
    """One limited-strain layer: x range on the body and the face it is glued to."""

    index: int
    x0_mm: float
    x1_mm: float
    side: str             # "top" or "bottom"


@dataclass(frozen=True)
class Layout:
    """Channels of all networks sorted by x, with the rule and density that made them."""

    rule: str
    phi0_per_mm: float
    channels: tuple[Channel, ...]
    strain_segments: tuple[StrainSegment, ...]
    notes: tuple[str, ...] = field(default=())

    def network(self, n: int) -> list[Channel]:
        return [c for c in self.channels if c.network == n]

    @property
    def networks(self) -> list[int]:
        return sorted({c.network for c in self.channels})

    def groups(self, n: int) -> list[list[Channel]]:
        """Consecutive runs of network n (no channel of another network between them)."""
        out: dict[int, list[Channel]] = {}
        for c in self.network(n):
            out.setdefault(c.group, []).append(c)
        return [out[g] for g in sorted(out)]

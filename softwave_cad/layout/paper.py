"""The "paper" layout rule: the paper's global rule for every network, unchanged (shift 0)."""

from __future__ import annotations

from ..design.schema import Design
from ..wave.density import wavenumber
from .assemble import assemble_layout, sign_at
from .discrete import paper_positions, phi0_from_count
from .types import Layout


def paper_layout(design: Design) -> Layout:
    """The paper's global rule for every network, unchanged (shift 0)."""
    k = wavenumber(design.wave.wavelength_mm)
    l = design.body.length_mm
    phi0 = phi0_from_count(design.channels.count_per_network, k, l)
    nets, xs, signs = [], [], []
    networks = (1, 2, 3) if design.actuation.mode == "auxiliary" else (1, 2)
    for n in networks:
        for x in paper_positions(n, k, phi0, l):
            nets.append(n)
            xs.append(float(x))
            signs.append(sign_at(n, k, x))
    return assemble_layout("paper", design, phi0, nets, xs, list(xs), signs)

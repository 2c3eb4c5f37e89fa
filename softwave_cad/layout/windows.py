"""Fabricable layouts for limited-strain layers (DESIGN-NOTES section 3) and the entry point
:func:`make_layout`.

Network 1 owns the windows where |cos kx| >= |sin kx|, network 2 the rest, so every channel's
sign matches the layer over it. Each window lies inside one half period of its network's
density; the window gets that half period's share of channels, placed by the paper's rule
applied locally, then all channels (both networks, in x order) are moved by the exact
minimal-total-squared-displacement solution (:mod:`.chain_qp`) to meet: centre spacing
>= 2 r + gap, inside the window (and at least r from a strain-layer boundary, so a channel lies
under one layer), and at least end_wall + r from the body ends (and far enough for the lane's
turn into the first crossing: min(end_wall, side_wall) + bend_radius).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError
from ..wave.density import cumulative_abs, cumulative_abs_inverse, shape, wavenumber
from ..wave.body_curve import body_curve
from .chain_qp import feasibility, solve_chain_qp
from .discrete import paper_positions, phi0_from_count
from .strain_pattern import strain_segments
from .types import Channel, Layout


@dataclass(frozen=True)
class Window:
    """x range [lo, hi] owned by ``network``, inside the half period [a, b] of its density."""

    network: int
    lo: float
    hi: float
    a: float
    b: float
    sign: int


def windows(network: int, k: float, length_mm: float) -> list[Window]:
    """Windows of network 1 or 2 that meet [0, l], in x order."""
    lam = 2 * np.pi / k
    q = lam / 4.0
    # network 1: centred at m lambda/2, half width lambda/8; network 2: centred at lambda/4 + m lambda/2
    c0 = 0.0 if network == 1 else q
    out = []
    m = int(np.floor((0.0 - c0) / (lam / 2))) - 1
    while True:
        c = c0 + m * lam / 2
        lo, hi = c - lam / 8, c + lam / 8
        if lo >= length_mm:
            break
        if hi > 0:
            a, b = max(c - q, 0.0), min(c + q, length_mm)
            sgn = int(np.sign(shape(network, k, c)))
            out.append(Window(network, max(lo, 0.0), min(hi, length_mm), a, b, sgn))
        m += 1
    return out


def _local_positions(network: int, k: float, w: Window, n: int) -> np.ndarray:
    """n positions splitting the half period's |phi| content into equal shares (local rule)."""
    ca, cb = cumulative_abs(network, k, w.a), cumulative_abs(network, k, w.b)
    targets = ca + (np.arange(1, n + 1) - 0.5) * (cb - ca) / n
    return cumulative_abs_inverse(network, k, targets)


def _window_count(content: float, serpentine: bool) -> int:
    if serpentine:
        return int(2 * np.floor(content / 2.0 + 0.5))
    return int(np.floor(content + 0.5))


def window_problem(design: Design) -> tuple[list[dict], float]:
    """Channels (network, ideal x, bounds, sign, window) before the QP, and the spacing s."""
    ch, body = design.channels, design.body
    k = wavenumber(design.wave.wavelength_mm)
    phi0 = phi0_from_count(ch.count_per_network, k, body.length_mm)
    serp = ch.topology == "serpentine"
    r = ch.radius_mm
    # the end wall from the channel, and room for the lane's turn into the first crossing
    # (its fillet starts bend_radius before the channel and keeps min(end, side) wall)
    end_gap = max(ch.end_wall_mm + r,
                  min(ch.end_wall_mm, ch.side_wall_mm) + design.fabrication.core.bend_radius_mm)
    end_lo, end_hi = end_gap, body.length_mm - end_gap
    seg_edges = [s.x0_mm for s in strain_segments(body.length_mm, design.wave.wavelength_mm)][1:]
    items = []
    for net in (1, 2):
        for wi, w in enumerate(windows(net, k, body.length_mm)):
            content = phi0 * float(cumulative_abs(net, k, w.b) - cumulative_abs(net, k, w.a))
            n = _window_count(content, serp)
            if n == 0:
                continue
            lo, hi = w.lo, w.hi
            if any(abs(lo - e) < 1e-9 for e in seg_edges):
                lo += r
            if any(abs(hi - e) < 1e-9 for e in seg_edges):
                hi -= r
            lo, hi = max(lo, end_lo), min(hi, end_hi)
            for x in _local_positions(net, k, w, n):
                items.append(dict(network=net, ideal=float(x), lo=lo, hi=hi, sign=w.sign,
                                  window=(net, wi), win_range=(w.lo, w.hi)))
    # windows are disjoint and ordered in x, so channels keep their window's order
    items.sort(key=lambda d: (d["win_range"][0], d["ideal"]))
    return items, 2 * r + ch.min_gap_mm


def _assemble(rule: str, design: Design, phi0: float, nets: list[int], xs: list[float],
              ideals: list[float], signs: list[int], notes: tuple[str, ...] = ()) -> Layout:
    pc = body_curve(design)
    order = np.lexsort((nets, xs))
    chans, counters, group, prev = [], {}, -1, None
    for i in order:
        n = nets[i]
        if n != prev:
            group += 1
            prev = n
        counters[n] = counters.get(n, 0) + 1
        chans.append(Channel(network=n, index=counters[n], x_mm=float(xs[i]),
                             y_mm=float(pc.y(xs[i])), sign=int(signs[i]),
                             ideal_x_mm=float(ideals[i]), group=group))
    segs = strain_segments(design.body.length_mm, design.wave.wavelength_mm)
    return Layout(rule=rule, phi0_per_mm=phi0, channels=tuple(chans), strain_segments=segs,
                  notes=notes)


def _sign_at(network: int, k: float, x: float) -> int:
    v = float(shape(network, k, x))
    return 0 if abs(v) < 1e-9 else int(np.sign(v))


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
            signs.append(_sign_at(n, k, x))
    return _assemble("paper", design, phi0, nets, xs, list(xs), signs)


def window_layout(design: Design) -> Layout:
    """Fabricable window layout, channels moved by the exact minimal-displacement QP.

    Raises:
        DesignCheckError: ``layout_feasible`` when a run of channels cannot fit its windows.
    """
    items, s = window_problem(design)
    k = wavenumber(design.wave.wavelength_mm)
    phi0 = phi0_from_count(design.channels.count_per_network, k, design.body.length_mm)
    if not items:
        raise DesignCheckError("layout_feasible: no channel falls in any window "
                               "(count_per_network too small for this body)", ["layout_feasible"])
    c = np.array([d["ideal"] for d in items])
    lo = np.array([d["lo"] for d in items])
    hi = np.array([d["hi"] for d in items])
    bad = feasibility(lo, hi, s)
    if bad is not None:
        a, b = items[bad.first], items[bad.last]
        raise DesignCheckError(
            f"layout_feasible: channels {bad.first + 1}..{bad.last + 1} (x ideal "
            f"{a['ideal']:.2f}..{b['ideal']:.2f} mm) need {bad.needed_mm:.2f} mm at spacing "
            f"{s:.2f} mm but their windows give {bad.available_mm:.2f} mm "
            f"(reduce count_per_network, radius_mm or min_gap_mm)", ["layout_feasible"])
    x = solve_chain_qp(c, lo, hi, s)
    nets = [d["network"] for d in items]
    signs = [d["sign"] for d in items]
    notes = []
    n1 = nets.count(1)
    want = design.channels.count_per_network
    if n1 != want:
        # windows carry whole (serpentine: even) channel counts; p0 follows the real density
        notes.append(f"network 1 has {n1} channels, not count_per_network = {want}: each "
                     f"window holds a whole{' even' if design.channels.topology == 'serpentine' else ''}"
                     f" number; phi0 rescaled from {phi0:.5f} to {phi0 * n1 / want:.5f} /mm")
        phi0 = phi0 * n1 / want
    if design.actuation.mode == "auxiliary":
        # network 3 (phi3 = -(phi1 + phi2)) has the opposite sign of the layer everywhere;
        # placed by the paper's rule so that the checks can name the conflict.
        for xx in paper_positions(3, k, phi0, design.body.length_mm):
            nets.append(3)
            x = np.append(x, xx)
            c = np.append(c, xx)
            signs.append(_sign_at(3, k, xx))
        notes.append("auxiliary network 3 placed by the paper's rule (no strain-layer window)")
    return _assemble("windows", design, phi0, nets, list(x), list(c), signs, tuple(notes))


def make_layout(design: Design) -> Layout:
    """The layout the design asks for (``channels.layout_rule``)."""
    rule = design.channels.layout_rule
    if rule == "paper":
        return paper_layout(design)
    if rule == "optimal":
        from .optimal import optimal_layout  # noqa: PLC0415  (issue 5 module)
        return optimal_layout(design)
    return window_layout(design)

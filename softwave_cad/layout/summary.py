"""Figures of a layout: counts, groups, spacing, shifts (for check, manifest, notes)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .types import Layout


def layout_summary(layout: Layout, channels: bool = False) -> dict[str, Any]:
    """Counts per network, group sizes, min spacing and shift statistics (mm)."""
    xs = np.array([c.x_mm for c in layout.channels])
    sh = np.array([c.shift_mm for c in layout.channels])
    nets: dict[str, Any] = {}
    for n in layout.networks:
        cs = layout.network(n)
        nets[str(n)] = {
            "count": len(cs),
            "group_sizes": [len(g) for g in layout.groups(n)],
            "x_min_mm": min(c.x_mm for c in cs),
            "x_max_mm": max(c.x_mm for c in cs),
            "max_abs_shift_mm": max(abs(c.shift_mm) for c in cs),
        }
    out: dict[str, Any] = {
        "rule": layout.rule,
        "phi0_per_mm": layout.phi0_per_mm,
        "networks": nets,
        "min_spacing_mm": float(np.diff(xs).min()) if len(xs) > 1 else float("inf"),
        "max_abs_shift_mm": float(np.abs(sh).max()) if len(sh) else 0.0,
        "rms_shift_mm": float(np.sqrt(np.mean(sh**2))) if len(sh) else 0.0,
        "strain_segments": [
            {"index": s.index, "x0_mm": s.x0_mm, "x1_mm": s.x1_mm, "side": s.side}
            for s in layout.strain_segments],
        "notes": list(layout.notes),
    }
    if channels:
        out["channels"] = [
            {"network": c.network, "index": c.index, "x_mm": c.x_mm, "y_mm": c.y_mm,
             "side": c.side, "ideal_x_mm": c.ideal_x_mm, "shift_mm": c.shift_mm}
            for c in layout.channels]
    return out

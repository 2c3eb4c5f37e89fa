"""Mold placement: design -> print-bed transforms of the halves and their bounding boxes."""

from __future__ import annotations

import numpy as np

from ..description import Part
from .plan import MoldPlan, Section


def print_transform(plan: MoldPlan, half: str, s: Section, bed: tuple[float, float]
                     ) -> tuple[tuple[float, ...], ...]:
    """Design -> bed: flat face down at Z = 0, footprint centred on the bed (turned 90 degrees
    about Z when the footprint fits only that way)."""
    if half == "bottom":   # rotation about x by +90 deg: (x, y, z) -> (x, -z, y)
        r = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
        t = np.array([-s.x0, plan.z_half, -plan.y_floor])
    else:                  # rotation about x by -90 deg: (x, y, z) -> (x, z, -y)
        r = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])   # top: ceiling down,
        t = np.array([-s.x0, plan.z_half,                         # insert: its back down
                      plan.y_insert if half == "insert" else plan.y_ceil])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    fx, fy = plan.section_footprint(s), plan.footprint_width
    if not (fx <= bed[0] + 1e-9 and fy <= bed[1] + 1e-9) and (fy <= bed[0] + 1e-9
                                                              and fx <= bed[1] + 1e-9):
        rz = np.array([[0.0, -1.0, 0, fy], [1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])
        m = rz @ m
        fx, fy = fy, fx
    shift = np.eye(4)
    shift[:2, 3] = [max(0.0, (bed[0] - fx) / 2.0), max(0.0, (bed[1] - fy) / 2.0)]
    m = shift @ m
    return tuple(tuple(float(v) for v in row) for row in m)


def riser_transform(plan: MoldPlan, bed: tuple[float, float]) -> tuple[tuple[float, ...], ...]:
    """Design -> bed for the riser: upside down on its top end (design y -> bed -Z), centred,
    so the shoulder over the spigot faces up."""
    r = plan.riser
    assert r is not None
    m = np.eye(4)
    m[:3, :3] = [[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]     # (x, y, z) -> (x, z, -y)
    m[:3, 3] = [bed[0] / 2.0 - r.x, bed[1] / 2.0 - r.z, r.y1]
    return tuple(tuple(float(v) for v in row) for row in m)


def half_of(part: Part) -> str:
    """"bottom" or "top": the mold half a part belongs to, from its role."""
    if part.role not in ("mold_bottom", "mold_top", "mold_insert"):
        raise ValueError(f"{part.name} (role {part.role!r}) is not a mold half")
    return part.role.split("_", 1)[1]


def design_bounds(plan: MoldPlan, part: Part) -> tuple[np.ndarray, np.ndarray]:
    """Design-coordinate bounding box of a mold part from the plan (pins included)."""
    if part.role == "mold_riser":
        r = plan.riser
        assert r is not None
        return (np.array([r.x - r.r_out, r.y0, r.z - r.r_out]),
                np.array([r.x + r.r_out, r.y1, r.z + r.r_out]))
    half = half_of(part)
    s = plan.sections_of(half)[(part.section or 1) - 1]
    x1 = s.x1 + (plan.tongue_len if s.tongue else 0.0)
    pmin, pmax = plan.parting_range(s.x0, x1)
    y0, y1 = ((plan.y_floor, pmax + plan.pin_height) if half == "bottom"
              else (pmin - plan.ridge_radius, plan.y_insert) if half == "insert"
              else (pmin, plan.y_ceil))
    return (np.array([s.x0, y0, -plan.z_half]), np.array([x1, y1, plan.z_half]))


def placed_bounds(plan: MoldPlan, part: Part) -> tuple[np.ndarray, np.ndarray]:
    """Bounding box of the plan's box of a part moved by its print transform."""
    lo, hi = design_bounds(plan, part)
    corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1])
                        for c in (lo[2], hi[2])])
    m = np.asarray(part.print_transform, float)
    q = corners @ m[:3, :3].T + m[:3, 3]
    return q.min(axis=0), q.max(axis=0)



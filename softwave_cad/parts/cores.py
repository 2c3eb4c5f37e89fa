"""PVA core of each network: a circle (or teardrop) swept along its routed path, with its exact
volume (Pappus), exact bounding box and its placement on the print bed. Pure numpy; mm.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..design.schema import Design
from ..foundation.errors import InternalError
from ..foundation.results import CheckResult, check
from ..geometry.path import Arc, Path, PrecurveRun
from ..geometry.sweep import TEARDROP_TIP, profile_area, tip_frames
from ..routing.comb import comb_volume
from .description import Node, Part, Sweep, Union_

TIP = TEARDROP_TIP
# design (x, y, z) -> print (x, -z, y): the mid-surface lies flat, design y is print height
TO_BED = np.array([[1.0, 0.0, 0.0, 0.0],
                   [0.0, 0.0, -1.0, 0.0],
                   [0.0, 1.0, 0.0, 0.0],
                   [0.0, 0.0, 0.0, 1.0]])


def teardrop_centroid_offset(radius: float) -> float:
    """Distance of the teardrop's centroid from its circle centre towards the tip:
    (sqrt(2)/6) r / (3 pi / 4 + 1), mm."""
    return float(np.sqrt(2.0) / 6.0 * radius / (0.75 * np.pi + 1.0))


def _curvature_terms(seg, n_pieces: int = 64
                     ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Unit tangents, curvature vectors dt/ds (1/mm) and arc-length weights ds (mm) at
    Gauss-Legendre nodes (8 per piece) along an arc or a pre-curve run (exact formulas)."""
    gx, gw = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0.0, 1.0, n_pieces + 1)
    s = (0.5 * (edges[:-1, None] + edges[1:, None])
         + 0.5 * (edges[1:, None] - edges[:-1, None]) * gx[None, :]).ravel()
    w = (0.5 * (edges[1:, None] - edges[:-1, None]) * gw[None, :]).ravel()
    t = np.array([seg.tangent(x) for x in s])
    if isinstance(seg, Arc):
        ang = s * seg.angle
        kap = -(np.cos(ang)[:, None] * np.asarray(seg.u)
                + np.sin(ang)[:, None] * np.asarray(seg.v)) / seg.radius
        return t, kap, w * seg.length
    x = seg.x0 + s * (seg.x1 - seg.x0)
    th = seg.curve.tangent_angle(x)
    kap = seg.curve.curvature(x)[:, None] * np.stack(
        [-np.sin(th), np.cos(th), np.zeros_like(th)], axis=1)
    return t, kap, w * np.sqrt(1.0 + seg.curve.dy(x) ** 2) * abs(seg.x1 - seg.x0)


def sweep_exact_volume(sweep: Sweep) -> float:
    """Pappus: profile area x length of the centroid's path (sections normal to the path; a
    twist of the frame does not change it). A circle gives A L exactly. A teardrop's
    centroid sits e off the path along its tip frame a (the tip made normal to the path):
    V = A (L - e integral(dt/ds . a) ds), by Gauss-Legendre quadrature on arcs and pre-curve
    runs (lines add nothing)."""
    area = profile_area(sweep)
    length = sweep.path.length
    if sweep.profile == "circle":
        return float(area * length)
    e = teardrop_centroid_offset(sweep.radius)
    corr = 0.0
    for seg in sweep.path.segments:
        if isinstance(seg, (Arc, PrecurveRun)) and np.isfinite(seg.min_bend_radius()):
            t, kap, w = _curvature_terms(seg)
            corr += float(np.einsum("ij,ij->i", kap, tip_frames(t, sweep.tip)) @ w)
    return float(area * (length - e * corr))


def _frame_normals(sweep: Sweep, t: NDArray[np.float64], p: NDArray[np.float64]
                   ) -> NDArray[np.float64]:
    """Teardrop tip directions at samples (the tip made normal to the path)."""
    return tip_frames(t, sweep.tip)


def path_frames(path: Path, ds: float = 0.2, arc_err: float = 1e-5
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Points and unit tangents along the path, vectorised per segment: line end points (a
    tube's support is linear along a line), arcs at angle steps with chord error <= arc_err,
    pre-curve runs every <= ds mm."""
    ps, ts = [], []
    for seg in path.segments:
        if isinstance(seg, Arc):
            n = max(2, int(np.ceil(seg.angle / (2 * np.arccos(1 - arc_err / seg.radius)))) + 1)
            a = np.linspace(0.0, seg.angle, n)[:, None]
            u, v = np.asarray(seg.u), np.asarray(seg.v)
            ps.append(np.asarray(seg.center) + seg.radius * (np.cos(a) * u + np.sin(a) * v))
            ts.append(-np.sin(a) * u + np.cos(a) * v)
        elif isinstance(seg, PrecurveRun):
            n = max(2, int(np.ceil(abs(seg.x1 - seg.x0) / ds)) + 1)
            x = np.linspace(seg.x0, seg.x1, n)
            th = seg.curve.tangent_angle(x)
            sg = np.sign(seg.x1 - seg.x0)
            ps.append(np.stack([x, seg.curve.y(x) + seg.dy, np.full_like(x, seg.z)], 1))
            ts.append(sg * np.stack([np.cos(th), np.sin(th), np.zeros_like(th)], 1))
        else:
            ps.append(np.array([seg.point(0.0), seg.point(1.0)]))
            ts.append(np.array([seg.tangent(0.0), seg.tangent(1.0)]))
    return np.vstack(ps), np.vstack(ts)


def sweep_support(sweep: Sweep, directions: NDArray[np.float64]) -> NDArray[np.float64]:
    """Support function max over the solid of (x . d) for each unit direction d (mm): the
    profile's support in the normal plane, maximised over the path samples."""
    p, t = path_frames(sweep.path)
    r = sweep.radius
    a = _frame_normals(sweep, t, p) if sweep.profile == "teardrop" else None
    d = np.asarray(directions, float).reshape(-1, 3)
    td = t @ d.T                                         # (n, k)
    h = r * np.sqrt(np.clip(1.0 - td**2, 0.0, None))
    if a is not None:
        h = np.maximum(h, np.sqrt(2.0) * r * (a @ d.T))
    return (p @ d.T + h).max(axis=0)


def sweeps_of(node: Node) -> list[Sweep]:
    """The sweeps a core is made of: one (serpentine) or a union of sweeps (comb)."""
    if isinstance(node, Sweep):
        return [node]
    if isinstance(node, Union_) and all(isinstance(c, Sweep) for c in node.children):
        return list(node.children)  # type: ignore[arg-type]
    raise InternalError(f"Argument `node` has to be a Sweep or a union of sweeps, not "
                     f"{type(node).__name__}.")


def exact_bbox(solid: Node, matrix: NDArray[np.float64] | None = None
               ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Axis-aligned bounding box of the exact solid (a sweep or a union of sweeps) after a
    rigid transform, mm."""
    m = np.eye(4) if matrix is None else np.asarray(matrix, float)
    rot = m[:3, :3]
    # axis k of the transformed frame is the design direction rot[k]
    dirs = np.vstack([rot, -rot])
    sup = np.max([sweep_support(sw, dirs) for sw in sweeps_of(solid)], axis=0)
    hi = sup[:3] + m[:3, 3]
    lo = -sup[3:] + m[:3, 3]
    return tuple(map(float, lo)), tuple(map(float, hi))


def _footprint(solid: Node) -> NDArray[np.float64]:
    """Bed (x, y) of path samples: the core's outline on the bed is this plus the radius."""
    p = np.vstack([path_frames(sw.path, ds=0.5, arc_err=1e-3)[0] for sw in sweeps_of(solid)])
    return (p @ TO_BED[:3, :3].T)[:, :2]


def bed_fit(sweep: Node, bed_x: float, bed_y: float) -> tuple[float, float, float, float]:
    """Best in-plane rotation on the bed: (angle rad, footprint x, footprint y, overhang mm).
    overhang = how much the best orientation exceeds the bed (<= 0: fits, by -overhang mm).
    Along the bed axes (0, then 90 deg) when that fits, else the rotation (0.25 deg grid) with
    the most room; searched on the centreline footprint (+- r), the chosen one measured on the
    exact solid (support function)."""
    xy = _footprint(sweep)
    r = max(sw.radius for sw in sweeps_of(sweep))

    def overhang(ang: float) -> float:
        c, s = np.cos(ang), np.sin(ang)
        q = xy @ np.array([[c, s], [-s, c]])
        return max(np.ptp(q[:, 0]) + 2 * r - bed_x, np.ptp(q[:, 1]) + 2 * r - bed_y)

    # along the bed axes when that fits; otherwise the rotation with the most room
    fits = [a for a in (0.0, np.pi / 2) if overhang(a) <= 0.0]
    if fits:
        ang = fits[0]
    else:
        grid = np.linspace(0.0, np.pi, 721)
        ang = float(grid[int(np.argmin([overhang(a) for a in grid]))])
    lo, hi = exact_bbox(sweep, _rz(ang) @ TO_BED)
    wx, wy = hi[0] - lo[0], hi[1] - lo[1]
    return float(ang), float(wx), float(wy), float(max(wx - bed_x, wy - bed_y))


def _rz(ang: float) -> NDArray[np.float64]:
    c, s = np.cos(ang), np.sin(ang)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def print_transform(design: Design, sweep: Node) -> NDArray[np.float64]:
    """Design -> bed: mid-surface flat, rotated in the plane to fit, centred on the bed,
    lowest point at z = 0."""
    pr = design.fabrication.printer
    ang, *_ = bed_fit(sweep, pr.bed_x_mm, pr.bed_y_mm)
    m = _rz(ang) @ TO_BED
    lo, hi = exact_bbox(sweep, m)
    centre = 0.5 * (np.asarray(lo) + np.asarray(hi))
    shift = np.array([pr.bed_x_mm / 2 - centre[0], pr.bed_y_mm / 2 - centre[1], -lo[2]])
    m[:3, 3] += shift
    return m


def core_parts(design: Design, paths: dict[int, Path],
               fingers: dict[int, list[Path]] | None = None) -> list[Part]:
    """``core_net1``, ``core_net2``: role "core", material "PVA", exact volume, bed placement.
    With ``fingers`` (comb topology) a core is the union of its lane and finger sweeps."""
    core = design.fabrication.core
    r = design.channels.radius_mm
    parts = []
    for n in sorted(paths):
        sw = Sweep(paths[n], r, core.profile, TIP)
        solid: Node = sw
        exact = sweep_exact_volume(sw)
        if fingers is not None:
            solid = Union_((sw,) + tuple(Sweep(f, r, core.profile, TIP) for f in fingers[n]))
            exact = comb_volume(r, paths[n], fingers[n])
        m = print_transform(design, solid)
        parts.append(Part(name=f"core_net{n}", role="core", material="PVA", solid=solid,
                          print_transform=tuple(tuple(map(float, row)) for row in m),
                          exact_volume_mm3=exact))
    return parts


def core_length(part: Part) -> float:
    """Total centreline length of a core (lane plus fingers for a comb), mm."""
    return float(sum(sw.path.length for sw in sweeps_of(part.solid)))


def core_fit_checks(design: Design, parts: list[Part]) -> list[CheckResult]:
    """Whether each core fits the bed (best in-plane rotation) and the print height."""
    pr = design.fabrication.printer
    out = []
    for p in parts:
        sw = p.solid
        ang, wx, wy, over = bed_fit(sw, pr.bed_x_mm, pr.bed_y_mm)
        out.append(check(f"{p.name}_fits_bed", over, "<=", 0.0, "mm", group="printer",
                         detail=f"{p.name} footprint {wx:.1f} x {wy:.1f} mm (best rotation "
                         f"{np.degrees(ang):.1f} deg) exceeds the {pr.bed_x_mm:g} x "
                         f"{pr.bed_y_mm:g} mm bed by {over:.1f} mm"))
        lo, hi = exact_bbox(sw, np.asarray(p.print_transform))
        height = hi[2] - lo[2]
        out.append(check(f"{p.name}_print_height", height, "<=", pr.max_height_mm, "mm",
                         group="printer", detail=f"{p.name} is {height:.1f} mm tall"))
    return out

"""PVA core of each network: a circle (or teardrop) swept along its routed path, with its exact
volume (Pappus), exact bounding box and its placement on the print bed. Pure numpy; mm.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..checks.result import CheckResult, check
from ..design.schema import Design
from ..geometry.path import Arc, Line, Path, PrecurveRun
from ..kernels.tube import profile_area, tip_frames
from .description import Part, Sweep

TIP = (0.0, 1.0, 0.0)  # teardrop tip up (design +y), i.e. up on the bed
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
    Gauss-Legendre nodes along one segment (exact tangent and curvature per segment type)."""
    gx, gw = np.polynomial.legendre.leggauss(8)
    edges = np.linspace(0.0, 1.0, n_pieces + 1)
    s = (0.5 * (edges[:-1, None] + edges[1:, None])
         + 0.5 * (edges[1:, None] - edges[:-1, None]) * gx[None, :]).ravel()
    w = (0.5 * (edges[1:, None] - edges[:-1, None]) * gw[None, :]).ravel()
    t = np.array([seg.tangent(x) for x in s])
    if isinstance(seg, Arc):
        a = s * seg.angle
        kap = -(np.cos(a)[:, None] * np.asarray(seg.u) + np.sin(a)[:, None]
                * np.asarray(seg.v)) / seg.radius
        return t, kap, w * seg.length
    if isinstance(seg, PrecurveRun):
        x = seg.x0 + s * (seg.x1 - seg.x0)
        th = seg.curve.tangent_angle(x)
        kap = seg.curve.curvature(x)[:, None] * np.stack(
            [-np.sin(th), np.cos(th), np.zeros_like(th)], axis=1)
        ds = np.sqrt(1.0 + seg.curve.dy(x) ** 2) * abs(seg.x1 - seg.x0)
        return t, kap, w * ds
    return t, np.zeros_like(t), w * seg.length


def sweep_exact_volume(sweep: Sweep) -> float:
    """Pappus: profile area x length of the centroid's path. For a circle that is A L exactly;
    a teardrop whose centroid sits e off the path along the frame normal a (the tip direction
    made normal to the path) gives A (L - e integral(dt/ds . a) ds), by Gauss quadrature."""
    area = profile_area(sweep)
    length = sweep.path.length
    if sweep.profile == "circle":
        return float(area * length)
    e = teardrop_centroid_offset(sweep.radius)
    corr = 0.0
    for seg in sweep.path.segments:
        if isinstance(seg, Line):
            continue
        t, kap, w = _curvature_terms(seg)
        a = tip_frames(t, sweep.tip)
        corr += float(np.einsum("ij,ij->i", kap, a) @ w)
    return float(area * (length - e * corr))


def sweep_support(sweep: Sweep, directions: NDArray[np.float64], ds: float = 0.05
                  ) -> NDArray[np.float64]:
    """Support function max over the solid of (x . d) for each unit direction d (mm): the
    profile's support in the normal plane, maximised over densely sampled path points."""
    pts, tans = [], []
    for seg in sweep.path.segments:
        n = max(2, int(np.ceil(seg.length / ds)) + 1)
        for s in np.linspace(0.0, 1.0, n):
            pts.append(seg.point(s))
            tans.append(seg.tangent(s))
    p, t = np.asarray(pts), np.asarray(tans)
    out = []
    r = sweep.radius
    a = tip_frames(t, sweep.tip) if sweep.profile == "teardrop" else None
    for d in np.asarray(directions, float).reshape(-1, 3):
        perp = np.sqrt(np.clip(1.0 - (t @ d) ** 2, 0.0, None))
        h = r * perp
        if a is not None:
            h = np.maximum(h, np.sqrt(2.0) * r * (a @ d))
        out.append(float((p @ d + h).max()))
    return np.asarray(out)


def exact_bbox(sweep: Sweep, matrix: NDArray[np.float64] | None = None
               ) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Axis-aligned bounding box of the exact solid (after a rigid transform), mm."""
    m = np.eye(4) if matrix is None else np.asarray(matrix, float)
    rot = m[:3, :3]
    # axis k of the transformed frame is the design direction rot[k]
    dirs = np.vstack([rot, -rot])
    sup = sweep_support(sweep, dirs)
    hi = sup[:3] + m[:3, 3]
    lo = -sup[3:] + m[:3, 3]
    return tuple(map(float, lo)), tuple(map(float, hi))


def _footprint(sweep: Sweep) -> NDArray[np.float64]:
    """Design (x, z) of path samples: the core's outline on the bed is this plus the radius."""
    pts = []
    for seg in sweep.path.segments:
        n = max(2, int(np.ceil(seg.length / 0.5)) + 1)
        pts.extend(seg.point(s) for s in np.linspace(0.0, 1.0, n))
    p = np.asarray(pts) @ TO_BED[:3, :3].T
    return p[:, :2]


def bed_fit(sweep: Sweep, bed_x: float, bed_y: float) -> tuple[float, float, float, float]:
    """Best in-plane rotation on the bed: (angle rad, footprint x, footprint y, overhang mm).
    overhang = how much the best orientation exceeds the bed (<= 0: fits); angle 0 preferred."""
    xy = _footprint(sweep)
    r = sweep.radius
    best = None
    for ang in np.concatenate([[0.0, np.pi / 2], np.linspace(0.0, np.pi, 721)]):
        c, s = np.cos(ang), np.sin(ang)
        q = xy @ np.array([[c, s], [-s, c]])
        wx, wy = np.ptp(q[:, 0]) + 2 * r, np.ptp(q[:, 1]) + 2 * r
        over = max(wx - bed_x, wy - bed_y)
        key = (max(over, 0.0), ang != 0.0 and ang != np.pi / 2, ang)
        if best is None or key < best[0]:
            best = (key, ang, wx, wy, over)
    _, ang, wx, wy, over = best
    return float(ang), float(wx), float(wy), float(over)


def print_transform(design: Design, sweep: Sweep) -> NDArray[np.float64]:
    """Design -> bed: mid-surface flat, rotated in the plane to fit, centred on the bed,
    lowest point at z = 0."""
    pr = design.fabrication.printer
    ang, *_ = bed_fit(sweep, pr.bed_x_mm, pr.bed_y_mm)
    c, s = np.cos(ang), np.sin(ang)
    rz = np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    m = rz @ TO_BED
    lo, hi = exact_bbox(sweep, m)
    centre = 0.5 * (np.asarray(lo) + np.asarray(hi))
    shift = np.array([pr.bed_x_mm / 2 - centre[0], pr.bed_y_mm / 2 - centre[1], -lo[2]])
    m[:3, 3] += shift
    return m


def core_parts(design: Design, paths: dict[int, Path]) -> list[Part]:
    """``core_net1``, ``core_net2``: role "core", material "PVA", exact volume, bed placement."""
    core = design.fabrication.core
    parts = []
    for n in sorted(paths):
        sw = Sweep(paths[n], design.channels.radius_mm, core.profile, TIP)
        m = print_transform(design, sw)
        parts.append(Part(name=f"core_net{n}", role="core", material="PVA", solid=sw,
                          print_transform=tuple(tuple(map(float, row)) for row in m),
                          exact_volume_mm3=sweep_exact_volume(sw)))
    return parts


def core_fit_checks(design: Design, parts: list[Part]) -> list[CheckResult]:
    """Whether each core fits the bed (best in-plane rotation) and the print height."""
    pr = design.fabrication.printer
    out = []
    for p in parts:
        sw = p.solid
        assert isinstance(sw, Sweep)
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

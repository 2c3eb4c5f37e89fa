"""Routing checks (group "routing"): tube clearance everywhere along the paths, silicone walls
to every body face, bend radius, stubs, G1 joints and path lengths. Pure numpy + scipy KD-tree.
Lengths in mm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from ..design.schema import Design
from ..foundation.errors import InternalError
from ..foundation.results import CheckResult, check
from ..foundation.tolerances import TOL
from ..geometry.path import Arc, Line, Path, row_norms
from ..layout.types import Layout
from .comb import comb_fingers
from .lanes import Frame, routing_frame
from .step_refusals import step_refusals

GROUP = "routing"


def lane_end_wall(design: Design) -> float:
    """Wall any tube piece off the stub axes keeps from the end faces (mm): min(end wall,
    side wall). Channels (crossings, U-turns) keep the full end wall; lanes and their fillets
    run along the sides, bound by the side wall. The assembly proof uses the same bound."""
    ch = design.channels
    return min(ch.end_wall_mm, ch.side_wall_mm)


def fillet_end_clearance(paths: dict[int, Path], length_mm: float) -> tuple[float, float]:
    """Smallest distance from an end face to where a lane turns off its axis (fillet start,
    a quarter arc's lowest-x point; the ring of a turning tube never reaches below it), and
    that x (mm)."""
    best, where = float("inf"), float("nan")
    for p in paths.values():
        for seg in p.segments:
            if isinstance(seg, Arc) and abs(seg.angle - np.pi / 2) < TOL.angle_rad:
                for x in (float(seg.point(0.0)[0]), float(seg.point(1.0)[0])):
                    d = min(x, length_mm - x)
                    if d < best:
                        best, where = d, x
    return best, where


@dataclass(frozen=True)
class PathSamples:
    """Dense polyline of a path: points (n, 3), arc length s (n,), segment index (n,), and
    whether the sample lies on a channel piece (crossing or U-turn)."""

    points: NDArray[np.float64]
    s: NDArray[np.float64]
    segment: NDArray[np.int64]
    channel: NDArray[np.bool_]


def _is_channel_piece(seg, fr: Frame) -> bool:
    if isinstance(seg, Line):
        d = np.asarray(seg.p1) - np.asarray(seg.p0)
        return abs(d[0]) < TOL.zero and abs(d[1]) < TOL.zero  # along z: a crossing
    if isinstance(seg, Arc):
        return abs(seg.angle - np.pi) < TOL.angle_rad       # semicircle: a U-turn
    return False


def sample_path(path: Path, tol: float, spacing: float, fr: Frame) -> PathSamples:
    """Samples at the chordal tolerance, subdivided so consecutive points are <= spacing."""
    pts: list[NDArray[np.float64]] = []
    seg_id: list[int] = []
    chan: list[bool] = []
    for i, seg in enumerate(path.segments):
        ss = seg.sample(tol)
        dense = [ss[:1]]
        chord = row_norms(np.diff(seg.points(ss), axis=0))
        for a, b, ln in zip(ss[:-1], ss[1:], chord):
            n = max(1, int(np.ceil(ln / spacing)))
            dense.append(np.linspace(a, b, n + 1)[1:])
        ss = np.concatenate(dense)
        if i > 0:
            ss = ss[1:]
        pts.append(seg.points(ss))
        seg_id.extend([i] * len(ss))
        chan.extend([_is_channel_piece(seg, fr)] * len(ss))
    p = np.concatenate(pts)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    return PathSamples(p, s, np.asarray(seg_id), np.asarray(chan))


def seg_seg_closest(p1, q1, p2, q2
                    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Distances between segments p1-q1 and p2-q2 (row-wise, shape (n, 3) each) and the
    parameters in [0, 1] of the closest points on each."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    den = a * e - b * b
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(den > 1e-18 * np.maximum(a * e, 1e-300), (b * f - c * e) / den, 0.0)
        s = np.clip(s, 0.0, 1.0)
        t = np.where(e > 0, (b * s + f) / e, 0.0)
        s = np.where(t < 0, np.where(a > 0, np.clip(-c / a, 0, 1), 0.0), s)
        s = np.where(t > 1, np.where(a > 0, np.clip((b - c) / a, 0, 1), 0.0), s)
        t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm((p1 + s[:, None] * d1) - (p2 + t[:, None] * d2), axis=1), s, t


def seg_seg_distance(p1, q1, p2, q2) -> NDArray[np.float64]:
    """Distances between segments p1-q1 and p2-q2 (row-wise)."""
    return seg_seg_closest(p1, q1, p2, q2)[0]


def _apart(s_a, s_b, d):
    """Pairs on one core that are not neighbours: separation along the core > pi/2 x their
    distance (neighbours are joined by at most a half turn)."""
    return np.abs(s_a - s_b) > 0.5 * np.pi * d * (1 + TOL.length_rel) + TOL.length_mm


@dataclass(frozen=True)
class Piece:
    """A sampled piece of a core: the network's main path (root = nan) or a finger rooted on
    it at main-path arc length ``root``."""

    network: int
    index: int
    samples: PathSamples
    root: float = float("nan")


def _along(pc_i, s_i, root_i, pc_j, s_j, root_j):
    """Distance along the core (a tree: main path plus fingers) between samples of one
    network; s is the arc length within the piece, root the junction (nan on the main path)."""
    same = pc_i == pc_j
    fi, fj = ~np.isnan(root_i), ~np.isnan(root_j)
    ri = np.where(fi, root_i, s_i)
    rj = np.where(fj, root_j, s_j)
    di = np.where(fi, s_i, 0.0)
    dj = np.where(fj, s_j, 0.0)
    return np.where(same, np.abs(s_i - s_j), di + dj + np.abs(ri - rj))


def min_clearance(pieces: list[Piece], radius: float, search: float) -> tuple[float, str]:
    """Smallest surface-to-surface distance between any two pieces of tube (mm), and where.

    Points of all pieces go into one KD-tree; pairs closer than ``search`` are refined with the
    exact distance between their polyline edges. Pairs of one network whose separation along
    the core is at most pi/2 times their distance are neighbours (joined by at most a half
    turn) and are skipped.
    """
    pts = np.vstack([p.samples.points for p in pieces])
    cat = lambda f: np.concatenate([f(p) for p in pieces])  # noqa: E731
    net = cat(lambda p: np.full(len(p.samples.points), p.network))
    pc = cat(lambda p: np.full(len(p.samples.points), p.network * 100000 + p.index))
    s = cat(lambda p: p.samples.s)
    root = cat(lambda p: np.full(len(p.samples.points), p.root))
    local = cat(lambda p: np.arange(len(p.samples.points)))
    last = cat(lambda p: np.full(len(p.samples.points), len(p.samples.points) - 1))

    def keep(i, j, si, sj, d):
        along = _along(pc[i], si, root[i], pc[j], sj, root[j])
        return (net[i] != net[j]) | _apart(along, 0.0, d)

    tree = cKDTree(pts)
    r_q = search
    while True:
        pairs = tree.query_pairs(r_q, output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            d = np.linalg.norm(pts[i] - pts[j], axis=1)
            k = keep(i, j, s[i], s[j], d)
            i, j = i[k], j[k]
            if len(i):
                break
        if r_q > 4.0 * float(np.ptp(pts, axis=0).max()) + 1.0:
            return float("inf"), "no two pieces of tube face each other"
        r_q *= 2.0
    best, where = np.inf, ""
    for di in (-1, 0):
        for dj in (-1, 0):
            a0, b0 = local[i] + di, local[j] + dj
            ok = (a0 >= 0) & (a0 + 1 <= last[i]) & (b0 >= 0) & (b0 + 1 <= last[j])
            ia, ja = (i + di)[ok], (j + dj)[ok]
            if not len(ia):
                continue
            dist, u, v = seg_seg_closest(pts[ia], pts[ia + 1], pts[ja], pts[ja + 1])
            # closest points of the edges must still be apart along the core
            s_a = s[ia] + u * (s[ia + 1] - s[ia])
            s_b = s[ja] + v * (s[ja + 1] - s[ja])
            dist = np.where(keep(ia, ja, s_a, s_b, dist), dist, np.inf)
            k = int(np.argmin(dist))
            if dist[k] < best:
                best = float(dist[k])
                where = (f"network {net[ia[k]]} near {np.round(pts[ia[k]], 2).tolist()} and "
                         f"network {net[ja[k]]} near {np.round(pts[ja[k]], 2).tolist()}")
    return best - 2.0 * radius, where


def normal_offset(fr: Frame, x: NDArray[np.float64], y: NDArray[np.float64]
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Signed distance of points (x, y) from the mid-curve along its normal (+ up), and the x of
    their foot points (Newton on the foot-point condition)."""
    cv = fr.curve
    xf = np.array(x, dtype=float)
    for _ in range(6):
        g = (xf - x) + (cv.y(xf) - y) * cv.dy(xf)
        dg = 1.0 + cv.dy(xf) ** 2 + (cv.y(xf) - y) * cv.d2y(xf)
        xf = xf - g / dg
    nrm = cv.normal(xf)
    d = (x - xf) * nrm[:, 0] + (y - cv.y(xf)) * nrm[:, 1]
    return d, xf


def routing_checks(design: Design, layout: Layout, paths: dict[int, Path]) -> list[CheckResult]:
    """Every routing check with its figure (group "routing")."""
    fr = routing_frame(design)
    ch, core = design.channels, design.fabrication.core
    r, tol = ch.radius_mm, core.chordal_tolerance_mm
    r_top = np.sqrt(2.0) * r if core.profile == "teardrop" else r
    out: list[CheckResult] = []

    bend = min(p.min_bend_radius() for p in paths.values())
    if np.isfinite(bend):
        out.append(check("bend_radius", bend, ">", r, "mm", group=GROUP,
                         detail=f"smallest centreline bend radius {bend:.4g} mm does not "
                         f"exceed the tube radius {r} mm: the sweep would self-intersect"))
    else:
        out.append(CheckResult("bend_radius", True, "no bends", r, ">", "mm", "", GROUP))

    spacing = min(0.5, r)
    pieces = [Piece(n, 0, sample_path(p, tol, spacing, fr)) for n, p in sorted(paths.items())]
    if design.channels.topology == "comb":
        for n, fingers in comb_fingers(design, layout).items():
            main = next(pc.samples for pc in pieces if pc.network == n and pc.index == 0)
            for i, f in enumerate(fingers):
                root = f.start
                k = int(np.argmin(np.linalg.norm(main.points - root, axis=1)))
                s_root = main.s[k] + (root[0] - main.points[k, 0])  # lane ~ along x locally
                pieces.append(Piece(n, i + 1, sample_path(f, tol, spacing, fr), s_root))
    samples = {(pc.network, pc.index): pc.samples for pc in pieces}
    clear, where = min_clearance(pieces, r, 2 * r + ch.min_gap_mm + 2 * spacing)
    out.append(check("tube_clearance", clear, ">=", ch.min_gap_mm, "mm", group=GROUP,
                     detail=f"tubes {clear:.4g} mm apart at {where}"))

    allp = np.vstack([sm.points for sm in samples.values()])
    inside = (allp[:, 0] >= 0.0) & (allp[:, 0] <= fr.length)
    pin = allp[inside]
    d, xf = normal_offset(fr, pin[:, 0], pin[:, 1])
    top, bottom = fr.height / 2 - d - r_top, fr.height / 2 + d - r
    face = float(min(top.min(), bottom.min()))
    kf = int(np.argmin(np.minimum(top, bottom)))
    out.append(check("face_wall", face, ">=", ch.face_wall_mm, "mm", group=GROUP,
                     detail=f"tube at x = {pin[kf, 0]:.2f} mm is {face:.4g} mm from a "
                     "top/bottom face"))
    side = fr.width / 2 - np.abs(pin[:, 2]) - r
    ks = int(np.argmin(side))
    out.append(check("side_wall", float(side[ks]), ">=", ch.side_wall_mm, "mm", group=GROUP,
                     detail=f"tube at x = {pin[ks, 0]:.2f} mm, z = {pin[ks, 2]:.2f} mm"))
    chan = np.vstack([sm.points[sm.channel] for sm in samples.values()])
    if len(chan):
        ends = np.minimum(chan[:, 0], fr.length - chan[:, 0]) - r
        ke = int(np.argmin(ends))
        out.append(check("end_wall", float(ends[ke]), ">=", ch.end_wall_mm, "mm", group=GROUP,
                         detail=f"channel tube at x = {chan[ke, 0]:.2f} mm"))
        fd, fx = fillet_end_clearance(paths, fr.length)
        if np.isfinite(fd):
            out.append(check("fillet_end_wall", fd, ">=", lane_end_wall(design), "mm",
                             group=GROUP, detail=f"a lane turns off its axis at x = {fx:.2f} "
                             "mm, too close to the end face (move the first/last channel "
                             "inwards or reduce bend_radius_mm)"))
        dev, _ = normal_offset(fr, chan[:, 0], chan[:, 1])
        slack = fr.height / 2 - r_top - ch.face_wall_mm
        out.append(check("midsurface_deviation", float(np.abs(dev).max()), "<=", slack, "mm",
                         group=GROUP, detail="channel pieces leave the mid-surface by more "
                         "than the face walls allow"))

    for end, idx in (("x = 0", 0), (f"x = {fr.length:g}", -1)):
        stubs: dict[int, Line] = {}
        for n, p in paths.items():
            stub = p.segments[idx]
            if not isinstance(stub, Line):
                raise InternalError(f"Argument `paths` network {n} has to end in straight "
                                    f"stubs, not a {type(stub).__name__}.")
            stubs[n] = stub
        nets = sorted(stubs)
        if len(nets) == 2:
            a, b = stubs[nets[0]], stubs[nets[1]]
            dd = float(seg_seg_distance(np.array([a.p0]), np.array([a.p1]),
                                        np.array([b.p0]), np.array([b.p1]))[0]) - 2 * r
            out.append(check(f"stub_clearance_{'start' if idx == 0 else 'end'}", dd, ">=",
                             ch.min_gap_mm, "mm", group=GROUP,
                             detail=f"stubs at {end} are {dd:.4g} mm apart"))
        # the whole end cap must lie outside the end face (no face flush with the body)
        prot = []
        for st in stubs.values():
            t = (np.asarray(st.p1) - np.asarray(st.p0)) / st.length
            tip = np.asarray(st.p0 if idx == 0 else st.p1)
            outward = -1.0 if idx == 0 else 1.0
            face_x = 0.0 if idx == 0 else fr.length
            lateral = r_top * np.sqrt(max(0.0, 1.0 - t[0] ** 2))
            prot.append(outward * (tip[0] - face_x) - lateral)
        pmin = float(min(prot))
        out.append(check(f"stub_exit_{'start' if idx == 0 else 'end'}", pmin, ">=", tol, "mm",
                         group=GROUP, detail=f"a stub end cap at {end} reaches only {pmin:.4g}"
                         " mm beyond the end face (flush or inside the body)"))

    out += step_refusals(design, paths, design.fabrication.formats)

    gap, ang = 0.0, 0.0
    for p in paths.values():
        for sa, sb in zip(p.segments[:-1], p.segments[1:]):
            gap = max(gap, float(np.linalg.norm(sa.point(1.0) - sb.point(0.0))))
            ta, tb = sa.tangent(1.0), sb.tangent(0.0)
            ang = max(ang, float(np.arctan2(np.linalg.norm(np.cross(ta, tb)), ta @ tb)))
    out.append(check("g1_joint_gap", gap, "<=", TOL.length_mm, "mm", group=GROUP,
                     detail="consecutive path segments do not meet"))
    out.append(check("g1_joint_angle", ang, "<=", TOL.angle_rad, "rad", group=GROUP,
                     detail="path tangent jumps at a joint"))
    for n, p in sorted(paths.items()):
        lo = fr.length + 2 * fr.stub_length * min(
            abs(p.segments[0].tangent(0)[0]), abs(p.segments[-1].tangent(0)[0]))
        out.append(check(f"path_length_net{n}", p.length, ">=", lo, "mm", group=GROUP,
                         detail="path shorter than the body plus its stubs"))
    return out

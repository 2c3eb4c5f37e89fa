"""What holds each PVA core in the mold, and how far it sags there (pure numpy / scipy).

Sag model: the core's centreline (lane, crossings, U-turns, fillets, fingers), sampled every
<= ``fabrication.core.sag_element_mm``, as a 3D Euler-Bernoulli frame (``frame_fem``) of the
core's circular section (a teardrop's larger section is stiffer; its larger area is used for
the weight) under its own weight along the casting pose's gravity. Supports:

- the end stubs are clamped in their seats (every stub node fixed, 6 DOF);
- ``two_pour``: the core lies in a groove pressed into the cured first pour, a continuous
  support (every node's translation fixed; the figure is then the span between nodes);
- ``standoffs``: PVA legs fused to the core, from its axis along the mid-surface normal to the
  cavity face on gravity's side, each an axial spring E pi a^2 / l. Legs are added greedily
  where the core sags most (preferring spots whose pinhole a strain layer on that face covers)
  until the sag is within ``fabrication.core.max_sag_mm``.

Load: ``sag_load = "dry"`` uses the full PVA weight (the core sits in the empty mold before
the pour, the issue's figures); ``"submerged"`` the net weight (rho_pva - rho_silicone). Units:
mm, N, MPa, kg/m^3.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..design.schema import Design
from ..foundation.errors import DesignCheckError, InputError
from ..foundation.results import CheckResult, check
from ..geometry.path import Arc, Line, Path, PrecurveRun
from ..layout.types import Layout
from ..wave.body_curve import body_curve
from ..wave.precurve import PreCurve
from .description import Cylinder, Node
from .frame_fem import FrameModel, FrameSolution, Section

G_MM_S2 = 9806.65          # standard gravity, mm/s^2
GRAVITY_DESIGN = (0.0, -1.0, 0.0)   # default casting pose: gravity along -y (design)
MIN_LEG_SPACING = 2.0      # legs at least this many leg diameters apart
MAX_LEGS_PER_CORE = 400
UNCOVERED_WEIGHT = 0.6     # a spot no strain layer covers wins only if it sags 1/0.6 x more
MERGE_REL = 1e-3           # frame samples closer than this many elements are one node


@dataclass(frozen=True)
class Leg:
    """A standoff: a PVA cylinder of ``radius`` from the core axis point ``p0`` to ``p1`` on
    the cavity ``face`` ("bottom" / "top"); ``covered`` when a strain layer on that face lies
    over its pinhole; ``reaction_n`` the force it carries (N, > 0 in compression)."""

    node: int
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float
    face: str
    covered: bool
    reaction_n: float = 0.0

    def cylinder(self) -> Cylinder:
        return Cylinder(self.p0, self.p1, self.radius)

    def as_dict(self) -> dict:
        return {"x": self.p1[0], "y": self.p1[1], "z": self.p1[2], "face": self.face,
                "diameter_mm": 2 * self.radius, "length_mm": float(np.linalg.norm(
                    np.subtract(self.p1, self.p0))), "covered_by_strain_layer": self.covered,
                "reaction_n": self.reaction_n}


@dataclass(frozen=True)
class CoreFrame:
    """Frame nodes (n, 3) mm and elements (m, 2) of a core's centreline; per node whether it
    is on a stub (clamped), may carry a leg, and its body x."""

    nodes: NDArray[np.float64]
    elements: NDArray[np.int64]
    on_stub: NDArray[np.bool_]
    leg_ok: NDArray[np.bool_]


@dataclass(frozen=True)
class CoreSupport:
    """A core's support in the casting pose: method, legs, the sag figure (mm, under the
    ``sag_load``), the same under the other load, and the frame solution."""

    method: str
    legs: tuple[Leg, ...]
    sag_mm: float
    sag_dry_mm: float
    sag_submerged_mm: float
    gravity: tuple[float, float, float]
    sag_stubs_only_mm: float = 0.0    # the same load on the end seats alone (the case)
    sag_load: str = "dry"
    solution: FrameSolution | None = field(default=None, compare=False, repr=False)

    def as_dict(self) -> dict:
        return {"method": self.method, "continuous_support": self.method == "two_pour",
                "sag_mm": self.sag_mm, "sag_load": self.sag_load,
                "sag_stubs_only_mm": self.sag_stubs_only_mm, "sag_dry_mm": self.sag_dry_mm,
                "sag_submerged_mm": self.sag_submerged_mm, "gravity_design": list(self.gravity),
                "support_points": [lg.as_dict() for lg in self.legs],
                "pinholes": [{"x": lg.p1[0], "z": lg.p1[2], "face": lg.face,
                              "diameter_mm": 2 * lg.radius,
                              "covered_by_strain_layer": lg.covered} for lg in self.legs]}


def _segment_params(seg, ds: float, extra_x: NDArray[np.float64]) -> NDArray[np.float64]:
    """Parameters in [0, 1] of the samples of one segment (<= ds apart; arcs at least every
    pi / 8; a pre-curve run also at the body x of ``extra_x`` it passes)."""
    n = max(1, int(np.ceil(seg.length / ds)))
    if isinstance(seg, Arc):
        n = max(n, int(np.ceil(seg.angle / (np.pi / 8))))
    t = np.linspace(0.0, 1.0, n + 1)
    if isinstance(seg, PrecurveRun) and len(extra_x):
        lo, hi = sorted((seg.x0, seg.x1))
        te = (extra_x[(extra_x > lo) & (extra_x < hi)] - seg.x0) / (seg.x1 - seg.x0)
        # the breakpoints replace samples closer than a quarter element to them
        near = np.abs(t[:, None] - te[None, :]).min(axis=1, initial=np.inf) < 0.25 / n
        near[[0, -1]] = False
        t = np.union1d(t[~near], te)
    return t


def core_frame(paths: list[Path], ds: float, leg_radius: float, body_length: float
               ) -> CoreFrame:
    """Frame of a core made of ``paths`` (the first: the lane or serpentine with its stubs;
    the others: fingers rooted on it). Stub nodes: the first and last segment of the first
    path. Leg spots: nodes on straight crossings and lanes at least a leg radius from a bend
    and from any finger root, inside 0 < x < body length."""
    main = paths[0]
    roots = np.array([f.start[0] for f in paths[1:]], float)
    pts: list[NDArray[np.float64]] = []
    stub: list[bool] = []
    ok: list[bool] = []
    for k, seg in enumerate(main.segments):
        t = _segment_params(seg, ds, roots)
        p = seg.points(t)
        along = t * seg.length
        good = isinstance(seg, (Line, PrecurveRun)) and 0 < k < len(main.segments) - 1
        leg = good & (along >= leg_radius) & (along <= seg.length - leg_radius)
        # G1 path: a segment's first sample is the previous end; a sample closer than
        # MERGE_REL ds to the previous node is that node (a segment's end point is kept: the
        # next segment starts there)
        prev = pts[-1][-1] if pts else None
        idx: list[int] = []
        for j in range(len(p)):
            last = p[idx[-1]] if idx else prev
            if last is not None and np.linalg.norm(p[j] - last) <= MERGE_REL * ds:
                if j == len(p) - 1 and idx:
                    idx[-1] = j
                continue
            idx.append(j)
        if not idx:
            continue
        pts.append(p[idx])
        stub += [k in (0, len(main.segments) - 1)] * len(idx)
        ok += list(leg[idx])
    nodes = np.vstack(pts)
    elems = [(i, i + 1) for i in range(len(nodes) - 1)]
    on_stub = np.array(stub)
    leg_ok = np.array(ok) & (nodes[:, 0] > 0.0) & (nodes[:, 0] < body_length)
    for f in paths[1:]:
        root = int(np.argmin(np.linalg.norm(nodes - np.asarray(f.start), axis=1)))
        near = np.abs(nodes[:, 0] - nodes[root, 0]) < 2 * leg_radius + ds
        leg_ok &= ~(near & (np.abs(nodes[:, 2] - nodes[root, 2]) < 2 * leg_radius + ds))
        prev = root
        for seg in f.segments:
            t = _segment_params(seg, ds, np.array([]))[1:]
            p = seg.points(t)
            base = len(nodes)
            nodes = np.vstack([nodes, p])
            elems += [(prev, base)] + [(base + i, base + i + 1) for i in range(len(p) - 1)]
            prev = len(nodes) - 1
            on_stub = np.r_[on_stub, np.zeros(len(p), bool)]
            along = t * seg.length
            leg_ok = np.r_[leg_ok, (along >= leg_radius + ds) & (along <= seg.length - leg_radius)]
    return CoreFrame(nodes, np.array(elems, int), on_stub, leg_ok)


def gravity_of(pose: NDArray[np.float64] | None) -> NDArray[np.float64]:
    """Gravity direction in design coordinates for a casting pose: the 3x3 (or 4x4) rotation
    from design to casting coordinates, gravity along -z there (None: -y in design)."""
    if pose is None:
        return np.array(GRAVITY_DESIGN)
    r = np.asarray(pose, float)[:3, :3]
    g = r.T @ np.array([0.0, 0.0, -1.0])
    return g / np.linalg.norm(g)


def profile_area_mm2(profile: str, radius: float) -> float:
    """Circle pi r^2; teardrop (3 pi / 4 + 1) r^2 (mm^2)."""
    return float((np.pi if profile == "circle" else 0.75 * np.pi + 1.0) * radius**2)


def weight_per_mm(design: Design, density_kg_m3: float) -> float:
    """Weight of the core per length at a density: rho A g (N/mm)."""
    c = design.fabrication.core
    return density_kg_m3 * 1e-9 * profile_area_mm2(c.profile, design.channels.radius_mm) \
        * G_MM_S2 * 1e-3


def _shear_mpa(design: Design) -> float:
    c = design.fabrication.core
    return c.pva_shear_modulus_mpa or c.pva_youngs_modulus_mpa / 2.7


def _model(design: Design, fr: CoreFrame) -> FrameModel:
    """The core's frame assembled once (PVA moduli, the channel's circular section)."""
    c = design.fabrication.core
    try:
        return FrameModel.of(fr.nodes, fr.elements, c.pva_youngs_modulus_mpa,
                             _shear_mpa(design), Section.circle(design.channels.radius_mm))
    except InputError as exc:
        raise DesignCheckError(f"Check `core_sag` failed: the core's frame model cannot be "
                               f"solved ({exc})", ["core_sag"]) from None


def _solve(design: Design, fr: CoreFrame, model: FrameModel, gravity: NDArray[np.float64],
           legs: list[Leg], method: str) -> FrameSolution:
    """Frame solution under the full (dry) PVA weight."""
    c = design.fabrication.core
    q = weight_per_mm(design, c.pva_density_kg_m3) * gravity
    fixed: dict[int, tuple[int, ...]] = {int(i): (0, 1, 2, 3, 4, 5)
                                         for i in np.flatnonzero(fr.on_stub)}
    if method == "two_pour":
        for i in range(len(fr.nodes)):
            fixed.setdefault(i, (0, 1, 2))
    springs = []
    for lg in legs:
        d = np.subtract(lg.p1, lg.p0)
        ln = float(np.linalg.norm(d))
        springs.append((lg.node, d / ln, c.pva_youngs_modulus_mpa * np.pi * lg.radius**2 / ln))
    try:
        return model.solve(q, fixed, springs=springs)
    except InputError as exc:
        raise DesignCheckError(f"Check `core_sag` failed: the core's frame model cannot be "
                               f"solved ({exc})", ["core_sag"]) from None


def _leg_at(design: Design, layout: Layout | None, fr: CoreFrame, i: int,
            gravity: NDArray[np.float64], cv: PreCurve) -> Leg:
    """Leg from node i along the mid-surface normal to the face on gravity's side; its end on
    the face (shortened by the face's sag over the leg's disk, so the rim never enters it)."""
    c, h = design.fabrication.core, design.body.height_mm
    a = c.standoff_diameter_mm / 2.0
    p = fr.nodes[i]
    nx, ny = cv.normal(p[0])
    n = np.array([nx, ny, 0.0])
    sgn = 1.0 if n @ gravity > 0 else -1.0
    face = "top" if sgn > 0 else "bottom"
    off = (p[1] - float(cv.y(p[0]))) * ny          # centre off the mid-surface along n
    r_face = cv.min_radius_mm() - h / 2.0
    shorten = 0.0 if not np.isfinite(r_face) else a**2 / (2.0 * r_face)
    length = h / 2.0 - sgn * off - shorten
    p1 = p + sgn * n * length
    covered = layout is not None and any(
        s.side == face and s.x0_mm + a <= p1[0] <= s.x1_mm - a for s in layout.strain_segments)
    return Leg(i, (float(p[0]), float(p[1]), float(p[2])),
               (float(p1[0]), float(p1[1]), float(p1[2])), a, face, bool(covered))


def _with_reactions(legs: list[Leg], sol: FrameSolution) -> tuple[Leg, ...]:
    out = []
    for lg in legs:
        d = np.subtract(lg.p1, lg.p0)
        d = d / np.linalg.norm(d)
        out.append(Leg(lg.node, lg.p0, lg.p1, lg.radius, lg.face, lg.covered,
                       float(-(sol.reaction[lg.node, :3] @ d))))
    return tuple(out)


def core_support(design: Design, paths: list[Path], layout: Layout | None = None,
                 pose: NDArray[np.float64] | None = None, method: str | None = None
                 ) -> CoreSupport:
    """Support and sag of one core (``paths``: lane or serpentine first, then its fingers)
    for ``method`` (default ``fabrication.core.support``; "stubs" = the end seats alone)."""
    c = design.fabrication.core
    method = method or c.support
    g = gravity_of(pose)
    fr = core_frame(paths, c.sag_element_mm, c.standoff_diameter_mm / 2.0,
                    design.body.length_mm)
    legs: list[Leg] = []
    wet = max(c.pva_density_kg_m3 - design.body.density_kg_m3, 0.0) / c.pva_density_kg_m3
    scale = 1.0 if c.sag_load == "dry" else wet
    model = _model(design, fr)
    sol = _solve(design, fr, model, g, legs, method)
    stubs = (sol if method in ("stubs", "standoffs") else _solve(design, fr, model, g, [],
                                                                 "stubs")
             ).max_deflection_mm * scale
    if method == "standoffs":
        if c.standoff_diameter_mm > 2.0 * design.channels.radius_mm:
            raise DesignCheckError(
                f"Check `standoff_diameter` failed: standoff legs of "
                f"{c.standoff_diameter_mm:g} mm are wider than the "
                f"{2 * design.channels.radius_mm:g} mm core they hold "
                "(fabrication.core.standoff_diameter_mm <= 2 channels.radius_mm).",
                ["standoff_diameter"])
        spacing = MIN_LEG_SPACING * c.standoff_diameter_mm
        cv = body_curve(design)
        cand = {int(i): _leg_at(design, layout, fr, int(i), g, cv)
                for i in np.flatnonzero(fr.leg_ok)}
        weight = np.zeros(len(fr.nodes))
        for i, lg in cand.items():
            weight[i] = 1.0 if lg.covered else UNCOVERED_WEIGHT
        while sol.max_deflection_mm * scale > c.max_sag_mm and len(legs) < MAX_LEGS_PER_CORE \
                and weight.any():
            score = np.linalg.norm(sol.displacement, axis=1) * weight
            best = int(np.argmax(score))
            legs.append(cand[best])
            weight[np.linalg.norm(fr.nodes - fr.nodes[best], axis=1) < spacing] = 0.0
            sol = _solve(design, fr, model, g, legs, method)
    dry = sol.max_deflection_mm
    return CoreSupport(method, _with_reactions(legs, sol), dry * scale, dry, dry * wet,
                       (float(g[0]), float(g[1]), float(g[2])), stubs, c.sag_load, sol)


def leg_nodes(support: CoreSupport) -> tuple[Node, ...]:
    """The legs as cylinders (design coordinates), to union with the core's sweeps."""
    return tuple(lg.cylinder() for lg in support.legs)


def leg_overlap_mm3(leg_radius: float, tube_radius: float, profile: str, up: bool) -> float:
    """Volume of a leg (radius a <= r) starting on the axis of a straight tube that lies
    inside the tube: integral over the leg's disk of the tube's height above the axis along the
    leg, 2 int sqrt(a^2 - v^2) h(v) dv, h = sqrt(r^2 - v^2) (a teardrop's tip half, up:
    max(circle, sqrt(2) r - |v|)); Gauss-Legendre in v = a sin(phi), split at the kink."""
    a, r = leg_radius, tube_radius
    gx, gw = np.polynomial.legendre.leggauss(64)
    kink = np.arcsin(min(1.0, r / np.sqrt(2.0) / a)) if (up and profile == "teardrop") \
        else np.pi / 2
    edges = sorted({-np.pi / 2, -kink, kink, np.pi / 2})
    tot = 0.0
    for lo, hi in itertools.pairwise(edges):
        ph = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gx
        v = a * np.sin(ph)
        hgt = np.sqrt(np.clip(r**2 - v**2, 0.0, None))
        if up and profile == "teardrop":
            hgt = np.maximum(hgt, np.sqrt(2.0) * r - np.abs(v))
        tot += float(0.5 * (hi - lo) * gw @ (2.0 * a**2 * np.cos(ph) ** 2 * hgt))
    return tot


def legs_volume_mm3(support: CoreSupport, tube_radius: float, profile: str) -> float:
    """Volume the legs add to the core: pi a^2 l minus each leg's part inside the tube."""
    tot = 0.0
    for lg in support.legs:
        ln = float(np.linalg.norm(np.subtract(lg.p1, lg.p0)))
        up = lg.p1[1] > lg.p0[1]
        tot += np.pi * lg.radius**2 * ln - leg_overlap_mm3(lg.radius, tube_radius, profile, up)
    return float(tot)


def sag_checks(design: Design, supports: dict[str, CoreSupport]) -> list[CheckResult]:
    """``core_sag``: the largest sag of any core on its supports (mm) within
    ``fabrication.core.max_sag_mm``; standoff legs must push (a leg in tension lifts off)."""
    c = design.fabrication.core
    worst = max(supports, key=lambda k: supports[k].sag_mm)
    s = supports[worst]
    figs = ", ".join(f"{k} {v.sag_mm:.3g} mm" for k, v in sorted(supports.items()))
    out = [check("core_sag", s.sag_mm, "<=", c.max_sag_mm, "mm", group="cores",
                 detail=f"cores sag {figs} on {s.method} supports under their "
                 f"{c.sag_load} weight (E {c.pva_youngs_modulus_mpa:g} MPa), more than "
                 f"{c.max_sag_mm:g} mm: use fabrication.core.support = \"two_pour\" or "
                 "\"standoffs\"")]
    legs = [(k, lg) for k, v in supports.items() for lg in v.legs]
    if legs:
        k, lg = min(legs, key=lambda t: t[1].reaction_n)
        out.append(check("core_standoffs_push", lg.reaction_n, ">=", 0.0, "N", group="cores",
                         detail=f"{k} leg at x = {lg.p1[0]:.1f}, z = {lg.p1[2]:.1f} mm pulls "
                         f"({lg.reaction_n:.3g} N): it would lift off its face"))
    return out

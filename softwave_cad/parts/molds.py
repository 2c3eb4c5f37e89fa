"""Two-part PLA casting mold around the body and its cores, split into bed-sized sections.

Geometry (design coordinates, mm). The parting surface is the channel mid-surface y = P(x):
the mid-curve y0(x) over [0, l], continued past the ends along its end tangents (the core
stubs leave the body along them, so they lie in it). The closed mold is the block
x in [x_lo, x_hi], y in [y_floor, y_ceil], z in [-Z, Z] minus the cavity (the body). Each half
is a prism of its (x, y) profile (below / above P) along z, minus the cavity, minus a
half-round seat of radius r + seat_clearance around each stub; the bottom half carries the
registration pins (vertical, in the side flanges), the top half their through holes (radius
+ pin_clearance), a pour opening near x = 0 and vents at every crest of the top face and near
x = l. Walls, floors and ceilings are ``fabrication.mold.wall_mm`` at their thinnest.

Bed: each half prints flat face down (bottom: floor, top: ceiling). A half longer than the bed
is cut by planes x = c into sections joined by a tongue (on the section to the left of a cut)
and a through groove with pin clearance (on the section to its right) in each side flange, so
every feature is a vertical prism and nothing needs support. Cuts keep clear of the pour and
vents. Everything here is pure numpy; the solids are description nodes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design.schema import Design
from ..foundation.errors import DesignCheckError, FieldError
from ..foundation.results import CheckResult, check
from ..geometry.path import Line, Path, vec3
from ..geometry.profile import OffsetCurve2D, Polyline2D, Profile2D
from ..wave.body_curve import body_curve
from ..wave.precurve import PreCurve
from .body import body_part, check_no_cusp
from .description import Box, Cylinder, Difference, Intersection, Node, Part, Prism, Sweep, Union_

GROUP = "mold"
OVERLAP_MM = 0.5      # tools reach this far past a face they open, never end on it
FLUSH_MM = 0.5        # a stub end closer than this to the mold face is treated as flush
MAX_SECTIONS = 64


@dataclass(frozen=True)
class Seat:
    """Half-round seat around a stub: axis from ``p0`` (inside the cavity) to ``p1``."""

    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float
    through: bool     # reaches past the mold end face
    profile: str = "circle"   # "teardrop": the seat follows a teardrop core, tip +y

    def node(self) -> Node:
        """The tool cut from both halves: a cylinder, or a teardrop sweep along the axis."""
        if self.profile == "teardrop":
            return Sweep(Path((Line(self.p0, self.p1),)), self.radius, "teardrop",
                         (0.0, 1.0, 0.0))
        return Cylinder(self.p0, self.p1, self.radius)


@dataclass(frozen=True)
class Hole:
    """Vertical opening through the top half at (x, z): the pour or a vent."""

    kind: str         # "pour" or "vent"
    x: float
    z: float
    radius: float
    y0: float         # bottom of the tool, inside the cavity


@dataclass(frozen=True)
class Section:
    """x range [x0, x1] of one section; tongue past x1 unless last, groove at x0 unless first."""

    index: int
    x0: float
    x1: float
    tongue: bool
    groove: bool
    pin_x: tuple[float, float]   # x of the pin at +z_flange and at -z_flange
    pin_room: float = 0.0        # length of the x range the pins may use (< 0: no room)


@dataclass(frozen=True)
class MoldPlan:
    """Every dimension of the mold, decided once (mm)."""

    curve: PreCurve
    length: float
    x_lo: float
    x_hi: float
    y_floor: float
    y_ceil: float
    z_half: float             # Z: the mold spans z in [-Z, Z]
    z_flange: float           # z of pins, tongues and grooves (both signs)
    wall: float
    r_pin: float
    r_hole: float
    pin_height: float         # pin top above max P over its footprint
    tongue_len: float
    tongue_clear: float
    seats: tuple[Seat, ...]
    holes: tuple[Hole, ...]
    sections: tuple[Section, ...]
    bed_len: float            # longest footprint the bed takes (along its x or y)
    split: bool

    def parting_y(self, x) -> np.ndarray:
        """P(x): y0 on [0, l], tangent lines past the ends."""
        x = np.asarray(x, dtype=float)
        c, l = self.curve, self.length
        inside = c.y(np.clip(x, 0.0, l))
        left = c.y(0.0) + c.dy(0.0) * x
        right = c.y(l) + c.dy(l) * (x - l)
        return np.where(x < 0.0, left, np.where(x > l, right, inside))

    def parting_range(self, x0: float, x1: float) -> tuple[float, float]:
        """(min, max) of P over [x0, x1]."""
        xs = np.concatenate([np.linspace(x0, x1, 401), self._crests_in(x0, x1)])
        p = self.parting_y(xs)
        return float(p.min()), float(p.max())

    def _crests_in(self, x0: float, x1: float) -> np.ndarray:
        k = self.curve.k
        if self.curve.a0 == 0:
            return np.array([x0])
        lam = 2 * np.pi / k
        n = np.arange(np.floor(x0 / lam) - 1, np.ceil(x1 / lam) + 2)
        ext = np.concatenate([5 * lam / 8 + n * lam, lam / 8 + n * lam])
        ext = ext[(ext >= max(x0, 0.0)) & (ext <= min(x1, self.length))]
        return ext if ext.size else np.array([x0])

    @property
    def footprint_width(self) -> float:
        return 2.0 * self.z_half

    def section_footprint(self, s: Section) -> float:
        return (s.x1 - s.x0) + (self.tongue_len if s.tongue else 0.0)

    def half_height(self, half: str, s: Section) -> float:
        """Print height of a section of ``half`` ("bottom" with its pins, or "top")."""
        lo, hi = self.parting_range(s.x0, s.x1)
        if half == "bottom":
            top = hi + self.pin_height if self.r_pin > 0 else hi
            return top - self.y_floor
        return self.y_ceil - lo


def stub_lines(core_paths: dict[int, Path]) -> list[tuple[int, Line, bool]]:
    """(network, stub line, at_start) of every core: the first and last segment of its path."""
    out = []
    for n, p in sorted(core_paths.items()):
        for seg, start in ((p.segments[0], True), (p.segments[-1], False)):
            if not isinstance(seg, Line):
                raise DesignCheckError.check_failed("stub_seat", f"network {n} core path "
                                       f"{'starts' if start else 'ends'} with a "
                                       f"{type(seg).__name__}, not a straight stub.")
            out.append((n, seg, start))
    return out


def _top_face_y(curve: PreCurve, x, h: float) -> np.ndarray:
    """y of the top-face points whose normals start at mid-curve x (mm)."""
    return curve.offset_points(np.atleast_1d(x), h / 2.0)[:, 1]


def _crests(curve: PreCurve, length: float) -> list[float]:
    """Interior maxima of the top face: the crests of y0, x = 5 lambda / 8 + n lambda."""
    if curve.a0 == 0.0:
        return []
    lam = 2 * np.pi / curve.k
    n = np.arange(-1, int(np.ceil(length / lam)) + 1)
    xs = 5 * lam / 8 + n * lam
    return [float(x) for x in xs if 0.0 < x < length]


def _seats(design: Design, core_paths: dict[int, Path], plan_x: tuple[float, float],
           curve: PreCurve) -> tuple[Seat, ...]:
    l = design.body.length_mm
    r_seat = design.channels.radius_mm + design.fabrication.mold.seat_clearance_mm
    x_lo, x_hi = plan_x
    seats = []
    for n, seg, start in stub_lines(core_paths):
        p_body, p_out = (np.array(seg.p1), np.array(seg.p0)) if start else (
            np.array(seg.p0), np.array(seg.p1))
        d = p_out - p_body
        length = float(np.linalg.norm(d))
        u = d / length
        end_x = 0.0 if start else l
        tang = np.array([1.0, float(curve.dy(end_x)), 0.0])
        tang /= np.linalg.norm(tang)
        if abs(abs(float(u @ tang)) - 1.0) > 1e-9 or abs(float(p_body[1] - curve.y(end_x))) > 1e-6:
            raise DesignCheckError.check_failed("stub_seat", f"network {n} stub at x = {end_x:g} "
                                   f"does not leave along the mid-surface tangent, so it cannot "
                                   f"sit in a half-round seat on the parting surface.")
        face = x_lo if start else x_hi
        # distance along the stub from its body end to the plane x = face
        to_face = abs(face - p_body[0]) / abs(u[0])
        beyond = length - to_face
        if beyond >= FLUSH_MM or beyond <= -FLUSH_MM:
            seat_len, through = length, beyond > 0
        else:  # flush within FLUSH_MM: run the seat clearly through the face
            seat_len, through = to_face + (r_seat * abs(u[1]) + 1.0) / abs(u[0]), True
        p0 = p_body - OVERLAP_MM * u
        p1 = p_body + seat_len * u
        seats.append(Seat(vec3(p0), vec3(p1), r_seat, bool(through),
                          design.fabrication.core.profile))
    return tuple(seats)


def _bed_len(design: Design, width: float) -> tuple[float, str]:
    """Longest section footprint the bed takes with the mold width across the other axis,
    and the bed field it runs along."""
    pr = design.fabrication.printer
    fits = [(a, f) for a, b, f in ((pr.bed_x_mm, pr.bed_y_mm, "bed_x_mm"),
                                   (pr.bed_y_mm, pr.bed_x_mm, "bed_y_mm")) if width <= b + 1e-9]
    if not fits:
        raise FieldError("fabrication.printer.bed_y_mm", pr.bed_y_mm,
                         f"must be >= {width:.2f} mm (with bed_x_mm >= {width:.2f}): the mold "
                         f"is {width:.2f} mm wide and cannot be split across its width")
    return max(fits)


def _forbidden(plan_holes: tuple[Hole, ...], wall: float) -> list[tuple[float, float]]:
    return [(h.x - h.radius - wall, h.x + h.radius + wall) for h in plan_holes]


def _nudge(c: float, bad: list[tuple[float, float]], lo: float, hi: float) -> float | None:
    """Nearest x to c in [lo, hi] outside every forbidden interval, or None."""
    cands = [c] + [b for _, b in bad] + [a for a, _ in bad]
    ok = [x for x in cands if lo <= x <= hi and not any(a < x < b for a, b in bad)]
    return min(ok, key=lambda x: abs(x - c)) if ok else None


def _sections(x_lo: float, x_hi: float, bed_len: float, t_len: float, min_len: float,
              bad: list[tuple[float, float]], split: bool) -> tuple[list[float], bool]:
    """Interior cut positions and whether they are feasible."""
    total = x_hi - x_lo
    if total <= bed_len + 1e-9 or not split:
        return [], total <= bed_len + 1e-9
    if bed_len - t_len < min_len:
        return [], False
    n0 = max(2, int(np.ceil((total - t_len) / (bed_len - t_len) - 1e-12)))
    for n in range(n0, MAX_SECTIONS + 1):
        foot = (total + (n - 1) * t_len) / n
        if foot - t_len < min_len:
            break
        cuts, prev, okay = [], x_lo, True
        for _i in range(1, n):
            ideal = prev + (foot - t_len)
            lo = prev + min_len
            hi = prev + bed_len - t_len
            c = _nudge(min(ideal, hi), bad, lo, hi)
            if c is None:
                okay = False
                break
            cuts.append(c)
            prev = c
        if okay and x_hi - prev <= bed_len + 1e-9 and x_hi - prev >= min_len - 1e-9:
            return cuts, True
    return [], False


def mold_plan(design: Design, core_paths: dict[int, Path]) -> MoldPlan:
    """Decide every mold dimension (pure numpy).

    Raises:
        FieldError: pre-curve cusps; the bed is narrower than the mold.
        DesignCheckError: a stub cannot sit on the parting surface.
    """
    check_no_cusp(design)
    b, m = design.body, design.fabrication.mold
    curve = body_curve(design)
    l, h, w = b.length_mm, b.height_mm, b.width_mm
    wall = m.wall_mm
    r_seat = design.channels.radius_mm + m.seat_clearance_mm
    ends = np.concatenate([curve.offset_points([0.0, l], -h / 2), curve.offset_points([0.0, l],
                                                                                      h / 2)])
    x_lo = float(min(ends[:, 0].min(), 0.0)) - wall
    x_hi = float(max(ends[:, 0].max(), l)) + wall
    xs = np.linspace(0.0, l, 2001)
    bot = curve.offset_points(xs, -h / 2)[:, 1]
    top = curve.offset_points(xs, h / 2)[:, 1]
    p_ext = np.array([curve.y(0.0) + curve.dy(0.0) * x_lo,
                      curve.y(l) + curve.dy(l) * (x_hi - l)])
    # lowest / highest face points: -a0 - h/2 under a trough, a0 + h/2 over a crest
    y_floor = float(min(bot.min(), -curve.a0 - h / 2,
                        (p_ext - r_seat).min())) - wall
    y_ceil = float(max(top.max(), curve.a0 + h / 2, (p_ext + r_seat).max())) + wall
    r_pin = m.pin_diameter_mm / 2.0
    r_hole = r_pin + m.pin_clearance_mm
    z_flange = w / 2.0 + wall + r_hole
    z_half = z_flange + r_hole + wall
    t_len = 2.0 * m.pin_diameter_mm
    seats = _seats(design, core_paths, (x_lo, x_hi), curve)

    holes = []
    t0x = float(curve.offset_points([0.0], h / 2)[0, 0])
    tlx = float(curve.offset_points([l], h / 2)[0, 0])
    depth = min(1.0, h / 4.0)
    rp, rv = m.pour_diameter_mm / 2.0, m.vent_diameter_mm / 2.0
    xp = max(t0x, 0.0) + rp + OVERLAP_MM
    xv = min(tlx, l) - rv - OVERLAP_MM

    def hole(kind: str, x: float, r: float) -> Hole:
        yy = _top_face_y(curve, np.linspace(x - r, x + r, 41), h)
        return Hole(kind, x, 0.0, r, float(yy.min()) - depth)

    holes.append(hole("pour", xp, rp))
    for xc in _crests(curve, l):
        if xc - rv > xp + rp + wall and xc + rv < xv - rv - wall:
            holes.append(hole("vent", xc, rv))
    holes.append(hole("vent", xv, rv))
    holes_t = tuple(holes)

    pmax_all = float(max(p_ext.max(), curve.a0))
    pin_height = float(min(1.5 * m.pin_diameter_mm, y_ceil - pmax_all - 1.0))
    bed_len, bed_field = _bed_len(design, 2.0 * z_half)
    # a section must hold its groove (left), a pin clear of it, walls
    min_len = t_len + m.pin_clearance_mm + 2.0 * wall + 2.0 * r_hole
    cuts, feasible = _sections(x_lo, x_hi, bed_len, t_len, min_len,
                               _forbidden(holes_t, wall), m.split)
    if m.split and not feasible:
        bad = _forbidden(holes_t, wall)
        need = min_len + t_len
        while need < x_hi - x_lo and not _sections(x_lo, x_hi, need, t_len, min_len, bad,
                                                   True)[1]:
            need += 0.5  # the shortest bed the cuts (clear of pour and vents) can use
        pr = design.fabrication.printer
        raise FieldError(f"fabrication.printer.{bed_field}", getattr(pr, bed_field),
                         f"must be >= {need:.2f} mm: the shortest mold sections (tongue, groove, "
                         f"pins and walls, cuts clear of pour and vents) need "
                         f"{need:.2f} x {2 * z_half:.2f} mm")
    edges = [x_lo] + cuts + [x_hi]
    sections = []
    n = len(edges) - 1
    for i in range(n):
        x0, x1 = edges[i], edges[i + 1]
        lo = x0 + (t_len + m.pin_clearance_mm if i > 0 else 0.0) + wall + r_hole
        hi = x1 - wall - r_hole
        room = hi - lo
        if hi < lo:
            hi = lo = 0.5 * (lo + hi)
        sections.append(Section(i + 1, x0, x1, i < n - 1, i > 0, (lo, hi), room))
    return MoldPlan(curve, l, x_lo, x_hi, y_floor, y_ceil, z_half, z_flange, wall, r_pin, r_hole,
                    pin_height, t_len, m.pin_clearance_mm, seats, holes_t, tuple(sections),
                    bed_len, m.split)


def _half_profile(plan: MoldPlan, half: str) -> Profile2D:
    """(x, y) outline of a half, counter-clockwise, its mold-side edge along P(x)."""
    c, l = plan.curve, plan.length
    a = (plan.x_lo, float(plan.parting_y(plan.x_lo)))
    p0 = (0.0, float(c.y(0.0)))
    p1 = (l, float(c.y(l)))
    b = (plan.x_hi, float(plan.parting_y(plan.x_hi)))
    if half == "bottom":
        return Profile2D((
            Polyline2D(((plan.x_lo, plan.y_floor), (plan.x_hi, plan.y_floor), b, p1)),
            OffsetCurve2D(c, l, 0.0, 0.0),
            Polyline2D((p0, a, (plan.x_lo, plan.y_floor))),
        ))
    return Profile2D((
        Polyline2D((a, p0)),
        OffsetCurve2D(c, 0.0, l, 0.0),
        Polyline2D((p1, b, (plan.x_hi, plan.y_ceil), (plan.x_lo, plan.y_ceil), a)),
    ))


def _pins(plan: MoldPlan, s: Section, grow: float, y_lo: float | None, y_hi: float | None
          ) -> list[Cylinder]:
    out = []
    r = plan.r_pin + grow
    for x, zs in ((s.pin_x[0], 1.0), (s.pin_x[1], -1.0)):
        pmin, pmax = plan.parting_range(x - r, x + r)
        lo = pmin - 1.0 if y_lo is None else y_lo
        hi = pmax + plan.pin_height if y_hi is None else y_hi
        out.append(Cylinder((x, lo, zs * plan.z_flange), (x, hi, zs * plan.z_flange), r))
    return out


def _half_solid(plan: MoldPlan, half: str, cavity: Node) -> Node:
    """One whole half (all sections) with cavity, seats, pins or holes, pour and vents."""
    block = Prism(_half_profile(plan, half), -plan.z_half, plan.z_half)
    seats = [s.node() for s in plan.seats]
    if half == "bottom":
        pins = [p for s in plan.sections for p in _pins(plan, s, 0.0, None, None)]
        base: Node = Union_((block, *pins)) if pins else block
        return Difference(base, (cavity, *seats))
    holes = [p for s in plan.sections
             for p in _pins(plan, s, plan.r_hole - plan.r_pin, plan.y_floor, plan.y_ceil + 1.0)]
    openings = [Cylinder((o.x, o.y0, o.z), (o.x, plan.y_ceil + 1.0, o.z), o.radius)
                for o in plan.holes]
    return Difference(block, (cavity, *seats, *holes, *openings))


def _joint_boxes(plan: MoldPlan, s: Section) -> tuple[list[Box], list[Box]]:
    """Tongue regions past s.x1 (kept from the whole half, so the tongue is the flange itself:
    floor to P for the bottom, P to ceiling for the top) and through grooves at s.x0."""
    tongues, grooves = [], []
    hw, c = plan.r_pin, plan.tongue_clear
    y0, y1 = plan.y_floor - 1.0, plan.y_ceil + 1.0
    for zs in (1.0, -1.0):
        zc = zs * plan.z_flange
        if s.tongue:
            tongues.append(Box((s.x1 - OVERLAP_MM, y0, zc - hw),
                               (s.x1 + plan.tongue_len, y1, zc + hw)))
        if s.groove:
            grooves.append(Box((s.x0 - OVERLAP_MM, y0, zc - hw - c),
                               (s.x0 + plan.tongue_len + c, y1, zc + hw + c)))
    return tongues, grooves


def _print_transform(plan: MoldPlan, half: str, s: Section, bed: tuple[float, float]
                     ) -> tuple[tuple[float, ...], ...]:
    """Design -> bed: flat face down at Z = 0, footprint centred on the bed (turned 90 degrees
    about Z when the footprint fits only that way)."""
    if half == "bottom":   # rotation about x by +90 deg: (x, y, z) -> (x, -z, y)
        r = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
        t = np.array([-s.x0, plan.z_half, -plan.y_floor])
    else:                  # rotation about x by -90 deg: (x, y, z) -> (x, z, -y)
        r = np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]])
        t = np.array([-s.x0, plan.z_half, plan.y_ceil])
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


def mold_parts(design: Design, core_paths: dict[int, Path]) -> list[Part]:
    """Mold halves (``mold_bottom``, ``mold_top``) or their sections (``mold_bottom_1`` ...),
    each with its print transform.

    Raises:
        FieldError: cusping pre-curve, bed narrower than the mold or shorter than a section.
        DesignCheckError: a stub that cannot sit in a seat on the parting surface.
    """
    plan = mold_plan(design, core_paths)
    return parts_of_plan(design, plan)


def parts_of_plan(design: Design, plan: MoldPlan) -> list[Part]:
    """The description nodes of a plan (one Part per half or section)."""
    cavity = body_part(design).solid
    pr = design.fabrication.printer
    bed = (pr.bed_x_mm, pr.bed_y_mm)
    out = []
    for half in ("bottom", "top"):
        whole = _half_solid(plan, half, cavity)
        n = len(plan.sections)
        for s in plan.sections:
            if n == 1:
                solid, name = whole, f"mold_{half}"
            else:
                clip = Box((s.x0 if s.groove else plan.x_lo - 1.0, plan.y_floor - 1.0,
                            -plan.z_half - 1.0),
                           (s.x1 if s.tongue else plan.x_hi + 1.0, plan.y_ceil + 1.0,
                            plan.z_half + 1.0))
                tongues, grooves = _joint_boxes(plan, s)
                keep: Node = Union_((clip, *tongues)) if tongues else clip
                solid = Intersection((whole, keep))
                if grooves:
                    solid = Difference(solid, tuple(grooves))
                name = f"mold_{half}_{s.index}"
            out.append(Part(name=name, role=f"mold {half} half" + (
                f", section {s.index}/{n}" if n > 1 else ""), material="PLA", solid=solid,
                print_transform=_print_transform(plan, half, s, bed)))
    return out


def design_bounds(plan: MoldPlan, part: Part) -> tuple[np.ndarray, np.ndarray]:
    """Design-coordinate bounding box of a mold part from the plan (pins included)."""
    half = "bottom" if "bottom" in part.name else "top"
    idx = int(part.name.rsplit("_", 1)[1]) if part.name[-1].isdigit() else 1
    s = plan.sections[idx - 1]
    x1 = s.x1 + (plan.tongue_len if s.tongue else 0.0)
    pmin, pmax = plan.parting_range(s.x0, x1)
    y0, y1 = ((plan.y_floor, pmax + plan.pin_height) if half == "bottom"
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


def mold_checks(design: Design, parts: list[Part] | None = None,
                plan: MoldPlan | None = None,
                core_paths: dict[int, Path] | None = None) -> list[CheckResult]:
    """Bed fit (per section, or the size needed when splitting is off), print height, walls,
    pin engagement, the stub seats and, for ``parts``, each part's print placement inside the
    build volume (the plan's bounding box moved by its print transform), each with its figure.

    A bed smaller than any possible section fails ``mold_sections_fit`` with the size needed.
    """
    if plan is None:
        try:
            plan = mold_plan(design, core_paths or {})
        except FieldError as exc:
            return [CheckResult("mold_sections_fit", False, str(exc.value), exc.bound, "",
                                "mm", str(exc), GROUP)]
    m, pr = design.fabrication.mold, design.fabrication.printer
    out: list[CheckResult] = []
    longest = max(plan.section_footprint(s) for s in plan.sections)
    need = f"{longest:.2f} x {plan.footprint_width:.2f} mm"
    detail = (f"a mold half needs a bed of {need}; the bed is {pr.bed_x_mm:g} x "
              f"{pr.bed_y_mm:g} mm" + ("" if plan.split else
                                       " (fabrication.mold.split = false)"))
    out.append(check("mold_fits_bed", longest, "<=", plan.bed_len, "mm", detail, GROUP))
    tallest = max(plan.half_height(hf, s) for hf in ("bottom", "top") for s in plan.sections)
    out.append(check("mold_print_height", tallest, "<=", pr.max_height_mm, "mm",
                     f"a mold half is {tallest:.2f} mm tall", GROUP))
    h = design.body.height_mm
    floor = float(min(plan.curve.offset_points(np.linspace(0, plan.length, 2001),
                                               -h / 2)[:, 1].min(),
                      -plan.curve.a0 - h / 2) - plan.y_floor)
    ceil = float(plan.y_ceil - max(plan.curve.offset_points(np.linspace(0, plan.length, 2001),
                                                            h / 2)[:, 1].max(),
                                   plan.curve.a0 + h / 2))
    side = plan.z_half - plan.z_flange - plan.r_hole
    inner = plan.z_flange - plan.r_hole - design.body.width_mm / 2
    walls = min(floor, ceil, side, inner, plan.x_hi - plan.length, -plan.x_lo)
    out.append(check("mold_min_wall", walls, ">=", m.wall_mm, "mm",
                     f"thinnest mold wall {walls:.3f} mm", GROUP, eps=1e-6))
    out.append(check("mold_pin_engagement", plan.pin_height, ">=", m.pin_diameter_mm / 2.0,
                     "mm", f"pins stand only {plan.pin_height:.2f} mm above the parting surface",
                     GROUP))
    for s in plan.sections:
        out.append(check(f"mold_section_{s.index}_pins", s.pin_room, ">=", 0.0, "mm",
                         f"section {s.index} has no room for pins clear of its joint", GROUP))
    for p in parts if parts is not None else parts_of_plan(design, plan):
        lo, hi = placed_bounds(plan, p)
        over = max(-lo.min(), hi[0] - pr.bed_x_mm, hi[1] - pr.bed_y_mm,
                   hi[2] - pr.max_height_mm, abs(lo[2]))
        out.append(check(f"{p.name}_on_bed", over, "<=", 0.0, "mm",
                         f"{p.name} placed at [{lo[0]:.1f}, {hi[0]:.1f}] x [{lo[1]:.1f}, "
                         f"{hi[1]:.1f}] x [{lo[2]:.1f}, {hi[2]:.1f}] mm leaves the "
                         f"{pr.bed_x_mm:g} x {pr.bed_y_mm:g} x {pr.max_height_mm:g} mm "
                         f"build volume", GROUP, eps=1e-6))
    widest = max(hh.radius for hh in plan.holes)
    out.append(check("mold_openings_inside_cavity", 2 * widest, "<=",
                     min(design.body.width_mm, plan.length / 2), "mm",
                     f"a pour/vent opening of {2 * widest:g} mm does not fit over the cavity",
                     GROUP))
    if plan.seats:
        r = design.channels.radius_mm
        out.append(check("mold_seat_clearance", plan.seats[0].radius - r, ">=", 0.0, "mm",
                         "seat smaller than the stub", GROUP))
    return out

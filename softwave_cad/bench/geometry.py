"""Geometry bench: each kernel (manifold3d mesh; OCC B-rep tessellated) over a range of
chordal tolerances, on parts with an exact volume (the Pappus core of a template network):
build time (median), triangle count, binary STL size, relative volume error and the
two-sided Hausdorff distance to a fine reference mesh. Lengths in mm, times in s.

trimesh.proximity needs rtree, which is not a dependency, so :func:`point_mesh_distance`
computes exact point-triangle distances (trimesh.triangles.closest_point) on candidates
pruned with per-triangle bounding spheres (provably the nearest triangle is kept).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import trimesh
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from .. import occ as occ_kernel
from ..design.schema import Design
from ..foundation.tolerances import TOL
from ..geometry.path import Path as GPath
from ..kernels.mesh import build_mesh
from ..kernels.meshdata import MeshData
from ..layout.rules import make_layout
from ..parts.cores import core_parts, sweep_exact_volume, sweeps_of
from ..parts.description import Part, Sweep
from ..routing.networks import route_networks
from .chart import save_chart
from .designs import template_design
from .timing import measure, write_csv

TOLERANCES = (0.2, 0.1, 0.05, 0.02, 0.01)
QUICK_TOLERANCES = (0.2, 0.05, 0.02)
COLUMNS = ("part", "kernel", "tol_mm", "median_s", "triangles", "stl_bytes", "volume_mm3",
           "exact_volume_mm3", "volume_rel_error", "hausdorff_mm", "error")


def stl_bytes(mesh: MeshData) -> int:
    """Size of the binary STL of the mesh, written by trimesh to memory (bytes)."""
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    return len(trimesh.exchange.stl.export_stl(tm))


def point_mesh_distance(points: NDArray[np.float64], mesh: MeshData,
                        chunk: int = 400_000) -> NDArray[np.float64]:
    """Unsigned distance of each point to the mesh surface (mm), exact.

    A first bound u comes from the 4 nearest triangle centroids; then every triangle whose
    bounding sphere (centroid c, radius r) may hold a closer point, |p - c| - r <= u, is
    tested, with one KD-tree per radius class so long slivers do not widen every query.
    """
    pts = np.asarray(points, float).reshape(-1, 3)
    tri = mesh.vertices[mesh.faces]
    cen = tri.mean(axis=1)
    rad = np.linalg.norm(tri - cen[:, None, :], axis=2).max(axis=1)
    tree = cKDTree(cen)
    _, near = tree.query(pts, k=min(4, len(cen)))
    near = np.atleast_2d(near.T).T if near.ndim == 1 else near
    pi = np.repeat(np.arange(len(pts)), near.shape[1])
    ti = near.ravel()
    best = np.full(len(pts), np.inf)
    _min_pairs(best, pts, tri, pi, ti, chunk)
    # radius classes: factor 4 apart
    cls = np.floor(np.log(np.maximum(rad, TOL.zero) / max(rad.min(), TOL.zero)) / np.log(4.0))
    for c in np.unique(cls):
        ids = np.flatnonzero(cls == c)
        sub = cKDTree(cen[ids])
        r_max = float(rad[ids].max())
        lists = sub.query_ball_point(pts, best + r_max)
        lens = np.fromiter((len(x) for x in lists), int, len(lists))
        if lens.sum() == 0:
            continue
        pi = np.repeat(np.arange(len(pts)), lens)
        ti = ids[np.concatenate([np.asarray(x, int) for x in lists if len(x)])]
        keep = np.linalg.norm(pts[pi] - cen[ti], axis=1) - rad[ti] <= best[pi]
        _min_pairs(best, pts, tri, pi[keep], ti[keep], chunk)
    return best


def _min_pairs(best, pts, tri, pi, ti, chunk) -> None:
    for s in range(0, len(pi), chunk):
        p, t = pi[s:s + chunk], ti[s:s + chunk]
        q = trimesh.triangles.closest_point(tri[t], pts[p])
        np.minimum.at(best, p, np.linalg.norm(q - pts[p], axis=1))


def surface_samples(mesh: MeshData, count: int, seed: int) -> NDArray[np.float64]:
    """``count`` area-weighted random surface points, plus up to ``count`` face centroids and
    ``count`` vertices drawn at random (centroids are where a chordal error peaks)."""
    rng = np.random.default_rng(seed)
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    rnd, _ = trimesh.sample.sample_surface(tm, count, seed=seed)
    f = rng.choice(len(mesh.faces), min(count, len(mesh.faces)), replace=False)
    v = rng.choice(len(mesh.vertices), min(count, len(mesh.vertices)), replace=False)
    return np.vstack([rnd, mesh.vertices[mesh.faces[f]].mean(axis=1), mesh.vertices[v]])


def hausdorff(a: MeshData, b: MeshData, count: int = 2000, seed: int = 0) -> float:
    """Two-sided Hausdorff distance between the surfaces, estimated on samples of each (mm):
    max(max_a d(a, B), max_b d(b, A)); exact distances, sampled maxima (a lower bound)."""
    da = point_mesh_distance(surface_samples(a, count, seed), b)
    db = point_mesh_distance(surface_samples(b, count, seed + 1), a)
    return float(max(da.max(), db.max()))


def occ_available() -> bool:
    """Whether cadquery and its OCP are installed (the OCC kernel: ``softwave_cad.occ``)."""
    return occ_kernel.available()


def kernel_builders() -> dict[str, Callable[[Any, float], MeshData]]:
    """kernel name -> f(node, tol) -> MeshData; OCC builds the B-rep then tessellates."""

    out: dict[str, Callable[[Any, float], MeshData]] = {"mesh": build_mesh}
    if occ_available():
        def occ_mesh(node: Any, tol: float) -> MeshData:
            return occ_kernel.tessellate(occ_kernel.build_occ(node), tol, angular_tol(tol, node),
                                  relative=False)

        out["occ"] = occ_mesh
    return out


def angular_tol(tol: float, node: Any, radius: float | None = None) -> float:
    """OCC angular deflection equal to the chord angle of the tube circle at ``tol``,
    2 acos(1 - tol / r) (capped at 1 rad), so the chordal tolerance governs as in the mesh
    kernel; r is the sweep radius (or ``radius``; 1 mm when neither is known)."""
    r = radius if radius is not None else float(getattr(node, "radius", 1.0))
    return float(min(1.0, 2.0 * np.arccos(max(-1.0, 1.0 - tol / r))))


def core_piece(part: Part, segments: int = 9) -> Part:
    """The first ``segments`` segments of a core's path (stub, lane, fillet, crossings and
    U-turns of the first group) as a part with its exact Pappus volume; a small, fast object
    with every segment kind (the channel tube alone: no socket boss, no legs)."""

    sw = sweeps_of(part.solid)[0]
    piece = Sweep(GPath(sw.path.segments[:segments]), sw.radius, sw.profile, sw.tip)
    return Part(f"{part.name}[:{segments}]", part.role, part.material, piece,
                exact_volume_mm3=sweep_exact_volume(piece))


def template_cores(design: Design) -> list[Part]:
    """The core parts (exact Pappus volume) of a design: layout, routing, core_parts."""

    return core_parts(design, route_networks(design, make_layout(design)))


@dataclass(frozen=True)
class GeometryRow:
    part: str
    kernel: str
    tol_mm: float
    median_s: float
    triangles: int
    stl_bytes: int
    volume_mm3: float
    exact_volume_mm3: float
    volume_rel_error: float
    hausdorff_mm: float
    error: str = ""


def bench_part(part: Part, tolerances: tuple[float, ...], ref_tol: float,
               builders: dict[str, Callable[[Any, float], MeshData]] | None = None,
               repeat: int = 3, samples: int = 4000, seed: int = 0) -> list[GeometryRow]:
    """Rows for one part: every kernel at every tolerance against the reference mesh (the
    mesh kernel at ``ref_tol``) and the exact volume. A kernel failure is a row with
    ``error`` set (the bench goes on)."""
    builders = builders or kernel_builders()
    exact = float(part.exact_volume_mm3) if part.exact_volume_mm3 else float("nan")
    ref = builders["mesh"](part.solid, ref_tol)
    rows = []
    for name, fn in builders.items():
        for tol in tolerances:
            try:
                t = measure(lambda: fn(part.solid, tol), repeat=repeat)
            except Exception as exc:  # a kernel that breaks is a finding, recorded
                rows.append(GeometryRow(part.name, name, tol, float("nan"), 0, 0, float("nan"),
                                        exact, float("nan"), float("nan"),
                                        f"{type(exc).__name__}: {exc}"[:200]))
                continue
            m: MeshData = t.value
            vol = m.volume
            rows.append(GeometryRow(part.name, name, tol, t.median_s, m.triangles,
                                    stl_bytes(m), vol, exact, abs(vol - exact) / exact,
                                    hausdorff(m, ref, samples, seed)))
    return rows


def equal_accuracy_ratios(rows: list[GeometryRow], fast: str = "mesh", slow: str = "occ"
                          ) -> list[dict[str, Any]]:
    """For each part and each Hausdorff distance H reached by ``fast``, the time ``slow``
    needs for the same H, interpolated log-log along its own tolerance sweep (only where H
    lies inside the range ``slow`` covered); ratio = slow time / fast time."""
    out = []
    for part in dict.fromkeys(r.part for r in rows):
        f = [r for r in rows if r.part == part and r.kernel == fast and not r.error]
        sl = sorted((r for r in rows if r.part == part and r.kernel == slow and not r.error),
                    key=lambda r: r.hausdorff_mm)
        if len(sl) < 2:
            continue
        lh = np.log([r.hausdorff_mm for r in sl])
        lt = np.log([r.median_s for r in sl])
        for r in f:
            h = np.log(r.hausdorff_mm)
            if lh[0] <= h <= lh[-1]:
                t_slow = float(np.exp(np.interp(h, lh, lt)))
                out.append({"part": part, "tol_mm": r.tol_mm, "hausdorff_mm": r.hausdorff_mm,
                            f"{fast}_s": r.median_s, f"{slow}_s": t_slow,
                            "ratio": t_slow / r.median_s})
    return out


def plot(rows: list[GeometryRow], path: Path) -> Path:
    """Two panels: time against Hausdorff distance and against volume error, one curve per
    kernel (and part), tolerances annotated."""
    import matplotlib  # noqa: PLC0415
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
    keys = list(dict.fromkeys((r.part, r.kernel) for r in rows if not r.error))
    for part, kernel in keys:
        sub = sorted((r for r in rows if (r.part, r.kernel) == (part, kernel) and not r.error),
                     key=lambda r: -r.tol_mm)
        t = [r.median_s * 1e3 for r in sub]
        for ax, err in zip(axes, ([r.hausdorff_mm for r in sub],
                                  [r.volume_rel_error for r in sub])):
            ax.loglog(err, t, "o-", label=f"{kernel} ({part})")
            for r, e, tt in zip(sub, err, t):
                ax.annotate(f"{r.tol_mm:g}", (e, tt), fontsize=6, xytext=(3, 3),
                            textcoords="offset points")
    axes[0].set_xlabel("Hausdorff distance to reference, mm")
    axes[1].set_xlabel("relative volume error |V - V_exact| / V_exact")
    for ax in axes:
        ax.set_ylabel("median build time, ms")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("kernel build time against error (labels: chordal tolerance, mm)", fontsize=9)
    return save_chart(fig, path)


def run(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Bench the network-1 core of both templates; write geometry.csv and geometry.png."""

    out_dir = Path(out_dir)
    tols = QUICK_TOLERANCES if quick else TOLERANCES
    names = ("precurved",) if quick else ("precurved", "straight")
    ref_tol = 0.005 if quick else 0.002
    rows: list[GeometryRow] = []
    for name in names:
        part = template_cores(template_design(name))[0]
        if quick:
            part = core_piece(part)
        part = Part(f"{name}:{part.name}", part.role, part.material, part.solid,
                    part.print_transform, part.exact_volume_mm3)
        rows += bench_part(part, tols, ref_tol, repeat=3 if quick else 5,
                           samples=1000 if quick else 2500)
    write_csv(out_dir / "geometry.csv", [r.__dict__ for r in rows], COLUMNS)
    plot(rows, out_dir / "geometry.png")
    summary: dict[str, Any] = {"reference_tol_mm": ref_tol, "files": ["geometry.csv",
                                                                    "geometry.png"],
                               "kernels": sorted({r.kernel for r in rows}),
                               "errors": [f"{r.part} {r.kernel} tol={r.tol_mm}: {r.error}"
                                          for r in rows if r.error]}
    summary["equal_hausdorff_ratios"] = equal_accuracy_ratios(rows)
    for r in rows:
        if not r.error:
            summary[f"{r.part}|{r.kernel}|{r.tol_mm:g}"] = {
                "median_s": r.median_s, "triangles": r.triangles,
                "volume_rel_error": r.volume_rel_error, "hausdorff_mm": r.hausdorff_mm}
    return summary

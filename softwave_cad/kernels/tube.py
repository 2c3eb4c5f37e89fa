"""The ring mesh of a :class:`~softwave_cad.geometry.sweep.Sweep` (pure numpy): profile rings
on the sampled path and flat end caps. Every tessellation decision (sides, samples, frames,
the split of the tolerance) is made in :mod:`softwave_cad.geometry.sweep`. Lengths in mm.
"""

from __future__ import annotations

import numpy as np

from ..geometry.sweep import (
    Sweep,
    profile_polygon,
    rotation_minimising_frames,
    sweep_path_samples,
    tip_frames,
)
from .meshdata import MeshData


def sweep_mesh(sweep: Sweep, tol: float) -> MeshData:
    """One closed, outward-wound tube mesh of the sweep: profile rings on the sampled path and
    flat end caps. A circle rides on rotation-minimising frames; a teardrop keeps its tip
    along ``Sweep.tip`` made normal to the path at every ring (tip up on the bed everywhere,
    so it prints without support; on a non-planar path this frame twists). Within ``tol`` of
    the exact surface both ways (profile sag + outer-fibre path sag <= tol)."""
    pts, tans, _ = sweep_path_samples(sweep, tol)
    if sweep.profile == "teardrop":
        a = tip_frames(tans, sweep.tip)
    else:
        a = rotation_minimising_frames(pts, tans)
    b = np.cross(tans, a)
    poly = profile_polygon(sweep, tol)
    k, m = len(poly), len(pts)
    verts = (pts[:, None, :] + poly[None, :, 0, None] * a[:, None, :]
             + poly[None, :, 1, None] * b[:, None, :]).reshape(-1, 3)
    i = np.arange(m - 1)[:, None]
    j = np.arange(k)[None, :]
    v00 = i * k + j
    v01 = i * k + (j + 1) % k
    v11 = (i + 1) * k + (j + 1) % k
    v10 = (i + 1) * k + j
    side = np.concatenate([np.stack([v00, v01, v11], -1).reshape(-1, 3),
                           np.stack([v00, v11, v10], -1).reshape(-1, 3)])
    c0, c1 = m * k, m * k + 1
    jj = np.arange(k)
    cap0 = np.stack([np.full(k, c0), (jj + 1) % k, jj], 1)
    cap1 = np.stack([np.full(k, c1), (m - 1) * k + jj, (m - 1) * k + (jj + 1) % k], 1)
    centre0 = pts[0] + poly.mean(axis=0)[0] * a[0] + poly.mean(axis=0)[1] * b[0]
    centre1 = pts[-1] + poly.mean(axis=0)[0] * a[-1] + poly.mean(axis=0)[1] * b[-1]
    verts = np.vstack([verts, centre0, centre1])
    return MeshData(verts, np.vstack([side, cap0, cap1]))

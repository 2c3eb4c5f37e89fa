"""Exact minimal-displacement placement under ordering, spacing and box constraints.

minimise sum_i (x_i - c_i)^2  s.t.  x_{i+1} - x_i >= s,  lo_i <= x_i <= hi_i.

With y_i = x_i - i s this is isotonic regression with a box on each y_i; the pool-adjacent-
violators algorithm with the block minimiser clip(mean, max lo, min hi) solves it exactly
(separable convex objective under a simple chain; Best, Chakravarti and Ubhaya 2000), in O(n).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..foundation.tolerances import TOL


@dataclass(frozen=True)
class Infeasible:
    """The tightest run of channels that cannot fit: indices i..j need more room than given."""

    first: int
    last: int
    needed_mm: float
    available_mm: float


def feasibility(lo: NDArray[np.float64], hi: NDArray[np.float64], s: float) -> Infeasible | None:
    """None if some x satisfies the constraints, else the most violated run (i, j)."""
    n = len(lo)
    idx = np.arange(n)
    L = lo - idx * s
    U = hi - idx * s
    worst: Infeasible | None = None
    worst_gap = 0.0
    # a run i..j is infeasible when lo_i + (j - i) s > hi_j; scan with prefix max of L
    best_i = 0
    for j in range(n):
        if L[j] > L[best_i]:
            best_i = j
        gap = L[best_i] - U[j]
        if gap > TOL.round_off_mm and gap > worst_gap:
            worst_gap = gap
            worst = Infeasible(best_i, j, needed_mm=(j - best_i) * s,
                               available_mm=float(hi[j] - lo[best_i]))
    return worst


def solve_chain_qp(c: ArrayLike, lo: ArrayLike, hi: ArrayLike, s: float) -> NDArray[np.float64]:
    """Exact minimiser of sum (x - c)^2 under the chain spacing and box constraints.

    Raises:
        ValueError: when infeasible (check :func:`feasibility` first for a diagnosis).
    """
    c = np.asarray(c, dtype=float)
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    n = len(c)
    if n == 0:
        return c.copy()
    idx = np.arange(n)
    t, L, U = c - idx * s, lo - idx * s, hi - idx * s
    # blocks: [start, count, sum, maxL, minU, value]
    starts: list[int] = []
    counts: list[int] = []
    sums: list[float] = []
    lows: list[float] = []
    highs: list[float] = []
    vals: list[float] = []
    for i in range(n):
        starts.append(i)
        counts.append(1)
        sums.append(t[i])
        lows.append(L[i])
        highs.append(U[i])
        vals.append(min(max(t[i], L[i]), U[i]))
        while len(vals) > 1 and vals[-2] > vals[-1] + 1e-15:
            cnt = counts[-2] + counts[-1]
            sm = sums[-2] + sums[-1]
            lw = max(lows[-2], lows[-1])
            hg = min(highs[-2], highs[-1])
            if lw > hg + TOL.length_mm:
                raise ValueError("Argument `lo`/`hi` leave no room for the spacing `s`.")
            for lst in (starts, counts, sums, lows, highs, vals):
                lst.pop()
            counts[-1], sums[-1], lows[-1], highs[-1] = cnt, sm, lw, hg
            vals[-1] = min(max(sm / cnt, lw), hg)
    y = np.empty(n)
    for st, cnt, v in zip(starts, counts, vals):
        y[st:st + cnt] = v
    return y + idx * s

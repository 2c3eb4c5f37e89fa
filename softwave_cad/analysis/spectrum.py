"""Spectra on non-uniform samples in O(n log n): a type-1 non-uniform FFT by Gaussian gridding
(Greengard & Lee, SIAM Review 46, 2004) and the least-squares periodograms the wave searches
minimise (a single harmonic plus a constant in time; plus a + b x in space).

``nufft_grid(p, w, step, count)[r, m] = sum_j w[r, j] exp(-2 pi i m step p_j)``, m = 0..count-1,
for any sample positions p (s or mm) and any weights; cost O(n + count log count) per weight
row. Evenly spaced p whose spacing times step is 1/L take one zero-padded FFT of length L
(exact); other p, with a step of at most 1/(span of p), match the direct sum to about 1e-8 of
sum |w| (spreading width 8 on a grid oversampled twice: ample for locating a peak that the
exact least squares then refine).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.fft import fft, next_fast_len, rfft

from ..foundation.errors import InternalError

_OVERSAMPLE = 2      # oversampled FFT grid length / number of output frequencies
_SPREAD = 8          # grid points on each side of a sample that receive its Gaussian
_DET_REL = 1e-12     # a [cos, sin] pair this close to collinear with 1 explains nothing
_UNIFORM_REL = 1e-9  # spacing (and FFT length) equal to this are evenly spaced samples
_CHUNK = 1 << 16     # samples x weight rows spread at once (memory bound)


def nufft_grid(p: NDArray[np.float64], w: NDArray[np.floating] | NDArray[np.complexfloating],
               step: float, count: int) -> NDArray[np.complex128]:
    """Direct-sum-equivalent ``sum_j w[r, j] e^{-2 pi i m step p_j}`` for m < count.

    Args:
        p: sample positions, shape (n,), any unit; span(p) * step must be < 1.
        w: weights, shape (rows, n) or (n,).
        step: frequency step, cycles per unit of p.
        count: number of frequencies m = 0, 1, ..., count - 1.

    Returns:
        complex array (rows, count) (or (count,) for 1-D w).
    """
    p = np.asarray(p, dtype=float)
    w2 = np.atleast_2d(np.asarray(w))
    p0 = float(np.min(p))
    span = float(np.max(p)) - p0
    if not span * step < 1.0:
        raise InternalError(f"nufft_grid: span {span:g} x step {step:g} must be < 1")
    uniform = _uniform_fft_length(p, step)
    if uniform:   # evenly spaced samples: a zero-padded FFT is the exact sum
        idx = np.arange(count) % uniform
        if np.isrealobj(w2):   # real weights: half the transform, the rest by symmetry
            half = rfft(w2, n=uniform, axis=1)
            low = idx <= uniform // 2
            spec = np.empty((w2.shape[0], count), dtype=complex)
            spec[:, low] = half[:, idx[low]]
            spec[:, ~low] = np.conj(half[:, uniform - idx[~low]])
        else:
            spec = fft(w2, n=uniform, axis=1)[:, idx]
        spec *= np.exp(-2j * np.pi * np.arange(count) * step * p0)[None, :]
        return spec[0] if np.ndim(w) == 1 else spec
    kh = (count + 1) // 2                   # output k = -kh .. kh-1 shifted to m = k + kh
    m_out = 2 * kh
    mr = next_fast_len(_OVERSAMPLE * m_out)  # FFT length with small prime factors
    ratio = mr / m_out
    tau = np.pi * _SPREAD / (m_out**2 * ratio * (ratio - 0.5))
    xj = 2.0 * np.pi * step * (p - p0)      # in [0, 2 pi)
    # shift so that the symmetric transform k in [-kh, kh) gives m = k + kh in [0, 2 kh)
    c = w2 * np.exp(-1j * kh * xj)[None, :]
    h = 2.0 * np.pi / mr
    near = np.floor(xj / h).astype(np.int64)
    offs = np.arange(-_SPREAD + 1, _SPREAD + 1)
    idx = near[:, None] + offs[None, :]                       # (n, 2 S)
    g = np.exp(-((xj[:, None] - idx * h) ** 2) / (4.0 * tau))  # (n, 2 S)
    idx %= mr
    rows = w2.shape[0]
    grid = np.zeros(rows * mr, dtype=complex)
    base = (np.arange(rows) * mr)[:, None, None]
    # samples per block: at least mr / (2 S), so that the blocks' O(mr) sums stay O(n) in all
    chunk = max(_CHUNK // max(rows, 1), -(-mr // (2 * _SPREAD)), 1)
    for j0 in range(0, xj.size, chunk):       # bounded memory: spread a block at a time
        sl = slice(j0, j0 + chunk)
        flat = (idx[None, sl, :] + base).ravel()
        vals = (c[:, sl, None] * g[None, sl, :]).ravel()
        grid += np.bincount(flat, weights=vals.real, minlength=rows * mr)
        grid += 1j * np.bincount(flat, weights=vals.imag, minlength=rows * mr)
    grid = grid.reshape(rows, mr)
    spec = fft(grid, axis=1) / mr                      # k = 0..mr-1 (negative wrap)
    k = np.arange(-kh, kh)
    out = spec[:, k % mr] * (np.sqrt(np.pi / tau) * np.exp(k.astype(float) ** 2 * tau))[None, :]
    # undo the origin shift p0: e^{-2 pi i m step p0}
    m = np.arange(m_out)
    out *= np.exp(-2j * np.pi * m * step * p0)[None, :]
    out = out[:, :count]
    return out[0] if np.ndim(w) == 1 else out


def _even_spacing(p: NDArray[np.float64]) -> float:
    """The common spacing of evenly spaced p (to _UNIFORM_REL), else 0."""
    if p.size < 2:
        return 0.0
    d = np.diff(p)
    d0 = float(d[0])
    if not d0 > 0 or np.max(np.abs(d - d0)) > _UNIFORM_REL * d0:
        return 0.0
    return d0


def fast_step(p: NDArray[np.float64], step: float) -> float:
    """A frequency step <= ``step`` for which evenly spaced samples p take an FFT of a length
    with small prime factors (``step`` itself for unevenly spaced p)."""
    d0 = _even_spacing(p)
    if not d0:
        return step
    return 1.0 / (d0 * next_fast_len(int(np.ceil(1.0 / (step * d0) - _UNIFORM_REL))))


def _uniform_fft_length(p: NDArray[np.float64], step: float) -> int:
    """L with step * (p_j - p_0) = j / L exactly (evenly spaced p, L an integer >= n), else 0."""
    d0 = _even_spacing(p)
    if not d0:
        return 0
    length = 1.0 / (step * d0)
    n_fft = round(length)
    if abs(length - n_fft) > _UNIFORM_REL * length or n_fft < p.size:
        return 0
    return n_fft


def harmonic_power(t: NDArray[np.float64], series: NDArray[np.float64], step: float,
                   m_lo: int, m_hi: int) -> NDArray[np.float64]:
    """Sum over the columns of ``series`` (n, c) of the energy a fit by
    [cos 2 pi f t, sin 2 pi f t, 1] explains beyond the mean, at f = m step, m_lo <= m < m_hi.

    The least-squares residual of that fit is sum (s - mean s)^2 minus this power (the floating-
    mean Lomb-Scargle periodogram, Zechmeister & Kuerster 2009), so its maximum is the residual's
    minimum. Non-uniform t and gaps are handled exactly.
    """
    n = t.size
    s = series - series.mean(axis=0)
    m = np.arange(m_lo, m_hi)
    ys = nufft_grid(t, s.T, step, m_hi)[:, m]  # sum s e^{-i w t}: Re = sum s cos, -Im = sin
    one = nufft_grid(t, np.ones(n), step, 2 * m_hi)
    c1, s1 = one[m].real, -one[m].imag
    c2, s2 = one[2 * m].real, -one[2 * m].imag
    cc = 0.5 * (n + c2) - c1 * c1 / n
    ss = 0.5 * (n - c2) - s1 * s1 / n
    cs = 0.5 * s2 - c1 * s1 / n
    yc, ysn = ys.real, -ys.imag       # (c, M); the mean of s is zero
    det = cc * ss - cs * cs
    with np.errstate(divide="ignore", invalid="ignore"):
        power = (yc**2 * ss - 2.0 * yc * ysn * cs + ysn**2 * cc) / det
    scale = max(float(np.max(cc + ss)), 1.0)      # det <= scale^2 / 4
    power = np.where(det > _DET_REL * scale * scale, power, 0.0)
    return power.sum(axis=0)


def spatial_power(x: NDArray[np.float64], y: NDArray[np.float64], valid: NDArray[np.bool_],
                  x_center: float, x_scale: float, step: float, m_lo: int, m_hi: int
                  ) -> NDArray[np.float64]:
    """Sum over frames (rows of y) of the energy a fit of each frame's valid samples by
    [1, (x - xc)/s, cos k x, sin k x] explains, at k = 2 pi m step (rad/mm), m_lo <= m < m_hi.

    The single-harmonic spatial residual is sum w y^2 minus this power.
    """
    wt = valid.astype(float)
    y0 = np.where(valid, y, 0.0)
    xn = (x - x_center) / x_scale
    rows = y.shape[0]
    spec = nufft_grid(x, np.vstack([wt, wt * xn[None, :], y0]), step, 2 * m_hi)
    m = np.arange(m_lo, m_hi)
    sw, sx, sy = spec[:rows], spec[rows:2 * rows], spec[2 * rows:]
    nw = wt.sum(axis=1)[:, None] * np.ones(m.size)
    n1 = (wt @ xn)[:, None] * np.ones(m.size)
    n2 = (wt @ xn**2)[:, None] * np.ones(m.size)
    c1, s1 = sw[:, m].real, -sw[:, m].imag
    c2, s2 = sw[:, 2 * m].real, -sw[:, 2 * m].imag
    xc1, xs1 = sx[:, m].real, -sx[:, m].imag
    g = np.stack([
        np.stack([nw, n1, c1, s1], -1),
        np.stack([n1, n2, xc1, xs1], -1),
        np.stack([c1, xc1, 0.5 * (nw + c2), 0.5 * s2], -1),
        np.stack([s1, xs1, 0.5 * s2, 0.5 * (nw - c2)], -1)], -2)   # (rows, M, 4, 4)
    hv = np.stack([np.broadcast_to((y0.sum(axis=1))[:, None], c1.shape),
                   np.broadcast_to((y0 @ xn)[:, None], c1.shape),
                   sy[:, m].real, -sy[:, m].imag], -1)             # (rows, M, 4)
    coef = np.einsum("rmpq,rmq->rmp", np.linalg.pinv(g, rcond=1e-12, hermitian=True), hv)
    return np.sum(coef * hv, axis=(0, 2))

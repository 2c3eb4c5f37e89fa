"""Channel densities phi_i(x) (`phi1phi2`, `ThirdChannel`) and their cumulative integrals.

Densities are channels per mm; x in mm; k = 2 pi / lambda in rad/mm.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Network = int  # 1, 2 (3 = auxiliary)


def wavenumber(wavelength_mm: float) -> float:
    """k = 2 pi / lambda, rad/mm."""
    return 2.0 * np.pi / wavelength_mm


def shape(network: Network, k: float, x: ArrayLike) -> NDArray[np.float64]:
    """phi_i(x) / phi0: cos(kx), sin(kx), or -(sin kx + cos kx) for the auxiliary network."""
    x = np.asarray(x, dtype=float)
    if network == 1:
        return np.cos(k * x)
    if network == 2:
        return np.sin(k * x)
    if network == 3:
        return -(np.sin(k * x) + np.cos(k * x))
    raise ValueError(f"Argument `network` has to be 1, 2 or 3, not {network!r}.")


def phase(network: Network) -> float:
    """Phase s such that |phi_i/phi0| = c |sin(kx + s)| (c = sqrt 2 for network 3)."""
    return {1: np.pi / 2, 2: 0.0, 3: np.pi / 4}[network]


def amplitude(network: Network) -> float:
    """Peak of |phi_i/phi0|."""
    return np.sqrt(2.0) if network == 3 else 1.0


def _abs_sin_integral(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """G(u) = int_0^u |sin s| ds for u >= 0 (closed form, 2 per half period)."""
    n = np.floor(u / np.pi)
    return 2.0 * n + 1.0 - np.cos(u - n * np.pi)


def _abs_sin_integral_inverse(g: NDArray[np.float64]) -> NDArray[np.float64]:
    """Inverse of :func:`_abs_sin_integral` for g >= 0."""
    n = np.floor(g / 2.0)
    rem = g - 2.0 * n
    return n * np.pi + np.arccos(np.clip(1.0 - rem, -1.0, 1.0))


def cumulative_abs(network: Network, k: float, x: ArrayLike) -> NDArray[np.float64]:
    """int_0^x |phi_i(s)/phi0| ds in mm (closed form), for x >= 0."""
    x = np.asarray(x, dtype=float)
    s = phase(network)
    return (amplitude(network)
            * (_abs_sin_integral(k * x + s) - _abs_sin_integral(np.asarray(s))) / k)


def cumulative_abs_inverse(network: Network, k: float, c: ArrayLike) -> NDArray[np.float64]:
    """x such that :func:`cumulative_abs` (x) = c (closed form), c >= 0 in mm."""
    c = np.asarray(c, dtype=float)
    s = phase(network)
    g = c * k / amplitude(network) + _abs_sin_integral(np.asarray(s))
    return (_abs_sin_integral_inverse(g) - s) / k

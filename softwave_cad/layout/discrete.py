"""The paper's discrete rule (`discrete_locations`): int_0^{x_j} |phi(x)| dx = j - 1/2.

Closed-form inverse for the sinusoidal densities, and a numeric inverse (adaptive quadrature
plus Brent's method) for any density function. x in mm, phi in channels per mm.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import quad
from scipy.optimize import brentq

from ..foundation.tolerances import TOL
from ..wave.density import cumulative_abs, cumulative_abs_inverse


def phi0_from_count(count: int, k: float, length_mm: float) -> float:
    """phi0 (1/mm) that gives network 1 ``count`` channels over [0, l]: count / int_0^l |cos kx|."""
    return count / float(cumulative_abs(1, k, length_mm))


def channel_count(network: int, k: float, phi0: float, length_mm: float) -> int:
    """Number of j >= 1 with j - 1/2 <= phi0 int_0^l |phi_n/phi0|."""
    total = phi0 * float(cumulative_abs(network, k, length_mm))
    return int(np.floor(total + 0.5 + TOL.zero))


def paper_positions(network: int, k: float, phi0: float, length_mm: float) -> NDArray[np.float64]:
    """Closed-form x_j of the paper's rule for network 1, 2 or 3 (mm, increasing)."""
    n = channel_count(network, k, phi0, length_mm)
    targets = (np.arange(1, n + 1) - 0.5) / phi0
    return cumulative_abs_inverse(network, k, targets)


def numeric_positions(density: Callable[[float], float], length_mm: float,
                      xtol: float = 1e-10) -> NDArray[np.float64]:
    """x_j of the paper's rule for any density phi(x) (1/mm), by quadrature and root finding.

    Integrates |phi| piecewise from one channel to the next (scipy.integrate.quad) and solves
    F(x) = j - 1/2 with Brent's method; accurate to ``xtol`` mm.
    """
    if not length_mm > 0:
        raise ValueError(f"Argument `length_mm` has to be greater than 0, not {length_mm}.")
    absd = lambda s: abs(density(s))  # noqa: E731
    total = quad(absd, 0.0, length_mm, limit=500)[0]
    xs: list[float] = []
    x_prev, f_prev, j = 0.0, 0.0, 1
    while j - 0.5 <= total + TOL.zero:
        target = j - 0.5

        def g(x: float) -> float:
            return f_prev + quad(absd, x_prev, x, limit=200, epsabs=1e-13, epsrel=1e-13)[0] - target

        x = brentq(g, x_prev, length_mm, xtol=xtol, rtol=4 * np.finfo(float).eps)
        f_prev = target
        x_prev = x
        xs.append(x)
        j += 1
    return np.asarray(xs)

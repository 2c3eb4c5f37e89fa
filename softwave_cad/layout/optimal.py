"""The "optimal" layout rule: channel positions that minimise the predicted shape error under the
window rule's fabrication constraints (:func:`~softwave_cad.layout.window_problem.window_problem`):
same channels, networks, windows and signs; centre spacing >= 2 r + gap; inside each window;
end walls.

Shape error (mm^2 over mm): for each network n the unit-schedule deflection of its kinks at the
nominal pressure p0, Y_n(x) = -(A k^2 / phi0) sum_k s_k (x - x_k)_+ (gamma p0 / E = A k^2 / phi0
per channel), should be the continuous target T_1 = A cos kx, T_2 = A sin kx; the free beam's
a + b x is not part of the error (projected out):

    J(x) = sum_n || P_perp (Y_n - T_n) ||^2 / l.

Every wave of the model is a fixed combination of the Y_n (p_n(t) = p0 g_n(t)), so J bounds the
shape error at every instant. Minimised by SLSQP with the exact gradient from the window
layout (feasible start); the auxiliary network 3 stays where the window rule puts it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from ..design.schema import Design
from ..foundation.tolerances import TOL
from ..wave.density import wavenumber
from .assemble import assemble_layout
from .chain_qp import solve_chain_qp
from .types import Layout
from .window_problem import window_problem

GRID_MM = 0.1   # quadrature grid of J; J is piecewise quadratic in x_k between nodes


class ShapeError:
    """J(x) and its gradient for channels of networks ``nets`` with signs ``signs``."""

    def __init__(self, design: Design, phi0: float, nets: NDArray[np.int_],
                 signs: NDArray[np.float64]):
        length = design.body.length_mm
        k = wavenumber(design.wave.wavelength_mm)
        a = design.wave.amplitude_mm
        self.x = np.linspace(0.0, length, int(np.ceil(length / GRID_MM)) + 1)
        self.dx = length / (self.x.size - 1)
        self.length = length
        self.c = a * k * k / phi0
        self.nets = np.asarray(nets)
        self.signs = np.asarray(signs, dtype=float)
        self.targets = {1: a * np.cos(k * self.x), 2: a * np.sin(k * self.x)}
        q, _ = np.linalg.qr(np.stack([np.ones_like(self.x), self.x / length], axis=1))
        self.q = q

    def _perp(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        return v - self.q @ (self.q.T @ v)

    def residuals(self, xk: NDArray[np.float64]) -> dict[int, NDArray[np.float64]]:
        out = {}
        for n, tgt in self.targets.items():
            m = self.nets == n
            y = -self.c * (self.signs[m, None] * np.maximum(self.x[None, :] - xk[m, None],
                                                            0.0)).sum(axis=0)
            out[n] = self._perp(y - tgt)
        return out

    def value(self, xk: NDArray[np.float64]) -> float:
        return float(sum(np.sum(r * r) for r in self.residuals(xk).values())
                     * self.dx / self.length)

    def gradient(self, xk: NDArray[np.float64]) -> NDArray[np.float64]:
        """dJ/dx_k = 2 c s_k sum_{x_j > x_k} (P_perp e_n)(x_j) dx / l (P_perp is symmetric)."""
        g = np.zeros_like(xk)
        for n, r in self.residuals(xk).items():
            m = self.nets == n
            tail = np.concatenate([np.cumsum(r[::-1])[::-1], [0.0]])  # sum of r[j:] for j
            j = np.searchsorted(self.x, xk[m], side="right")
            g[m] = 2.0 * self.c * self.signs[m] * tail[j] * self.dx / self.length
        return g

    def rms_mm(self, xk: NDArray[np.float64]) -> float:
        """sqrt(J / 2): rms shape error per network, mm."""
        return float(np.sqrt(self.value(xk) / 2.0))


def optimal_layout(design: Design, base: Layout) -> Layout:
    """Window-rule channels moved to minimise the predicted shape error J (module docstring);
    ``base`` is the window rule's layout of the design (its phi0, notes and network 3).

    Raises:
        DesignCheckError: ``layout_feasible`` when the window constraints cannot be met (as for
            the window rule).
    """
    items, s = window_problem(design)
    c = np.array([d["ideal"] for d in items])
    lo = np.array([d["lo"] for d in items])
    hi = np.array([d["hi"] for d in items])
    x0 = solve_chain_qp(c, lo, hi, s)
    nets = np.array([d["network"] for d in items])
    signs = np.array([d["sign"] for d in items], dtype=float)
    err = ShapeError(design, base.phi0_per_mm, nets, signs)
    n = x0.size
    scale = design.body.length_mm
    # spacing constraints x_{i+1} - x_i - s >= 0 (linear, exact Jacobian), in units of l
    jac = np.zeros((max(n - 1, 0), n))
    if n > 1:
        jac[np.arange(n - 1), np.arange(n - 1)] = -1.0
        jac[np.arange(n - 1), np.arange(1, n)] = 1.0
    cons = [{"type": "ineq", "fun": lambda u: jac @ (u * scale) - s,
             "jac": lambda u: jac * scale}] if n > 1 else []
    res = minimize(lambda u: err.value(u * scale), x0 / scale,
                   jac=lambda u: err.gradient(u * scale) * scale, method="SLSQP",
                   bounds=list(zip(lo / scale, hi / scale)), constraints=cons,
                   options={"maxiter": 500, "ftol": 1e-14})
    x = np.clip(res.x * scale, lo, hi)
    # keep the result only if it is feasible to round-off and no worse than the start
    feasible = n < 2 or np.all(np.diff(x) >= s - TOL.fit_mm)
    if not feasible or err.value(x) > err.value(x0):
        x = x0
    before, after = err.rms_mm(x0), err.rms_mm(x)
    note = (f"optimal: shape error rms {after:.4f} mm per network vs {before:.4f} mm for the "
            f"window rule (same windows, spacing {s:.2f} mm and end walls; "
            f"SLSQP: {res.message})")
    all_nets = [int(v) for v in nets]
    xs = [float(v) for v in x]
    ideals = [float(v) for v in c]
    sg = [int(v) for v in signs]
    for ch in base.network(3):
        all_nets.append(3)
        xs.append(ch.x_mm)
        ideals.append(ch.ideal_x_mm)
        sg.append(ch.sign)
    return assemble_layout("optimal", design, base.phi0_per_mm, all_nets, xs, ideals, sg,
                     (*base.notes, note))

"""Clamped-beam calibration of the channel gain (paper SI, "Deflection calibration").

A section of N channels is clamped and pressurised; its total angle change is measured. The
angle per channel psi = angle / N is regressed on p/E (dimensionless; p in mbar, E in MPa,
p/E = p / (1e4 E)) separately for positive and negative gauge pressures:
gamma+ = d psi / d(p/E) on p > 0, gamma- on p < 0, ratio gamma+/gamma-.

Choice: the lines go through the origin (psi is measured from the unpressurised shape, so
psi(0) = 0 by definition; a free intercept would absorb a zero error into gamma). R^2 is the
centred one, 1 - SS_res / sum (psi - mean psi)^2, the stricter of the two usual definitions for
a line through the origin. Input CSV: header ``p_mbar,angle_rad`` or ``p_mbar,angle_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import FieldError, InputError
from ..foundation.files import short
from ..wave.pressure import MBAR_PER_MPA
from .csv_text import parse_number, read_csv_rows
from .limits import LIMITS, DataLimits

MIN_POINTS = 2
E_MIN_MPA, E_MAX_MPA = 1e-4, 1e4   # Young's moduli accepted (elastomers are 0.01-10 MPa)
P_MAX_MBAR = 1e5                   # |p| accepted (100 bar)
ANGLE_MAX_RAD = 1e3                # |total angle| accepted


@dataclass(frozen=True)
class SlopeFit:
    """psi = gamma (p/E) through the origin on one pressure range."""

    gamma: float
    r2: float
    points: int


@dataclass(frozen=True)
class Calibration:
    positive: SlopeFit
    negative: SlopeFit | None
    channels: int
    youngs_modulus_mpa: float

    @property
    def gamma(self) -> float:
        return self.positive.gamma

    @property
    def gamma_ratio(self) -> float | None:
        return None if self.negative is None else self.positive.gamma / self.negative.gamma

    def as_dict(self) -> dict[str, object]:
        out: dict[str, object] = {
            "gamma_plus": self.positive.gamma, "r2_plus": self.positive.r2,
            "points_plus": self.positive.points, "channels": self.channels,
            "youngs_modulus_mpa": self.youngs_modulus_mpa, "through_origin": True,
        }
        if self.negative is not None:
            out.update(gamma_minus=self.negative.gamma, r2_minus=self.negative.r2,
                       points_minus=self.negative.points, gamma_ratio=self.gamma_ratio)
        return out

    def toml_snippet(self) -> str:
        """Key lines for the design's ``[actuation]`` table (no table header, so that pasting
        them into an existing table cannot declare it twice)."""
        lines = ["# from softwave-cad calibrate: psi per channel vs p/E, lines through the origin",
                 (f"# gamma+ R^2 = {self.positive.r2:.4f} ({self.positive.points} points), "
                 f"E = {self.youngs_modulus_mpa:g} MPa, {self.channels} channels")]
        if self.negative is not None:
            lines.append(f"# gamma- = {self.negative.gamma:.6g}, R^2 = {self.negative.r2:.4f} "
                         f"({self.negative.points} points)")
        lines += ["# paste these keys into the design's [actuation] table in place of its own,",
                  "# or run `softwave-cad calibrate DATA --design D --apply` (keeps a backup)",
                  f"gamma = {self.gamma:.6g}"]
        if self.gamma_ratio is not None:
            lines.append(f"gamma_ratio = {self.gamma_ratio:.6g}")
        return "\n".join(lines) + "\n"


def fit_through_origin(u: NDArray[np.float64], v: NDArray[np.float64]) -> SlopeFit:
    """Least-squares slope of v = g u and the centred R^2."""
    g = float(np.dot(u, v) / np.dot(u, u))
    ss_res = float(np.sum((v - g * u) ** 2))
    ss_tot = float(np.sum((v - v.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else (1.0 if ss_res == 0 else 0.0)
    return SlopeFit(g, r2, int(u.size))


def calibrate(p_mbar: NDArray[np.float64], angle_rad: NDArray[np.float64], channels: int,
              youngs_modulus_mpa: float) -> Calibration:
    """gamma+ and gamma- from total angles (rad) of `channels` channels at pressures (mbar).

    Raises:
        FieldError: channels < 1, E <= 0, fewer than 2 positive pressures, ratio < 1.
    """
    if channels < 1:
        raise FieldError("channels", channels, "must be >= 1")
    if not (math.isfinite(youngs_modulus_mpa) and E_MIN_MPA <= youngs_modulus_mpa <= E_MAX_MPA):
        raise FieldError("youngs_modulus_mpa", youngs_modulus_mpa,
                         f"must be a finite number in [{E_MIN_MPA:g}, {E_MAX_MPA:g}] MPa "
                         "(an elastomer)")
    p = np.asarray(p_mbar, dtype=float)
    a = np.asarray(angle_rad, dtype=float)
    if p.shape != a.shape or p.ndim != 1:
        raise InputError(f"p_mbar {p.shape} and angle_rad {a.shape} must be 1-D of one length")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(a))):
        raise InputError("p_mbar and angle_rad must be finite numbers")
    if np.max(np.abs(p), initial=0.0) > P_MAX_MBAR:
        raise FieldError("p_mbar", float(np.max(np.abs(p))), f"|p| must be <= {P_MAX_MBAR:g} mbar")
    if np.max(np.abs(a), initial=0.0) > ANGLE_MAX_RAD:
        raise FieldError("angle_rad", float(np.max(np.abs(a))),
                         f"|angle| must be <= {ANGLE_MAX_RAD:g} rad")
    u = p / (MBAR_PER_MPA * youngs_modulus_mpa)
    psi = a / channels
    pos, neg = p > 0, p < 0
    if pos.sum() < MIN_POINTS:
        raise FieldError("p_mbar", f"{int(pos.sum())} positive pressures",
                         f"must have >= {MIN_POINTS} positive pressures to fit gamma+")
    fp = fit_through_origin(u[pos], psi[pos])
    if not fp.gamma > 0:
        raise FieldError("gamma+", fp.gamma, "must be > 0 (angle falls with pressure: "
                         "check the angle sign)")
    fn = None
    if neg.sum() >= MIN_POINTS:
        fn = fit_through_origin(u[neg], psi[neg])
        if not fn.gamma > 0:
            raise FieldError("gamma-", fn.gamma, "must be > 0 (check the angle sign)")
        if fp.gamma / fn.gamma < 1.0:
            raise FieldError("gamma_ratio", round(fp.gamma / fn.gamma, 6),
                             "must be >= 1 (design schema: gamma- <= gamma+)")
    elif neg.sum() == 1:
        raise FieldError("p_mbar", "1 negative pressure",
                         f"must have 0 or >= {MIN_POINTS} negative pressures to fit gamma-")
    return Calibration(fp, fn, channels, youngs_modulus_mpa)


def read_calibration_csv(path: str | Path, limits: DataLimits = LIMITS
                         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(p_mbar, angle_rad) from a CSV with header p_mbar,angle_rad or p_mbar,angle_deg."""
    pth = Path(path)
    src = short(str(pth))
    rows = read_csv_rows(pth, "calibration", limits)
    head = [c.strip() for c in rows[0]]
    if "p_mbar" not in head or not ({"angle_rad", "angle_deg"} & set(head)):
        raise InputError(f"{src}: header must hold `p_mbar` and `angle_rad` or `angle_deg`, "
                         f"not {short(','.join(head), 60)}")
    ip = head.index("p_mbar")
    deg = "angle_rad" not in head
    ia = head.index("angle_deg" if deg else "angle_rad")
    p, a = [], []
    for j, row in enumerate(rows[1:], start=2):
        if len(row) <= max(ip, ia):
            raise InputError(f"{src}: row {j} needs numbers in columns p_mbar and {head[ia]}")
        pv = parse_number(row[ip], f"{src}: row {j} column p_mbar")
        av = parse_number(row[ia], f"{src}: row {j} column {head[ia]}")
        p.append(pv)
        a.append(math.radians(av) if deg else av)
    if not p:
        raise InputError(f"{src}: no data rows below the header")
    return np.array(p), np.array(a)

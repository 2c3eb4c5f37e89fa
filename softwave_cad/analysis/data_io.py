"""Read and write measured deflection records y(x,t).

CSV: first row ``t_s`` then the x positions in mm; then one row per frame: time in s, then y in
mm; empty cells or ``nan`` are missing samples. NPZ: arrays ``t`` (n_t,), ``x`` (n_x,),
``y`` (n_t, n_x) with NaN for missing samples.
"""

from __future__ import annotations

import csv
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import InputError
from .csv_text import read_csv_rows


@dataclass(frozen=True)
class WaveRecord:
    """Frame times t (s), positions x (mm), deflections y (mm, NaN = missing)."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    source: str = ""


def _number(cell: str, where: str, missing_ok: bool) -> float:
    s = cell.strip()
    if s == "" or s.lower() in ("nan", "na"):
        if missing_ok:
            return float("nan")
        raise InputError(f"{where}: value is missing (only y cells may be empty)")
    try:
        return float(s)
    except ValueError:
        raise InputError(f"{where}: {s!r} is not a number") from None


def read_csv(path: str | Path) -> WaveRecord:
    """Read the CSV layout described in the module docstring."""
    p = Path(path)
    rows = read_csv_rows(p, "data")
    head = rows[0]
    if not head or head[0].strip() != "t_s":
        raise InputError(f"{p}: first cell of the header must be `t_s`, "
                         f"not {head[0].strip() if head else ''!r}")
    x = np.array([_number(c, f"{p}: header column {i + 2}", False)
                  for i, c in enumerate(head[1:])])
    if x.size == 0:
        raise InputError(f"{p}: header has no x positions after `t_s`")
    t, y = [], []
    for j, row in enumerate(rows[1:], start=2):
        if len(row) > x.size + 1:
            raise InputError(f"{p}: row {j} has {len(row)} cells; the header has {x.size + 1}")
        cells = row + [""] * (x.size + 1 - len(row))
        t.append(_number(cells[0], f"{p}: row {j} column t_s", False))
        y.append([_number(c, f"{p}: row {j}", True) for c in cells[1:]])
    if not t:
        raise InputError(f"{p}: no data rows below the header")
    return _checked(np.array(t), x, np.array(y, dtype=float), str(p))


def read_npz(path: str | Path) -> WaveRecord:
    """Read an NPZ with arrays t, x, y."""
    p = Path(path)
    try:
        with np.load(p, allow_pickle=False) as z:
            missing = [n for n in ("t", "x", "y") if n not in z.files]
            if missing:
                raise InputError(f"{p}: NPZ lacks array(s) {', '.join(missing)} "
                                 f"(needs t, x, y)")
            t, x, y = (np.asarray(z[n], dtype=float) for n in ("t", "x", "y"))
    except FileNotFoundError:
        raise InputError(f"{p}: data file not found") from None
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"{p}: not a readable NPZ file ({exc})") from None
    return _checked(t.reshape(-1), x.reshape(-1), y, str(p))


def _checked(t: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
             src: str) -> WaveRecord:
    if y.ndim != 2 or y.shape != (t.size, x.size):
        raise InputError(f"{src}: y has shape {y.shape}; expected (len(t), len(x)) = "
                         f"({t.size}, {x.size})")
    if not np.all(np.isfinite(t)):
        raise InputError(f"{src}: times t_s contain NaN or inf")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{src}: positions x contain NaN or inf")
    order = np.argsort(t, kind="stable")
    if np.any(np.diff(t[order]) <= 0):
        raise InputError(f"{src}: times t_s must be distinct (a time occurs twice)")
    return WaveRecord(t[order], x, y[order], src)


def read_wave_data(path: str | Path) -> WaveRecord:
    """Read a CSV or NPZ record, chosen by the file suffix."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npz":
        return read_npz(path)
    if suffix in (".csv", ".txt"):
        return read_csv(path)
    raise InputError(f"{path}: unknown data format {suffix!r} (use .csv or .npz)")


def write_csv(path: str | Path, t: NDArray[np.float64], x: NDArray[np.float64],
              y: NDArray[np.float64]) -> Path:
    """Write a record in the CSV layout (missing samples as empty cells)."""
    p = Path(path)
    with p.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s"] + [repr(float(v)) for v in x])
        for tj, row in zip(t, y):
            w.writerow([repr(float(tj))] + ["" if not np.isfinite(v) else repr(float(v))
                                            for v in row])
    return p

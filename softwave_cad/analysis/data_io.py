"""Read and write measured deflection records y(x,t), sizes checked before anything is loaded.

CSV: first row ``t_s`` then the x positions in mm; then one row per frame: time in s, then y in
mm; empty cells or ``nan`` are missing samples. NPZ: arrays ``t`` (n_t,), ``x`` (n_x,),
``y`` (n_t, n_x) with NaN for missing samples; integer or float dtypes only.

Before reading, a CSV is measured by its file size, its row count and the length of its cells;
an NPZ by its size and by the header of each member (shape, dtype, order) read through
``zipfile`` and ``numpy.lib.format`` -- a member is unpacked only once its header is in bounds.
"""

from __future__ import annotations

import math
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ..foundation.errors import InputError
from ..foundation.files import os_reason, short
from .csv_text import checked_file, count_lines, iter_csv_rows, parse_number
from .limits import LIMITS, DataLimits


@dataclass(frozen=True)
class WaveRecord:
    """Frame times t (s), positions x (mm), deflections y (mm, NaN = missing)."""

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    source: str = ""


def read_csv(path: str | Path, limits: DataLimits = LIMITS) -> WaveRecord:
    """Read the CSV layout described in the module docstring, within ``limits``."""
    p = checked_file(path, "data", limits)
    lines = count_lines(p)
    if lines > limits.max_frames + 1:
        raise InputError(f"{short(str(p))}: {lines} lines > limit {limits.max_frames} frames "
                         f"(--max-frames)")
    rows = iter_csv_rows(p, "data", limits)
    first = next(rows, None)
    if first is None:
        raise InputError(f"{short(str(p))}: data file is empty")
    head = first[1]
    if head[0].strip() != "t_s":
        raise InputError(f"{short(str(p))}: first cell of the header must be `t_s`, "
                         f"not {short(head[0].strip(), 40)}")
    if len(head) - 1 > limits.max_positions:
        raise InputError(f"{short(str(p))}: {len(head) - 1} positions > limit "
                         f"{limits.max_positions} (--max-positions)")
    if (len(head) - 1) * lines > limits.max_samples:
        raise InputError(f"{short(str(p))}: up to {(len(head) - 1) * lines} samples > limit "
                         f"{limits.max_samples} (--max-samples)")
    x = np.array([parse_number(c, f"{short(str(p))}: header column {i + 2}")
                  for i, c in enumerate(head[1:])])
    if x.size == 0:
        raise InputError(f"{short(str(p))}: header has no x positions after `t_s`")
    t = np.empty(max(lines, 1))
    y = np.empty((max(lines, 1), x.size))
    n = 0
    for j, row in rows:
        if len(row) > x.size + 1:
            raise InputError(f"{short(str(p))}: row {j} has {len(row)} cells; the header has "
                             f"{x.size + 1}")
        row = row + [""] * (x.size + 1 - len(row))  # noqa: PLW2901  (padded in place)
        vals = _fast_row(row)
        if vals is None:   # something float() would misread or refuse: the strict parser
            t[n] = parse_number(row[0], f"{short(str(p))}: row {j} column t_s")
            y[n] = [parse_number(c, f"{short(str(p))}: row {j}", True) for c in row[1:]]
        else:
            t[n], y[n] = vals[0], vals[1:]
        n += 1
    if n == 0:
        raise InputError(f"{short(str(p))}: no data rows below the header")
    return _checked(t[:n], x, y[:n], short(str(p)))


_PLAIN = re.compile(r"[0-9eE+\-., \t]*\Z")  # a row float() reads the way parse_number does


def _fast_row(row: list[str]) -> list[float] | None:
    """float() of every cell (empty = NaN) when the row holds only digits, signs, points,
    exponents and blanks and gives finite numbers with a time; else None (strict path)."""
    if not _PLAIN.match(",".join(row)):
        return None
    try:
        vals = list(map(float, row))
    except ValueError:   # empty cells (missing samples) or a malformed number
        try:
            vals = [float(c) if c.strip() else math.nan for c in row]
        except ValueError:
            return None
        if not math.isfinite(vals[0]) or any(map(math.isinf, vals)):
            return None
        return vals
    return vals if all(map(math.isfinite, vals)) else None


_NUMERIC_KINDS = "iuf"  # signed, unsigned integers and floats; not bool, complex, text, object


def _member_header(zf: zipfile.ZipFile, name: str, src: str
                   ) -> tuple[tuple[int, ...], bool, np.dtype]:
    """(shape, fortran order, dtype) of ``name`` read from its .npy header only."""
    with zf.open(name) as fh:
        version = np.lib.format.read_magic(fh)
        if version == (1, 0):
            return np.lib.format.read_array_header_1_0(fh)
        if version in ((2, 0), (3, 0)):
            return np.lib.format.read_array_header_2_0(fh)
        raise InputError(f"{src}: member {name} has .npy format version {version}")


def _npz_array(zf: zipfile.ZipFile, key: str, ndim: int, src: str,
               limits: DataLimits) -> tuple[str, tuple[int, ...], bool, np.dtype]:
    name = f"{key}.npy"
    shape, fortran, dtype = _member_header(zf, name, src)
    if dtype.hasobject or dtype.fields is not None or dtype.subdtype is not None:
        raise InputError(f"{src}: array `{key}` has dtype {short(str(dtype), 60)}; plain "
                         f"numbers are required (no structured or object arrays)")
    if dtype.kind not in _NUMERIC_KINDS:
        raise InputError(f"{src}: array `{key}` has dtype {dtype} ({dtype.kind!r}); integer "
                         f"or float numbers are required")
    if len(shape) != ndim:
        raise InputError(f"{src}: array `{key}` has shape {short(shape, 60)}; expected "
                         f"{ndim} dimension(s)")
    size = math.prod(shape)
    if size == 0:
        raise InputError(f"{src}: array `{key}` is empty (shape {shape})")
    return name, shape, fortran, dtype


def _npz_load(zf: zipfile.ZipFile, name: str, shape: tuple[int, ...], fortran: bool,
              dtype: np.dtype, src: str) -> NDArray[np.float64]:
    """Read exactly the bytes the (checked) header announces; refuse a short member."""
    nbytes = math.prod(shape) * dtype.itemsize
    with zf.open(name) as fh:
        version = np.lib.format.read_magic(fh)
        (np.lib.format.read_array_header_1_0 if version == (1, 0)
         else np.lib.format.read_array_header_2_0)(fh)
        data = fh.read(nbytes)
    if len(data) != nbytes:
        raise InputError(f"{src}: member {name} holds {len(data)} bytes; its header announces "
                         f"{nbytes}")
    arr = np.frombuffer(data, dtype=dtype).reshape(shape, order="F" if fortran else "C")
    return arr.astype(float)


def read_npz(path: str | Path, limits: DataLimits = LIMITS) -> WaveRecord:
    """Read an NPZ with arrays t, x, y, every header checked before any array is unpacked."""
    p = checked_file(path, "data", limits)
    src = short(str(p))
    try:
        with zipfile.ZipFile(p) as zf:
            names = set(zf.namelist())
            missing = [n for n in ("t", "x", "y") if f"{n}.npy" not in names]
            if missing:
                raise InputError(f"{src}: NPZ lacks array(s) {', '.join(missing)} "
                                 f"(needs t, x, y)")
            heads = {k: _npz_array(zf, k, nd, src, limits)
                     for k, nd in (("t", 1), ("x", 1), ("y", 2))}
            nt, nx = heads["t"][1][0], heads["x"][1][0]
            if heads["y"][1] != (nt, nx):
                raise InputError(f"{src}: y has shape {heads['y'][1]}; expected (len(t), "
                                 f"len(x)) = ({nt}, {nx})")
            _size_limits(nt, nx, src, limits)
            t, x, y = (_npz_load(zf, *heads[k], src) for k in ("t", "x", "y"))
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, zipfile.LargeZipFile,
            NotImplementedError) as exc:
        if isinstance(exc, InputError):
            raise
        why = os_reason(exc) if isinstance(exc, OSError) else short(str(exc) or
                                                                     type(exc).__name__, 80)
        raise InputError(f"{src}: not a readable NPZ file ({why})") from None
    return _checked(t, x, y, src)


def _size_limits(nt: int, nx: int, src: str, limits: DataLimits) -> None:
    if nt > limits.max_frames:
        raise InputError(f"{src}: {nt} frames > limit {limits.max_frames} (--max-frames)")
    if nx > limits.max_positions:
        raise InputError(f"{src}: {nx} positions > limit {limits.max_positions} "
                         f"(--max-positions)")
    if nt * nx > limits.max_samples:
        raise InputError(f"{src}: {nt * nx} samples > limit {limits.max_samples} "
                         f"(--max-samples)")


def _checked(t: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
             src: str) -> WaveRecord:
    if y.ndim != 2 or y.shape != (t.size, x.size):
        raise InputError(f"{src}: y has shape {y.shape}; expected (len(t), len(x)) = "
                         f"({t.size}, {x.size})")
    if not np.all(np.isfinite(t)):
        raise InputError(f"{src}: times t_s contain NaN or inf")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{src}: positions x contain NaN or inf")
    if np.any(np.isinf(y)):
        raise InputError(f"{src}: deflections y contain inf (missing samples are NaN)")
    order = np.argsort(t, kind="stable")
    if np.any(np.diff(t[order]) <= 0):
        raise InputError(f"{src}: times t_s must be distinct (a time occurs twice)")
    return WaveRecord(t[order], x, y[order], src)


def read_wave_data(path: str | Path, limits: DataLimits = LIMITS) -> WaveRecord:
    """Read a CSV or NPZ record, chosen by the file suffix, within ``limits``."""
    suffix = Path(path).suffix.lower()
    if suffix == ".npz":
        return read_npz(path, limits)
    if suffix in (".csv", ".txt"):
        return read_csv(path, limits)
    raise InputError(f"{short(str(path))}: unknown data format {short(suffix, 20)} "
                     f"(use .csv or .npz)")


def csv_text(t: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64]) -> str:
    """A record in the CSV layout (missing samples as empty cells)."""
    lines = [",".join(["t_s"] + [repr(float(v)) for v in x])]
    for tj, row in zip(t, y):
        lines.append(",".join([repr(float(tj))] + ["" if not np.isfinite(v) else
                                                   repr(float(v)) for v in row]))
    return "\n".join(lines) + "\n"


def write_csv(path: str | Path, t: NDArray[np.float64], x: NDArray[np.float64],
              y: NDArray[np.float64]) -> Path:
    """Write a record in the CSV layout (missing samples as empty cells)."""
    p = Path(path)
    p.write_text(csv_text(t, x, y), encoding="utf-8")
    return p

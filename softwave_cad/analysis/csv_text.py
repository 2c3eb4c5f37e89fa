"""CSV primitives of the measured-data readers: a file checked (regular, size) before it is
opened, rows streamed with bounded cells, strict decimal numbers, one-line errors naming it."""

from __future__ import annotations

import csv
import math
import re
from pathlib import Path

from ..foundation.errors import InputError
from ..foundation.files import os_reason, require_regular_file, short
from .limits import LIMITS, DataLimits

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
_MISSING = ("", "nan", "na")


def parse_number(cell: str, where: str, missing_ok: bool = False) -> float:
    """A plain decimal number (no ``_``, no ``inf``); ``''``/``nan``/``na`` is NaN if allowed."""
    s = cell.strip()
    if s.lower() in _MISSING:
        if missing_ok:
            return float("nan")
        raise InputError(f"{where}: value is missing (only y cells may be empty)")
    if not _NUMBER.match(s):
        raise InputError(f"{where}: {short(s, 40)} is not a number")
    v = float(s)
    if not math.isfinite(v):
        raise InputError(f"{where}: {short(s, 40)} is beyond the float range")
    return v


def checked_file(path: str | Path, what: str, limits: DataLimits = LIMITS) -> Path:
    """``path`` is a regular file (stat before open: a FIFO would hang) within the size limit."""
    p = require_regular_file(Path(path), what)
    size = p.stat().st_size
    if size > limits.max_file_bytes:
        raise InputError(f"{short(str(p))}: {size} bytes > limit {limits.max_file_bytes} "
                         f"(--max-file-mb)")
    if size == 0:
        raise InputError(f"{short(str(p))}: {what} file is empty")
    return p


def count_lines(p: Path) -> int:
    """Line breaks in the file (an upper bound of the CSV rows minus one), read in blocks."""
    n = 0
    with p.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            n += block.count(b"\n")
    return n


def iter_csv_rows(p: Path, what: str, limits: DataLimits = LIMITS):
    """Non-empty rows (lists of cells) of a UTF-8 (BOM allowed) CSV, cells within the limit.

    Yields (line number, row). Raises InputError for undecodable text, a cell longer than
    ``limits.max_cell_chars`` or malformed quoting.
    """
    old_limit = csv.field_size_limit(max(limits.max_cell_chars + 1, 1024))
    try:
        with p.open(encoding="utf-8-sig", newline="") as fh:
            reader = csv.reader(fh)
            while True:
                try:
                    row = next(reader)
                except StopIteration:
                    return
                except csv.Error as exc:
                    raise InputError(f"{short(str(p))}: line {reader.line_num}: a cell is "
                                     f"longer than {limits.max_cell_chars} characters or "
                                     f"badly quoted ({short(str(exc), 60)})") from None
                longest = max(map(len, row), default=0)
                if longest > limits.max_cell_chars:
                    raise InputError(f"{short(str(p))}: line {reader.line_num}: a cell of "
                                     f"{longest} characters > limit {limits.max_cell_chars} "
                                     f"(--max-cell-chars)")
                if "".join(row).strip():
                    yield reader.line_num, row
    except UnicodeDecodeError:
        raise InputError(f"{short(str(p))}: {what} file is not UTF-8 text") from None
    except OSError as exc:
        raise InputError(f"{short(str(p))}: cannot read {what} file ({os_reason(exc)})") \
            from None
    finally:
        csv.field_size_limit(old_limit)


def read_csv_rows(path: str | Path, what: str, limits: DataLimits = LIMITS
                  ) -> list[list[str]]:
    """Non-empty rows of a small UTF-8 (BOM allowed) CSV file within ``limits`` (file size,
    line count as frames, cell length); ``what`` names it in errors."""
    p = checked_file(path, what, limits)
    lines = count_lines(p)
    if lines > limits.max_frames + 1:
        raise InputError(f"{short(str(p))}: {lines} lines > limit {limits.max_frames} rows "
                         f"(--max-frames)")
    rows = [row for _, row in iter_csv_rows(p, what, limits)]
    if not rows:
        raise InputError(f"{short(str(p))}: {what} file is empty")
    return rows



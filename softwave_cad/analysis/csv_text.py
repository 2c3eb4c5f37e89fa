"""Read a small CSV file into non-empty rows, with one-line errors naming the file."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..foundation.errors import InputError


def read_csv_rows(path: str | Path, what: str) -> list[list[str]]:
    """Non-empty rows of a UTF-8 (BOM allowed) CSV file; ``what`` names it in errors.

    Raises:
        InputError: the file is missing, unreadable or empty.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"{p}: {what} file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{p}: cannot read {what} file ({exc})") from None
    rows = [r for r in csv.reader(io.StringIO(text)) if any(c.strip() for c in r)]
    if not rows:
        raise InputError(f"{p}: {what} file is empty")
    return rows

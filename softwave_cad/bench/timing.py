"""One timing helper for every bench: median wall time of N runs (time.perf_counter) and the
peak Python/numpy heap of one extra run (tracemalloc), plus small CSV/fit utilities."""

from __future__ import annotations

import csv
import statistics
import time
import tracemalloc
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..foundation.errors import InternalError


@dataclass(frozen=True)
class Timing:
    """Result of :func:`measure`: ``median_s`` over ``runs_s`` (s), ``peak_bytes`` the peak
    traced heap of a separate run (None when not asked), ``value`` the last return value."""

    median_s: float
    runs_s: tuple[float, ...]
    peak_bytes: int | None
    value: Any = field(repr=False, default=None)

    @property
    def min_s(self) -> float:
        return min(self.runs_s)


def measure(fn: Callable[[], Any], repeat: int = 3, warmup: int = 0,
            memory: bool = False) -> Timing:
    """Call ``fn`` ``warmup`` times untimed, then ``repeat`` times timed; median in s.

    With ``memory`` one more call runs under tracemalloc and its peak (bytes) is reported;
    tracemalloc sees Python and numpy allocations, not those made inside C++ extensions.
    """
    if repeat < 1:
        raise InternalError(f"Argument `repeat` has to be greater than 0, not {repeat!r}.")
    for _ in range(warmup):
        fn()
    runs, value = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        value = fn()
        runs.append(time.perf_counter() - t0)
    peak = None
    if memory:
        was = tracemalloc.is_tracing()
        if not was:
            tracemalloc.start()
        tracemalloc.reset_peak()
        base = tracemalloc.get_traced_memory()[0]
        fn()
        peak = max(0, tracemalloc.get_traced_memory()[1] - base)
        if not was:
            tracemalloc.stop()
    return Timing(float(statistics.median(runs)), tuple(runs), peak, value)


def loglog_exponent(n: Sequence[float], y: Sequence[float]) -> tuple[float, float]:
    """Least-squares fit log y = b log n + log a; returns (b, a).

    Raises:
        InputError: fewer than two points, or a non-positive value.
    """
    n_arr, y_arr = np.asarray(n, float), np.asarray(y, float)
    if len(n_arr) < 2 or len(n_arr) != len(y_arr):
        raise InternalError(f"Argument `n` has to hold at least 2 points matching `y`, not "
                         f"{len(n_arr)} and {len(y_arr)}.")
    if np.any(n_arr <= 0) or np.any(y_arr <= 0):
        raise InternalError("Argument `y` has to be greater than 0 everywhere for a log-log fit.")
    b, loga = np.polyfit(np.log(n_arr), np.log(y_arr), 1)
    return float(b), float(np.exp(loga))


def write_csv(path: Path, rows: Iterable[dict[str, Any]], columns: Sequence[str]) -> Path:
    """Write rows (dicts) with a fixed header; floats with 6 significant digits."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for r in rows:
            w.writerow([_fmt(r.get(c)) for c in columns])
    return path


def read_csv(path: Path) -> list[dict[str, str]]:
    """Rows of a CSV written by :func:`write_csv` (strings)."""
    with Path(path).open(newline="") as fh:
        return list(csv.DictReader(fh))


def _fmt(v: Any) -> Any:
    if v is None:
        return ""
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.6g}"
    return v

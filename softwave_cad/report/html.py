"""One self-contained ``report.html`` (inline CSS, images referenced by relative path)."""

from __future__ import annotations

import html
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from ..design.schema import Design
from ..foundation.results import CheckResult
from ..layout.types import Layout

_CSS = """
body{font-family:sans-serif;max-width:980px;margin:2em auto;color:#222}
table{border-collapse:collapse;margin:0.5em 0 1.5em}
td,th{border:1px solid #bbb;padding:3px 8px;text-align:left;font-size:0.9em}
th{background:#eee} .fail{color:#b00;font-weight:bold} .pass{color:#070}
figure{margin:1em 0} figcaption{font-size:0.9em;color:#444} img{max-width:100%}
"""


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _table(rows: Iterable[Sequence[Any]], head: Sequence[str] | None = None) -> str:
    out = ["<table>"]
    if head:
        out.append("<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{html.escape(_fmt(c))}</td>" for c in r) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def summary_rows(design: Design, layout: Layout, figures: dict[str, Any]) -> list[tuple]:
    """(quantity, value, unit) rows of the summary table."""
    d = design
    rows: list[tuple] = [
        ("design", d.name, ""),
        ("actuation mode", d.actuation.mode, ""),
        ("body l x h x w", f"{d.body.length_mm:g} x {d.body.height_mm:g} x "
         f"{d.body.width_mm:g}", "mm"),
        ("target wave A, lambda, f", f"{d.wave.amplitude_mm:g}, {d.wave.wavelength_mm:g}, "
         f"{d.wave.frequency_hz:g}", "mm, mm, Hz"),
        ("direction", d.wave.direction, ""),
        ("layout rule", layout.rule, ""),
        ("channels per network", ", ".join(f"{n}: {len(layout.network(n))}"
                                           for n in layout.networks), ""),
        ("phi0", layout.phi0_per_mm, "1/mm"),
        ("strain layers", len(layout.strain_segments), ""),
    ]
    names = [("p0_mbar", "nominal pressure p0", "mbar"),
             ("p1_hat_mbar", "p1_hat", "mbar"), ("p2_hat_mbar", "p2_hat", "mbar"),
             ("theta_rad", "theta", "rad"),
             ("predicted_twr", "predicted TWR", ""),
             ("predicted_direction", "predicted direction", ""),
             ("amplitude_mm", "predicted amplitude |U+| + |U-|", "mm"),
             ("u_plus_abs_mm", "|U+|", "mm"), ("u_minus_abs_mm", "|U-|", "mm"),
             ("deviation_mm", "deviation D", "mm"),
             ("speed_mm_per_cycle", "crawling distance", "mm/cycle"),
             ("speed_mm_s", "crawling speed", "mm/s"),
             ("fit_residual_rms_mm", "shape beyond N_x = 4 harmonics (rms)", "mm"),
             ("rigid_offset_std_mm", "rigid-body offset a(t), std", "mm"),
             ("rigid_slope_std", "rigid-body tilt b(t), std", ""),
             ("map_best_p1_hat_mbar", "lowest-TWR map point p1_hat", "mbar"),
             ("map_best_p2_hat_mbar", "lowest-TWR map point p2_hat", "mbar"),
             ("map_best_twr", "lowest map TWR", ""),
             ("p_hat_min_deviation_mbar", "working point p1_hat = p2_hat of least D", "mbar"),
             ("min_deviation_mm", "least D on that diagonal", "mm")]
    rows += [(label, figures[key], unit) for key, label, unit in names if key in figures]
    return rows


def write_report(path: Path, design: Design, layout: Layout, figures: dict[str, Any],
                 images: Sequence[tuple[str, str]], checks: Sequence[CheckResult] = (),
                 notes: Sequence[str] = ()) -> Path:
    """Write report.html; ``images`` are (path relative to the report, caption)."""
    path = Path(path)
    parts = [
        "<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
        f"<title>softwave-cad report: {html.escape(design.name)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>softwave-cad report: {html.escape(design.name)}</h1>",
        "<h2>Summary</h2>",
        _table(summary_rows(design, layout, figures), ("quantity", "value", "unit")),
    ]
    if notes or layout.notes:
        parts.append("<h2>Notes</h2><ul>" + "".join(
            f"<li>{html.escape(n)}</li>" for n in (*layout.notes, *notes)) + "</ul>")
    if checks:
        parts.append("<h2>Checks</h2><table><tr><th>check</th><th>group</th><th>result</th>"
                     "<th>figure</th><th>bound</th><th>detail</th></tr>")
        for c in checks:
            cls = "pass" if c.passed else "fail"
            parts.append(
                f"<tr><td>{html.escape(c.name)}</td><td>{html.escape(c.group)}</td>"
                f"<td class='{cls}'>{'pass' if c.passed else 'FAIL'}</td>"
                f"<td>{html.escape(_fmt(c.figure))} {html.escape(c.unit)}</td>"
                f"<td>{html.escape(c.relation)} {html.escape(_fmt(c.bound))}</td>"
                f"<td>{html.escape(c.detail)}</td></tr>")
        parts.append("</table>")
    parts.append("<h2>Figures</h2>")
    for rel, caption in images:
        parts.append(f"<figure><img src='{html.escape(rel)}' alt='{html.escape(caption)}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    parts.append("<h2>Channels</h2>")
    parts.append(_table(((c.network, c.index, round(c.x_mm, 3), round(c.y_mm, 3), c.side,
                          round(c.shift_mm, 3)) for c in layout.channels),
                        ("network", "index", "x (mm)", "y (mm)", "side", "shift (mm)")))
    parts.append("</body></html>")
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return path


_REF = re.compile(r"""(?:src|href)\s*=\s*['"]([^'"]+)['"]""", re.IGNORECASE)


def referenced_files(path: Path) -> list[str]:
    """Every src/href target of an HTML file."""
    return _REF.findall(Path(path).read_text(encoding="utf-8"))

"""`softwave-cad check DESIGN [--json]`: every check with its figure and bound, and the layout."""

from __future__ import annotations

import json
import sys

import click

from ..checks.run import CheckReport, run_checks
from ..design.load import load_design
from ..layout.summary import layout_summary


def _fmt(v: object) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    return "" if v is None else str(v)


def print_report(rep: CheckReport) -> None:
    """Rich tables: checks, then the layout."""
    from rich.console import Console  # noqa: PLC0415
    from rich.table import Table  # noqa: PLC0415

    con = Console(width=160)
    t = Table(title="design checks")
    for col in ("check", "group", "figure", "", "bound", "unit", "result", "where"):
        t.add_column(col)
    for r in rep.results:
        t.add_row(r.name, r.group, _fmt(r.figure), r.relation, _fmt(r.bound), r.unit,
                  "[green]pass[/]" if r.passed else "[red]FAIL[/]", r.detail)
    con.print(t)
    if rep.layout is not None:
        s = layout_summary(rep.layout)
        lt = Table(title=f"layout ({s['rule']} rule, phi0 = {s['phi0_per_mm']:.5f} /mm)")
        for col in ("network", "channels", "groups", "x range mm", "largest shift mm"):
            lt.add_column(col)
        for n, ns in s["networks"].items():
            lt.add_row(str(n), str(ns["count"]), " ".join(map(str, ns["group_sizes"])),
                       f"{ns['x_min_mm']:.2f}..{ns['x_max_mm']:.2f}",
                       f"{ns['max_abs_shift_mm']:.3f}")
        con.print(lt)
        con.print(f"min centre spacing {s['min_spacing_mm']:.3f} mm, largest shift "
                  f"{s['max_abs_shift_mm']:.3f} mm, RMS shift {s['rms_shift_mm']:.3f} mm")
        ct = Table(title="channels")
        for col in ("net", "#", "x mm", "y mm", "side", "ideal x mm", "shift mm"):
            ct.add_column(col, justify="right")
        for c in rep.layout.channels:
            ct.add_row(str(c.network), str(c.index), f"{c.x_mm:.3f}", f"{c.y_mm:.3f}", c.side,
                       f"{c.ideal_x_mm:.3f}", f"{c.shift_mm:+.3f}")
        con.print(ct)
    con.print("[green]all checks pass[/]" if rep.passed else
              f"[red]{len(rep.failed)} check(s) failed:[/] " +
              ", ".join(r.name for r in rep.failed))


@click.command("check")
@click.argument("design", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="print a JSON object instead of tables")
def command(design: str, as_json: bool) -> None:
    """Check DESIGN: exit 0 when every check passes, 1 when any fails, 2 on bad input."""
    d = load_design(design)
    rep = run_checks(d)
    if as_json:
        out = {"design": d.name, "passed": rep.passed,
               "checks": [r.as_dict() for r in rep.results],
               "layout": layout_summary(rep.layout, channels=True) if rep.layout else None}
        click.echo(json.dumps(out, indent=2, default=float))
    else:
        print_report(rep)
    if not rep.passed:
        sys.exit(1)

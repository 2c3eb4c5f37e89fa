"""`softwave-cad calibrate DATA --channels N --youngs-modulus-mpa E`: gamma+, gamma- and ratio
from the SI clamped-beam test; writes a TOML snippet for the design's [actuation] table."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..foundation.errors import InputError


@click.command("calibrate")
@click.argument("data", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--channels", type=int, required=True,
              help="number of channels in the measured section")
@click.option("--youngs-modulus-mpa", "e_mpa", type=float, required=True,
              help="Young's modulus E of the silicone, MPa")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="write the TOML snippet ([actuation] gamma, gamma_ratio) here")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def command(data: Path, channels: int, e_mpa: float, output: Path | None,
            as_json: bool) -> None:
    """Fit gamma = d psi / d(p/E) per channel (lines through the origin) with R^2."""
    from ..analysis.calibrate import calibrate, read_calibration_csv

    p, a = read_calibration_csv(data)
    cal = calibrate(p, a, channels, e_mpa)
    snippet = cal.toml_snippet()
    if output is not None:
        try:
            output.write_text(snippet, encoding="utf-8")
        except OSError as exc:
            raise InputError(f"{output}: cannot write snippet ({exc.strerror})") from None
    if as_json:
        click.echo(json.dumps(cal.as_dict(), indent=2))
        return
    d = cal.as_dict()
    click.echo(f"gamma+  {d['gamma_plus']:.6g}  R^2 {d['r2_plus']:.4f}  "
               f"({d['points_plus']} points)")
    if cal.negative is not None:
        click.echo(f"gamma-  {d['gamma_minus']:.6g}  R^2 {d['r2_minus']:.4f}  "
                   f"({d['points_minus']} points)")
        click.echo(f"ratio   {d['gamma_ratio']:.4f}")
    else:
        click.echo("gamma-  not measured (no negative pressures)")
    click.echo(snippet.rstrip())

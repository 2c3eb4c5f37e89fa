"""`softwave-cad analyze DATA`: TWR, U+, U-, D of a measured y(x,t) (SI two-stage fit)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from ..foundation.errors import InputError


def _summary(d: dict) -> str:
    return "\n".join([
        f"TWR                {d['twr']:.4f}  ({d['direction']})",
        f"U+                 {d['u_plus_re_mm']:+.4f} {d['u_plus_im_mm']:+.4f}i mm  "
        f"|U+| = {d['u_plus_abs']:.4f} mm",
        f"U-                 {d['u_minus_re_mm']:+.4f} {d['u_minus_im_mm']:+.4f}i mm  "
        f"|U-| = {d['u_minus_abs']:.4f} mm",
        f"deviation D        {d['deviation_mm']:.4f} mm",
        f"residual rms       {d['residual_rms_mm']:.4f} mm",
        f"wavenumber k       {d['wavenumber_per_mm']:.6f} rad/mm (lambda "
        f"{d['wavelength_mm']:.3f} mm{', searched' if d['wavenumber_searched'] else ''})",
        f"frequency f        {d['frequency_hz']:.6f} Hz"
        f"{' (searched)' if d['frequency_searched'] else ''}",
        f"frames used        {d['frames_used']} (skipped {d['frames_skipped']}), "
        f"samples {d['samples_used']}, condition number {d['condition_number']:.3g}",
        f"rigid body         offset {d['rigid_offset_mean_mm']:+.4f} +/- "
        f"{d['rigid_offset_std_mm']:.4f} mm, slope {d['rigid_slope_mean']:+.5f} +/- "
        f"{d['rigid_slope_std']:.5f}",
    ])


@click.command("analyze")
@click.argument("data", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--design", "design_path", type=click.Path(dir_okay=False, path_type=Path),
              help="design TOML: take the wavenumber 2 pi / lambda from it (else searched)")
@click.option("--frequency", "frequency_hz", type=float, default=None,
              help="known excitation frequency, Hz (else searched)")
@click.option("--nx", type=int, default=4, show_default=True, help="spatial harmonics N_x")
@click.option("--nt", type=int, default=3, show_default=True, help="temporal harmonics N_t")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path),
              help="also write the JSON result to this file")
def command(data: Path, design_path: Path | None, frequency_hz: float | None, nx: int, nt: int,
            as_json: bool, output: Path | None) -> None:
    """Identify the traveling wave in a measured y(x,t) (CSV or NPZ)."""
    from ..analysis.data_io import read_wave_data
    from ..analysis.identify import identify

    k = None
    if design_path is not None:
        from ..design.load import load_design
        from ..wave.density import wavenumber
        k = wavenumber(load_design(design_path).wave.wavelength_mm)
    rec = read_wave_data(data)
    fit = identify(rec.t, rec.x, rec.y, frequency_hz=frequency_hz, wavenumber_per_mm=k,
                   nx=nx, nt=nt)
    d = fit.as_dict()
    d["source"] = str(data)
    text = json.dumps(d, indent=2)
    if output is not None:
        try:
            output.write_text(text + "\n", encoding="utf-8")
        except OSError as exc:
            raise InputError(f"{output}: cannot write result ({exc.strerror})") from None
    click.echo(text if as_json else _summary(d))

"""Build stage: PNG plots under ``plots/`` and ``report.html`` beside the files; every file is
read back (PNG decodes at the right size; the HTML references only files that exist)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..checks.design_checks import layout_checks
from ..foundation.errors import ProofError
from ..predict.checks import prediction_checks
from ..predict.maps import pressure_map
from ..report import plots
from ..report.html import referenced_files, write_report
from .context import BuildContext, required


def _check_png(path: Path) -> None:
    from matplotlib.image import imread  # noqa: PLC0415  (matplotlib: heavy, on demand)

    try:
        img = imread(path)
    except Exception as exc:  # noqa: BLE001 - any decode failure is a proof failure
        raise ProofError(f"{path.name}: PNG does not decode ({exc})") from None
    if img.shape[:2] != (plots.HEIGHT_PX, plots.WIDTH_PX):
        raise ProofError(f"{path.name}: PNG is {img.shape[1]} x {img.shape[0]} px, expected "
                         f"{plots.WIDTH_PX} x {plots.HEIGHT_PX}")
    if float(np.ptp(img[..., :3])) == 0.0:
        raise ProofError(f"{path.name}: PNG is blank")


def check_html(path: Path) -> list[str]:
    """Targets of report.html; raises ProofError unless each is a relative file that exists."""
    refs = referenced_files(path)
    for ref in refs:
        if "://" in ref or ref.startswith("/") or ".." in Path(ref).parts:
            raise ProofError(f"{path.name}: reference {ref!r} is not a relative path inside "
                             f"the output folder")
        if not (path.parent / ref).is_file():
            raise ProofError(f"{path.name}: references missing file {ref!r}")
    return refs


def run(ctx: BuildContext) -> None:
    d, lay = ctx.design, ctx.layout
    pr = required(ctx.outputs.prediction, "prediction")
    pmap = required(ctx.outputs.pressure_map, "pressure_map")
    sweep = required(ctx.outputs.phase_sweep, "phase_sweep")
    figures = ctx.figures or pr.figures()
    # the map is affine in (p1_hat, p2_hat): a fine grid for the contour costs nothing more
    fine = pressure_map(d, lay, n=45, theta_rad=pmap.theta_rad)
    out = ctx.out_dir / "plots"
    out.mkdir(exist_ok=True)
    items = [
        ("densities.png", lambda p: plots.plot_densities(d, lay, p),
         "Channel densities phi1, phi2 with the channel positions (markers: layer side) and "
         "the strain-layer pattern"),
        ("precurve.png", lambda p: plots.plot_precurve(d, lay, p),
         "Body side view: mid-surface, faces, channels and strain layers"),
        ("pressure_schedule.png", lambda p: plots.plot_schedule(d, pr.schedule, p),
         "Inlet pressure schedules over two cycles with the controller range"),
        ("predicted_wave.png", lambda p: plots.plot_wave_map(pr, p),
         "Predicted y(x,t) of the discrete layout (rigid-body terms removed)"),
        ("snapshots.png", lambda p: plots.plot_snapshots(pr, p),
         "Predicted shapes over a quarter-cycle sequence against the target wave"),
        ("twr_map.png", lambda p: plots.plot_pressure_map(fine, p, grid=pmap),
         "Predicted TWR and deviation D over p1_hat, p2_hat at theta = pi/2"),
        ("crawling.png", lambda p: plots.plot_crawling(pr, p),
         "Crawling kinematics: contact point and a lower-face point over three cycles"),
        ("twr_theta.png", lambda p: plots.plot_phase_sweep(sweep, p),
         "Predicted TWR over theta with the analytic curve, and the crawling distance"),
    ]
    images = []
    for name, draw, caption in items:
        path = draw(out / name)
        _check_png(path)
        ctx.add_file(path, role="plot", material=None, caption=caption)
        images.append((f"plots/{name}", caption))
    checks = list(prediction_checks(d, lay, pr))
    checks = layout_checks(d, lay) + checks
    html_path = write_report(ctx.out_dir / "report.html", d, lay, figures, images, checks)
    refs = check_html(html_path)
    if sorted(refs) != sorted(i[0] for i in images):
        raise ProofError("report.html: image references differ from the plots written")
    ctx.add_file(html_path, role="report", material=None)

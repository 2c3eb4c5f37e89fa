"""`build`: checks first, then every stage into a temporary folder renamed into place only when
all stages and proofs succeeded (a failed build leaves nothing behind)."""

from __future__ import annotations

import importlib
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Mapping

from .. import __version__
from ..checks.run import run_checks
from ..design.schema import Design
from ..foundation.errors import DesignCheckError, InputError
from ..kernels.availability import require_occ
from ..layout.summary import layout_summary
from .context import BuildContext

# stage name -> module under softwave_cad.pipeline exposing run(ctx); run in this order
STAGES: list[tuple[str, str]] = [
    ("tables", "stage_tables"),
    ("strain_layers", "stage_strain_layers"),
    ("cores", "stage_cores"),
    ("molds", "stage_molds"),   # after cores: uses ctx.artifacts core_paths / core_meshes
    ("prediction", "stage_prediction"),
    ("report", "stage_report"),
]


def _stage(mod: str) -> Callable[[BuildContext], None]:
    return importlib.import_module(f"{__package__}.{mod}").run


def build(design: Design, out_root: Path, formats: tuple[str, ...] | None = None,
          progress: Callable[[str], None] | None = None,
          stages: list[tuple[str, str]] | None = None,
          overrides: Mapping[str, Any] | None = None) -> Path:
    """Build ``design`` into ``out_root/<name>/`` atomically and return that folder.

    ``overrides`` (the dotted keys a caller changed, e.g. from ``--set``) are recorded in the
    manifest as ``overrides``; ``design`` already holds them.

    Raises:
        InputError: STEP asked for without cadquery installed (nothing written).
        DesignCheckError: a design check failed (nothing written).
        ProofError: a file failed its read-back proof (nothing written).
    """
    t0 = time.perf_counter()
    fmts = tuple(dict.fromkeys(("stl",) + tuple(formats or design.fabrication.formats)))
    if "step" in fmts:
        require_occ("STEP output (fabrication.formats or --formats)")
    rep = run_checks(design)
    if not rep.passed:
        names = list(dict.fromkeys(r.name for r in rep.failed))
        first = rep.failed[0]
        raise DesignCheckError(
            f"design check failed: {', '.join(names)} ({first.name}: {first.detail or first.figure})",
            names)
    assert rep.layout is not None
    out_root = Path(out_root)
    created_root = not out_root.exists()
    try:
        out_root.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out_root}: cannot create output folder ({exc.strerror})") from None
    tmp = Path(tempfile.mkdtemp(prefix=f".{design.name}.tmp-", dir=out_root))
    tmp.chmod(0o755)
    ctx = BuildContext(design=design, layout=rep.layout, out_dir=tmp, formats=fmts)
    ctx.artifacts["check_results"] = rep.results  # stages reuse them instead of re-checking
    ctx.timings_s["checks_and_layout"] = time.perf_counter() - t0
    try:
        for name, mod in (stages if stages is not None else STAGES):
            if progress:
                progress(name)
            ts = time.perf_counter()
            _stage(mod)(ctx)
            ctx.timings_s[name] = time.perf_counter() - ts
        ctx.timings_s["total"] = time.perf_counter() - t0
        _write_manifest(ctx, rep, dict(overrides or {}))
        final = out_root / design.name
        old = None
        if final.exists():
            old = out_root / f".{design.name}.old-{os.getpid()}"
            final.rename(old)
        tmp.rename(final)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return final
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        if created_root:
            shutil.rmtree(out_root, ignore_errors=True)
        raise


def _write_manifest(ctx: BuildContext, rep: Any, overrides: dict[str, Any]) -> None:
    d = ctx.design
    man = {
        "tool": "softwave-cad",
        "version": __version__,
        "design": d.model_dump(mode="json"),
        "overrides": overrides,
        "units": {"length": "mm", "pressure": "mbar", "time": "s", "angle": "rad",
                  "volume": "mm^3", "mass": "g"},
        "layout": layout_summary(ctx.layout),
        "checks": [r.as_dict() for r in rep.results],
        "figures": ctx.figures,
        "files": ctx.files,
        "solids": ctx.solids,
        "timings_s": ctx.timings_s,
        "messages": ctx.messages,
    }
    p = ctx.out_dir / "manifest.json"
    p.write_text(json.dumps(man, indent=2, default=_json_default))
    json.loads(p.read_text())  # read back


def _json_default(o: Any) -> Any:
    import numpy as np  # noqa: PLC0415

    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (set, tuple)):
        return list(o)
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")

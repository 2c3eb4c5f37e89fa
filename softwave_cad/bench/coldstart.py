"""Cold start: wall time of a fresh ``softwave-cad build`` process, STL only against a build
with STEP, and whether the CAD kernel (cadquery / OCP) was imported in the STL-only run.

Each run is ``python -c <probe>`` where the probe registers an atexit hook that writes the
loaded top-level modules to a JSON file named by the environment variable
``SOFTWAVE_BENCH_MODULES``, then calls the real entry point ``softwave_cad.cli.main``.
Times in s.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ..design.templates import template_text
from ..kernels.availability import occ_installed
from .designs import current_base_overrides
from .timing import write_csv

ENV_FLAG = "SOFTWAVE_BENCH_MODULES"
CAD_MODULES = ("cadquery", "OCP")
PROBE = (
    "import atexit, json, os, sys\n"
    "def _dump():\n"
    f"    p = os.environ.get({ENV_FLAG!r})\n"
    "    if p:\n"
    "        open(p, 'w').write(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n"
    "atexit.register(_dump)\n"
    "from softwave_cad.cli import main\n"
    "main()\n")
COLUMNS = ("case", "args", "median_s", "runs", "exit_code", "cad_kernel_imported", "modules")


def run_cli(args: list[str], cwd: Path | None = None) -> dict[str, Any]:
    """One fresh CLI process: wall time (s), exit code, top-level modules loaded at exit."""
    with tempfile.TemporaryDirectory(prefix="swcold-") as tmp:
        mod_file = Path(tmp) / "modules.json"
        env = {**os.environ, ENV_FLAG: str(mod_file)}
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True,
                              text=True, env=env, cwd=cwd, check=False)
        wall = time.perf_counter() - t0
        mods = json.loads(mod_file.read_text()) if mod_file.exists() else []
    return {"wall_s": wall, "exit_code": proc.returncode, "modules": mods,
            "stderr": proc.stderr.strip().splitlines()[-1:] if proc.returncode else []}


def cases(out: Path, template: str = "straight") -> dict[str, list[str]]:
    """The command lines compared: help only, build STL only and, when cadquery is installed,
    build STL + STEP (the template is written to ``out`` first)."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{template}.toml"
    path.write_text(template_text(template), encoding="utf-8")
    design = str(path)
    sets = [a for k, v in current_base_overrides().items()
            for a in ("--set", f"{k}={json.dumps(v)}")]  # JSON scalars/lists are TOML values
    out_cases = {
        "help": ["--help"],
        "build_stl": ["build", design, "-o", str(out / "stl"), "-q", "--formats", "stl", *sets],
    }
    if occ_installed():
        out_cases["build_stl_step"] = ["build", design, "-o", str(out / "step"), "-q",
                                       "--formats", "stl,step", *sets]
    return out_cases


def bench_coldstart(repeat: int = 1, template: str = "straight") -> list[dict[str, Any]]:
    """Median wall time per case; ``cad_kernel_imported`` from the modules at exit."""
    rows = []
    with tempfile.TemporaryDirectory(prefix="swcold-out-") as tmp:
        for case, args in cases(Path(tmp), template).items():
            runs = [run_cli(args) for _ in range(repeat)]
            mods = runs[-1]["modules"]
            rows.append(dict(case=case, args=" ".join(args[:1] + args[2:]).replace(tmp, "TMP"),
                             median_s=statistics.median(r["wall_s"] for r in runs),
                             runs=repeat, exit_code=max(r["exit_code"] for r in runs),
                             cad_kernel_imported=any(m in mods for m in CAD_MODULES),
                             modules=len(mods), stderr=runs[-1]["stderr"]))
    return rows


def run(out_dir: Path, quick: bool = False) -> dict[str, Any]:
    """Write coldstart.csv; the summary states whether the STL-only build stayed kernel-free
    (``stl_only_kernel_free``) and the STEP / STL time ratio."""
    out_dir = Path(out_dir)
    rows = bench_coldstart(1 if quick else 3)
    write_csv(out_dir / "coldstart.csv", rows, COLUMNS)
    by = {r["case"]: r for r in rows}
    step = by.get("build_stl_step")  # None: cadquery not installed (base install)
    return {
        "help_s": by["help"]["median_s"],
        "build_stl_s": by["build_stl"]["median_s"],
        "build_stl_step_s": step["median_s"] if step else None,
        "step_over_stl": step["median_s"] / by["build_stl"]["median_s"] if step else None,
        "stl_only_kernel_free": not by["build_stl"]["cad_kernel_imported"],
        "help_kernel_free": not by["help"]["cad_kernel_imported"],
        "step_imports_kernel": step["cad_kernel_imported"] if step else None,
        "exit_codes": {r["case"]: r["exit_code"] for r in rows},
        "errors": {r["case"]: r["stderr"] for r in rows if r["exit_code"]},
        "files": ["coldstart.csv"],
    }

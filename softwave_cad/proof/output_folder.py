"""Re-read every file a finished build recorded in its manifest (the stability bench's test of a
build folder): size and sha256 as recorded, STL watertight with consistent winding and
positive volume, DXF with entities, CSV a rectangular table, JSON parseable."""

from __future__ import annotations

import csv
import hashlib
import json
from pathlib import Path
from typing import cast

import ezdxf
import trimesh


def reread_output(folder: Path) -> list[str]:
    """Problems found re-reading every file a build recorded (empty when all are valid)."""
    problems = []
    man = json.loads((folder / "manifest.json").read_text())
    for rec in man["files"]:
        p = folder / rec["path"]
        if not p.is_file():
            problems.append(f"{rec['path']}: missing")
            continue
        data = p.read_bytes()
        if len(data) != rec["size_bytes"] or hashlib.sha256(data).hexdigest() != rec["sha256"]:
            problems.append(f"{rec['path']}: size/sha256 differ from the manifest")
        fmt = rec["format"]
        try:
            if fmt == "stl":
                m = cast(trimesh.Trimesh, trimesh.load(str(p), force="mesh"))
                m.merge_vertices()
                if not (m.is_watertight and m.is_winding_consistent and m.volume > 0):
                    problems.append(f"{rec['path']}: watertight={m.is_watertight} winding="
                                    f"{m.is_winding_consistent} volume={m.volume:.4g}")
            elif fmt == "dxf":
                doc = ezdxf.readfile(str(p))
                if len(doc.modelspace()) == 0:
                    problems.append(f"{rec['path']}: empty modelspace")
            elif fmt == "csv":
                with p.open(newline="") as fh:
                    rows = list(csv.reader(fh))
                if len(rows) < 2 or any(len(r) != len(rows[0]) for r in rows):
                    problems.append(f"{rec['path']}: ragged or empty table")
            elif fmt == "json":
                json.loads(data)
        except Exception as exc:  # noqa: BLE001 - a file that cannot be read is the finding
            problems.append(f"{rec['path']}: cannot be read ({type(exc).__name__}: {exc})")
    return problems

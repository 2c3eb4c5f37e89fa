"""What every build stage receives and fills in."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..design.schema import Design
from ..layout.types import Layout


@dataclass
class BuildContext:
    """Shared state of one build.

    Stages write files under ``out_dir`` (a temporary folder renamed into place only when the
    whole build succeeded) and record them with :meth:`add_file`; solids with :meth:`add_solid`;
    scalar results (predicted TWR, silicone mass, ...) in ``figures``; stage times in
    ``timings_s``. ``artifacts`` passes objects between stages (e.g. core paths, meshes).
    """

    design: Design
    layout: Layout
    out_dir: Path
    formats: tuple[str, ...]
    files: list[dict[str, Any]] = field(default_factory=list)
    solids: list[dict[str, Any]] = field(default_factory=list)
    figures: dict[str, Any] = field(default_factory=dict)
    timings_s: dict[str, float] = field(default_factory=dict)
    artifacts: dict[str, Any] = field(default_factory=dict)
    messages: list[str] = field(default_factory=list)
    sections: dict[str, Any] = field(default_factory=dict)   # extra top-level manifest keys

    def add_file(self, path: Path, role: str, material: str | None = None,
                 **extra: Any) -> dict[str, Any]:
        """Record a written file (size, sha256) relative to the output folder."""
        data = Path(path).read_bytes()
        rec = {
            "path": str(Path(path).relative_to(self.out_dir)),
            "role": role,
            "material": material,
            "format": Path(path).suffix.lstrip(".").lower(),
            "size_bytes": len(data),
            "sha256": hashlib.sha256(data).hexdigest(),
        }
        rec.update(extra)
        self.files.append(rec)
        return rec

    def add_solid(self, name: str, **data: Any) -> dict[str, Any]:
        """Record a solid: volume_mm3, exact_volume_mm3, bbox_mm, triangles, checks, ..."""
        rec = {"name": name, **data}
        self.solids.append(rec)
        return rec

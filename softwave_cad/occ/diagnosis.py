"""What a STEP file reads back as (pure data; the reader: ``occ.step_readback``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


@dataclass(frozen=True)
class StepDiagnosis:
    """Solids, B-rep validity, volume (mm^3), bounding box (mm) and unit of a STEP file."""

    path: str
    solids: int
    valid: bool
    volume_mm3: float
    bbox: tuple[tuple[float, float, float], tuple[float, float, float]]
    length_unit: str

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

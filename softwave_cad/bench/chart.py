"""Write a bench chart: one place for the figure's layout, resolution and closing."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def save_chart(fig: Any, path: Path, dpi: int = 90) -> Path:
    """Tight layout, PNG at ``dpi``, figure closed; returns ``path``."""
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path

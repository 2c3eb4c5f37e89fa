"""Design schema (pydantic) and design-file loading."""

from .load import load_design, parse_design
from .schema import Design

__all__ = ["Design", "load_design", "parse_design"]

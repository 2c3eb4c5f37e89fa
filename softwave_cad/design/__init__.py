"""Design schema (pydantic) and design-file loading."""

from .schema import Design
from .load import load_design, parse_design

__all__ = ["Design", "load_design", "parse_design"]

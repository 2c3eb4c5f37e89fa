"""Exact curve pieces (pure numpy): 3D path segments and 2D profile edges."""

"""Solid kernels: ``mesh`` (manifold3d) and ``occ`` (cadquery/OCC, imported lazily)."""

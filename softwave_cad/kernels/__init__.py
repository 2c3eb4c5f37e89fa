"""Solid kernels: ``mesh`` (manifold3d) and the tube mesh; the OCC kernel is fenced in
``softwave_cad.occ``."""

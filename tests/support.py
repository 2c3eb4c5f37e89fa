"""Helpers the tests share, imported by name (``from support import ...``)."""

from __future__ import annotations

from softwave_cad.kernels.mesh import build_mesh
from softwave_cad.parts.cores import core_parts
from softwave_cad.pipeline.context import BuildContext
from softwave_cad.routing import route_networks


def with_core_outputs(ctx: BuildContext) -> BuildContext:
    """What the cores stage hands on (paths, parts, meshes), without writing its files: for
    tests that run a later stage alone."""
    d = ctx.design
    paths = route_networks(d, ctx.layout)
    parts = core_parts(d, paths)
    ctx.outputs.core_paths = paths
    ctx.outputs.core_parts = parts
    ctx.outputs.core_meshes = {p.name: build_mesh(p.solid, d.fabrication.core.chordal_tolerance_mm)
                               for p in parts}
    return ctx

"""The analytic shapes (durer.config.SHAPE_KINDS) as the triangle meshes that stand for them
when rasterized or written to formats that hold only meshes.

In object space: the unit sphere at the origin (96 segments x 48 rings, with UVs), the plane
y = 0 facing +Y as a square of half-size ``extent`` with texture coordinates (x, -z), and the box
[-1, 1]^3. The ray tracer draws the same shapes exactly (durer.kernels.shapes).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.geometry import primitives as prim
from durer.geometry.mesh import TriangleMesh

__all__ = ["tessellate"]


def tessellate(kind: str, extent: float = 100.0) -> TriangleMesh:
    """The mesh standing for the analytic shape ``kind``; ``extent`` is the plane's half-size.

    One mesh per shape (and per plane extent), made once and shared: its arrays are read-only.
    """
    if kind not in SHAPE_KINDS:
        raise SceneError(f"unknown analytic shape {kind!r}: choose from {', '.join(SHAPE_KINDS)}")
    return _tessellation(kind, float(extent) if kind == "plane" else 0.0)


@lru_cache(maxsize=64)
def _tessellation(kind: str, extent: float) -> TriangleMesh:
    if kind == "sphere":
        return prim.uv_sphere(1.0, 96, 48, uvs=True)
    if kind == "box":
        return prim.box(2.0)
    grid = prim.plane_grid(2.0 * extent, 2.0 * extent, 1, 1)
    return TriangleMesh(
        grid.vertices,
        grid.faces,
        normals=grid.normals,
        uvs=np.c_[grid.vertices[:, 0], -grid.vertices[:, 2]],
        name="plane",
    )

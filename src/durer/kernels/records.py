"""The ray tracer's bundles of arrays, and what it finds at a hit, as named tuples: numba
passes them like plain tuples (a struct, free after inlining), the code reads by name.

A kernel builds each bundle from its own arguments on entry (borrowed: see
durer.kernels._intrinsics.borrow) and hands it to the per-ray steps.
"""

from __future__ import annotations

from collections import namedtuple

__all__ = ["Accel", "Geometry", "Shapes", "Surface", "Tables"]

# The RenderScene's triangle meshes: positions, normals, colors (N, 3) float64, uvs (N, 2)
# float64, faces (M, 3), face_material and face_object (M,), tangents and bitangents (M, 3)
# float64 dP/du, dP/dv (0 rows without normal maps).
Geometry = namedtuple("Geometry", ["positions", "normals", "uvs", "colors", "faces",
                                   "face_material", "face_object", "tangents", "bitangents"])

# The BVH over the triangles (durer.kernels.bvh): boxes and links flattened, tri (m, 9) the
# packed triangles, sphere its bounding ball, prim (m,) each packed triangle's face, cullable
# (m,) uint8 its back-face culling flag, face_object (M,) the object of each face, corners
# (m, 3) int32 its vertex ids (all in leaf order but face_object).
Accel = namedtuple("Accel", ["boxes", "links", "tri", "sphere", "prim", "cullable",
                             "face_object", "corners"])

# The analytic shapes: kind (s,) SHAPE_*, inv (s, 4, 4) object_from_world, material and
# object (s,), bound (s, 4) a bounding ball (radius < 0: none), fast (s, FAST_COLUMNS) the
# world-space forms (durer.kernels.surface).
Shapes = namedtuple("Shapes", ["kind", "inv", "material", "object", "bound", "fast"])

# The tables of durer.kernels.layout: materials, lights (no ambient ones), ambient (3,) their
# summed colour, and the texture pack texels, levels, textures.
Tables = namedtuple("Tables", ["materials", "lights", "ambient", "texels", "levels",
                               "textures"])

# The surface at a hit (durer.kernels.surface.surface_at): n the unit shading normal (3), g the
# outward unit geometric normal (3), u, v, color the vertex colour (3), material, object and
# duv (du/dx, dv/dx, du/dy, dv/dy) the uv derivatives of the ray's footprint.
Surface = namedtuple("Surface", ["n", "g", "u", "v", "color", "material", "object", "duv"])

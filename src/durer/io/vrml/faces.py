"""VRML 2.0 IndexedFaceSet decoding: one node's faces, attributes and winding in its own space.

VRML's four indexing rules (per vertex or per face, through an index list or coordIndex) for
normals, colours and texture coordinates; convex and concave polygons triangulated; ``ccw
FALSE`` faces turned to face out. Colours are display (sRGB) values in the file and are decoded
to linear light here. Also the Transform matrix of VRML97 (T C R SR S SR^-1 C^-1).
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from durer.errors import MeshFormatError
from durer.io._corners import rows_at, split_corners
from durer.io._polygon import triangulate_polygons
from durer.io.vrml.parse import VrmlNode
from durer.math.color import linear_from_srgb
from durer.math.transform import rotate, scale, translate

__all__ = ["Context", "FaceSet", "face_set", "linear_color", "transform_matrix", "vector"]


@dataclass
class FaceSet:
    """One IndexedFaceSet in its own space: vertices (n, 3) float64, faces (m, 3) int64 facing
    out (counter-clockwise seen from the front), normals (n, 3), uvs (n, 2), colors (n, 3)
    linear, each None where the node has none."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    uvs: np.ndarray | None
    colors: np.ndarray | None
    polygon: np.ndarray  # (m,) int64: the file's polygon each triangle came from


class Context:
    """The file a node came from, for messages and relative file names."""

    def __init__(self, path):
        self.path = path
        self.folder = os.path.dirname(os.path.abspath(path))

    def error(self, node: VrmlNode, message: str):
        """MeshFormatError naming the file the node's text is in (an inlined one, maybe)."""
        return MeshFormatError(f"{node.type}: {message}", getattr(node, "source", None) or self.path, line=node.line)

    def folder_of(self, node: VrmlNode) -> str:
        """The folder a node's relative URLs are resolved in: that of the file it is written in."""
        source = getattr(node, "source", None)
        return os.path.dirname(os.path.abspath(source)) if source else self.folder


def vector(node: VrmlNode, key: str, default, n: int, ctx: Context) -> np.ndarray:
    """A numeric field of ``n`` finite numbers (``default`` when absent), else an error naming it."""
    v = node.floats(key, default)
    if len(v) != n or not np.all(np.isfinite(v)):
        raise ctx.error(node, f"{key} needs {n} finite numbers, got {len(v)}")
    return v


def linear_color(values) -> np.ndarray:
    """Colours (..., 3) as linear light: VRML colours are display (sRGB) values in [0, 1]."""
    return linear_from_srgb(np.clip(np.asarray(values, np.float64), 0.0, 1.0))


def _rotation(r: np.ndarray) -> np.ndarray:
    """(4, 4) rotation of a VRML SFRotation (axis x y z, angle in radians)."""
    if r[3] == 0.0 or not np.any(r[:3]):
        return np.eye(4)
    return rotate(r[:3], r[3])


def transform_matrix(node: VrmlNode, ctx: Context | None = None) -> np.ndarray:
    """(4, 4) parent_from_local of a Transform: T * C * R * SR * S * SR^-1 * C^-1 (VRML97)."""
    ctx = ctx or Context("<vrml>")
    t = vector(node, "translation", (0, 0, 0), 3, ctx)
    c = vector(node, "center", (0, 0, 0), 3, ctx)
    r = _rotation(vector(node, "rotation", (0, 0, 1, 0), 4, ctx))
    s = vector(node, "scale", (1, 1, 1), 3, ctx)
    sr = _rotation(vector(node, "scaleOrientation", (0, 0, 1, 0), 4, ctx))
    return translate(t) @ translate(c) @ r @ sr @ scale(s) @ sr.T @ translate(-c)


def _table(node: VrmlNode | None, key: str, width: int, ctx: Context) -> np.ndarray | None:
    """(n, width) values of a Coordinate / Normal / Color / TextureCoordinate node."""
    if node is None:
        return None
    v = node.floats(key, ())
    if len(v) % width:
        raise ctx.error(node, f"{key} holds {len(v)} numbers, not a multiple of {width}")
    return v.reshape(-1, width)


def _indices(geom: VrmlNode, key: str, ctx: Context) -> np.ndarray:
    v = geom.floats(key, ())
    if np.any(v != np.round(v)):
        raise ctx.error(geom, f"{key} holds a non-integer")
    return v.astype(np.int64)


def _per_corner(geom, key, per_vertex, n_values, ci, sizes, ctx, what):
    """(c,) index of an attribute at each corner, following VRML's four indexing rules."""
    idx = _indices(geom, key, ctx)
    if per_vertex:
        corners = idx[idx >= 0] if len(idx) else ci[ci >= 0]
        if len(corners) != int(sizes.sum()):
            raise ctx.error(geom, f"{key} has {len(corners)} entries for {int(sizes.sum())} face corners")
    else:
        faces = idx[idx >= 0] if len(idx) else np.arange(len(sizes))
        if len(faces) < len(sizes):
            raise ctx.error(geom, f"{key} has {len(faces)} entries for {len(sizes)} faces")
        corners = np.repeat(faces[: len(sizes)], sizes)
    if len(corners) and corners.max() >= n_values:
        raise ctx.error(geom, f"{key} refers to {what} {int(corners.max())}, but there are {n_values}")
    return corners


def _polygons(ci: np.ndarray) -> np.ndarray:
    """(f,) corner count of each face of a coordIndex list (-1 ends a face)."""
    if len(ci) == 0:
        return np.zeros(0, np.int64)
    sep = ci < 0
    face = np.cumsum(sep) - sep  # face of every entry; a -1 belongs to the face it ends
    return np.bincount(face[~sep], minlength=int(face[-1]) + 1)


def _face_set(geom: VrmlNode, ctx: Context):
    """(points (n, 3), sizes (f,), corners (c,), corner_vertex (c,), vertex_point (v,),
    [uv, normal, colour] per vertex or None) of an IndexedFaceSet, in its own space."""
    points = _table(geom.node("coord"), "point", 3, ctx)
    if not np.all(np.isfinite(points)):
        raise ctx.error(geom.node("coord"), "a point is not finite")
    ci = _indices(geom, "coordIndex", ctx)
    if len(ci) and ci.max() >= len(points):
        raise ctx.error(geom, f"coordIndex refers to point {int(ci.max())}, but there are {len(points)}")
    sizes, pos = _polygons(ci), ci[ci >= 0]
    sources = []  # (table, per-corner indices, or None where the attribute follows coordIndex)
    for node, key, width, field, per_vertex in (
        ("texCoord", "point", 2, "texCoordIndex", True),
        ("normal", "vector", 3, "normalIndex", geom.flag("normalPerVertex", True)),
        ("color", "color", 3, "colorIndex", geom.flag("colorPerVertex", True)),
    ):
        table = _table(geom.node(node), key, width, ctx)
        if table is None:
            sources.append((None, None))
        elif per_vertex and len(geom.floats(field, ())) == 0:
            if len(pos) and pos.max() >= len(table):
                raise ctx.error(geom, f"{node} has {len(table)} values for point {int(pos.max())}")
            sources.append((table, None))
        else:
            sources.append((table, _per_corner(geom, field, per_vertex, len(table), ci, sizes, ctx, field[:-5])))
    keep = np.repeat(sizes >= 3, sizes)  # faces of fewer than 3 corners have no area
    sizes, pos = sizes[sizes >= 3], pos[keep]
    indexed = [i[keep] for _, i in sources if i is not None]
    corner_v, vpos, vattr = split_corners(len(points), pos, indexed)
    got, values = iter(vattr), []
    for table, idx in sources:
        values.append(None if table is None else rows_at(table, vpos if idx is None else next(got)))
    return points, sizes, pos, corner_v, vpos, values


def face_set(geom: VrmlNode, ctx: Context) -> FaceSet | None:
    """The faces of an IndexedFaceSet node (None when it has no coord), ``ccw FALSE`` turned
    round so that faces are counter-clockwise seen from the front."""
    if geom.node("coord") is None:
        return None
    points, sizes, pos, corner_v, vpos, (uvs, normals, colours) = _face_set(geom, ctx)
    tris, polygon = triangulate_polygons(sizes, points[pos])
    faces = corner_v[tris]
    if not geom.flag("ccw", True):
        faces = faces[:, [0, 2, 1]]
    return FaceSet(points[vpos], faces, normals, uvs, None if colours is None else linear_color(colours), polygon)

"""VRML geometry nodes to arrays: IndexedFaceSet (with creaseAngle normals), the nodes
:mod:`durer.io.vrml.geometry` makes (Cone, Cylinder, Extrusion, ElevationGrid), and
IndexedLineSet / PointSet as a LineSet / PointCloud. Functions of one node and its file's
:class:`~durer.io.vrml.faces.Context`; errors name the node's file and line.
"""

from __future__ import annotations

import itertools

import numpy as np

from durer.errors import DurerError
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.io.vrml import geometry as vg
from durer.io.vrml.faces import Context, face_set, linear_color, vector
from durer.io.vrml.node import VrmlNode

__all__ = ["face_set_arrays", "generated_mesh", "line_or_point_set"]


def face_set_arrays(geom: VrmlNode, ctx: Context):
    """(vertices, faces, normals, uvs, colours) of an IndexedFaceSet in its own space, normals
    by VRML's creaseAngle rule where the file gives none (None for creaseAngle 0: flat), or
    None when it has no coord."""
    p = face_set(geom, ctx)
    if p is None:
        return None
    v, f, n, uv, col = p.vertices, p.faces, p.normals, p.uvs, p.colors
    crease = float(vector(geom, "creaseAngle", (0,), 1, ctx)[0])
    if n is None and crease > 0 and len(f):  # VRML's rule, not one normal per vertex
        c = vg.crease_normals(v, f, p.polygon, crease)
        v, f, n = c.positions, c.faces, c.normals
        uv = None if uv is None else uv[c.source]
        col = None if col is None else col[c.source]
    return v, f, n, uv, col


def generated_mesh(geom: VrmlNode, ctx: Context) -> vg.VrmlMesh:
    """The mesh of a Cone, Cylinder, Extrusion or ElevationGrid node (colours as in the file)."""
    g, flag = geom.floats, geom.flag
    crease = float(vector(geom, "creaseAngle", (0,), 1, ctx)[0])
    try:
        if geom.type == "Cone":
            return vg.cone(
                g("bottomRadius", (1,))[0], g("height", (2,))[0], flag("side", True), flag("bottom", True), segments=48
            )
        if geom.type == "Cylinder":
            return vg.cylinder(
                g("radius", (1,))[0],
                g("height", (2,))[0],
                flag("side", True),
                flag("top", True),
                flag("bottom", True),
                segments=48,
            )
        if geom.type == "Extrusion":
            return vg.extrusion(
                _pairs(g("crossSection", vg.DEFAULT_CROSS_SECTION), 2),
                _pairs(g("spine", ((0, 0, 0), (0, 1, 0))), 3),
                _pairs(g("scale", (1, 1)), 2),
                _pairs(g("orientation", (0, 0, 1, 0)), 4),
                flag("beginCap", True),
                flag("endCap", True),
                flag("ccw", True),
                flag("convex", True),
                crease,
                flag("solid", True),
            )
        return _elevation_grid(geom, ctx, crease)
    except DurerError as e:
        raise ctx.error(geom, str(e)) from None


def _elevation_grid(geom, ctx, crease):
    def table(key, field, width):
        node = geom.node(key)
        return None if node is None else _pairs(node.floats(field, ()), width)

    dims = [vector(geom, k, (0,), 1, ctx)[0] for k in ("xDimension", "zDimension")]
    if any(d != int(d) for d in dims):
        raise ctx.error(geom, f"xDimension and zDimension must be whole numbers, got {dims}")
    return vg.elevation_grid(
        geom.floats("height", ()),
        int(dims[0]),
        int(dims[1]),
        float(vector(geom, "xSpacing", (1,), 1, ctx)[0]),
        float(vector(geom, "zSpacing", (1,), 1, ctx)[0]),
        geom.flag("ccw", True),
        crease,
        color=table("color", "color", 3),
        color_per_vertex=geom.flag("colorPerVertex", True),
        normal=table("normal", "vector", 3),
        normal_per_vertex=geom.flag("normalPerVertex", True),
        tex_coord=table("texCoord", "point", 2),
    )


def line_or_point_set(geom: VrmlNode, ctx: Context):
    """The LineSet of an IndexedLineSet or the PointCloud of a PointSet (colours linear), or
    None when it has no points."""
    coord = geom.node("coord")
    points = _pairs(coord.floats("point", ()), 3) if coord is not None else np.zeros((0, 3))
    if not np.all(np.isfinite(points)):
        raise ctx.error(coord, "a point is not finite")
    color = geom.node("color")
    table = linear_color(_pairs(color.floats("color", ()), 3)) if color is not None else None
    if not len(points):
        return None
    if geom.type == "PointSet":
        if table is not None and len(table) < len(points):
            raise ctx.error(geom, f"color has {len(table)} values for {len(points)} points")
        return PointCloud(points, colors=None if table is None else table[: len(points)])
    runs = _runs(_indices(geom, "coordIndex", ctx))
    corner = np.concatenate(runs) if runs else np.zeros(0, np.int64)
    if not len(corner):
        return None
    if corner.max() >= len(points):
        raise ctx.error(geom, f"coordIndex refers to point {int(corner.max())}, but there are {len(points)}")
    starts = np.cumsum([0] + [len(r) for r in runs])
    polylines = [np.arange(a, b) for a, b in itertools.pairwise(starts)]
    colors = per_line = None
    if table is not None:
        per_vertex = geom.flag("colorPerVertex", True)
        given = _indices(geom, "colorIndex", ctx)
        if per_vertex:
            idx = np.concatenate(_runs(given)) if len(given) else corner
            if len(idx) != len(corner):
                raise ctx.error(geom, f"colorIndex has {len(idx)} entries for {len(corner)} polyline vertices")
        else:
            idx = given[: len(runs)] if len(given) else np.arange(len(runs))
        if len(idx) < (len(corner) if per_vertex else len(runs)) or idx.max() >= len(table):
            raise ctx.error(geom, f"color has {len(table)} values; colorIndex or the polylines ask for more")
        colors, per_line = (table[idx], None) if per_vertex else (None, table[idx])
    return LineSet.from_polylines(points[corner], polylines, colors=colors, polyline_colors=per_line)


def _indices(geom, key, ctx):
    v = geom.floats(key, ())
    if np.any(v != np.round(v)):
        raise ctx.error(geom, f"{key} holds a non-integer")
    return v.astype(np.int64)


def _runs(index: np.ndarray) -> list:
    """The runs of a -1 separated index list (empty runs dropped)."""
    runs = (r[r >= 0] for r in np.split(index, np.flatnonzero(index < 0)))
    return [r for r in runs if len(r)]


def _pairs(values, width: int) -> np.ndarray:
    """A flat MF field's numbers as rows of ``width`` (a partial last row is dropped)."""
    v = np.asarray(values, np.float64).reshape(-1)
    return v[: len(v) // width * width].reshape(-1, width)

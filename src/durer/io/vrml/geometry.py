"""VRML97 geometry nodes as triangle meshes, and VRML's creaseAngle rule for normals.

ISO/IEC 14772-1:1997: Box (6.4), Cone (6.12), ElevationGrid (6.15), Cylinder (6.17),
Extrusion (6.18), Sphere (6.42), creaseAngle (4.6.3.5). Plain functions of field values already
taken out of the file (arrays, numbers, booleans); each returns a :class:`VrmlMesh` in the
node's local space, faces counter-clockwise seen from the front (the side the normals face:
outside for the solids), so ``ccw`` FALSE reverses them. Bad values raise DurerError naming
the field; the callers add the file and line.

The round solids turn about +Y. Column j of a side lies at phi = 2 pi j / segments from the
back, counter-clockwise seen from above: (x, z) = r (-sin phi, -cos phi), s = j / segments,
which puts the texture seam at the back (-Z) as 6.12, 6.17 and 6.42 ask; t runs up.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from durer.errors import DurerError
from durer.geometry import primitives
from durer.geometry.normals import VERTEX_NORMAL_FALLBACK, face_cross, normalize_rows
from durer.geometry.primitives import check_count, check_positive
from durer.io._corners import split_corners
from durer.io._polygon import triangulate_polygons
from durer.math.quat_ops import quat_from_axis_angle, quat_to_matrix

__all__ = [
    "DEFAULT_CROSS_SECTION",
    "CreaseNormals",
    "VrmlMesh",
    "box",
    "cone",
    "crease_normals",
    "cylinder",
    "elevation_grid",
    "extrusion",
    "sphere",
]

#: Extrusion's default crossSection: the square of side 2, counter-clockwise about +Y.
DEFAULT_CROSS_SECTION = ((1, 1), (1, -1), (-1, -1), (-1, 1), (1, 1))


class VrmlMesh(NamedTuple):
    """A triangle mesh in a node's local space."""

    positions: np.ndarray  # (n, 3) float64
    faces: np.ndarray  # (m, 3) int64, counter-clockwise seen from the front
    normals: np.ndarray | None  # (n, 3) float64 unit vectors
    uvs: np.ndarray | None  # (n, 2) float64 texture coordinates (s, t)
    colors: np.ndarray | None = None  # (n, 3) float64, an ElevationGrid's color field


class CreaseNormals(NamedTuple):
    """The vertices :func:`crease_normals` makes: originals copied where normals differ."""

    positions: np.ndarray  # (n', 3) float64, positions[source]
    faces: np.ndarray  # (m, 3) int64 into the new vertices: the same faces, in order
    normals: np.ndarray  # (n', 3) float64 unit vectors
    source: np.ndarray  # (n',) int64 original vertex of each new vertex


def _empty(colors=False) -> VrmlMesh:
    return VrmlMesh(
        np.zeros((0, 3)),
        np.zeros((0, 3), np.int64),
        np.zeros((0, 3)),
        np.zeros((0, 2)),
        np.zeros((0, 3)) if colors else None,
    )


def _array(value, width, name) -> np.ndarray:
    """(k, width) float64 of a field's values, flat or in rows; raises unless finite numbers."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise DurerError(f"{name} must hold numbers") from None
    if a.ndim <= 1 and a.size % width == 0:
        a = a.reshape(-1, width)
    if a.ndim != 2 or a.shape[1] != width:
        raise DurerError(f"{name} needs {width} numbers per value, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise DurerError(f"{name} holds a value that is not finite")
    return a


# --- creaseAngle ------------------------------------------------------------------------------
def _corner_angles(p, f) -> np.ndarray:
    """(m, 3) interior angle of each triangle at each of its corners, radians."""
    t = p[f]
    e1, e2 = np.roll(t, -1, axis=1) - t, np.roll(t, 1, axis=1) - t
    return np.arctan2(np.linalg.norm(np.cross(e1, e2), axis=2), np.einsum("mki,mki->mk", e1, e2))


def _sum_by(index, values, n) -> np.ndarray:
    return np.stack([np.bincount(index, values[:, a], n) for a in range(3)], axis=1)


def _within(wv, unit, weighted, cos_limit, budget=1 << 22) -> np.ndarray:
    """(w, 3) per wedge a: the sum of ``weighted[b]`` over the wedges b at a's vertex whose
    ``unit`` normal is within the limit of a's (a itself always), in blocks of ~budget pairs."""
    deg = np.bincount(wv)
    size, first = deg[wv], (np.cumsum(deg) - deg)[wv]  # wedges are sorted by vertex
    ends = np.cumsum(size)
    cuts = np.searchsorted(ends, np.arange(budget, ends[-1], budget))
    bounds = np.unique(np.concatenate([[0], cuts, [len(wv)]]))
    acc = np.zeros_like(weighted)
    for lo, hi in zip(bounds[:-1].tolist(), bounds[1:].tolist()):
        s = size[lo:hi]
        a = np.repeat(np.arange(lo, hi), s)
        b = np.repeat(first[lo:hi] - (np.cumsum(s) - s), s) + np.arange(len(a))
        keep = (a == b) | (np.einsum("ij,ij->i", unit[a], unit[b]) > cos_limit)
        # b ascending for every a: equal neighbour sets sum in the same order, to equal bits
        acc[lo:hi] = _sum_by(a[keep] - lo, weighted[b[keep]], hi - lo)
    return acc


def crease_normals(positions, faces, face_polygon=None, crease_angle=0.0) -> CreaseNormals:
    """Per-vertex normals by VRML's creaseAngle rule (4.6.3.5), splitting vertices as needed.

    The normal a face gets at a vertex averages the normals of the faces around that vertex
    whose normal is within ``crease_angle`` of its own (the angle strictly less), weighted by
    each face's angle at the vertex; corners of a vertex that end with the same normal share a
    new vertex.  crease_angle 0 gives flat faces, >= pi one smooth normal per vertex.

    positions : (n, 3) float64.  faces : (m, 3) int, counter-clockwise seen from the front.
    face_polygon : (m,) int polygon of each triangle, or None (each triangle its own): the
        triangles of a polygon share its normal (their summed cross products) and never
        crease against each other.  crease_angle : radians >= 0.
    Vertices no face uses are dropped; a polygon of zero area counts for nothing.
    """
    p = _array(positions, 3, "positions")
    f = np.asarray(faces).reshape(-1, 3).astype(np.int64)
    if len(f) and (f.min() < 0 or f.max() >= len(p)):
        raise DurerError(f"faces refer to vertices outside [0, {len(p)})")
    poly = np.arange(len(f)) if face_polygon is None else np.asarray(face_polygon).astype(np.int64)
    if poly.shape != (len(f),):
        raise DurerError(f"face_polygon must have shape ({len(f)},), got {poly.shape}")
    limit = float(crease_angle)
    if not limit >= 0:
        raise DurerError(f"crease_angle must be >= 0 radians, got {crease_angle!r}")
    if len(f) == 0:
        return CreaseNormals(np.zeros((0, 3)), f, np.zeros((0, 3)), np.zeros(0, np.int64))
    _, poly = np.unique(poly, return_inverse=True)  # dense ids keep the wedge key small
    n_poly = int(poly.max()) + 1
    unit = normalize_rows(_sum_by(poly.reshape(-1), face_cross(p, f), n_poly))
    # a wedge: the corners of one polygon at one vertex, weighted by the polygon's angle there
    key, wedge = np.unique(f.reshape(-1) * n_poly + np.repeat(poly, 3), return_inverse=True)
    wv, wp = key // n_poly, key % n_poly
    weight = np.bincount(wedge.reshape(-1), _corner_angles(p, f).reshape(-1), len(key))
    weighted = unit[wp] * weight[:, None]
    if limit >= np.pi:
        acc = _sum_by(wv, weighted, int(wv.max()) + 1)[wv]
    elif limit == 0:
        acc = unit[wp]
    else:
        acc = _within(wv, unit[wp], weighted, np.cos(limit))
    acc = np.where(np.any(acc != 0, axis=1)[:, None], acc, unit[wp])  # nothing summed: own
    normals = normalize_rows(acc, fallback=VERTEX_NORMAL_FALLBACK)
    # corners whose normals agree to rounding (coplanar faces at crease 0) share a vertex
    rows = np.column_stack([wv, (np.round(normals, 12) + 0.0).view(np.int64)])
    _, first, vertex = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    new_faces = vertex.reshape(-1)[wedge.reshape(-1)].reshape(-1, 3)
    return CreaseNormals(p[wv[first]], new_faces, normals[first], wv[first])


def _finish(
    positions,
    faces,
    polygon,
    crease_angle,
    uvs,
    normal=None,
    normal_per_polygon=False,
    color=None,
    color_per_polygon=False,
) -> VrmlMesh:
    """VrmlMesh of ``faces`` (m, 3) into ``positions`` (n, 3), a vertex split wherever its
    corners get different normals or per-polygon values.  uvs : (n, 2).  normal, color :
    tables per position, or per polygon; no normal table: the creaseAngle rule, on positions
    welded by exact equality (a closed cross-section's seam, a cap's rim)."""
    polygon_of_corner = np.repeat(polygon, 3)
    if normal is None:
        welded, weld = np.unique(positions, axis=0, return_inverse=True)
        made = crease_normals(welded, weld.reshape(-1)[faces], polygon, crease_angle)
        normal, normal_at = made.normals, made.faces.reshape(-1)
    else:
        normal = normalize_rows(normal, fallback=VERTEX_NORMAL_FALLBACK)
        normal_at = polygon_of_corner if normal_per_polygon else None
    color_at = polygon_of_corner if color is not None and color_per_polygon else None
    sources = [(normal, normal_at), (color, color_at)]
    corner_v, vpos, vattr = split_corners(len(positions), faces.reshape(-1), [i for _, i in sources if i is not None])
    got = iter(vattr)
    values = [None if t is None else t[vpos if i is None else next(got)] for t, i in sources]
    return VrmlMesh(positions[vpos], corner_v.reshape(-1, 3).astype(np.int64), values[0], uvs[vpos], values[1])


# --- Extrusion (6.18) -------------------------------------------------------------------------
def _y_to(v) -> np.ndarray:
    """(3, 3) shortest rotation taking +Y to the unit vector v (half a turn about X for -Y)."""
    axis = np.array([v[2], 0.0, -v[0]])  # +Y x v
    if np.linalg.norm(axis) <= 1e-12:
        return np.eye(3) if v[1] > 0 else np.diag([1.0, -1.0, -1.0])
    return quat_to_matrix(quat_from_axis_angle(axis, np.arccos(np.clip(v[1], -1.0, 1.0))))


def _unit(v) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _scp(spine) -> np.ndarray:
    """(s, 3, 3) spine-aligned cross-section plane of each spine point: columns X, Y, Z.

    6.18's rules: Y along spine[i+1] - spine[i-1] (the end segments at an open spine's ends,
    spine[1] - spine[n-2] at both ends of a closed one), Z = (spine[i+1] - spine[i]) x
    (spine[i-1] - spine[i]) (an open spine's ends copy their neighbour's), an undefined Z the
    previous point's (the first defined one before it), Z flipped where it turns against the
    previous Z, X = Y x Z; a wholly collinear spine turns +Y onto its direction; coincident
    points share one SCP.
    """
    extent = max(float(np.ptp(spine, axis=0).max()), np.finfo(np.float64).tiny)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(spine, axis=0), axis=1) > 1e-12 * extent])
    u, idx = spine[keep], np.cumsum(keep) - 1
    n = len(u)
    if n == 1:
        return np.tile(np.eye(3), (len(spine), 1, 1))
    closed = n > 3 and np.linalg.norm(u[-1] - u[0]) <= 1e-12 * extent
    y, z = np.empty((n, 3)), np.zeros((n, 3))
    y[1:-1] = u[2:] - u[:-2]
    z[1:-1] = np.cross(u[2:] - u[1:-1], u[:-2] - u[1:-1])
    if closed:
        y[0] = y[-1] = u[1] - u[-2]
        z[0] = z[-1] = np.cross(u[1] - u[0], u[-2] - u[0])
    else:
        y[0], y[-1] = u[1] - u[0], u[-1] - u[-2]
        z[0], z[-1] = z[min(1, n - 1)], z[max(n - 2, 0)]
    back = np.concatenate([u[1:2] - u[:1], np.diff(u, axis=0)])  # a spine folding back on itself
    y = np.where(np.linalg.norm(y, axis=1, keepdims=True) > 1e-12 * extent, y, back)
    defined = np.linalg.norm(z, axis=1) > 1e-12 * extent * extent
    if not defined.any():  # the entire spine is collinear
        return np.tile(_y_to(_unit(u[1] - u[0])), (len(spine), 1, 1))
    last = np.maximum.accumulate(np.where(defined, np.arange(n), -1))
    z = z[np.where(last < 0, np.argmax(defined), last)]
    turn = np.einsum("ij,ij->i", z[1:], z[:-1]) < 0
    z = z * np.cumprod(np.concatenate([[1.0], np.where(turn, -1.0, 1.0)]))[:, None]
    if closed:
        z[-1] = z[0]
    y = _unit(y)
    z = _unit(z - np.einsum("ij,ij->i", z, y)[:, None] * y)
    return np.stack([np.cross(y, z), y, z], axis=-1)[idx]


def _per_spine(value, width, s, name) -> np.ndarray:
    a = _array(value, width, name)
    if len(a) == 1:
        return np.repeat(a, s, axis=0)
    if len(a) < s:
        raise DurerError(f"{name} has {len(a)} values for {s} spine points (1, or at least {s})")
    return a[:s]


def _rotations(orientation) -> np.ndarray:
    """(s, 3, 3) matrices of SFRotations (axis x y z, angle radians); a zero axis: identity."""
    axis, angle = orientation[:, :3].copy(), orientation[:, 3].copy()
    none = np.linalg.norm(axis, axis=1) == 0
    axis[none], angle[none] = (0.0, 0.0, 1.0), 0.0
    return quat_to_matrix(quat_from_axis_angle(axis, angle))


def _arc(points) -> np.ndarray:
    """(k,) cumulative length along a polyline, from 0 to 1 (evenly spaced if it has none)."""
    d = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return d / d[-1] if d[-1] > 0 else np.linspace(0.0, 1.0, len(points))


def _cap_triangles(cs) -> np.ndarray:
    """(c - 2, 3) triangles of the cap polygon ``cs`` (c, 2), in its winding; ear clipping
    whenever it is concave (files leave convex TRUE on concave cross-sections)."""
    flat = np.stack([cs[:, 0], np.zeros(len(cs)), cs[:, 1]], axis=1)
    return triangulate_polygons(np.array([len(cs)]), flat)[0]


def extrusion(
    cross_section=DEFAULT_CROSS_SECTION,
    spine=((0, 0, 0), (0, 1, 0)),
    scale=((1, 1),),
    orientation=((0, 0, 1, 0),),
    begin_cap=True,
    end_cap=True,
    ccw=True,
    convex=True,
    crease_angle=0.0,
    solid=True,
) -> VrmlMesh:
    """An Extrusion node (6.18) as triangles, with normals by ``crease_angle``.

    cross_section : (k, 2) float64 (x, z) in the cross-section plane.  spine : (s, 3).
    scale : (1 or >= s, 2) (x, z) factors >= 0.  orientation : (1 or >= s, 4) axis-angle
    rotations applied within each spine point's SCP (see :func:`_scp`).  Point j at spine i:
    spine[i] + SCP_i R_i (scale_x x_j, 0, scale_z z_j).  Faces: the quads (i, j), (i, j + 1),
    (i + 1, j + 1), (i + 1, j), so a cross-section counter-clockwise about the spine's
    direction faces out; the end cap faces along the spine, the begin cap against it, each
    the cross-section (its closing point dropped), ear-clipped where concave whatever
    ``convex`` says.  uvs: s by length along the cross-section, t by length along the spine;
    on the caps (x, z) less the box's minimum, over its larger side.  ``solid`` (culling)
    changes no geometry.  Fewer than 2 points in either curve: an empty mesh.
    """
    cs, sp = _array(cross_section, 2, "crossSection"), _array(spine, 3, "spine")
    k, s = len(cs), len(sp)
    if k < 2 or s < 2:
        return _empty()
    sc = _per_spine(scale, 2, s, "scale")
    if np.any(sc < 0):
        bad = sc[np.any(sc < 0, axis=1)][0]
        raise DurerError(f"scale must not be negative, got {bad.tolist()}")
    frame = _scp(sp) @ _rotations(_per_spine(orientation, 4, s, "orientation"))
    local = np.stack([sc[:, :1] * cs[:, 0], np.zeros((s, k)), sc[:, 1:] * cs[:, 1]], axis=-1)
    rings = np.einsum("sij,skj->ski", frame, local) + sp[:, None]
    grid_s, grid_t = np.meshgrid(_arc(cs), _arc(sp))
    j, i = np.meshgrid(np.arange(k - 1), np.arange(s - 1))
    v = (i * k + j).reshape(-1)
    quads = np.stack([v, v + 1, v + k + 1, v + k], axis=1)
    positions, uvs = [rings.reshape(-1, 3)], [np.stack([grid_s, grid_t], -1).reshape(-1, 2)]
    faces = [quads[:, [0, 1, 2, 0, 2, 3]].reshape(-1, 3)]
    polygon = [np.repeat(np.arange(len(v)), 2)]
    extent = max(float(np.ptp(cs, axis=0).max()), np.finfo(np.float64).tiny)
    c = k - 1 if k > 2 and np.linalg.norm(cs[-1] - cs[0]) <= 1e-12 * extent else k
    caps = [(i, flip) for i, flip, on in ((0, True, begin_cap), (s - 1, False, end_cap)) if on]
    if c >= 3 and caps:
        tris, cap_uv = _cap_triangles(cs[:c]), (cs[:c] - cs[:c].min(axis=0)) / extent
        for at, flip in caps:
            faces.append((tris[:, ::-1] if flip else tris) + sum(len(p) for p in positions))
            polygon.append(np.full(len(tris), len(v) + len(polygon) - 1))
            positions.append(rings[at, :c])
            uvs.append(cap_uv)
    faces = np.concatenate(faces)
    return _finish(
        np.concatenate(positions),
        faces if ccw else faces[:, ::-1],
        np.concatenate(polygon),
        crease_angle,
        np.concatenate(uvs),
    )


# --- ElevationGrid (6.15) ---------------------------------------------------------------------
def _table(value, width, per_vertex, xd, zd, name):
    """(rows, width) values of a color / normal / texCoord field: at least one per vertex, or
    per quad; None stays None."""
    if value is None:
        return None
    a = _array(value, width, name)
    need = xd * zd if per_vertex else (xd - 1) * (zd - 1)
    if len(a) < need:
        what = "vertex" if per_vertex else "quad"
        raise DurerError(f"{name} has {len(a)} values for {need} grid {what}s")
    return a[:need]


def elevation_grid(
    height,
    x_dimension,
    z_dimension,
    x_spacing=1.0,
    z_spacing=1.0,
    ccw=True,
    crease_angle=0.0,
    color=None,
    color_per_vertex=True,
    normal=None,
    normal_per_vertex=True,
    tex_coord=None,
) -> VrmlMesh:
    """An ElevationGrid node (6.15) as triangles.

    height : (x_dimension * z_dimension,) float64; vertex (i, j) at (x_spacing i,
    height[i + j x_dimension], z_spacing j).  Quad (i, j) is (i, j), (i, j + 1), (i + 1, j + 1),
    (i + 1, j): counter-clockwise seen from above, so normals point up (+Y) for ccw TRUE; it
    is split along (i, j)-(i + 1, j + 1).  color (rows, 3), normal (rows, 3): per vertex
    (i + j x_dimension) or per quad (i + j (x_dimension - 1)); no normal: by ``crease_angle``.
    tex_coord (x_dimension z_dimension, 2); by default s = i / (x_dimension - 1),
    t = j / (z_dimension - 1).  Extra values are ignored; fewer than 2 points a side: empty.
    """
    xd, zd = check_count("xDimension", x_dimension, 0), check_count("zDimension", z_dimension, 0)
    xs, zs = check_positive("xSpacing", x_spacing), check_positive("zSpacing", z_spacing)
    h = _array(height, 1, "height")[:, 0]
    if len(h) < xd * zd:
        raise DurerError(f"height has {len(h)} values for xDimension x zDimension = {xd * zd}")
    if xd < 2 or zd < 2:
        return _empty(colors=color is not None)
    i, j = (a.reshape(-1) for a in np.meshgrid(np.arange(xd), np.arange(zd)))
    positions = np.stack([xs * i, h[: xd * zd], zs * j], axis=1)
    uvs = _table(tex_coord, 2, True, xd, zd, "texCoord")
    if uvs is None:
        uvs = np.stack([i / (xd - 1), j / (zd - 1)], axis=1)
    qi, qj = (a.reshape(-1) for a in np.meshgrid(np.arange(xd - 1), np.arange(zd - 1)))
    a = qi + qj * xd
    quads = np.stack([a, a + xd, a + xd + 1, a + 1], axis=1)
    faces = quads[:, [0, 1, 2, 0, 2, 3]].reshape(-1, 3)
    return _finish(
        positions,
        faces if ccw else faces[:, ::-1],
        np.repeat(np.arange(len(a)), 2),
        crease_angle,
        uvs,
        normal=_table(normal, 3, normal_per_vertex, xd, zd, "normal"),
        normal_per_polygon=not normal_per_vertex,
        color=_table(color, 3, color_per_vertex, xd, zd, "color"),
        color_per_polygon=not color_per_vertex,
    )


# --- Box, Cone, Cylinder, Sphere (6.4, 6.12, 6.17, 6.42) --------------------------------------
def _around(turns):
    """(-sin phi, -cos phi) at phi = 2 pi turns: the outward horizontal direction that far
    round from the back; exact at quarter turns, so the seam's last column is its first."""
    phi = 2.0 * np.pi * turns
    dx, dz = -np.sin(phi), -np.cos(phi)
    quarter = 4.0 * turns == np.round(4.0 * turns)
    q = np.round(4.0 * turns[quarter]).astype(int) % 4
    dx[quarter] = np.array([0.0, -1.0, 0.0, 1.0])[q]
    dz[quarter] = np.array([-1.0, 0.0, 1.0, 0.0])[q]
    return dx, dz


def _lathe(rho, y, n_rho, n_y, t, k):
    """(positions, normals, uvs, faces) of a profile turned about +Y, its rows top to bottom.

    rho, y : (r,) radius and height of the profile's points; n_rho, n_y : (r,) their outward
    normal in the (rho, y) plane; t : (r,) texture t.  A row of radius 0 (a pole, an apex) has
    a vertex per column gap, at its middle, with that s and normal direction.
    """
    rows, start = [], [0]
    for r in range(len(rho)):
        pole = rho[r] == 0
        s = (np.arange(k) + 0.5) / k if pole else np.arange(k + 1) / k
        dx, dz = _around(s)
        one = np.ones_like(s)
        rows.append(
            (
                np.stack([rho[r] * dx, y[r] * one, rho[r] * dz], 1),
                np.stack([n_rho[r] * dx, n_y[r] * one, n_rho[r] * dz], 1),
                np.stack([s, t[r] * one], 1),
            )
        )
        start.append(start[-1] + len(s))
    j, faces = np.arange(k), []
    for r in range(len(rho) - 1):
        a, b = start[r] + j, start[r + 1] + j
        if rho[r] == 0:
            faces.append(np.stack([a, b, b + 1], 1))
        elif rho[r + 1] == 0:
            faces.append(np.stack([a, b, a + 1], 1))
        else:
            faces += [np.stack([a, b, b + 1], 1), np.stack([a, b + 1, a + 1], 1)]
    return (*(np.concatenate(c) for c in zip(*rows)), np.concatenate(faces))


def _disc(radius, y, up, k):
    """(positions, normals, uvs, faces) of a cap: centre and ring, facing +Y if ``up``; the
    texture square cut to the circle, upright with the top tilted to +Z (up) or -Z (down)."""
    dx, dz = _around(np.arange(k) / k)
    ring = np.stack([radius * dx, np.full(k, y), radius * dz], 1)
    positions = np.concatenate([[[0.0, y, 0.0]], ring])
    uvs = 0.5 + 0.5 * np.stack([positions[:, 0], positions[:, 2] * (-1 if up else 1)], 1) / radius
    j = np.arange(k)
    order = [np.zeros(k, int), 1 + j, 1 + (j + 1) % k]
    faces = np.stack(order if up else order[::-1], 1)
    return positions, np.tile([0.0, 1.0 if up else -1.0, 0.0], (k + 1, 1)), uvs, faces


def _join(parts) -> VrmlMesh:
    """One VrmlMesh of (positions, normals, uvs, faces) parts whose faces index their own part."""
    if not parts:
        return _empty()
    offsets = np.cumsum([0] + [len(p[0]) for p in parts])
    positions, normals, uvs = (np.concatenate([p[c] for p in parts]) for c in range(3))
    faces = np.concatenate([p[3] + o for p, o in zip(parts, offsets)]).astype(np.int64)
    return VrmlMesh(positions, faces, normals, uvs)


def box(size=(2.0, 2.0, 2.0)) -> VrmlMesh:
    """A Box node (6.4): 24 vertices, 12 triangles; each side maps the whole texture, upright
    seen from outside (the top with -Z up, the bottom with +Z up).  size : (3,) > 0."""
    m = primitives.box(size)
    return VrmlMesh(np.array(m.vertices), np.array(m.faces, np.int64), np.array(m.normals), np.array(m.uvs))


def cone(bottom_radius=1.0, height=2.0, side=True, bottom=True, segments=32) -> VrmlMesh:
    """A Cone node (6.12): apex (0, height/2, 0), base at y = -height/2 facing -Y.

    The side (``segments`` triangles, smooth normals; one apex vertex per triangle with the
    normal at its middle angle) and the bottom (a fan of ``segments`` from its centre) each
    only when asked.
    """
    r, h = check_positive("bottomRadius", bottom_radius), check_positive("height", height)
    k = check_count("segments", segments, 3)
    slope = np.hypot(h, r)  # the side's outward normal is (h, r) / slope in the (rho, y) plane
    parts = []
    if side:
        parts.append(_lathe([0.0, r], [h / 2, -h / 2], [h / slope] * 2, [r / slope] * 2, [1.0, 0.0], k))
    if bottom:
        parts.append(_disc(r, -h / 2, False, k))
    return _join(parts)


def cylinder(radius=1.0, height=2.0, side=True, top=True, bottom=True, segments=32) -> VrmlMesh:
    """A Cylinder node (6.17) from y = -height/2 to height/2: the side (2 ``segments``
    triangles, radial normals), the top and bottom (fans of ``segments``), each when asked."""
    r, h = check_positive("radius", radius), check_positive("height", height)
    k = check_count("segments", segments, 3)
    parts = []
    if side:
        parts.append(_lathe([r, r], [h / 2, -h / 2], [1.0, 1.0], [0.0, 0.0], [1.0, 0.0], k))
    if top:
        parts.append(_disc(r, h / 2, True, k))
    if bottom:
        parts.append(_disc(r, -h / 2, False, k))
    return _join(parts)


def sphere(radius=1.0, segments=32, rings=16) -> VrmlMesh:
    """A Sphere node (6.42): ``segments`` columns, ``rings`` bands from pole to pole,
    2 segments (rings - 1) triangles, radial normals, t from 0 (-Y) to 1 (+Y)."""
    r = check_positive("radius", radius)
    k, n = check_count("segments", segments, 3), check_count("rings", rings, 2)
    theta = np.pi * np.arange(n + 1) / n
    rho, y = np.sin(theta), np.cos(theta)
    rho[[0, -1]] = 0.0  # the poles exactly on the axis
    y[[0, -1]] = 1.0, -1.0
    positions, normals, uvs, faces = _lathe(r * rho, r * y, rho, y, 1.0 - theta / np.pi, k)
    return VrmlMesh(positions, faces.astype(np.int64), normals, uvs)

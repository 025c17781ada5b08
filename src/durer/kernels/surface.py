"""What a ray hits in a RenderScene and the surface there: the closest hit over the BVH and the
analytic shapes, the opaque shadow test, and the hit's normals, uv, colour and material.

New rays start off the surface on the side they travel to, so they do not hit it again, by an
offset along the geometric normal scaled to the magnitude of the numbers the hit point was
computed from (Waechter and Binder 2019, "A Fast and Robust Method for Avoiding
Self-Intersection", Ray Tracing Gems ch. 6): :func:`hit_point` recomputes a triangle's hit
from its barycentrics (its rounding error then scales with the corners' coordinates, not with
the ray's length) and :func:`lift` offsets it. One scale for the point rather than one per
coordinate: float64 leaves 2^8 ulps of margin either way. A ray that goes on through a
triangle instead ignores that triangle (see closest_hit).

Textures are filtered by the ray's footprint (:func:`surface_at`'s ``foot``): the offsets
across the ray of one pixel step in x and in y, carried onto the surface's plane, give the
uv derivatives of the rasterizer (durer.kernels.texture.footprint_duv) and so its level of
detail, on triangles and on every analytic shape.
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import inline, njit
from durer.kernels.intersect import (
    CULL_BACK,
    CULL_NONE,
    MISS,
    NO_RING,
    bvh_first,
    bvh_occluded,
    outside_sphere,
    ray_shape,
    ray_sphere,
    shape_normal_uv,
)
from durer.kernels.layout import (
    FILTER_TRILINEAR,
    M_CHECKER_COLOR,
    M_CHECKER_SCALE,
    M_COLOR,
    M_DIFFUSE_TEX,
    M_FILTER,
    M_NORMAL_TEX,
    M_OPACITY,
    SHAPE_SPHERE,
)
from durer.kernels.records import Surface
from durer.kernels.scalar import checker_odd
from durer.kernels.texture import footprint_duv, material_normal, material_texture

__all__ = [
    "FAST_AXES",
    "FAST_COLUMNS",
    "FAST_CULLABLE",
    "FAST_EXTENT",
    "FAST_GENERAL",
    "FAST_PLANE",
    "FAST_SPHERE",
    "NO_FOOT",
    "NO_SKIP",
    "NO_SKIPS",
]


# Shapes placed by a similarity (a round sphere) or planes are intersected in world space from
# shape_fast (s, FAST_COLUMNS) rows: column 0 the mode, FAST_SPHERE (1-3 centre, 4 radius^2,
# 5 1 / radius), FAST_PLANE (1-3 unit normal, 4 offset n.p) or FAST_GENERAL (the general path
# maps the ray into object space, behind a bounding-ball test); columns FAST_EXTENT.. + 3 a
# plane's bounds in object space (x_lo, x_hi, z_lo, z_hi: the square the rasterizer draws),
# FAST_AXES.. + 7 rows 0 and 2 of its object_from_world (object x and z of a world point, kept
# beside the rest so that the bounds test reads one row); column FAST_CULLABLE 1 where
# back-face culling applies (a single-sided material).
FAST_GENERAL, FAST_SPHERE, FAST_PLANE = 0.0, 1.0, 2.0
FAST_EXTENT, FAST_CULLABLE, FAST_AXES, FAST_COLUMNS = 6, 10, 11, 19
REL_OFFSET = 2.0 ** -44  # 2^8 ulps of float64: a new ray's offset, per unit of magnitude
SAME_SPOT = 2.0 ** -30  # a hit this near (per unit of magnitude) where a ray crossed: that spot
NO_FOOT = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)  # no footprint: the finest texture level


@inline
def _shape_t(shp, s, ox, oy, oz, dx, dy, dz, t_min, t_max):
    """t of the ray's hit with shape s in (t_min, t_max), or MISS."""
    fast, bound = shp.fast, shp.bound
    mode = fast[s, 0]
    t = MISS
    if mode == FAST_SPHERE:
        t = ray_sphere(ox - fast[s, 1], oy - fast[s, 2], oz - fast[s, 3], dx, dy, dz, t_min,
                       t_max, fast[s, 4])
    elif mode == FAST_PLANE:
        den = fast[s, 1] * dx + fast[s, 2] * dy + fast[s, 3] * dz
        if den != 0.0:
            tp = (fast[s, 4] - (fast[s, 1] * ox + fast[s, 2] * oy + fast[s, 3] * oz)) / den
            if tp > t_min and tp < t_max and _on_square(fast, s, ox + tp * dx, oy + tp * dy,
                                                        oz + tp * dz):
                t = tp
    elif not outside_sphere(bound[s, 0], bound[s, 1], bound[s, 2], bound[s, 3], ox, oy, oz, dx,
                            dy, dz, t_max):
        t = ray_shape(shp.kind[s], shp.inv, s, ox, oy, oz, dx, dy, dz, t_min, t_max)
    return t


@inline
def _on_square(fast, s, px, py, pz):
    """Whether world point p of plane s lies on the square that stands for it (object x, z)."""
    a = FAST_AXES
    x = fast[s, a] * px + fast[s, a + 1] * py + fast[s, a + 2] * pz + fast[s, a + 3]
    z = fast[s, a + 4] * px + fast[s, a + 5] * py + fast[s, a + 6] * pz + fast[s, a + 7]
    e = FAST_EXTENT
    return fast[s, e] <= x <= fast[s, e + 1] and fast[s, e + 2] <= z <= fast[s, e + 3]


@inline
def _shape_culled(shp, s, ox, oy, oz, dx, dy, dz, t, cull):
    """Whether the hit at t of shape s is culled (see durer.kernels.intersect): its outward
    normal there faces along the ray (a back face) or against it (a front face)."""
    fast = shp.fast
    if fast[s, FAST_CULLABLE] == 0.0:
        return False
    if fast[s, 0] == FAST_PLANE:
        nx, ny, nz = fast[s, 1], fast[s, 2], fast[s, 3]
    elif fast[s, 0] == FAST_SPHERE:  # the normal's direction: from the centre to the hit
        nx, ny, nz = ox + t * dx - fast[s, 1], oy + t * dy - fast[s, 2], oz + t * dz - fast[s, 3]
    else:
        n = shape_normal_uv(shp.kind[s], shp.inv, s, ox + t * dx, oy + t * dy, oz + t * dz, False)
        nx, ny, nz = n[0], n[1], n[2]
    facing = nx * dx + ny * dy + nz * dz
    return facing >= 0.0 if cull == CULL_BACK else facing <= 0.0


@njit
def _unculled_shapes(shp, ox, oy, oz, dx, dy, dz, t_max, t, hit, cull):
    """The loop over the shapes of closest_hit again, from the triangle hit (t, and hit: its
    kind, id, key), each shape's culled hits passed over (a culled front or back gives way to
    the shape's next hit): a call of its own for the rare camera ray whose nearest shape hit
    is culled, which keeps the common loop as short as without culling."""
    kind, ident, key = hit
    for s in range(shp.kind.shape[0]):
        ts = _shape_t(shp, s, ox, oy, oz, dx, dy, dz, 0.0, min(t, t_max))
        if ts < t and _shape_culled(shp, s, ox, oy, oz, dx, dy, dz, ts, cull):
            ts = _shape_t(shp, s, ox, oy, oz, dx, dy, dz, ts, min(t, t_max))  # its far side
            ts = MISS if ts < MISS and _shape_culled(shp, s, ox, oy, oz, dx, dy, dz, ts,
                                                     cull) else ts
        if ts < t:
            t, kind, ident, key = ts, 1, s, NO_SKIP
    return t, kind, ident, key


NO_SKIP = -1  # the key of no surface
NO_SKIPS = (NO_SKIP, NO_SKIP)


@inline
def closest_hit(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack, tstack, skip, cull=CULL_NONE,
             ring=NO_RING):
    """(t, kind, id, u, v, key): kind 0 a triangle (id its face), 1 a shape, -1 nothing
    (t = MISS); key: the packed index of the triangle hit, else NO_SKIP.

    The triangles whose keys are in ``skip`` (a pair: the last two a ray went on through,
    NO_SKIPS for none) are ignored: a ray going on through a flat triangle cannot meet it again.
    Nor does it stop at a triangle of the same object that it meets within SAME_SPOT x its
    origin's magnitude: that is the crossed face's neighbour, met through their shared edge
    (the diagonal of a translucent quad would be seen twice), and it is crossed too; a surface
    of another object there (a sheet lying on a floor) is met. A shape (a sphere, a box) can be
    crossed twice and is never skipped. cull: CULL_* of durer.kernels.intersect (camera rays);
    a culled shape hit gives way to the shape's next. ring: the corners of a face whose
    neighbours are ignored (see shadow_blocked)."""
    boxes, links, tri, sphere, prim = acc.boxes, acc.links, acc.tri, acc.sphere, acc.prim
    t, k, u, v = MISS, -1, 0.0, 0.0
    if tri.shape[0] > 0:  # a scene of analytic shapes only skips the call
        t, k, u, v = bvh_first(boxes, links, tri, sphere, bstack, tstack, ox, oy, oz, dx, dy,
                               dz, 0.0, t_max, skip[0], (skip[1], cull, acc.cullable, ring,
                                                          acc.corners))
        if k >= 0 and skip[0] >= 0 and _same_spot(acc, k, skip[0], t, ox, oy, oz):
            t, k, u, v = _past_the_spot(acc, ox, oy, oz, dx, dy, dz, t_max, bstack, tstack,
                                        (k, skip[0]), cull, ring)
    kind, ident, key = (0, prim[k], k) if k >= 0 else (-1, -1, NO_SKIP)
    t_tri, hit_tri = t, (kind, ident, key)
    for s in range(shp.kind.shape[0]):
        ts = _shape_t(shp, s, ox, oy, oz, dx, dy, dz, 0.0, min(t, t_max))
        if ts < t:
            t, kind, ident, key = ts, 1, s, NO_SKIP
    if kind == 1 and cull != CULL_NONE and _shape_culled(shp, ident, ox, oy, oz, dx, dy, dz, t,
                                                         cull):
        t, kind, ident, key = _unculled_shapes(shp, ox, oy, oz, dx, dy, dz, t_max, t_tri,
                                               hit_tri, cull)
    return t, kind, ident, u, v, key


@inline
def _same_spot(acc, k, crossed, t, ox, oy, oz):
    """Whether packed triangle k, hit at t, belongs to the object of the triangle ``crossed``
    that the ray went on through, within SAME_SPOT x its origin's magnitude."""
    prim, face_object = acc.prim, acc.face_object
    return (face_object[prim[k]] == face_object[prim[crossed]]
            and t < SAME_SPOT * max(abs(ox), abs(oy), abs(oz)))


@njit
def _past_the_spot(acc, ox, oy, oz, dx, dy, dz, t_max, bstack, tstack, skip, cull, ring):
    """The closest triangle hit past the neighbours of the crossed face met at the spot the
    ray crossed it (see closest_hit): a call of its own for a rare case (a ray through the edge
    or corner of faces it goes on through), which keeps the common path short."""
    t, k, u, v = MISS, -1, 0.0, 0.0
    for _ in range(4):  # a ray through a corner may meet a few such neighbours
        t, k, u, v = bvh_first(acc.boxes, acc.links, acc.tri, acc.sphere, bstack, tstack, ox,
                               oy, oz, dx, dy, dz, 0.0, t_max, skip[0],
                               (skip[1], cull, acc.cullable, ring, acc.corners))
        if not (k >= 0 and _same_spot(acc, k, skip[0], t, ox, oy, oz)):
            break
        skip = (k, skip[0])
    return t, k, u, v


@inline
def shadow_blocked(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack, skip, ring):
    """Whether anything lies on the ray before t_max (an opaque shadow test), the triangle
    whose key is ``skip`` (the one the ray leaves) aside, and with ring (3 vertex ids, or
    NO_RING) the triangles that share a corner with that face: around a smooth-shaded face
    they stand for the same smooth surface, which its shading normal says is lit."""
    hit = acc.tri.shape[0] > 0 and bvh_occluded(acc.boxes, acc.links, acc.tri, acc.sphere,
                                                bstack, ox, oy, oz, dx, dy, dz, 0.0, t_max,
                                                skip, ring, acc.corners)
    for s in range(shp.kind.shape[0]):
        hit = hit or _shape_t(shp, s, ox, oy, oz, dx, dy, dz, 0.0, t_max) < MISS
    return hit


@inline
def hit_point(acc, kind, key, bu, bv, ox, oy, oz, dx, dy, dz, t):
    """(p (3), magnitude): the hit point, and the magnitude of the numbers it was computed
    from, which bounds its rounding error. A triangle's point is v0 + u e1 + v e2 from its
    packed row (magnitude max over x, y, z of |v0| + |e1| + |e2|); a shape's is o + t d
    (magnitude |o| + t, d unit)."""
    if kind == 0:
        tri = acc.tri
        px = tri[key, 0] + bu * tri[key, 3] + bv * tri[key, 6]
        py = tri[key, 1] + bu * tri[key, 4] + bv * tri[key, 7]
        pz = tri[key, 2] + bu * tri[key, 5] + bv * tri[key, 8]
        mag = max(abs(tri[key, 0]) + abs(tri[key, 3]) + abs(tri[key, 6]),
                  abs(tri[key, 1]) + abs(tri[key, 4]) + abs(tri[key, 7]),
                  abs(tri[key, 2]) + abs(tri[key, 5]) + abs(tri[key, 8]))
        return px, py, pz, mag
    return (ox + t * dx, oy + t * dy, oz + t * dz,
            max(abs(ox), abs(oy), abs(oz)) + abs(t))


@inline
def lift(p, g, side, mag):
    """p moved off the surface of unit geometric normal g, to the side ``side`` (+1 or -1) of
    g, by REL_OFFSET x mag (Waechter and Binder's offset, scaled to the hit's magnitude)."""
    k = side * REL_OFFSET * mag
    return p[0] + k * g[0], p[1] + k * g[1], p[2] + k * g[2]


@inline
def surface_at(geo, shp, tab, kind, ident, bu, bv, px, py, pz, foot):
    """The :class:`~durer.kernels.records.Surface` at a hit of kind (0 a triangle, 1 a
    shape) and id ident, at barycentrics (bu, bv) or world point p.

    n is the interpolated (or analytic) unit normal, bent by a normal map; g the outward unit
    geometric normal; duv the uv derivatives of the footprint foot (a (3), b (3), d (3): see
    durer.kernels.texture.footprint_duv; NO_FOOT for none, or where the material does not
    filter trilinearly)."""
    materials = tab.materials
    duv = (0.0, 0.0, 0.0, 0.0)
    if kind == 1:
        m = shp.material[ident]
        fast, inv = shp.fast, shp.inv
        mode, need_uv = fast[ident, 0], _needs_uv(materials, m)
        if mode == FAST_PLANE:  # uv = (x, -z) in object space: two rows of object_from_world
            nx, ny, nz, u, v = fast[ident, 1], fast[ident, 2], fast[ident, 3], 0.0, 0.0
            if need_uv:
                q = ident
                u = inv[q, 0, 0] * px + inv[q, 0, 1] * py + inv[q, 0, 2] * pz + inv[q, 0, 3]
                v = -(inv[q, 2, 0] * px + inv[q, 2, 1] * py + inv[q, 2, 2] * pz + inv[q, 2, 3])
                if _filtered(materials, m, foot):
                    duv = footprint_duv(foot, (nx, ny, nz),
                                        (inv[q, 0, 0], inv[q, 0, 1], inv[q, 0, 2]),
                                        (-inv[q, 2, 0], -inv[q, 2, 1], -inv[q, 2, 2]))
        elif mode == FAST_SPHERE and not need_uv:
            k = fast[ident, 5]  # 1 / radius
            nx = (px - fast[ident, 1]) * k
            ny = (py - fast[ident, 2]) * k
            nz = (pz - fast[ident, 3]) * k
            u = v = 0.0
        else:
            nx, ny, nz, u, v = shape_normal_uv(shp.kind[ident], inv, ident, px, py, pz, need_uv)
            if need_uv and _filtered(materials, m, foot):
                tu, tv = _shape_uv_gradients(shp.kind[ident], inv, ident, px, py, pz)
                duv = footprint_duv(foot, (nx, ny, nz), tu, tv)
        n = (nx, ny, nz)  # int64 ids: both paths return one Surface type, whatever the dtypes
        return Surface(n, n, u, v, (1.0, 1.0, 1.0), np.int64(m), np.int64(shp.object[ident]),
                       duv)
    f = ident
    positions, normals, uvs, colors, faces = geo.positions, geo.normals, geo.uvs, geo.colors, \
        geo.faces
    a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
    w0, w1, w2 = 1.0 - bu - bv, bu, bv
    ax, ay, az = positions[a, 0], positions[a, 1], positions[a, 2]
    e1x, e1y, e1z = positions[b, 0] - ax, positions[b, 1] - ay, positions[b, 2] - az
    e2x, e2y, e2z = positions[c, 0] - ax, positions[c, 1] - ay, positions[c, 2] - az
    gx, gy, gz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
    g = 1.0 / math.sqrt(gx * gx + gy * gy + gz * gz)
    gx, gy, gz = gx * g, gy * g, gz * g
    nx = w0 * normals[a, 0] + w1 * normals[b, 0] + w2 * normals[c, 0]
    ny = w0 * normals[a, 1] + w1 * normals[b, 1] + w2 * normals[c, 1]
    nz = w0 * normals[a, 2] + w1 * normals[b, 2] + w2 * normals[c, 2]
    s = nx * nx + ny * ny + nz * nz
    if s > 1e-300:
        s = 1.0 / math.sqrt(s)
        nx, ny, nz = nx * s, ny * s, nz * s
    else:
        nx, ny, nz = gx, gy, gz
    u = w0 * uvs[a, 0] + w1 * uvs[b, 0] + w2 * uvs[c, 0]
    v = w0 * uvs[a, 1] + w1 * uvs[b, 1] + w2 * uvs[c, 1]
    m = geo.face_material[f]
    if _filtered(materials, m, foot):
        tu, tv = _uv_gradients(positions, uvs, faces, f)
        duv = footprint_duv(foot, (gx, gy, gz), tu, tv)
    if materials[m, M_NORMAL_TEX] >= 0.0 and geo.tangents.shape[0] > 0:
        nx, ny, nz = material_normal((nx, ny, nz), f, materials, m, u, v, duv, tab.texels,
                                     tab.levels, tab.textures, geo.tangents, geo.bitangents)
    color = (w0 * colors[a, 0] + w1 * colors[b, 0] + w2 * colors[c, 0],
             w0 * colors[a, 1] + w1 * colors[b, 1] + w2 * colors[c, 1],
             w0 * colors[a, 2] + w1 * colors[b, 2] + w2 * colors[c, 2])
    return Surface((nx, ny, nz), (gx, gy, gz), u, v, color, np.int64(m),
                   np.int64(geo.face_object[f]), duv)


@inline
def lod_material(materials, m):
    """Whether material m reads a texture by level of detail (trilinear filtering)."""
    return materials[m, M_FILTER] == FILTER_TRILINEAR and (
        materials[m, M_DIFFUSE_TEX] >= 0.0 or materials[m, M_NORMAL_TEX] >= 0.0)


@inline
def _filtered(materials, m, foot):
    """Whether material m reads a texture by level of detail and the ray has a footprint."""
    return foot[6] * foot[6] + foot[7] * foot[7] + foot[8] * foot[8] != 0.0 and \
        lod_material(materials, m)


@njit
def _uv_gradients(positions, uvs, faces, f):
    """World-space gradients (3-tuples) of a triangle's texture u and v along its plane:
    sum over corners 1, 2 of (uv_k - uv_0) grad w_k, with grad w_1 = (e2 x N) / |N|^2 and
    grad w_2 = (N x e1) / |N|^2, N = e1 x e2 (w_k the barycentric weights)."""
    a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
    e1x, e1y, e1z = positions[b, 0] - positions[a, 0], positions[b, 1] - positions[a, 1], \
        positions[b, 2] - positions[a, 2]
    e2x, e2y, e2z = positions[c, 0] - positions[a, 0], positions[c, 1] - positions[a, 1], \
        positions[c, 2] - positions[a, 2]
    nx, ny, nz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
    k = nx * nx + ny * ny + nz * nz
    k = 1.0 / k if k > 0.0 else 0.0
    g1 = ((e2y * nz - e2z * ny) * k, (e2z * nx - e2x * nz) * k, (e2x * ny - e2y * nx) * k)
    g2 = ((ny * e1z - nz * e1y) * k, (nz * e1x - nx * e1z) * k, (nx * e1y - ny * e1x) * k)
    du1, du2 = uvs[b, 0] - uvs[a, 0], uvs[c, 0] - uvs[a, 0]
    dv1, dv2 = uvs[b, 1] - uvs[a, 1], uvs[c, 1] - uvs[a, 1]
    return ((du1 * g1[0] + du2 * g2[0], du1 * g1[1] + du2 * g2[1], du1 * g1[2] + du2 * g2[2]),
            (dv1 * g1[0] + dv2 * g2[0], dv1 * g1[1] + dv2 * g2[1], dv1 * g1[2] + dv2 * g2[2]))


@njit
def _shape_uv_gradients(kind, inv, s, px, py, pz):
    """World gradients (3-tuples) of the texture u and v of sphere or box s (the uv of
    durer.kernels.shapes.shape_normal_uv) at world point p: their object-space gradients
    mapped by object_from_world, grad_p = M^T grad_q. The sphere's u = atan2(-z, x) / 2 pi
    and v = 1 - acos(y) / pi (|q| = 1) have grad u = (z, 0, -x) / (2 pi rho^2) and
    grad v = (e_y - y q) / (pi rho), rho = sqrt(x^2 + z^2) (singular at the poles, as the uv
    is: the coarsest level there); a box side's uv is affine, 1/2 per unit."""
    qx = inv[s, 0, 0] * px + inv[s, 0, 1] * py + inv[s, 0, 2] * pz + inv[s, 0, 3]
    qy = inv[s, 1, 0] * px + inv[s, 1, 1] * py + inv[s, 1, 2] * pz + inv[s, 1, 3]
    qz = inv[s, 2, 0] * px + inv[s, 2, 1] * py + inv[s, 2, 2] * pz + inv[s, 2, 3]
    if kind == SHAPE_SPHERE:
        r = math.sqrt(qx * qx + qy * qy + qz * qz)
        qx, qy, qz = qx / r, qy / r, qz / r
        rho2 = max(qx * qx + qz * qz, 1e-12)
        ku, kv = 1.0 / (2.0 * math.pi * rho2), 1.0 / (math.pi * math.sqrt(rho2))
        gu = (qz * ku, 0.0, -qx * ku)
        gv = (-qy * qx * kv, (1.0 - qy * qy) * kv, -qy * qz * kv)
    else:  # the side of _box_side: the largest coordinate, u and v as the box primitive's
        ax, ay, az = abs(qx), abs(qy), abs(qz)
        if ax >= ay and ax >= az:
            gu, gv = (0.0, 0.0, -0.5 if qx > 0.0 else 0.5), (0.0, 0.5, 0.0)
        elif ay >= az:
            gu, gv = (0.5, 0.0, 0.0), (0.0, 0.0, -0.5 if qy > 0.0 else 0.5)
        else:
            gu, gv = (0.5 if qz > 0.0 else -0.5, 0.0, 0.0), (0.0, 0.5, 0.0)
    return ((gu[0] * inv[s, 0, 0] + gu[1] * inv[s, 1, 0] + gu[2] * inv[s, 2, 0],
             gu[0] * inv[s, 0, 1] + gu[1] * inv[s, 1, 1] + gu[2] * inv[s, 2, 1],
             gu[0] * inv[s, 0, 2] + gu[1] * inv[s, 1, 2] + gu[2] * inv[s, 2, 2]),
            (gv[0] * inv[s, 0, 0] + gv[1] * inv[s, 1, 0] + gv[2] * inv[s, 2, 0],
             gv[0] * inv[s, 0, 1] + gv[1] * inv[s, 1, 1] + gv[2] * inv[s, 2, 1],
             gv[0] * inv[s, 0, 2] + gv[1] * inv[s, 1, 2] + gv[2] * inv[s, 2, 2]))


@inline
def base_color(tab, m, u, v, duv):
    """(r, g, b, alpha) of the surface before lighting: the colour or the checkerboard's
    (M_COLOR where floor(u s) + floor(v s) is even, as the rasterizer), times the diffuse
    texture at the level of detail of the uv derivatives duv (4) (zeros: the finest level),
    alpha = opacity x its alpha."""
    materials = tab.materials
    o = M_COLOR
    sc = materials[m, M_CHECKER_SCALE]
    if sc > 0.0 and checker_odd(u, v, sc):
        o = M_CHECKER_COLOR
    r, g, b, a = materials[m, o], materials[m, o + 1], materials[m, o + 2], materials[m, M_OPACITY]
    if materials[m, M_DIFFUSE_TEX] >= 0.0:
        tr, tg, tb, ta = material_texture(materials, m, u, v, duv, tab.texels, tab.levels,
                                          tab.textures)
        r, g, b, a = r * tr, g * tg, b * tb, a * ta
    return r, g, b, a


@njit
def _needs_uv(materials, m):
    """Whether material m reads texture coordinates (a texture, a map or the checkerboard)."""
    return (materials[m, M_CHECKER_SCALE] > 0.0 or materials[m, M_DIFFUSE_TEX] >= 0.0
            or materials[m, M_NORMAL_TEX] >= 0.0)

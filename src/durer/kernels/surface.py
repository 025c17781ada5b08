"""What a ray hits in a RenderScene and the surface there: the closest hit over the BVH and the
analytic shapes, the opaque shadow test, and the hit's normals, uv, colour and material.

New rays start a small ``eps`` off the surface on the side they travel to, so they do not hit
it again; a ray that goes on through a triangle instead ignores that triangle (see _closest).
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import inline, njit
from durer.kernels.intersect import (
    MISS,
    bvh_any,
    bvh_first,
    outside_sphere,
    ray_shape,
    ray_sphere,
    shape_normal_uv,
)
from durer.kernels.layout import (
    M_CHECKER_COLOR,
    M_CHECKER_SCALE,
    M_COLOR,
    M_DIFFUSE_TEX,
    M_NORMAL_TEX,
    M_OPACITY,
)
from durer.kernels.texture import material_normal, material_texture


__all__ = [
    "FAST_GENERAL",
    "FAST_PLANE",
    "FAST_SPHERE",
    "NO_SKIP",
]


# Shapes placed by a similarity (a round sphere) or planes are intersected in world space from
# shape_fast (s, 6) rows: mode 1 (centre, radius^2, 1 / radius), mode 2 (unit normal, offset
# n.p), mode 0 none: the general path maps the ray into object space, behind a bounding-ball
# test.
FAST_GENERAL, FAST_SPHERE, FAST_PLANE = 0.0, 1.0, 2.0


@inline
def _shape_t(shp, s, ox, oy, oz, dx, dy, dz, t_max):
    """t of the ray's hit with shape s before t_max, or MISS."""
    fast, bound = shp[5], shp[4]
    mode = fast[s, 0]
    t = MISS
    if mode == FAST_SPHERE:
        t = ray_sphere(ox - fast[s, 1], oy - fast[s, 2], oz - fast[s, 3], dx, dy, dz, 0.0, t_max,
                       fast[s, 4])
    elif mode == FAST_PLANE:
        den = fast[s, 1] * dx + fast[s, 2] * dy + fast[s, 3] * dz
        if den != 0.0:
            tp = (fast[s, 4] - (fast[s, 1] * ox + fast[s, 2] * oy + fast[s, 3] * oz)) / den
            t = tp if tp > 0.0 and tp < t_max else MISS
    elif not outside_sphere(bound[s, 0], bound[s, 1], bound[s, 2], bound[s, 3], ox, oy, oz, dx,
                            dy, dz, t_max):
        t = ray_shape(shp[0][s], shp[1], s, ox, oy, oz, dx, dy, dz, 0.0, t_max)
    return t


NO_SKIP = -1  # the key of no surface


@inline
def _closest(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack, tstack, skip):
    """(t, kind, id, u, v, key): kind 0 a triangle (id its face), 1 a shape, -1 nothing
    (t = MISS); key: the packed index of the triangle hit, else NO_SKIP. The triangle whose key
    is ``skip`` is ignored: a ray going on through a flat triangle cannot meet it again, while
    a shape (a sphere, a box) can be crossed twice and is never skipped."""
    boxes, links, tri, sphere, prim = acc
    t, k, u, v = MISS, -1, 0.0, 0.0
    if tri.shape[0] > 0:  # a scene of analytic shapes only skips the call
        t, k, u, v = bvh_first(boxes, links, tri, sphere, bstack, tstack, ox, oy, oz, dx, dy,
                               dz, 0.0, t_max, skip)
    kind, ident, key = (0, prim[k], k) if k >= 0 else (-1, -1, NO_SKIP)
    for s in range(shp[0].shape[0]):
        ts = _shape_t(shp, s, ox, oy, oz, dx, dy, dz, min(t, t_max))
        if ts < t:
            t, kind, ident, key = ts, 1, s, NO_SKIP
    return t, kind, ident, u, v, key


@inline
def _blocked(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack):
    """Whether anything lies on the ray before t_max (an opaque shadow test)."""
    boxes, links, tri, sphere = acc[0], acc[1], acc[2], acc[3]
    hit = tri.shape[0] > 0 and bvh_any(boxes, links, tri, sphere, bstack, ox, oy, oz, dx, dy,
                                       dz, 0.0, t_max)
    for s in range(shp[0].shape[0]):
        hit = hit or _shape_t(shp, s, ox, oy, oz, dx, dy, dz, t_max) < MISS
    return hit


@inline
def _surface(geo, shp, tab, kind, ident, bu, bv, px, py, pz):
    """Attributes at a hit: (n (3), ng (3), u, v, vertex colour (3), material, object).

    n is the interpolated (or analytic) unit normal, bent by a normal map; ng the outward unit
    geometric normal."""
    positions, normals, uvs, colors, faces, face_material, face_object, tangents, bitangents = geo
    if kind == 1:
        m = shp[2][ident]
        fast, inv = shp[5], shp[1]
        mode, need_uv = fast[ident, 0], _needs_uv(tab[0], m)
        if mode == FAST_PLANE:  # uv = (x, -z) in object space: two rows of object_from_world
            nx, ny, nz, u, v = fast[ident, 1], fast[ident, 2], fast[ident, 3], 0.0, 0.0
            if need_uv:
                q = ident
                u = inv[q, 0, 0] * px + inv[q, 0, 1] * py + inv[q, 0, 2] * pz + inv[q, 0, 3]
                v = -(inv[q, 2, 0] * px + inv[q, 2, 1] * py + inv[q, 2, 2] * pz + inv[q, 2, 3])
        elif mode == FAST_SPHERE and not need_uv:
            k = fast[ident, 5]  # 1 / radius
            nx = (px - fast[ident, 1]) * k
            ny = (py - fast[ident, 2]) * k
            nz = (pz - fast[ident, 3]) * k
            u = v = 0.0
        else:
            nx, ny, nz, u, v = shape_normal_uv(shp[0][ident], inv, ident, px, py, pz, need_uv)
        return nx, ny, nz, nx, ny, nz, u, v, 1.0, 1.0, 1.0, m, shp[3][ident]
    f = ident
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
    m = face_material[f]
    materials = tab[0]
    if materials[m, M_NORMAL_TEX] >= 0.0 and tangents.shape[0] > 0:
        nx, ny, nz = material_normal((nx, ny, nz), f, materials, m, u, v, (0.0, 0.0, 0.0, 0.0),
                                     tab[3], tab[4], tab[5], tangents, bitangents)
    return (nx, ny, nz, gx, gy, gz, u, v,
            w0 * colors[a, 0] + w1 * colors[b, 0] + w2 * colors[c, 0],
            w0 * colors[a, 1] + w1 * colors[b, 1] + w2 * colors[c, 1],
            w0 * colors[a, 2] + w1 * colors[b, 2] + w2 * colors[c, 2], m, face_object[f])


@inline
def _base_color(tab, m, u, v):
    """(r, g, b, alpha) of the surface before lighting: the colour or the checkerboard's
    (M_COLOR where floor(u s) + floor(v s) is even, as the rasterizer), times the diffuse
    texture at its finest level (a ray has no screen footprint), alpha = opacity x its alpha."""
    materials = tab[0]
    o = M_COLOR
    sc = materials[m, M_CHECKER_SCALE]
    if sc > 0.0:
        k = np.floor(u * sc) + np.floor(v * sc)  # floats: math.floor would round-trip via int
        if k - 2.0 * np.floor(0.5 * k) == 1.0:
            o = M_CHECKER_COLOR
    r, g, b, a = materials[m, o], materials[m, o + 1], materials[m, o + 2], materials[m, M_OPACITY]
    if materials[m, M_DIFFUSE_TEX] >= 0.0:
        tr, tg, tb, ta = material_texture(materials, m, u, v, (0.0, 0.0, 0.0, 0.0), tab[3], tab[4],
                                          tab[5])
        r, g, b, a = r * tr, g * tg, b * tb, a * ta
    return r, g, b, a




@njit
def _needs_uv(materials, m):
    """Whether material m reads texture coordinates (a texture, a map or the checkerboard)."""
    return (materials[m, M_CHECKER_SCALE] > 0.0 or materials[m, M_DIFFUSE_TEX] >= 0.0
            or materials[m, M_NORMAL_TEX] >= 0.0)

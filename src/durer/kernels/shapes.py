"""Exact analytic shapes, intersected in object space, and the bounding-ball rejection test.

The ray is mapped by object_from_world (t is unchanged, since o' + t d' = M^-1 (o + t d)) and
the object normal is mapped back by the inverse transpose, so a scaled sphere is exactly an
ellipsoid. Object-space shapes: the unit sphere, the plane y = 0 (facing +Y, uv = (x, -z)) and
the box [-1, 1]^3. Misses return MISS (durer.kernels.intersect).
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import inline, njit
from durer.kernels.layout import SHAPE_BOX, SHAPE_PLANE, SHAPE_SPHERE

__all__ = [
    "MISS",
    "outside_sphere",
    "ray_box",
    "ray_plane",
    "ray_shape",
    "ray_sphere",
    "shape_normal_uv",
    "shapes_any",
    "shapes_first",
]

MISS = 1e300  # the distance of no hit


@njit
def outside_sphere(sx, sy, sz, r, ox, oy, oz, dx, dy, dz, t_max=MISS):
    """Whether the ray o + t d, 0 < t < t_max, surely misses the ball of centre s and radius r
    (r < 0: unbounded, never missed): no division, so the many rays that miss everything (the
    background) cost a few products."""
    cx, cy, cz = sx - ox, sy - oy, sz - oz
    b = cx * dx + cy * dy + cz * dz
    dd = dx * dx + dy * dy + dz * dz
    c2 = cx * cx + cy * cy + cz * cz
    r2 = r * r
    out = r >= 0.0 and ((c2 - r2) * dd > b * b or (b < 0.0 and c2 > r2))  # misses, or behind
    if r >= 0.0 and not out and t_max < MISS:
        out = b > t_max * dd + r * math.sqrt(dd)  # the ball lies beyond t_max
    return out


@njit
def ray_sphere(ox, oy, oz, dx, dy, dz, t_min, t_max, r2=1.0):
    """Nearest t in (t_min, t_max) of |o + t d|^2 = r2 (a sphere at the origin), or MISS;
    the roots by the stable formula (no cancellation between b and the root)."""
    a = dx * dx + dy * dy + dz * dz
    b = ox * dx + oy * dy + oz * dz  # half the linear coefficient
    c = ox * ox + oy * oy + oz * oz - r2
    disc = b * b - a * c
    if disc < 0.0 or a == 0.0 or (c > 0.0 and b > 0.0):  # missed, or outside and moving away
        return MISS
    q = -(b + math.copysign(math.sqrt(disc), b))
    t0 = q / a
    t1 = c / q if q != 0.0 else t0
    if t0 > t1:
        t0, t1 = t1, t0
    return _first_in(t0, t1, t_min, t_max)


@inline
def _first_in(t0, t1, t_min, t_max):
    """The first of the roots t0 <= t1 inside (t_min, t_max), or MISS."""
    if t0 > t_min and t0 < t_max:
        return t0
    if t1 > t_min and t1 < t_max:
        return t1
    return MISS


@njit
def ray_plane(ox, oy, oz, dx, dy, dz, t_min, t_max):
    """t of the ray's crossing of y = 0, or MISS."""
    if dy == 0.0:
        return MISS
    t = -oy / dy
    if t > t_min and t < t_max:
        return t
    return MISS


@njit
def ray_box(ox, oy, oz, dx, dy, dz, t_min, t_max):
    """Nearest t in (t_min, t_max) on the surface of [-1, 1]^3 (entry, or exit from inside)."""
    t0, t1 = -np.inf, np.inf
    for o, d in ((ox, dx), (oy, dy), (oz, dz)):
        if d == 0.0:
            if o < -1.0 or o > 1.0:
                return MISS
            continue
        a = (-1.0 - o) / d
        b = (1.0 - o) / d
        if a > b:
            a, b = b, a
        t0 = max(t0, a)
        t1 = min(t1, b)
    if t0 > t1:
        return MISS
    return _first_in(t0, t1, t_min, t_max)


@njit
def _to_object(inv, s, ox, oy, oz, dx, dy, dz):
    """The ray mapped by shape s's object_from_world (s, 4, 4): point o, vector d."""
    return (inv[s, 0, 0] * ox + inv[s, 0, 1] * oy + inv[s, 0, 2] * oz + inv[s, 0, 3],
            inv[s, 1, 0] * ox + inv[s, 1, 1] * oy + inv[s, 1, 2] * oz + inv[s, 1, 3],
            inv[s, 2, 0] * ox + inv[s, 2, 1] * oy + inv[s, 2, 2] * oz + inv[s, 2, 3],
            inv[s, 0, 0] * dx + inv[s, 0, 1] * dy + inv[s, 0, 2] * dz,
            inv[s, 1, 0] * dx + inv[s, 1, 1] * dy + inv[s, 1, 2] * dz,
            inv[s, 2, 0] * dx + inv[s, 2, 1] * dy + inv[s, 2, 2] * dz)


@njit
def ray_shape(kind, inv, s, ox, oy, oz, dx, dy, dz, t_min, t_max):
    """t of the world ray's hit with shape s (SHAPE_* kind, inv its object_from_world), or MISS."""
    qx, qy, qz, ex, ey, ez = _to_object(inv, s, ox, oy, oz, dx, dy, dz)
    if kind == SHAPE_SPHERE:
        return ray_sphere(qx, qy, qz, ex, ey, ez, t_min, t_max)
    if kind == SHAPE_PLANE:
        return ray_plane(qx, qy, qz, ex, ey, ez, t_min, t_max)
    if kind == SHAPE_BOX:
        return ray_box(qx, qy, qz, ex, ey, ez, t_min, t_max)
    return MISS


@njit
def _box_side(x, y, z):
    """Outward object normal and uv of a point on the box surface (the primitives' layout)."""
    ax, ay, az = abs(x), abs(y), abs(z)
    if ax >= ay and ax >= az:
        if x > 0.0:
            return 1.0, 0.0, 0.0, 0.5 * (1.0 - z), 0.5 * (y + 1.0)
        return -1.0, 0.0, 0.0, 0.5 * (z + 1.0), 0.5 * (y + 1.0)
    if ay >= az:
        if y > 0.0:
            return 0.0, 1.0, 0.0, 0.5 * (x + 1.0), 0.5 * (1.0 - z)
        return 0.0, -1.0, 0.0, 0.5 * (x + 1.0), 0.5 * (z + 1.0)
    if z > 0.0:
        return 0.0, 0.0, 1.0, 0.5 * (x + 1.0), 0.5 * (y + 1.0)
    return 0.0, 0.0, -1.0, 0.5 * (1.0 - x), 0.5 * (y + 1.0)


@njit
def shape_normal_uv(kind, inv, s, px, py, pz, need_uv=True):
    """Unit outward world normal and uv at world point p on shape s. Returns five floats.

    uv: the sphere's longitude u = atan2(-z, x) / 2 pi in [0, 1) and v = 1 - polar / pi (as the
    tessellated uv sphere), the plane's (x, -z), the box's per side in [0, 1]^2 (as the box
    primitive); all in object space. need_uv False skips the sphere's (costly) angles.
    """
    qx = inv[s, 0, 0] * px + inv[s, 0, 1] * py + inv[s, 0, 2] * pz + inv[s, 0, 3]
    qy = inv[s, 1, 0] * px + inv[s, 1, 1] * py + inv[s, 1, 2] * pz + inv[s, 1, 3]
    qz = inv[s, 2, 0] * px + inv[s, 2, 1] * py + inv[s, 2, 2] * pz + inv[s, 2, 3]
    if kind == SHAPE_SPHERE:
        nx, ny, nz, u, v = qx, qy, qz, 0.0, 0.0
        if need_uv:
            u = math.atan2(-qz, qx) / (2.0 * math.pi)
            u = u + 1.0 if u < 0.0 else u
            q = math.sqrt(qx * qx + qy * qy + qz * qz)
            v = 1.0 - math.acos(min(max(qy / q, -1.0), 1.0)) / math.pi
    elif kind == SHAPE_PLANE:
        nx, ny, nz, u, v = 0.0, 1.0, 0.0, qx, -qz
    else:
        nx, ny, nz, u, v = _box_side(qx, qy, qz)
    # normals map by the inverse transpose: n_world = (object_from_world)^T n_object
    wx = inv[s, 0, 0] * nx + inv[s, 1, 0] * ny + inv[s, 2, 0] * nz
    wy = inv[s, 0, 1] * nx + inv[s, 1, 1] * ny + inv[s, 2, 1] * nz
    wz = inv[s, 0, 2] * nx + inv[s, 1, 2] * ny + inv[s, 2, 2] * nz
    k = 1.0 / math.sqrt(wx * wx + wy * wy + wz * wz)
    return wx * k, wy * k, wz * k, u, v


@njit
def shapes_first(shape_type, shape_inv, ox, oy, oz, dx, dy, dz, t_min, t_max):
    """(t, s) of the nearest analytic shape hit before t_max; (MISS, -1) if none."""
    best, bs = t_max, -1
    for s in range(shape_type.shape[0]):
        t = ray_shape(shape_type[s], shape_inv, s, ox, oy, oz, dx, dy, dz, t_min, best)
        if t < best:
            best, bs = t, s
    if bs < 0:
        return MISS, -1
    return best, bs


@njit
def shapes_any(shape_type, shape_inv, ox, oy, oz, dx, dy, dz, t_min, t_max):
    for s in range(shape_type.shape[0]):
        if ray_shape(shape_type[s], shape_inv, s, ox, oy, oz, dx, dy, dz, t_min, t_max) < MISS:
            return True
    return False

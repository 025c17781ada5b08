"""Ray intersection: triangles (Moller-Trumbore) through a BVH, and exact analytic shapes.

A ray is o + t d, t in (t_min, t_max); d need not be unit length (t is then in units of |d|).
Misses return ``MISS``, a large finite number rather than inf, so that comparisons stay cheap
and nothing depends on inf arithmetic.

Triangles come packed in leaf order as rows (v0, e1 = v1 - v0, e2 = v2 - v0) of a (m, 9)
float64 array (:func:`durer.kernels.bvh.pack_triangles`). The Moller-Trumbore test (Moller and
Trumbore 1997) accepts barycentrics a hair outside [0, 1] (``BARY_TOL``): two triangles that
share an edge then both claim a ray through it, so a closed mesh has no cracks; the closest
hit is the same either way.

Analytic shapes are intersected in object space: the ray is mapped by object_from_world (t is
unchanged, since o' + t d' = M^-1 (o + t d)) and the object normal is mapped back by the
inverse transpose, so a scaled sphere is exactly an ellipsoid. Object-space shapes: the unit
sphere, the plane y = 0 (facing +Y, uv = (x, -z)) and the box [-1, 1]^3.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba.core import cgutils, types
from numba.extending import intrinsic

from durer.kernels._jit import njit, pjit, prange
from durer.kernels.layout import SHAPE_BOX, SHAPE_PLANE, SHAPE_SPHERE

__all__ = [
    "BARY_TOL",
    "MISS",
    "borrow",
    "bvh_any",
    "bvh_first",
    "intersect_any_kernel",
    "intersect_first_kernel",
    "outside_sphere",
    "ray_box",
    "ray_plane",
    "ray_shape",
    "ray_sphere",
    "ray_triangle",
    "shape_normal_uv",
    "shapes_any",
    "shapes_first",
]

MISS = 1e300  # the distance of no hit
BARY_TOL = 1e-10  # barycentric slack that makes shared edges watertight
_TINY = 1e-30  # a direction component below this is treated as this (no 0 * inf)
_CHUNK = 256  # rays per parallel work item


@intrinsic
def _borrow(typingctx, arr):
    """The same array without its reference count (a null meminfo)."""
    if not isinstance(arr, types.Array):
        return None

    def codegen(context, builder, signature, args):
        src = context.make_array(arr)(context, builder, value=args[0])
        out = context.make_array(arr)(context, builder)
        cgutils.copy_struct(out, src)
        out.meminfo = cgutils.get_null_value(out.meminfo.type)
        out.parent = cgutils.get_null_value(out.parent.type)
        return out._getvalue()

    return arr(arr), codegen


# borrow(arr): a view of arr that numba does not reference-count, for use inside a kernel.
# Every call that passes an array to a helper numba did not inline costs an atomic increment
# and decrement of the array's reference count, and two threads doing so contend for one cache
# line: in a per-ray loop that dominates. A borrowed view skips both (its meminfo is null). It
# must not outlive the array it was taken from, so kernels borrow their own arguments on entry
# and never return or store the views. Without the JIT it is the identity.
if numba.config.DISABLE_JIT:
    def borrow(arr):
        return arr
else:
    borrow = _borrow


@njit
def _inv(d):
    """1 / d, with |d| raised to _TINY: a slab test then never computes 0 * inf."""
    return 1.0 / d if abs(d) >= _TINY else (1.0 / _TINY if d >= 0.0 else -1.0 / _TINY)


@njit
def _inv3(dx, dy, dz, node):
    """1 / d per axis for a ray that enters the tree (node 0), zeros for one that does not:
    three divisions cost as much as the bounding-sphere test that saves them."""
    return (_inv(dx), _inv(dy), _inv(dz)) if node >= 0 else (0.0, 0.0, 0.0)


@njit
def ray_triangle(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, ox, oy, oz, dx, dy, dz, t_min,
                 t_max):
    """(t, u, v) of the ray's hit with triangle (v0, v0 + e1, v0 + e2); u, v the weights of the
    second and third corners; t = MISS if none (Moller and Trumbore 1997)."""
    px = dy * e2z - dz * e2y  # P = d x e2
    py = dz * e2x - dx * e2z
    pz = dx * e2y - dy * e2x
    det = e1x * px + e1y * py + e1z * pz
    t, u, v = MISS, 0.0, 0.0
    if det != 0.0:  # else the ray is parallel to the plane
        inv = 1.0 / det
        tx, ty, tz = ox - v0x, oy - v0y, oz - v0z
        u = (tx * px + ty * py + tz * pz) * inv
        if u >= -BARY_TOL and u <= 1.0 + BARY_TOL:
            qx = ty * e1z - tz * e1y  # Q = T x e1
            qy = tz * e1x - tx * e1z
            qz = tx * e1y - ty * e1x
            v = (dx * qx + dy * qy + dz * qz) * inv
            if v >= -BARY_TOL and u + v <= 1.0 + BARY_TOL:
                s = (e2x * qx + e2y * qy + e2z * qz) * inv
                if s > t_min and s < t_max:
                    t = s
    return t, u, v


@njit(fastmath={"contract"})
def _slab(n0, n1, n2, f0, f1, f2, ox, oy, oz, ix, iy, iz, t_min, t_max):
    """Entry distance into a box given its near (n*) and far (f*) slab planes, or MISS.
    o* here are the origin times the inverse direction: t = plane * i - o i, one fused op."""
    t0 = max(n0 * ix - ox, n1 * iy - oy, n2 * iz - oz, t_min)
    t1 = min(f0 * ix - ox, f1 * iy - oy, f2 * iz - oz, t_max)
    return t0 if t0 <= t1 else MISS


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


# The traversals below index their arrays themselves and call only helpers that take scalars:
# a call that passes an array from inside a loop costs an atomic reference-count update per
# call when numba cannot prune it, which is slow and makes threads contend.

@njit
def bvh_first(boxes, links, tri, sphere, stack, tstack, ox, oy, oz, dx, dy, dz, t_min, t_max,
              skip=-1):
    """Closest triangle hit: (t, k, u, v) with k the packed (leaf-order) index, -1 and MISS if none.
    The packed triangle ``skip`` is ignored (a ray continuing through the surface it just hit).

    boxes (k, 12) float64 and links (k, 4) int32: the pair records of :mod:`durer.kernels.bvh`;
    tri (m, 9) float64 packed triangles; sphere (4,) float64 a bounding sphere; stack (D,)
    int32 and tstack (D,) float64 scratch of at least the tree depth. A hit leaf is
    intersected at once; of two hit interior children the nearer is visited first, and a
    popped node farther than the best hit is skipped.
    """
    best, bu, bv, bk = t_max, 0.0, 0.0, -1
    outside = outside_sphere(sphere[0], sphere[1], sphere[2], sphere[3], ox, oy, oz, dx, dy, dz,
                             t_max)
    node, sp = (0 if tri.shape[0] > 0 and not outside else -1), 0
    ix, iy, iz = _inv3(dx, dy, dz, node)
    sx, sy, sz = 3 if ix < 0.0 else 0, 3 if iy < 0.0 else 0, 3 if iz < 0.0 else 0
    qx, qy, qz = ox * ix, oy * iy, oz * iz
    while node >= 0:
        ta = _slab(boxes[node, sx], boxes[node, 1 + sy], boxes[node, 2 + sz], boxes[node, 3 - sx],
                   boxes[node, 4 - sy], boxes[node, 5 - sz], qx, qy, qz, ix, iy, iz, t_min, best)
        tb = _slab(boxes[node, 6 + sx], boxes[node, 7 + sy], boxes[node, 8 + sz],
                   boxes[node, 9 - sx], boxes[node, 10 - sy], boxes[node, 11 - sz], qx, qy, qz, ix, iy, iz, t_min, best)
        ia, ca, ib, cb = links[node, 0], links[node, 1], links[node, 2], links[node, 3]
        for side in range(2):
            first, count, hit = (ia, ca, ta < MISS) if side == 0 else (ib, cb, tb < MISS)
            if count > 0 and hit:
                for k in range(first, first + count):
                    t, u, v = ray_triangle(tri[k, 0], tri[k, 1], tri[k, 2], tri[k, 3],
                                           tri[k, 4], tri[k, 5], tri[k, 6], tri[k, 7],
                                           tri[k, 8], ox, oy, oz, dx, dy, dz, t_min, best)
                    if t < best and k != skip:
                        best, bu, bv, bk = t, u, v, k
        go_a = ca == 0 and ta < MISS and ta <= best
        go_b = cb == 0 and tb < MISS and tb <= best
        node = -1
        if go_a and go_b:
            if ta <= tb:
                node, stack[sp], tstack[sp] = ia, ib, tb
            else:
                node, stack[sp], tstack[sp] = ib, ia, ta
            sp += 1
        elif go_a:
            node = ia
        elif go_b:
            node = ib
        while node < 0 and sp > 0:  # pop, skipping nodes beyond the best hit so far
            sp -= 1
            if tstack[sp] <= best:
                node = stack[sp]
    if bk < 0:
        best = MISS
    return best, bk, bu, bv


@njit
def bvh_any(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max):
    """Whether any triangle is hit with t in (t_min, t_max): the shadow-ray query."""
    ix, iy, iz = _inv(dx), _inv(dy), _inv(dz)
    sx, sy, sz = 3 if ix < 0.0 else 0, 3 if iy < 0.0 else 0, 3 if iz < 0.0 else 0
    qx, qy, qz = ox * ix, oy * iy, oz * iz
    outside = outside_sphere(sphere[0], sphere[1], sphere[2], sphere[3], ox, oy, oz, dx, dy, dz,
                             t_max)
    node, sp, hit = (0 if tri.shape[0] > 0 and not outside else -1), 0, False
    while node >= 0:
        ta = _slab(boxes[node, sx], boxes[node, 1 + sy], boxes[node, 2 + sz], boxes[node, 3 - sx],
                   boxes[node, 4 - sy], boxes[node, 5 - sz], qx, qy, qz, ix, iy, iz, t_min, t_max)
        tb = _slab(boxes[node, 6 + sx], boxes[node, 7 + sy], boxes[node, 8 + sz],
                   boxes[node, 9 - sx], boxes[node, 10 - sy], boxes[node, 11 - sz], qx, qy, qz, ix, iy, iz, t_min, t_max)
        ia, ca, ib, cb = links[node, 0], links[node, 1], links[node, 2], links[node, 3]
        for side in range(2):
            first, count, near = (ia, ca, ta < MISS) if side == 0 else (ib, cb, tb < MISS)
            if count > 0 and near and not hit:
                for k in range(first, first + count):
                    if not hit:
                        hit = ray_triangle(tri[k, 0], tri[k, 1], tri[k, 2], tri[k, 3],
                                           tri[k, 4], tri[k, 5], tri[k, 6], tri[k, 7],
                                           tri[k, 8], ox, oy, oz, dx, dy, dz, t_min,
                                           t_max)[0] < MISS
        go_a = ca == 0 and ta < MISS
        go_b = cb == 0 and tb < MISS
        node = -1
        if hit:
            sp = 0
        elif go_a:
            node = ia
            if go_b:
                stack[sp] = ib
                sp += 1
        elif go_b:
            node = ib
        if node < 0 and sp > 0:
            sp -= 1
            node = stack[sp]
    return hit


# --- analytic shapes, in object space ----------------------------------------------------------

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
    if t0 > t_min and t0 < t_max:
        return t0
    if t1 > t_min and t1 < t_max:
        return t1
    return MISS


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


# --- batched queries -----------------------------------------------------------------------------

@pjit
def _first_kernel(origins, directions, t_min, t_max, boxes, links, tri, sphere, prim, depth, out_t,
                  out_face, out_uv):
    """Closest hits of many rays: out_t (r,) float64 (inf where none), out_face (r,) int32
    face ids (-1), out_uv (r, 2) float64 barycentric weights of corners 1 and 2.

    origins, directions (r, 3) float64; t_min, t_max (r,) or (1,) float64 (one for all);
    boxes, links, tri, sphere as in bvh_first; prim (m,) int32 face id per packed triangle; depth
    the tree depth (stack size).
    """
    n = origins.shape[0]
    one_min, one_max = t_min.shape[0] == 1, t_max.shape[0] == 1
    for chunk in prange((n + _CHUNK - 1) // _CHUNK):
        stack = np.empty(depth + 1, np.int32)
        tstack = np.empty(depth + 1, np.float64)
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            t, k, u, v = bvh_first(boxes, links, tri, sphere, stack, tstack, origins[i, 0],
                                   origins[i, 1], origins[i, 2], directions[i, 0],
                                   directions[i, 1], directions[i, 2],
                                   t_min[0 if one_min else i], t_max[0 if one_max else i])
            out_t[i] = t if k >= 0 else np.inf
            out_face[i] = prim[k] if k >= 0 else -1
            out_uv[i, 0] = u
            out_uv[i, 1] = v


@pjit
def _any_kernel(origins, directions, t_min, t_max, boxes, links, tri, sphere, depth, out):
    """Any-hit of many rays: out (r,) bool, True where a triangle lies in (t_min, t_max)."""
    n = origins.shape[0]
    one_min, one_max = t_min.shape[0] == 1, t_max.shape[0] == 1
    for chunk in prange((n + _CHUNK - 1) // _CHUNK):
        stack = np.empty(depth + 1, np.int32)
        for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
            out[i] = bvh_any(boxes, links, tri, sphere, stack, origins[i, 0], origins[i, 1],
                             origins[i, 2], directions[i, 0], directions[i, 1],
                             directions[i, 2], t_min[0 if one_min else i],
                             t_max[0 if one_max else i])


def scheduled(kernel, chunk, *args):
    """Run a parallel kernel with its prange iterations handed out ``chunk`` at a time, as
    threads become free: rays differ in cost, so an even static split leaves a thread idle."""
    old = numba.set_parallel_chunksize(chunk)
    try:
        return kernel(*args)
    finally:
        numba.set_parallel_chunksize(old)


def intersect_first_kernel(*args):
    """:func:`_first_kernel` with a dynamic schedule (see its docstring for the arguments)."""
    return scheduled(_first_kernel, 4, *args)


def intersect_any_kernel(*args):
    """:func:`_any_kernel` with a dynamic schedule."""
    return scheduled(_any_kernel, 4, *args)

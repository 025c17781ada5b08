"""Ray intersection: triangles (Moller-Trumbore) through a BVH, one ray or a batch at a time.

A ray is o + t d, t in (t_min, t_max); d need not be unit length (t is then in units of |d|).
Misses return ``MISS``, a large finite number rather than inf, so that comparisons stay cheap
and nothing depends on inf arithmetic.

Triangles come packed in leaf order as rows (v0, e1 = v1 - v0, e2 = v2 - v0) of a (m, 9)
float64 array (:func:`durer.kernels.bvh.pack_triangles`). The Moller-Trumbore test (Moller and
Trumbore 1997) accepts barycentrics a hair outside [0, 1] (``BARY_TOL``): two triangles that
share an edge then both claim a ray through it, so a closed mesh has no cracks; the closest
hit is the same either way.

Back-face culling (camera rays only, in the ray tracer): a triangle faces a ray when
d . (e1 x e2) < 0 (counter-clockwise seen from the front, as the rasterizer's front faces);
``CULL_BACK`` ignores the triangles that do not face the ray, ``CULL_FRONT`` those that do,
each only where its ``cullable`` flag is set (single-sided materials).

The analytic shapes are durer.kernels.shapes (re-exported here).
"""

from __future__ import annotations

import numpy as np

from durer.kernels._intrinsics import claim, true_without_filters
from durer.kernels._jit import (
    get_num_threads,
    inline,
    njit,
    njit_contract,
    pjit,
    prange,
)
from durer.kernels.shapes import (  # re-exported: the shapes are part of the intersection API
    MISS,
    outside_sphere,
    ray_box,
    ray_plane,
    ray_shape,
    ray_sphere,
    shape_normal_uv,
    shapes_any,
    shapes_first,
)

__all__ = [
    "BARY_TOL",
    "CULL_BACK",
    "CULL_FRONT",
    "CULL_NONE",
    "LANES",
    "MISS",
    "NO_RING",
    "bvh_any",
    "bvh_any_packet",
    "bvh_first",
    "bvh_occluded",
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

BARY_TOL = 1e-10  # barycentric slack that makes shared edges watertight
_TINY = 1e-30  # a direction component below this is treated as this (no 0 * inf)
_CHUNK = 256  # rays per parallel work item
CULL_NONE, CULL_BACK, CULL_FRONT = 0, 1, 2  # the rasterizer's cull modes, as integer tags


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
def _triangle_setup(dx, dy, dz, e1x, e1y, e1z, e2x, e2y, e2z):
    """The part of the Moller-Trumbore test that depends on the direction and the triangle
    only, shared by rays of one direction: P = d x e2, det = e1 . P and 1 / det (0 when the
    ray is parallel to the plane)."""
    px = dy * e2z - dz * e2y  # P = d x e2
    py = dz * e2x - dx * e2z
    pz = dx * e2y - dy * e2x
    det = e1x * px + e1y * py + e1z * pz
    inv = 1.0 / det if det != 0.0 else 0.0
    return px, py, pz, det, inv


@njit
def _triangle_hit(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, px, py, pz, det, inv, ox, oy, oz,
                  dx, dy, dz, t_min, t_max):
    """(t, u, v) of :func:`ray_triangle` given its :func:`_triangle_setup`."""
    tx, ty, tz = ox - v0x, oy - v0y, oz - v0z
    u = (tx * px + ty * py + tz * pz) * inv
    qx = ty * e1z - tz * e1y  # Q = T x e1
    qy = tz * e1x - tx * e1z
    qz = tx * e1y - ty * e1x
    v = (dx * qx + dy * qy + dz * qz) * inv
    s = (e2x * qx + e2y * qy + e2z * qz) * inv
    inside = ((det != 0.0) & (u >= -BARY_TOL) & (u <= 1.0 + BARY_TOL) & (v >= -BARY_TOL)
              & (u + v <= 1.0 + BARY_TOL) & (s > t_min) & (s < t_max))
    return (s if inside else MISS), u, v


@njit
def ray_triangle(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, ox, oy, oz, dx, dy, dz, t_min,
                 t_max):
    """(t, u, v) of the ray's hit with triangle (v0, v0 + e1, v0 + e2); u, v the weights of the
    second and third corners; t = MISS if none, and then u, v mean nothing (Moller and
    Trumbore 1997). Every test is made and the verdict combined at the end, without early
    exits: the arithmetic they skipped cost less than their branches (BUNNY-RT primary rays
    2 % faster)."""
    px, py, pz, det, inv = _triangle_setup(dx, dy, dz, e1x, e1y, e1z, e2x, e2y, e2z)
    return _triangle_hit(v0x, v0y, v0z, e1x, e1y, e1z, e2x, e2y, e2z, px, py, pz, det, inv, ox,
                         oy, oz, dx, dy, dz, t_min, t_max)


@njit
def _planes(ix, iy, iz):
    """Offsets in a box (lo x, y, z, hi x, y, z) of the near planes x, y, z, then the far ones,
    for a ray of inverse direction i: the lower plane is the near one where i >= 0."""
    sx, sy, sz = 3 if ix < 0.0 else 0, 3 if iy < 0.0 else 0, 3 if iz < 0.0 else 0
    return sx, 1 + sy, 2 + sz, 3 - sx, 4 - sy, 5 - sz


@njit_contract
def _slab(n0, n1, n2, f0, f1, f2, ox, oy, oz, ix, iy, iz, t_min, t_max):
    """Entry distance into a box given its near (n*) and far (f*) slab planes, or MISS.
    o* here are the origin times the inverse direction: t = plane * i - o i, one fused op."""
    t0 = max(n0 * ix - ox, n1 * iy - oy, n2 * iz - oz, t_min)
    t1 = min(f0 * ix - ox, f1 * iy - oy, f2 * iz - oz, t_max)
    return t0 if t0 <= t1 else MISS


@inline
def _record(boxes, links, node, planes, q, inv, t_min, t_max):
    """Pair record ``node`` against a ray: (entry into child A or MISS, the same for B, A's
    index and count, B's). planes: _planes of the ray; q: origin times inv, the inverse
    direction."""
    r, c = 12 * node, 4 * node
    nx, ny, nz, fx, fy, fz = planes
    ta = _slab(boxes[r + nx], boxes[r + ny], boxes[r + nz], boxes[r + fx], boxes[r + fy],
               boxes[r + fz], q[0], q[1], q[2], inv[0], inv[1], inv[2], t_min, t_max)
    r += 6
    tb = _slab(boxes[r + nx], boxes[r + ny], boxes[r + nz], boxes[r + fx], boxes[r + fy],
               boxes[r + fz], q[0], q[1], q[2], inv[0], inv[1], inv[2], t_min, t_max)
    return ta, tb, links[c], links[c + 1], links[c + 2], links[c + 3]


# The traversals below index their arrays themselves and call only helpers that take scalars:
# a call that passes an array from inside a loop costs an atomic reference-count update per
# call when numba cannot prune it, which is slow and makes threads contend. bvh_first is
# inlined into its callers: a call passes six arrays by value, which cost the 87 % of primary
# rays that miss the mesh more than their bounding-sphere test (15 % of a BUNNY-RT cast).
# Inlining bvh_any measured 5 % slower on shadow rays, so it stays a call.

@inline
def _culled(tri, k, dx, dy, dz, cull):
    """Whether packed triangle k is culled for direction d (see the module docstring)."""
    e1x, e1y, e1z, e2x, e2y, e2z = tri[k, 3], tri[k, 4], tri[k, 5], tri[k, 6], tri[k, 7], tri[k, 8]
    facing = (dx * (e1y * e2z - e1z * e2y) + dy * (e1z * e2x - e1x * e2z)
              + dz * (e1x * e2y - e1y * e2x))  # d . (e1 x e2): negative for a front face
    return facing >= 0.0 if cull == CULL_BACK else facing <= 0.0


NO_RING = (-1, -1, -1)  # no face whose neighbours a ray ignores


@inline
def _in_ring(corners, k, ring):
    """Whether packed triangle k (vertex ids corners[k], (m, 3) int32 in leaf order) has a
    corner in ring (3 vertex ids)."""
    for i in range(3):
        c = corners[k, i]
        if c == ring[0] or c == ring[1] or c == ring[2]:
            return True
    return False


@true_without_filters
def _accepted(filters, tri, k, dx, dy, dz):
    """Whether the candidate hit of packed triangle k passes bvh_first's filters: () passes
    every triangle; (skip2, cull, cullable, ring, corners) drops packed triangle skip2, the
    triangles culled by cull (CULL_*) whose flag in cullable (m,) uint8 (leaf order) is set,
    and with ring (3 vertex ids, NO_RING for none) those with a corner among them (corners
    (m, 3) int32: each packed triangle's vertex ids)."""
    if len(filters) == 0:
        return True
    skip2, cull, cullable, ring, corners = filters
    return k != skip2 and not (cull != CULL_NONE and cullable[k] != 0
                               and _culled(tri, k, dx, dy, dz, cull)) and not (
        ring[0] >= 0 and _in_ring(corners, k, ring))


@inline
def bvh_first(boxes, links, tri, sphere, stack, tstack, ox, oy, oz, dx, dy, dz, t_min, t_max,
              skip=-1, filters=()):
    """Closest triangle hit: (t, k, u, v) with k the packed (leaf-order) index, -1 and MISS if none.
    The packed triangle ``skip`` is ignored (a ray continuing through the surface it just hit),
    and those that the filters drop (see _accepted: another skipped triangle, culling, the
    neighbours of a face). The filters are tested on a candidate hit only, so they cost
    nothing to the boxes and triangles a ray misses, and without them (the batched queries)
    they are compiled away.

    boxes (12 k,) float64 and links (4 k,) int32: the pair records of :mod:`durer.kernels.bvh`,
    flattened (record r at 12 r and 4 r: a constant stride, which indexes faster than a 2-D
    array's run-time one; 10 % on shadow rays); tri (m, 9) float64 packed triangles; sphere (4,)
    float64 a bounding sphere; stack (D,) int32 and tstack (D,) float64 scratch of at least the
    tree depth. A hit leaf is intersected at once; of two hit interior children the nearer is
    visited first, and a popped node farther than the best hit is skipped.
    """
    best, bu, bv, bk = t_max, 0.0, 0.0, -1
    outside = outside_sphere(sphere[0], sphere[1], sphere[2], sphere[3], ox, oy, oz, dx, dy, dz,
                             t_max)
    node, sp = (0 if tri.shape[0] > 0 and not outside else -1), 0
    ix, iy, iz = _inv3(dx, dy, dz, node)
    inv, q, planes = (ix, iy, iz), (ox * ix, oy * iy, oz * iz), _planes(ix, iy, iz)
    while node >= 0:
        ta, tb, ia, ca, ib, cb = _record(boxes, links, node, planes, q, inv, t_min, best)
        for side in range(2):
            first, count, hit = (ia, ca, ta < MISS) if side == 0 else (ib, cb, tb < MISS)
            if count > 0 and hit:
                for k in range(first, first + count):
                    t, u, v = ray_triangle(tri[k, 0], tri[k, 1], tri[k, 2], tri[k, 3],
                                           tri[k, 4], tri[k, 5], tri[k, 6], tri[k, 7],
                                           tri[k, 8], ox, oy, oz, dx, dy, dz, t_min, best)
                    if t < best and k != skip and _accepted(filters, tri, k, dx, dy, dz):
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


_NO_FACES = np.zeros((1, 3), np.int32)  # the faces of no ring (NO_RING never reads them)


@njit
def bvh_any(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max):
    """Whether any triangle is hit with t in (t_min, t_max): the shadow-ray query."""
    return _any_hit(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max, -1,
                    NO_RING, _NO_FACES)


@njit
def bvh_occluded(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max, skip,
                 ring, corners):
    """:func:`bvh_any`, but for the packed triangle ``skip`` (-1: none), which a shadow ray
    leaving a flat triangle cannot meet again, and the triangles with a corner in ring (see
    _accepted), which are ignored."""
    return _any_hit(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max, skip,
                    ring, corners)


@inline
def _any_hit(boxes, links, tri, sphere, stack, ox, oy, oz, dx, dy, dz, t_min, t_max, skip, ring,
             corners):
    """The traversal of bvh_any and bvh_occluded, inlined into each (a call that passes arrays
    would count their references)."""
    ix, iy, iz = _inv(dx), _inv(dy), _inv(dz)
    inv, q, planes = (ix, iy, iz), (ox * ix, oy * iy, oz * iz), _planes(ix, iy, iz)
    outside = outside_sphere(sphere[0], sphere[1], sphere[2], sphere[3], ox, oy, oz, dx, dy, dz,
                             t_max)
    node, sp, hit = (0 if tri.shape[0] > 0 and not outside else -1), 0, False
    while node >= 0:
        ta, tb, ia, ca, ib, cb = _record(boxes, links, node, planes, q, inv, t_min, t_max)
        for side in range(2):
            first, count, near = (ia, ca, ta < MISS) if side == 0 else (ib, cb, tb < MISS)
            if count > 0 and near and not hit:
                for k in range(first, first + count):
                    if not hit:
                        hit = ray_triangle(tri[k, 0], tri[k, 1], tri[k, 2], tri[k, 3],
                                           tri[k, 4], tri[k, 5], tri[k, 6], tri[k, 7],
                                           tri[k, 8], ox, oy, oz, dx, dy, dz, t_min,
                                           t_max)[0] < MISS
                        if hit and (k == skip or (ring[0] >= 0 and _in_ring(corners, k, ring))):
                            hit = False  # tested on a hit only: no cost to the many misses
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


LANES = 8  # rays per bvh_any_packet: two 256-bit vectors of float64 (4, 16 or 32: slower)


@inline
def bvh_any_packet(boxes, links, tri, stack, masks, lanes, active, dx, dy, dz):
    """Any-hit of a packet of LANES rays that share the direction d: an int64 whose bit j is set
    where ray j is blocked. Ray j is traced where bit j of ``active`` is set.

    lanes (8, LANES) float64: the rays' origin x, y, z, t_min and t_max in rows 0-4, rows 5-7
    scratch; stack (D,) int32 and masks (D,) int64: scratch of at least the tree depth.
    Each step tests both children's boxes against every ray of the packet in one loop, which
    LLVM vectorises (the near and far planes are the same for all of them), and goes on with
    the rays that hit each; a triangle's P and det (_triangle_setup) are computed once for the
    packet. Every ray reaches exactly the leaves that :func:`bvh_any` visits for it and tests
    their triangles with the same arithmetic, so the answers are the same. BUNNY-RT shadow
    rays: 2.3x faster than one at a time.
    """
    ix, iy, iz = _inv(dx), _inv(dy), _inv(dz)
    nx, ny, nz, fx, fy, fz = _planes(ix, iy, iz)
    for j in range(LANES):  # origin times inverse direction, as in bvh_any
        lanes[5, j] = lanes[0, j] * ix
        lanes[6, j] = lanes[1, j] * iy
        lanes[7, j] = lanes[2, j] * iz
    done, node, mask, sp = 0, (0 if active != 0 and tri.shape[0] > 0 else -1), active, 0
    while node >= 0:
        r, c = 12 * node, 4 * node
        a0, a1, a2 = boxes[r + nx], boxes[r + ny], boxes[r + nz]
        a3, a4, a5 = boxes[r + fx], boxes[r + fy], boxes[r + fz]
        b0, b1, b2 = boxes[r + 6 + nx], boxes[r + 6 + ny], boxes[r + 6 + nz]
        b3, b4, b5 = boxes[r + 6 + fx], boxes[r + 6 + fy], boxes[r + 6 + fz]
        ma, mb = 0, 0
        for j in range(LANES):
            qx, qy, qz, lo, hi = lanes[5, j], lanes[6, j], lanes[7, j], lanes[3, j], lanes[4, j]
            ta = _slab(a0, a1, a2, a3, a4, a5, qx, qy, qz, ix, iy, iz, lo, hi)
            tb = _slab(b0, b1, b2, b3, b4, b5, qx, qy, qz, ix, iy, iz, lo, hi)
            ma |= np.int64(ta < MISS) << j
            mb |= np.int64(tb < MISS) << j
        ma &= mask
        mb &= mask
        ia, ca, ib, cb = links[c], links[c + 1], links[c + 2], links[c + 3]
        for side in range(2):
            first, count, m = (ia, ca, ma) if side == 0 else (ib, cb, mb)
            m &= ~done
            if count > 0 and m != 0:
                for k in range(first, first + count):
                    px, py, pz, det, inv = _triangle_setup(dx, dy, dz, tri[k, 3], tri[k, 4],
                                                           tri[k, 5], tri[k, 6], tri[k, 7],
                                                           tri[k, 8])
                    hits = 0
                    for j in range(LANES):
                        t = _triangle_hit(tri[k, 0], tri[k, 1], tri[k, 2], tri[k, 3], tri[k, 4],
                                          tri[k, 5], tri[k, 6], tri[k, 7], tri[k, 8], px, py,
                                          pz, det, inv, lanes[0, j], lanes[1, j], lanes[2, j],
                                          dx, dy, dz, lanes[3, j], lanes[4, j])[0]
                        hits |= np.int64(t < MISS) << j
                    done |= hits & m
        ma &= ~done
        mb &= ~done
        go_a = ca == 0 and ma != 0
        go_b = cb == 0 and mb != 0
        node = -1
        if go_a:
            node, mask = ia, ma
            if go_b:
                stack[sp], masks[sp] = ib, mb
                sp += 1
        elif go_b:
            node, mask = ib, mb
        while node < 0 and sp > 0:  # pop, dropping the rays found blocked meanwhile
            sp -= 1
            mask = masks[sp] & ~done
            if mask != 0:
                node = stack[sp]
    return done


# --- batched queries -----------------------------------------------------------------------------

@pjit
def _first_kernel(origins, directions, t_min, t_max, boxes, links, tri, sphere, prim, depth, out_t,
                  out_face, out_uv, workers):
    """Closest hits of many rays: out_t (r,) float64 (inf where none), out_face (r,) int32
    face ids (-1), out_uv (r, 2) float64 barycentric weights of corners 1 and 2.

    origins, directions (r, 3) float64; t_min, t_max (r,) or (1,) float64 (one for all);
    boxes, links (flattened), tri, sphere as in bvh_first; prim (m,) int32 face id per packed
    triangle; depth the tree depth (stack size); workers the number of threads (each claims
    chunks of rays).
    """
    n = origins.shape[0]
    one_min, one_max = t_min.shape[0] == 1, t_max.shape[0] == 1
    n_chunks, counter = (n + _CHUNK - 1) // _CHUNK, np.zeros(1, np.int64)
    for _ in prange(workers):
        stack = np.empty(depth + 1, np.int32)
        tstack = np.empty(depth + 1, np.float64)
        chunk = claim(counter)
        while chunk < n_chunks:
            for i in range(chunk * _CHUNK, min(n, (chunk + 1) * _CHUNK)):
                t, k, u, v = bvh_first(boxes, links, tri, sphere, stack, tstack, origins[i, 0],
                                       origins[i, 1], origins[i, 2], directions[i, 0],
                                       directions[i, 1], directions[i, 2],
                                       t_min[0 if one_min else i], t_max[0 if one_max else i])
                out_t[i] = t if k >= 0 else np.inf
                out_face[i] = prim[k] if k >= 0 else -1
                out_uv[i, 0] = u
                out_uv[i, 1] = v
            chunk = claim(counter)


@inline
def _load_packet(origins, directions, t_min, t_max, sphere, lanes, start, n):
    """Fill ``lanes`` (see bvh_any_packet) with rays start.. (at most LANES, fewer at the end of
    the batch) when they all share the first one's direction; returns the mask of the rays to
    trace (those not outside the bounding sphere) and whether they could be packed."""
    dx, dy, dz = directions[start, 0], directions[start, 1], directions[start, 2]
    one_min, one_max = t_min.shape[0] == 1, t_max.shape[0] == 1
    active, shared = 0, True
    for j in range(LANES):
        i = min(start + j, n - 1)  # past the end: a copy of the last ray, not traced
        shared = shared and (directions[i, 0] == dx and directions[i, 1] == dy
                             and directions[i, 2] == dz)
        ox, oy, oz = origins[i, 0], origins[i, 1], origins[i, 2]
        hi = t_max[0 if one_max else i]
        lanes[0, j], lanes[1, j], lanes[2, j] = ox, oy, oz
        lanes[3, j], lanes[4, j] = t_min[0 if one_min else i], hi
        if start + j < n and not outside_sphere(sphere[0], sphere[1], sphere[2], sphere[3], ox,
                                                oy, oz, dx, dy, dz, hi):
            active |= np.int64(1) << j
    return active, shared


@pjit
def _any_kernel(origins, directions, t_min, t_max, boxes, links, tri, sphere, depth, out, workers):
    """Any-hit of many rays: out (r,) bool, True where a triangle lies in (t_min, t_max).

    Runs of LANES rays with one direction (the shadow rays of a directional light) are traced
    as packets (bvh_any_packet), the others one by one (bvh_any)."""
    n = origins.shape[0]
    one_min, one_max = t_min.shape[0] == 1, t_max.shape[0] == 1
    n_chunks, counter = (n + _CHUNK - 1) // _CHUNK, np.zeros(1, np.int64)
    for _ in prange(workers):
        stack = np.empty(depth + 1, np.int32)
        masks = np.empty(depth + 1, np.int64)
        lanes = np.empty((8, LANES))
        chunk = claim(counter)
        while chunk < n_chunks:
            end = min(n, (chunk + 1) * _CHUNK)
            for start in range(chunk * _CHUNK, end, LANES):
                active, shared = _load_packet(origins, directions, t_min, t_max, sphere, lanes,
                                              start, end)
                if shared:
                    blocked = bvh_any_packet(boxes, links, tri, stack, masks, lanes, active,
                                             directions[start, 0], directions[start, 1],
                                             directions[start, 2])
                    for i in range(start, min(end, start + LANES)):
                        out[i] = (blocked >> (i - start)) & 1 == 1
                    continue
                for i in range(start, min(end, start + LANES)):
                    out[i] = bvh_any(boxes, links, tri, sphere, stack, origins[i, 0],
                                     origins[i, 1], origins[i, 2], directions[i, 0],
                                     directions[i, 1], directions[i, 2],
                                     t_min[0 if one_min else i], t_max[0 if one_max else i])
            chunk = claim(counter)


def intersect_first_kernel(*args):
    """:func:`_first_kernel` (see its docstring for the arguments); its threads share out the
    rays themselves (durer.kernels._intrinsics.claim)."""
    return _first_kernel(*args, get_num_threads())


def intersect_any_kernel(*args):
    """:func:`_any_kernel`; its threads share out the rays themselves (claim)."""
    return _any_kernel(*args, get_num_threads())

"""Slow, obviously right references for the rasterization core, and small test scenes.

Nothing here shares code with durer's kernels: coverage is decided with exact rational
arithmetic from the geometric statement of the fill rule, visibility by casting one ray per
pixel centre in world space, lines by the closed-form nearest-pixel rule.
"""

from __future__ import annotations

from fractions import Fraction
from math import floor

import numpy as np

# --- coverage --------------------------------------------------------------------------------------


def _is_top_left(a, b, c):
    """Is edge a-b of triangle abc (window coordinates, y down) a top or a left edge?

    Top: horizontal with the third corner below it (larger y). Left: not horizontal, with the
    triangle to its right (the third corner has larger x than the edge's line at its height).
    """
    if a[1] == b[1]:
        return c[1] > a[1]
    x_on_edge = a[0] + (c[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
    return c[0] > x_on_edge


def coverage_oracle(tri, width, height):
    """(H, W) bool: pixel centres covered by window triangle tri (3, 2) under the top-left rule.

    A centre strictly inside is covered; one on an edge's line (inside the closed triangle) is
    covered only if every edge through it is top or left. Degenerate triangles cover nothing.
    """
    v = [(Fraction(x), Fraction(y)) for x, y in np.asarray(tri, np.float64)]

    def side(a, b, p):  # twice the signed area of (a, b, p)
        return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])

    area = side(v[0], v[1], v[2])
    out = np.zeros((height, width), bool)
    if area == 0:
        return out
    edges = [(v[1], v[2], v[0]), (v[2], v[0], v[1]), (v[0], v[1], v[2])]
    xs = [p[0] for p in v]
    ys = [p[1] for p in v]
    for i in range(max(0, floor(min(ys)) - 1), min(height, floor(max(ys)) + 2)):
        for j in range(max(0, floor(min(xs)) - 1), min(width, floor(max(xs)) + 2)):
            p = (Fraction(2 * j + 1, 2), Fraction(2 * i + 1, 2))
            ok = True
            for a, b, c in edges:
                s = side(a, b, p) * (1 if area > 0 else -1)
                if s < 0 or (s == 0 and not _is_top_left(a, b, c)):
                    ok = False
                    break
            out[i, j] = ok
    return out


# --- visibility by ray casting ---------------------------------------------------------------------


def _rays(clip_from_world, width, height, dx=0.0, dy=0.0):
    """World points where each pixel centre's ray meets the near and the far plane: (H*W, 3) x 2."""
    j, i = np.meshgrid(np.arange(width) + 0.5 + dx, np.arange(height) + 0.5 + dy)
    nx = 2.0 * j.ravel() / width - 1.0
    ny = 1.0 - 2.0 * i.ravel() / height
    inv = np.linalg.inv(clip_from_world)
    ends = []
    for nz in (-1.0, 1.0):
        q = np.stack([nx, ny, np.full_like(nx, nz), np.ones_like(nx)], 1) @ inv.T
        ends.append(q[:, :3] / q[:, 3:4])
    return ends


def _cast(positions, faces, clip_from_world, width, height, dx=0.0, dy=0.0, sign=1.0):
    """Nearest hit per pixel (farthest when sign = -1): face (P,), window depth (P,), bary (P, 3),
    depth gap to the next hit."""
    a, b = _rays(clip_from_world, width, height, dx, dy)
    d = b - a
    n = len(a)
    best_t = np.full(n, np.inf)
    second_t = np.full(n, np.inf)
    face = np.full(n, -1)
    bary = np.zeros((n, 3))
    for k, (i0, i1, i2) in enumerate(faces):
        v0, v1, v2 = positions[i0], positions[i1], positions[i2]
        mat = np.stack([d, np.broadcast_to(v0 - v1, d.shape), np.broadcast_to(v0 - v2, d.shape)], 2)
        det = np.linalg.det(mat)
        ok = np.abs(det) > 1e-300
        sol = np.zeros((n, 3))
        sol[ok] = np.linalg.solve(mat[ok], (v0 - a)[ok][..., None])[..., 0]
        t, u, v = sol[:, 0], sol[:, 1], sol[:, 2]
        hit = ok & (t >= 0) & (t <= 1) & (u >= 0) & (v >= 0) & (u + v <= 1)
        # the segment from the near to the far plane, parametrised by t, covers the view volume
        t = sign * t
        nearer = hit & (t < best_t)
        second_t = np.where(nearer, best_t, np.where(hit, np.minimum(second_t, t), second_t))
        best_t = np.where(nearer, t, best_t)
        face = np.where(nearer, k, face)
        bary[nearer] = np.stack([1 - u - v, u, v], 1)[nearer]
    best_t, second_t = sign * best_t, sign * second_t
    p = a + np.where(face >= 0, best_t, 0.0)[:, None] * d
    clip = np.concatenate([p, np.ones((n, 1))], 1) @ clip_from_world.T
    with np.errstate(invalid="ignore", divide="ignore"):
        depth = np.where(face >= 0, (clip[:, 2] / clip[:, 3] + 1) / 2, 1.0)
        p2 = a + np.where(np.isfinite(second_t), second_t, 1.0)[:, None] * d
        c2 = np.concatenate([p2, np.ones((n, 1))], 1) @ clip_from_world.T
        gap = np.where(np.isfinite(second_t), np.abs((c2[:, 2] / c2[:, 3] + 1) / 2 - depth), np.inf)
    return face, depth, bary, gap


def raycast(positions, faces, clip_from_world, width, height, jitter=0.02, farthest=False):
    """Per-pixel visible face by ray casting, and which pixels are unambiguous.

    Returns face (H, W) int (-1: none), window depth (H, W), bary (H, W, 3) perspective-correct
    (world-space) barycentrics, and reliable (H, W) bool: the visible face is the same at the
    centre and at centres moved by +-jitter pixel, and no other face is within 1e-7 in depth,
    so the rasterizer's rounding cannot change the answer there. farthest: the farthest hit.
    """
    p = np.asarray(positions, np.float64)
    f = np.asarray(faces)
    m = np.asarray(clip_from_world, np.float64)
    sign = -1.0 if farthest else 1.0
    face, depth, bary, gap = _cast(p, f, m, width, height, sign=sign)
    reliable = gap > 1e-7
    for dx, dy in ((jitter, 0), (-jitter, 0), (0, jitter), (0, -jitter)):
        reliable &= _cast(p, f, m, width, height, dx, dy, sign)[0] == face
    shape = (height, width)
    return face.reshape(shape), depth.reshape(shape), bary.reshape(shape + (3,)), reliable.reshape(shape)


# --- lines -----------------------------------------------------------------------------------------


def line_oracle(p, q):
    """Pixels (row, col) of the segment between integer pixels p = (row, col) and q.

    Along the major axis (columns when |dcol| >= |drow|) every step takes the pixel nearest to
    the exact line, a tie going to the larger minor coordinate.
    """
    (ra, ca), (rb, cb) = p, q
    if abs(cb - ca) >= abs(rb - ra):
        if cb < ca:
            (ra, ca), (rb, cb) = (rb, cb), (ra, ca)
        if ca == cb:
            return {(ra, ca)}
        return {
            (floor(Fraction(ra) + Fraction((c - ca) * (rb - ra), cb - ca) + Fraction(1, 2)), c)
            for c in range(ca, cb + 1)
        }
    return {(r, c) for c, r in line_oracle((ca, ra), (cb, rb))}


# --- scenes ----------------------------------------------------------------------------------------


def cyclic_overlap_triangles():
    """Three long triangles overlapping cyclically: each lies over the next at one crossing.

    Returns (positions (9, 3) float64, faces (3, 3) int32), counter-clockwise seen from +z,
    around the z axis with z in [-0.8, 0.8]; for a camera on the +z axis looking down -z. Each
    triangle rises towards its tip, and by the three-fold symmetry the tip of one crosses over
    the base of the next, so no order of the three faces draws every crossing right.
    """
    pos = []
    for i in range(3):
        a = 2.0 * np.pi * i / 3.0
        d = np.array([np.cos(a), np.sin(a)])  # long axis
        n = np.array([-d[1], d[0]])
        c = 0.45 * n  # each axis passes 0.45 from the centre: the three cross pairwise
        base, tip = c - 1.6 * d, c + 1.6 * d
        for q, z in ((base + 0.3 * n, -0.8), (base - 0.3 * n, -0.8), (tip, 0.8)):
            pos.append([q[0], q[1], z])
    return np.array(pos, np.float64), np.arange(9, dtype=np.int32).reshape(3, 3)


def icosphere(subdivisions=2):
    """Closed unit sphere mesh: (vertices (n, 3) float64, faces (m, 3) int32), outward CCW."""
    t = (1.0 + 5**0.5) / 2.0
    v = [
        (-1, t, 0),
        (1, t, 0),
        (-1, -t, 0),
        (1, -t, 0),
        (0, -1, t),
        (0, 1, t),
        (0, -1, -t),
        (0, 1, -t),
        (t, 0, -1),
        (t, 0, 1),
        (-t, 0, -1),
        (-t, 0, 1),
    ]
    f = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    for _ in range(subdivisions):
        cache, nf = {}, []

        def mid(i, j, cache=cache):
            key = (min(i, j), max(i, j))
            if key not in cache:
                m = verts[i] + verts[j]
                verts.append(m / np.linalg.norm(m))
                cache[key] = len(verts) - 1
            return cache[key]

        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return np.array(verts), np.array(f, np.int32)

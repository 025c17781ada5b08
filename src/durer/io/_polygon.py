"""Triangulating the polygons of a mesh file, vectorised by polygon size.

Triangles come out with the winding of their polygon. Quads are split along the diagonal
through their reflex corner, if any (all at once). Larger convex polygons (all of one size
tested at once) are fanned from their first corner; the others go one by one to
:func:`durer.geometry.polygon.triangulate_polygon` (ear clipping). A polygon that is not
simple (its edges cross), which that refuses, is ear-clipped here as well as it can be, so
that a file with one bad face still loads.
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError
from durer.geometry.polygon import convex_polygons, triangulate_polygon

__all__ = ["triangulate_polygons", "ear_clip"]


def _newell(p: np.ndarray) -> np.ndarray:
    """(k, 3) Newell normals (twice the vector area) of polygons ``p`` : (k, n, 3)."""
    q = np.roll(p, -1, axis=1)
    return np.stack(
        [
            np.sum((p[..., 1] - q[..., 1]) * (p[..., 2] + q[..., 2]), axis=1),
            np.sum((p[..., 2] - q[..., 2]) * (p[..., 0] + q[..., 0]), axis=1),
            np.sum((p[..., 0] - q[..., 0]) * (p[..., 1] + q[..., 1]), axis=1),
        ],
        axis=1,
    )


def _project(p: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """(n, 2) coordinates of a polygon in the plane that keeps it counter-clockwise."""
    ax = int(np.argmax(np.abs(normal)))
    u, v = (ax + 1) % 3, (ax + 2) % 3
    if normal[ax] < 0:
        u, v = v, u
    return p[:, [u, v]]


def _inside(a, b, c, pts) -> np.ndarray:
    """Which of ``pts`` : (k, 2) lie in or on the counter-clockwise triangle (a, b, c)."""

    def side(p, q):
        return (q[0] - p[0]) * (pts[:, 1] - p[1]) - (q[1] - p[1]) * (pts[:, 0] - p[0])

    return (side(a, b) >= 0) & (side(b, c) >= 0) & (side(c, a) >= 0)


def ear_clip(pts2: np.ndarray) -> list[tuple[int, int, int]]:
    """Triangles (local corner ids) of a simple counter-clockwise polygon ``pts2`` : (n, 2).

    O(n^2) ear clipping. A polygon with no ear left (self-intersecting or degenerate) has its
    remaining corners fanned, so every polygon yields n - 2 triangles.
    """
    ring = list(range(len(pts2)))
    tris = []
    while len(ring) > 3:
        n = len(ring)
        for j in range(n):
            i, k = ring[j - 1], ring[(j + 1) % n]
            a, b, c = pts2[i], pts2[ring[j]], pts2[k]
            if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) <= 0:
                continue  # reflex or flat corner: not an ear
            others = [r for r in ring if r not in (i, ring[j], k)]
            inside = _inside(a, b, c, pts2[others]) if others else np.zeros(0, bool)
            same = np.all(pts2[others] == b, axis=1) if others else inside
            if not np.any(inside & ~same):
                tris.append((i, ring[j], k))
                del ring[j]
                break
        else:
            tris.extend((ring[0], ring[m], ring[m + 1]) for m in range(1, len(ring) - 1))
            return tris
    tris.append(tuple(ring))
    return tris


def _quads(base: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(k * 2, 3) corner ids of quads, split along the diagonal through a reflex corner.

    A simple quad has at most one reflex corner, and the diagonal from it is the only one
    inside; this is what ear clipping gives, for all quads at once.
    """
    normal = _newell(p)
    into = p - np.roll(p, 1, axis=1)
    out = np.roll(p, -1, axis=1) - p
    turn = np.einsum("knc,kc->kn", np.cross(into, out), normal)  # < 0 at a reflex corner
    bd = (turn[:, 1] < 0) | (turn[:, 3] < 0)
    ac = np.array([[0, 1, 2], [0, 2, 3]])
    bdt = np.array([[0, 1, 3], [1, 2, 3]])
    return (base[:, None, None] + np.where(bd[:, None, None], bdt, ac)).reshape(-1, 3)


def _one(p: np.ndarray) -> np.ndarray:
    """(n - 2, 3) local triangles of one non-convex polygon ``p`` : (n, 3)."""
    try:
        return triangulate_polygon(p).astype(np.int64)
    except DurerError:  # not simple: clip what ears there are, fan the rest
        return np.array(ear_clip(_project(p, _newell(p[None])[0])), dtype=np.int64)


def _same_size(base: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of polygons of one size n >= 5: fans where convex, ear clipping elsewhere.

    base : (k,) first corner id of each polygon; p : (k, n, 3) their corners.
    Returns (tris : (k * (n - 2), 3) corner ids, rows : (k * (n - 2),) row in ``base``).
    """
    k, n = p.shape[:2]
    flat = np.all(np.abs(_newell(p)) == 0, axis=1)  # degenerate: nothing better than a fan
    convex = convex_polygons(p) | flat
    fan = np.stack([np.zeros(n - 2, np.int64), np.arange(1, n - 1), np.arange(2, n)], axis=1)
    local = np.broadcast_to(fan, (k, n - 2, 3)).copy()
    for r in np.flatnonzero(~convex):
        local[r] = _one(p[r])
    tris = (base[:, None, None] + local).reshape(-1, 3)
    return tris, np.repeat(np.arange(k), n - 2)


def triangulate_polygons(sizes: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate polygons laid end to end.

    sizes : (p,) int64 corner count of each polygon, all >= 3.
    points : (sum(sizes), 3) float64 position of each corner, polygon after polygon.
    Returns (tris : (m, 3) int64 corner ids into ``points``, poly : (m,) int64 polygon of each
    triangle), triangles in polygon order.
    """
    sizes = np.asarray(sizes, dtype=np.int64)
    if len(sizes) == 0:
        return np.zeros((0, 3), np.int64), np.zeros(0, np.int64)
    if np.all(sizes == 3):
        return np.arange(3 * len(sizes), dtype=np.int64).reshape(-1, 3), np.arange(len(sizes))
    offsets = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    all_tris, all_poly = [], []
    for n in np.unique(sizes).tolist():
        ids = np.flatnonzero(sizes == n)
        base = offsets[ids]
        if n == 3:
            tris, rows = base[:, None] + np.arange(3), np.arange(len(ids))
        elif n == 4:
            tris, rows = _quads(base, points[base[:, None] + np.arange(4)]), np.repeat(np.arange(len(ids)), 2)
        else:
            tris, rows = _same_size(base, points[base[:, None] + np.arange(n)])
        all_tris.append(tris)
        all_poly.append(ids[rows])
    tris, poly = np.concatenate(all_tris), np.concatenate(all_poly)
    order = np.argsort(poly, kind="stable")
    return tris[order], poly[order]

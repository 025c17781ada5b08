"""Planar polygons and triangles: areas, barycentric coordinates, containment, triangulation.

Polygons are ``(n, 2)`` or ``(n, 3)`` float64 vertex arrays in order, the closing edge implied.
Triangle functions are batched: their arguments broadcast against each other.
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError

__all__ = [
    "polygon_area_2d",
    "polygon_vector_area",
    "polygon_area_3d",
    "polygon_normal",
    "barycentric_2d",
    "barycentric_3d",
    "point_in_triangle",
    "convex_polygons",
    "triangulate_polygon",
]


def _points(points, dims, what="polygon"):
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] not in dims:
        raise DurerError(f"{what} must have shape (n, {' or '.join(map(str, dims))}), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise DurerError(f"{what} has non-finite coordinates")
    return p


def polygon_area_2d(points):
    """Signed area of a 2D polygon by the shoelace formula: positive when counter-clockwise.

    points : (n, 2) float64.  Returns a float (0 for fewer than 3 points).
    """
    p = _points(points, (2,))
    x, y = p[:, 0], p[:, 1]
    return float(0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def polygon_vector_area(points):
    """Vector area of a 3D polygon: half the sum of ``p_i x p_(i+1)`` (Newell's method).

    points : (n, 3) float64.  Returns (3,) float64: normal to a planar polygon, pointing the way
    its counter-clockwise side faces, with length equal to its area.  Accumulated relative to the
    first vertex so that a polygon far from the origin keeps its precision.
    """
    p = _points(points, (3,))
    if len(p) < 3:
        return np.zeros(3)
    q = p - p[0]
    return 0.5 * np.cross(q, np.roll(q, -1, axis=0)).sum(axis=0)


def polygon_area_3d(points):
    """Area of a planar 3D polygon: the length of its vector area.  points : (n, 3) float64."""
    return float(np.linalg.norm(polygon_vector_area(points)))


def polygon_normal(points):
    """Unit normal of a 3D polygon (its vector area normalised).

    points : (n, 3) float64.  Raises DurerError for a polygon of zero area.
    """
    a = polygon_vector_area(points)
    norm = np.linalg.norm(a)
    if not norm > 0.0:
        raise DurerError("a polygon of zero area has no normal")
    return a / norm


def barycentric_2d(p, a, b, c):
    """Barycentric coordinates of points with respect to 2D triangles.

    p, a, b, c : (..., 2) float64, broadcast together.  Returns (..., 3) float64 weights
    (wa, wb, wc) with ``p = wa a + wb b + wc c`` and wa + wb + wc = 1.  A degenerate triangle
    (zero area) gives NaN weights.
    """
    p, a, b, c = (np.asarray(x, dtype=np.float64) for x in (p, a, b, c))
    e1, e2, d = b - a, c - a, p - a
    det = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]  # twice the signed area
    with np.errstate(divide="ignore", invalid="ignore"):
        det = np.where(det == 0.0, np.nan, det)
        wb = (d[..., 0] * e2[..., 1] - d[..., 1] * e2[..., 0]) / det  # Cramer's rule
        wc = (e1[..., 0] * d[..., 1] - e1[..., 1] * d[..., 0]) / det
    return np.stack([1.0 - wb - wc, wb, wc], axis=-1)


def barycentric_3d(p, a, b, c):
    """Barycentric coordinates of points projected onto the planes of 3D triangles.

    p, a, b, c : (..., 3) float64, broadcast together.  Returns (..., 3) float64 weights that
    sum to 1 and reproduce the orthogonal projection of p onto the triangle's plane.  Solves the
    normal equations of ``p - a = wb (b - a) + wc (c - a)`` in least squares; a degenerate
    triangle gives NaN weights.
    """
    p, a, b, c = (np.asarray(x, dtype=np.float64) for x in (p, a, b, c))
    e1, e2, d = b - a, c - a, p - a
    d11, d12, d22 = (np.sum(x * y, axis=-1) for x, y in ((e1, e1), (e1, e2), (e2, e2)))
    d1, d2 = np.sum(d * e1, axis=-1), np.sum(d * e2, axis=-1)
    det = d11 * d22 - d12 * d12  # |e1 x e2|^2 by Lagrange's identity
    with np.errstate(divide="ignore", invalid="ignore"):
        det = np.where(det <= 1e-30 * d11 * d22, np.nan, det)
        wb = (d22 * d1 - d12 * d2) / det
        wc = (d11 * d2 - d12 * d1) / det
    return np.stack([1.0 - wb - wc, wb, wc], axis=-1)


def point_in_triangle(p, a, b, c, tol=1e-12):
    """Whether points lie in triangles (edges included), in 2D or 3D.

    p, a, b, c : (..., 2) or (..., 3) float64, broadcast together.
    tol : slack allowed on each barycentric weight (a point counts as inside when every weight
        is >= -tol); in 3D the point must also lie within ``tol`` times the longest edge of the
        triangle's plane.
    Returns (...,) bool; False for degenerate triangles.
    """
    p, a, b, c = (np.asarray(x, dtype=np.float64) for x in (p, a, b, c))
    dim = p.shape[-1]
    if dim not in (2, 3) or any(x.shape[-1] != dim for x in (a, b, c)):
        raise DurerError("point_in_triangle needs points that are all 2D or all 3D")
    w = barycentric_2d(p, a, b, c) if dim == 2 else barycentric_3d(p, a, b, c)
    with np.errstate(invalid="ignore"):
        inside = np.all(w >= -tol, axis=-1)
    if dim == 3:
        proj = w[..., 0:1] * a + w[..., 1:2] * b + w[..., 2:3] * c
        edge = np.max([np.linalg.norm(x - y, axis=-1) for x, y in ((a, b), (b, c), (c, a))], axis=0)
        with np.errstate(invalid="ignore"):
            inside &= np.linalg.norm(p - proj, axis=-1) <= tol * edge
    return inside


def _project_to_plane(p):
    """(..., n, 2) coordinates of 3D polygons (..., n, 3) in their dominant coordinate planes,
    keeping the winding: counter-clockwise about the polygon's normal stays counter-clockwise."""
    q = p - p[..., :1, :]
    normal = np.cross(q, np.roll(q, -1, axis=-2)).sum(axis=-2)  # Newell: twice the vector area
    axis = np.argmax(np.abs(normal), axis=-1)  # drop the coordinate the normal is largest along
    keep = np.array([(1, 2), (2, 0), (0, 1)])[axis]  # cyclic: ccw as seen from +axis
    keep = np.where((np.take_along_axis(normal, axis[..., None], -1) >= 0), keep, keep[..., ::-1])
    return np.take_along_axis(p, np.broadcast_to(keep[..., None, :], p.shape[:-1] + (2,)), -1)


def convex_polygons(polygons):
    """Which polygons are strictly convex (so that the fan from vertex 0 triangulates them).

    polygons : (k, n, 2) or (k, n, 3) float64, k polygons of n >= 3 vertices each; 3D ones are
    taken in their dominant coordinate plane.  Returns (k,) bool: every corner turns the same
    way by more than a straight angle's rounding, and the boundary winds round once.  A batch
    test lets a file reader fan its convex faces at once and ear-clip only the others.
    """
    p = np.asarray(polygons, dtype=np.float64)
    if p.ndim != 3 or p.shape[1] < 3 or p.shape[2] not in (2, 3):
        raise DurerError(f"polygons must have shape (k, n >= 3, 2 or 3), got {p.shape}")
    q = _project_to_plane(p) if p.shape[2] == 3 else p
    e = np.roll(q, -1, axis=1) - q  # edge i runs from vertex i to vertex i + 1
    e_in = np.roll(e, 1, axis=1)
    cross = e_in[..., 0] * e[..., 1] - e_in[..., 1] * e[..., 0]  # turn at each vertex
    dot = np.sum(e_in * e, axis=-1)
    scale = np.ptp(q, axis=1).max(axis=-1)
    sign = np.where(cross.sum(axis=1) >= 0, 1.0, -1.0)
    turns = sign[:, None] * cross
    with np.errstate(invalid="ignore"):
        strictly = np.all(turns > 1e-12 * (scale * scale)[:, None], axis=1)
        once = np.sum(np.arctan2(turns, dot), axis=1) < 3.0 * np.pi  # a star turns 4 pi
    return strictly & once & np.all(np.isfinite(q), axis=(1, 2))


def _proper_crossing(p):
    """True if two non-adjacent edges of the polygon cross at a single interior point."""
    n = len(p)
    a, b = p, np.roll(p, -1, axis=0)
    for start in range(0, n, 256):  # blocks of edges against all edges bound the memory
        i = np.arange(start, min(n, start + 256))[:, None]
        j = np.arange(n)[None, :]
        pairs = (j > i + 1) & ~((i == 0) & (j == n - 1))  # each pair once, neighbours excluded
        if not pairs.any():
            continue
        ii, jj = np.broadcast_to(i, pairs.shape)[pairs], np.broadcast_to(j, pairs.shape)[pairs]

        def orient(o, u, v):
            return np.sign((u[:, 0] - o[:, 0]) * (v[:, 1] - o[:, 1]) - (u[:, 1] - o[:, 1]) * (v[:, 0] - o[:, 0]))

        d1, d2 = orient(a[ii], b[ii], a[jj]), orient(a[ii], b[ii], b[jj])
        d3, d4 = orient(a[jj], b[jj], a[ii]), orient(a[jj], b[jj], b[ii])
        if np.any((d1 * d2 < 0) & (d3 * d4 < 0)):
            return True
    return False


def _cross(o, u, v):
    return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])


class _EarClipper:
    """Ear clipping of a simple 2D polygon: O(n^2), vectorised over the remaining vertices."""

    def __init__(self, q, sign):
        self.q = q * (1.0, sign)  # mirror a clockwise polygon in y: work counter-clockwise
        n = len(q)
        self.prev = np.roll(np.arange(n), 1)
        self.next = np.roll(np.arange(n), -1)
        self.alive = np.ones(n, dtype=bool)
        scale = np.ptp(q, axis=0).max()
        self.tol = 1e-12 * scale * scale  # twice-area below which a corner counts as straight
        self.ear = np.array([self._is_ear(i) for i in range(n)])

    def _is_ear(self, i):
        a, b, c = self.prev[i], i, self.next[i]
        qa, qb, qc = self.q[a], self.q[b], self.q[c]
        if _cross(qa, qb, qc) <= self.tol:  # reflex or straight corners are not ears
            return False
        others = self.alive.copy()
        others[[a, b, c]] = False
        r = self.q[others]
        # A vertex at one of the corners' positions (a polygon touching itself) does not block.
        same = np.all(r == qa, axis=1) | np.all(r == qb, axis=1) | np.all(r == qc, axis=1)
        r = r[~same]
        inside = (
            (_cross(qa, qb, r.T) >= -self.tol) & (_cross(qb, qc, r.T) >= -self.tol) & (_cross(qc, qa, r.T) >= -self.tol)
        )
        return not inside.any()

    def _clip(self, i):
        a, c = self.prev[i], self.next[i]
        self.next[a], self.prev[c] = c, a
        self.alive[i] = self.ear[i] = False
        self.ear[a], self.ear[c] = self._is_ear(a), self._is_ear(c)
        return a, i, c

    def _flat_rest(self):
        """Fan over what is left when no ear is: fine if it has no area, else not simple."""
        i = int(np.flatnonzero(self.alive)[0])
        ring = [i]
        while self.next[ring[-1]] != i:
            ring.append(int(self.next[ring[-1]]))
        if abs(polygon_area_2d(self.q[ring])) > self.tol * len(ring):
            raise DurerError("polygon cannot be triangulated: it is not simple (self-intersecting or overlapping)")
        return [(ring[0], ring[k], ring[k + 1]) for k in range(1, len(ring) - 1)]

    def run(self):
        triangles, left, i = [], len(self.q), 0
        while left > 3:
            candidates = np.flatnonzero(self.ear)
            if len(candidates) == 0:
                # A clipped vertex may have been the only blocker of some other corner: only
                # the neighbours were re-examined, so look at every corner again before giving up.
                alive = np.flatnonzero(self.alive)
                self.ear[alive] = [self._is_ear(k) for k in alive]
                candidates = np.flatnonzero(self.ear)
            if len(candidates) == 0:
                return triangles + self._flat_rest()
            after = candidates[candidates >= i]  # continue round the polygon: fewer slivers
            i = int(after[0] if len(after) else candidates[0])
            triangles.append(self._clip(i))
            i, left = int(self.next[i]), left - 1
        last = np.flatnonzero(self.alive)
        triangles.append((self.prev[last[0]], last[0], self.next[last[0]]))
        return triangles


def triangulate_polygon(points):
    """Split a simple planar polygon into triangles by ear clipping.

    points : (n, 2) or (n, 3) float64, n >= 3, in order around the polygon; a 3D polygon is
        projected onto its dominant coordinate plane.  Convex or not; collinear vertices are
        allowed and give no zero-area triangle when the polygon has area.
    Returns (n - 2, 3) int32 indices into ``points``; each triangle has the polygon's winding
    (counter-clockwise triangles for a counter-clockwise polygon).  A polygon with all its
    points on a line gives the fan from vertex 0 (zero-area triangles).
    Raises DurerError for fewer than 3 points, non-finite coordinates, or a polygon found not
    to be simple: two edges crossing, winding round more than once, folding onto itself.
    """
    p = _points(points, (2, 3))
    n = len(p)
    if n < 3:
        raise DurerError(f"a polygon needs at least 3 points, got {n}")
    fan = np.stack([np.zeros(n - 2, int), np.arange(1, n - 1), np.arange(2, n)], axis=1)
    if n == 3:
        return fan.astype(np.int32)
    q = _project_to_plane(p) if p.shape[1] == 3 else p
    area = polygon_area_2d(q)
    scale = np.ptp(q, axis=0).max()
    if abs(area) <= 1e-12 * scale * scale:
        spread = np.linalg.svd(q - q.mean(axis=0), compute_uv=False)
        if spread[1] <= 1e-12 * max(scale, spread[0]) * np.sqrt(n):
            return fan.astype(np.int32)  # all on a line: zero-area triangles are all there is
        if _proper_crossing(q):
            raise DurerError("polygon is self-intersecting: two of its edges cross")
        raise DurerError("polygon has zero area without lying on a line: it folds onto itself")
    if convex_polygons(q[None])[0]:
        return fan.astype(np.int32)  # strictly convex: any fan is a triangulation
    if _proper_crossing(q):
        raise DurerError("polygon is self-intersecting: two of its edges cross")
    return np.asarray(_EarClipper(q, 1.0 if area > 0 else -1.0).run(), dtype=np.int32)

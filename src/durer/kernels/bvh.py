"""Bounding volume hierarchy over triangles: a binned-SAH build, flattened into plain arrays.

The tree is built top-down (Wald 2007, "On fast construction of SAH-based bounding volume
hierarchies"): at every node the triangles' bounding-box centroids are sorted into ``N_BINS``
bins along each axis, the surface area heuristic

    cost(split) = C_TRAV + (A_left n_left + A_right n_right) / A_node        (one triangle test = 1)

is evaluated at every bin boundary, and the triangles are partitioned in place at the best one.
A node with at most ``max_leaf`` triangles becomes a leaf when that is cheaper (n >= cost);
a larger node whose centroids all coincide is split at its middle instead.

The build writes nodes (bounds, index, count: an interior node's children are adjacent,
index is the left one; a leaf's index is its first triangle, count > 0 its size), then
:func:`flatten_pairs` regroups them for traversal: record k describes the two children of one
interior node, which is all a traversal step reads:

| array | shape, dtype | meaning |
|---|---|---|
| boxes | (k, 12) float64 | child A's bounds lo x, y, z, hi x, y, z, then child B's |
| links | (k, 4) int32 | child A's index (leaf: first triangle; interior: its own record) and count (0: interior), then child B's |
| prim | (m,) int32 | face id of each triangle, in leaf order |

Record 0 holds the root's children. Bounds are float64 but rounded outwards to float32 values
during the build (the binning runs on float32 boxes), so a box never shrinks; float64 is read
faster by the traversal than float32, which it would convert to float64 at every test.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import njit

__all__ = [
    "C_TRAV",
    "MAX_LEAF",
    "N_BINS",
    "build_kernel",
    "flatten_pairs",
    "pack_triangles",
    "triangle_records",
]

N_BINS = 16  # bins per axis: 16 is within a few % of a full sweep's quality (Wald 2007)
C_TRAV = 1.0  # cost of visiting a node, in triangle tests
MAX_LEAF = 4  # the largest leaf the SAH may choose


@njit
def _down(x):
    """A float32 <= x (float64 in): bounds must never shrink. 2.4e-7 is two float32 ulps
    relative, 1e-37 covers the float32 denormals."""
    return np.float32(x - abs(x) * 2.4e-7 - 1e-37)


@njit
def _up(x):
    return np.float32(x + abs(x) * 2.4e-7 + 1e-37)


@njit
def triangle_records(positions, faces, rec, keep):
    """Bounds of every non-degenerate triangle; returns how many were kept.

    positions (N, 3) float64; faces (M, 3) int32; rec (M, 6) float32 and keep (M,) int32 are
    filled in their first ``count`` rows with the kept triangles' bounds and face ids. A
    triangle of zero area (|e1 x e2| <= 1e-14 |e1| |e2|) can be hit by no ray and is dropped.
    """
    count = 0
    for f in range(faces.shape[0]):
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        e1 = (positions[b, 0] - positions[a, 0], positions[b, 1] - positions[a, 1],
              positions[b, 2] - positions[a, 2])
        e2 = (positions[c, 0] - positions[a, 0], positions[c, 1] - positions[a, 1],
              positions[c, 2] - positions[a, 2])
        nx = e1[1] * e2[2] - e1[2] * e2[1]
        ny = e1[2] * e2[0] - e1[0] * e2[2]
        nz = e1[0] * e2[1] - e1[1] * e2[0]
        l1 = e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]
        l2 = e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2]
        if not nx * nx + ny * ny + nz * nz > 1e-28 * l1 * l2:
            continue
        for k in range(3):
            lo = min(positions[a, k], positions[b, k], positions[c, k])
            hi = max(positions[a, k], positions[b, k], positions[c, k])
            rec[count, k] = _down(lo)
            rec[count, k + 3] = _up(hi)
        keep[count] = f
        count += 1
    return count


# Every helper below indexes its arrays itself and calls nothing that takes an array: a call
# passing arrays from inside a loop costs atomic reference-count updates that numba cannot
# always prune. Bounds of the doubled centroids (lo + hi per axis) drive the binning.

@njit
def _half_area(x0, y0, z0, x1, y1, z1):
    """Half the surface area of a box; 0 for an empty one."""
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    if dx < 0.0 or dy < 0.0 or dz < 0.0:
        return 0.0
    return dx * dy + dy * dz + dz * dx


@njit
def _bin_of(c, lo, scale, nb):
    """Bin of a doubled centroid coordinate c (the same arithmetic binning and partitioning)."""
    return min(max(int((c - lo) * scale), 0), nb - 1)


@njit
def _bins_for(count):
    """Fewer bins for small nodes, whose binning cost is mostly setting the bins up."""
    return min(N_BINS, 4 + count // 4)


@njit
def _fill_bins(rec, s, e, cbs, row, bins, counts, nb):
    """Bin triangles s..e-1 along the three axes by doubled centroid; cbs[row] (6,) holds the
    centroid bounds. bins (3, N_BINS, 6) float64 bounds and counts (3, N_BINS), filled."""
    for a in range(3):
        for k in range(nb):
            counts[a, k] = 0
            for j in range(3):
                bins[a, k, j] = np.inf
                bins[a, k, j + 3] = -np.inf
    lx, ly, lz = cbs[row, 0], cbs[row, 1], cbs[row, 2]
    ex, ey, ez = cbs[row, 3] - lx, cbs[row, 4] - ly, cbs[row, 5] - lz
    kx = nb / ex if ex > 0.0 else 0.0  # 0: the axis is flat, every centroid in bin 0
    ky = nb / ey if ey > 0.0 else 0.0
    kz = nb / ez if ez > 0.0 else 0.0
    for i in range(s, e):
        x0, y0, z0, x1, y1, z1 = rec[i, 0], rec[i, 1], rec[i, 2], rec[i, 3], rec[i, 4], rec[i, 5]
        bx = _bin_of(x0 + x1, lx, kx, nb)
        by = _bin_of(y0 + y1, ly, ky, nb)
        bz = _bin_of(z0 + z1, lz, kz, nb)
        for a, k in ((0, bx), (1, by), (2, bz)):
            counts[a, k] += 1
            bins[a, k, 0] = min(bins[a, k, 0], x0)
            bins[a, k, 1] = min(bins[a, k, 1], y0)
            bins[a, k, 2] = min(bins[a, k, 2], z0)
            bins[a, k, 3] = max(bins[a, k, 3], x1)
            bins[a, k, 4] = max(bins[a, k, 4], y1)
            bins[a, k, 5] = max(bins[a, k, 5], z1)


@njit
def _best_split(bins, counts, cbs, row, nb, right_area, right_n):
    """(cost, axis, bin) of the cheapest split, areas unnormalised; axis -1 when none exists."""
    best, best_axis, best_bin = np.inf, -1, 0
    for a in range(3):
        if not cbs[row, a + 3] - cbs[row, a] > 0.0:
            continue
        x0, y0, z0, x1, y1, z1 = np.inf, np.inf, np.inf, -np.inf, -np.inf, -np.inf
        n = 0
        for k in range(nb - 1, 0, -1):  # right sides, from the top bin down
            n += counts[a, k]
            x0, y0, z0 = min(x0, bins[a, k, 0]), min(y0, bins[a, k, 1]), min(z0, bins[a, k, 2])
            x1, y1, z1 = max(x1, bins[a, k, 3]), max(y1, bins[a, k, 4]), max(z1, bins[a, k, 5])
            right_area[k] = _half_area(x0, y0, z0, x1, y1, z1)
            right_n[k] = n
        x0, y0, z0, x1, y1, z1 = np.inf, np.inf, np.inf, -np.inf, -np.inf, -np.inf
        n = 0
        for k in range(1, nb):  # split between bins k - 1 and k
            n += counts[a, k - 1]
            j = k - 1
            x0, y0, z0 = min(x0, bins[a, j, 0]), min(y0, bins[a, j, 1]), min(z0, bins[a, j, 2])
            x1, y1, z1 = max(x1, bins[a, j, 3]), max(y1, bins[a, j, 4]), max(z1, bins[a, j, 5])
            if n > 0 and right_n[k] > 0:
                cost = _half_area(x0, y0, z0, x1, y1, z1) * n + right_area[k] * right_n[k]
                if cost < best:
                    best, best_axis, best_bin = cost, a, k
    return best, best_axis, best_bin


@njit
def _partition(rec, prim, s, e, axis, split, nb, cbs, row):
    """Move the triangles of bins < split before the others; returns the first right index.

    The centroid bounds of the node (cbs[row]) are read, then cbs[row] and cbs[row + 1] are
    overwritten with those of the right and the left part.
    """
    lo = cbs[row, axis]
    scale = nb / (cbs[row, axis + 3] - lo)
    for r in (row, row + 1):
        for k in range(3):
            cbs[r, k] = np.inf
            cbs[r, k + 3] = -np.inf
    i, j = s, e - 1
    while i <= j:
        left = _bin_of(rec[i, axis] + rec[i, axis + 3], lo, scale, nb) < split
        if not left:
            for k in range(6):
                rec[i, k], rec[j, k] = rec[j, k], rec[i, k]
            prim[i], prim[j] = prim[j], prim[i]
        r = row + 1 if left else row
        at = i if left else j
        for k in range(3):
            c = rec[at, k] + rec[at, k + 3]
            cbs[r, k] = min(cbs[r, k], c)
            cbs[r, k + 3] = max(cbs[r, k + 3], c)
        if left:
            i += 1
        else:
            j -= 1
    return i


@njit
def _range_bounds(rec, s, e, out, o, cbs, row):
    """Bounds of triangles s..e-1 into out[o] and their doubled-centroid bounds into cbs[row]."""
    for k in range(3):
        out[o, k] = np.inf
        out[o, k + 3] = -np.inf
        cbs[row, k] = np.inf
        cbs[row, k + 3] = -np.inf
    for i in range(s, e):
        for k in range(3):
            out[o, k] = min(out[o, k], rec[i, k])
            out[o, k + 3] = max(out[o, k + 3], rec[i, k + 3])
            c = rec[i, k] + rec[i, k + 3]
            cbs[row, k] = min(cbs[row, k], c)
            cbs[row, k + 3] = max(cbs[row, k + 3], c)


@njit
def _emit_children(node_bounds, left, bins, axis, split, nb):
    """Write the bounds of the two children of a binned split (left child index ``left``)."""
    for c in range(2):
        k0, k1 = (0, split) if c == 0 else (split, nb)
        for j in range(3):
            lo, hi = np.inf, -np.inf
            for k in range(k0, k1):
                lo = min(lo, bins[axis, k, j])
                hi = max(hi, bins[axis, k, j + 3])
            node_bounds[left + c, j] = lo
            node_bounds[left + c, j + 3] = hi


@njit
def build_kernel(rec, prim, max_leaf, node_bounds, node_index, node_count):
    """Build the tree over the first n = len(prim) records; returns (nodes used, depth).

    rec (n, 6) float32 triangle bounds and prim (n,) int32 face ids, both permuted into leaf
    order; node_bounds (2n, 6) float32, node_index and node_count (2n,) int32, filled.
    """
    n = prim.shape[0]
    bins = np.empty((3, N_BINS, 6))
    counts = np.zeros((3, N_BINS), np.int64)
    right_area = np.empty(N_BINS)
    right_n = np.empty(N_BINS, np.int64)
    work = np.empty((n + 1, 4), np.int64)  # pending nodes: node, start, end, depth
    cbs = np.empty((n + 2, 6))  # and their doubled-centroid bounds
    _range_bounds(rec, 0, n, node_bounds, 0, cbs, 0)
    work[0, 0], work[0, 1], work[0, 2], work[0, 3] = 0, 0, n, 1
    sp, used, depth = 1, 1, 1
    while sp > 0:
        sp -= 1
        nd, s, e, d = work[sp, 0], work[sp, 1], work[sp, 2], work[sp, 3]
        depth = max(depth, d)
        count = e - s
        nb = _bins_for(count)
        cost, axis, split = np.inf, -1, 0
        if count > 1:
            _fill_bins(rec, s, e, cbs, sp, bins, counts, nb)
            cost, axis, split = _best_split(bins, counts, cbs, sp, nb, right_area, right_n)
        b = node_bounds
        area = _half_area(b[nd, 0], b[nd, 1], b[nd, 2], b[nd, 3], b[nd, 4], b[nd, 5])
        if count == 1 or (count <= max_leaf and (axis < 0 or area <= 0.0
                                                 or count <= C_TRAV + cost / area)):
            node_index[nd] = s
            node_count[nd] = count
            continue
        left = used
        used += 2
        node_index[nd] = left
        node_count[nd] = 0
        if axis >= 0:  # cbs[sp], cbs[sp + 1] become the right and left parts' bounds
            m = _partition(rec, prim, s, e, axis, split, nb, cbs, sp)
            _emit_children(node_bounds, left, bins, axis, split, nb)
        else:  # every centroid coincides: no plane separates them, halve the range
            m = s + count // 2
            _range_bounds(rec, s, m, node_bounds, left, cbs, sp + 1)
            _range_bounds(rec, m, e, node_bounds, left + 1, cbs, sp)
        work[sp, 0], work[sp, 1], work[sp, 2], work[sp, 3] = left + 1, m, e, d + 1
        work[sp + 1, 0], work[sp + 1, 1], work[sp + 1, 2], work[sp + 1, 3] = left, s, m, d + 1
        sp += 2
    return used, depth


@njit
def pack_triangles(positions, faces, prim, out):
    """Triangles in leaf order for intersection: out (m, 9) float64 rows of v0, e1, e2.

    positions (N, 3) float64; faces (M, 3) int32; prim (m,) int32 face ids.
    """
    for i in range(prim.shape[0]):
        f = prim[i]
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        for k in range(3):
            out[i, k] = positions[a, k]
            out[i, k + 3] = positions[b, k] - positions[a, k]
            out[i, k + 6] = positions[c, k] - positions[a, k]


@njit
def flatten_pairs(node_bounds, node_index, node_count, used, boxes, links):
    """Regroup nodes 0..used-1 into pair records; returns how many were written.

    boxes (k, 12) float64 and links (k, 4) int32 with k >= max(1, (used - 1) // 2). A root
    that is a leaf gets one record whose child B is an empty box.
    """
    if used == 1 or node_count[0] > 0:  # the root is a leaf: child A is the root itself
        for j in range(3):
            boxes[0, j], boxes[0, j + 3] = node_bounds[0, j], node_bounds[0, j + 3]
            boxes[0, 6 + j], boxes[0, 9 + j] = np.inf, -np.inf
        links[0, 0], links[0, 1], links[0, 2], links[0, 3] = node_index[0], node_count[0], 0, 0
        return 1
    n_pairs = (used - 1) // 2
    for k in range(n_pairs):
        for c in range(2):
            node = 2 * k + 1 + c  # children are allocated in pairs after the root
            for j in range(6):
                boxes[k, 6 * c + j] = node_bounds[node, j]
            leaf = node_count[node] > 0
            links[k, 2 * c] = node_index[node] if leaf else (node_index[node] - 1) // 2
            links[k, 2 * c + 1] = node_count[node]
    return n_pairs

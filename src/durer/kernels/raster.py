"""Rasterization: edge functions, the top-left fill rule and the depth test, strip by strip.

Coverage. A pixel (row i, column j) is sampled at its centre (j + 1/2, i + 1/2). The edge
function of edge a -> b is ``E(p) = (xb - xa)(py - ya) - (yb - ya)(px - xa)``. Window x and y
are snapped to 1/256 pixel and lie within the guard band (|x| < 2**16), so E at a pixel centre
is a multiple of 2**-16 below 2**35 in magnitude: float64 computes it, and every step of it,
exactly. Each triangle is oriented to positive area (clockwise on the screen, window y being
downward); a centre is covered when every edge function is > 0, or == 0 on an edge that is
"top" or "left":

* top edge: horizontal, with the triangle below it on the screen (at larger window y);
  in the oriented triangle, dy == 0 and dx > 0;
* left edge: not horizontal, with the triangle to its right (at larger window x);
  in the oriented triangle, dy < 0.

Two triangles sharing an edge see it with opposite directions, so a centre on it is covered by
exactly one of them. The rule is applied by subtracting the grain 2**-16 from the edge
functions of the other edges (E > 0 is E - 2**-16 >= 0) and testing >= 0.

Depth. Window z is affine in window x, y: z = z0 + l1 (z1 - z0) + l2 (z2 - z0) with the
screen-space barycentrics l_k = E_k / area from the exact edge functions, so any strip split
gives bit-identical depths. Depths are stored as float32, clamped to [0, 1].

Order. Strips are rasterized in parallel, interleaved over the threads (strip s by thread
s mod T) so that an object in one part of the screen still spreads over all threads. Inside a
strip, items are drawn in draw order and pixels in row-major order, so the result does not
depend on the number of threads, and compare "always" gives the painter's algorithm.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import inline, njit, pjit, prange
from durer.kernels.raster_bin import pixel_bounds, signed_area

__all__ = ["COMPARES", "MODE_ZBUFFER", "MODE_COUNT", "MODE_EMIT", "passes", "raster_kernel"]

#: Depth compare functions, in OpenGL's order (GL_NEVER + id): bit 0 of the id passes z < d,
#: bit 1 passes z == d, bit 2 passes z > d.
COMPARES = ("never", "less", "equal", "less_equal", "greater", "not_equal", "greater_equal", "always")
WIDE = 16  # bounding boxes at least this many columns wide take the vectorized row loop

MODE_ZBUFFER = 0  # depth-test and write depth and item id per pixel
MODE_COUNT = 1  # count the fragments passing the test against a fixed depth buffer, per strip
MODE_EMIT = 2  # write those fragments out, in draw order


@inline
def passes(lt, eq, gt, z, d):
    """Depth test of fragment depth z against stored d; (lt, eq, gt) = bits 0, 1, 2 of the compare id."""
    return (lt & (z < d)) | (eq & (z == d)) | (gt & (z > d))  # branch-free: it vectorizes


_GRAIN = 2.0**-16  # the spacing of edge function values at pixel centres


@inline
def _edge(xa, ya, xb, yb, sign, px, py):
    """Oriented edge a -> b: (value at (px, py) less the fill rule's grain, step per column, per row, grain)."""
    dx = sign * (xb - xa)
    dy = sign * (yb - ya)
    grain = 0.0 if (dy < 0.0 or (dy == 0.0 and dx > 0.0)) else _GRAIN  # top-left edges keep their centres
    return dx * (py - ya) - dy * (px - xa) - grain, -dy, dx, grain


@inline
def _corners(item, n_faces, win, faces, sub_win):
    """Window corners (x, y, z) of a drawn item: a face, or piece item - n_faces of a clipped face."""
    if item < n_faces:
        i0 = faces[item, 0]
        i1 = faces[item, 1]
        i2 = faces[item, 2]
        return (win[i0, 0], win[i0, 1], win[i0, 2], win[i1, 0], win[i1, 1], win[i1, 2],
                win[i2, 0], win[i2, 1], win[i2, 2])
    p = item - n_faces
    return (sub_win[p, 0, 0], sub_win[p, 0, 1], sub_win[p, 0, 2], sub_win[p, 1, 0], sub_win[p, 1, 1],
            sub_win[p, 1, 2], sub_win[p, 2, 0], sub_win[p, 2, 1], sub_win[p, 2, 2])


@pjit
def raster_kernel(win, faces, sub_win, n_faces, bins, bin_start, strip_h, compare, mode, nthreads, clear,
                  depth, ids, rows, frag_start, frag_count, frag_pixel, frag_item, frag_depth):
    """Rasterize every strip's items.

    win : (N, 4) float64 window coordinates; faces : (M, 3) int32; sub_win : (P, 3, 4) float64
    window corners of clipped pieces; bins : (B,) int32 item ids of strip s in
    bins[bin_start[s]:bin_start[s + 1]] (bin_start : (nstrips + 1,) int64), in draw order.
    MODE_ZBUFFER: depth (H, W) float32 and ids (H, W) int32 are cleared to clear and -1, then
    written; rows (H, 3) int64 receives, per row, the number of pixels holding an item and the
    first and last such column (for the resolve).
    Otherwise depth is only read; MODE_COUNT fills frag_count (nstrips,) int64, MODE_EMIT
    writes strip s's fragments from row frag_start[s] on: frag_pixel (F,) int64 row * W +
    column, frag_item (F,) int32, frag_depth (F,) float32. nthreads : strip s goes to s mod it.
    """
    height, width = depth.shape
    nstrips = bin_start.shape[0] - 1
    nthreads = max(1, min(nthreads, nstrips))
    for t in prange(nthreads):
        for s in range(t, nstrips, nthreads):
            ya = s * strip_h
            yb = min(height, ya + strip_h) - 1
            if mode == MODE_ZBUFFER:  # cleared by the thread that draws the rows: then cache-hot
                depth[ya:yb + 1] = clear
                ids[ya:yb + 1] = -1
            out = frag_start[s] if mode == MODE_EMIT else 0
            for b in range(bin_start[s], bin_start[s + 1]):
                out = _draw(bins[b], ya, yb, win, faces, sub_win, n_faces, compare, mode, depth, ids,
                            out, frag_pixel, frag_item, frag_depth, width, height)
            if mode == MODE_COUNT:
                frag_count[s] = out
            elif mode == MODE_ZBUFFER:
                for r in range(ya, yb + 1):  # while the strip is still in cache
                    _row_extent(ids[r], rows, r)


@inline
def _row_extent(row, rows, r):
    """rows[r] = (pixels of row (W,) int32 holding an item, first and last such column)."""
    width = row.shape[0]
    n, first, last = 0, width, -1
    for c in range(width):  # branch-free, so that it vectorizes
        hit = row[c] >= 0
        n += hit
        first = min(first, c if hit else width)
        last = max(last, c if hit else -1)
    rows[r, 0], rows[r, 1], rows[r, 2] = n, first, last


@inline
def _draw(item, ya, yb, win, faces, sub_win, n_faces, compare, mode, depth, ids, out,
          frag_pixel, frag_item, frag_depth, width, height):
    """Rasterize one item within rows ya..yb; returns the fragment counter advanced."""
    x0, y0, z0, x1, y1, z1, x2, y2, z2 = _corners(item, n_faces, win, faces, sub_win)
    area = signed_area(x0, y0, x1, y1, x2, y2)
    c0, c1, r0, r1 = pixel_bounds(x0, y0, x1, y1, x2, y2, width, height)
    r0 = max(r0, ya)
    r1 = min(r1, yb)
    sign = 1.0 if area > 0.0 else -1.0
    px = c0 + 0.5
    py = r0 + 0.5
    e0, e0x, e0y, _ = _edge(x1, y1, x2, y2, sign, px, py)  # opposite corner 0
    e1, e1x, e1y, g1 = _edge(x2, y2, x0, y0, sign, px, py)  # opposite corner 1
    e2, e2x, e2y, g2 = _edge(x0, y0, x1, y1, sign, px, py)  # opposite corner 2
    inv = 1.0 / (sign * area)
    k1 = (z1 - z0) * inv
    k2 = (z2 - z0) * inv
    z00 = z0 + g1 * k1 + g2 * k2  # undoes the grain: z = z0 + E1 k1 + E2 k2
    lt, eq, gt = compare & 1 != 0, compare & 2 != 0, compare & 4 != 0
    if mode == MODE_ZBUFFER and c1 - c0 + 1 >= WIDE:
        _draw_wide(item, e0, e0x, e0y, e1, e1x, e1y, e2, e2x, e2y, z00, k1, k2, c0, c1, r0, r1,
                   lt, eq, gt, depth, ids)
        return out
    return _draw_narrow(item, e0, e0x, e0y, e1, e1x, e1y, e2, e2x, e2y, z00, k1, k2, c0, c1, r0, r1,
                        lt, eq, gt, mode, depth, ids, out, frag_pixel, frag_item, frag_depth, width)


@inline
def _draw_narrow(item, e0, e0x, e0y, e1, e1x, e1y, e2, e2x, e2y, z00, k1, k2, c0, c1, r0, r1,
                 lt, eq, gt, mode, depth, ids, out, frag_pixel, frag_item, frag_depth, width):
    """Pixel by pixel along each row of the bounding box: small triangles, and the fragment modes."""
    for r in range(r0, r1 + 1):
        f0, f1, f2 = e0, e1, e2
        c = c0
        while c <= c1 and min(f0, min(f1, f2)) < 0.0:  # up to the row's span ...
            f0 += e0x
            f1 += e1x
            f2 += e2x
            c += 1
        while c <= c1 and min(f0, min(f1, f2)) >= 0.0:  # ... and along it (a triangle is convex)
            zf = np.float32(min(max(z00 + f1 * k1 + f2 * k2, 0.0), 1.0))
            if passes(lt, eq, gt, zf, depth[r, c]):
                if mode == MODE_ZBUFFER:
                    depth[r, c] = zf
                    ids[r, c] = item
                elif mode == MODE_EMIT:
                    frag_pixel[out] = r * width + c
                    frag_item[out] = item
                    frag_depth[out] = zf
                out += 1
            f0 += e0x
            f1 += e1x
            f2 += e2x
            c += 1
        e0 += e0y
        e1 += e1y
        e2 += e2y
    return out


@njit  # not inlined: called once per large triangle, and it would double the compile time
def _draw_wide(item, e0, e0x, e0y, e1, e1x, e1y, e2, e2x, e2y, z00, k1, k2, c0, c1, r0, r1,
               lt, eq, gt, depth, ids):
    """Large triangles into the z-buffer: each row's exact span, then a branch-free (SIMD) loop."""
    i0 = 1.0 / e0x if e0x != 0.0 else 0.0
    i1 = 1.0 / e1x if e1x != 0.0 else 0.0
    i2 = 1.0 / e2x if e2x != 0.0 else 0.0
    zr = z00 + e1 * k1 + e2 * k2
    dzx = e1x * k1 + e2x * k2
    dzy = e1y * k1 + e2y * k2
    for r in range(r0, r1 + 1):
        lo, hi = _span(e0, e0x, i0, c0, c0, c1)
        lo, hi = _span(e1, e1x, i1, c0, lo, hi)
        lo, hi = _span(e2, e2x, i2, c0, lo, hi)
        if hi >= lo:
            ds = depth[r, lo:hi + 1]  # views indexed from 0: the loop vectorizes
            dids = ids[r, lo:hi + 1]
            zs = zr + (lo - c0) * dzx
            for d in range(hi - lo + 1):
                zf = np.float32(min(max(zs + d * dzx, 0.0), 1.0))
                dv = ds[d]
                ok = passes(lt, eq, gt, zf, dv)
                ds[d] = zf if ok else dv
                dids[d] = item if ok else dids[d]
        e0 += e0y
        e1 += e1y
        e2 += e2y
        zr += dzy


@inline
def _span(f, fx, ifx, c0, lo, hi):
    """Narrow [lo, hi] to the columns c with f + (c - c0) fx >= 0 (f, fx exact; ifx = 1 / fx).

    The division's rounding can put the bound one column off; the exact edge function decides.
    """
    if fx > 0.0:
        m = c0 + int(np.ceil(-f * ifx))
        if f + (m - c0) * fx < 0.0:
            m += 1
        if f + (m - 1 - c0) * fx >= 0.0:
            m -= 1
        return max(lo, m), hi
    if fx < 0.0:
        m = c0 + int(np.floor(-f * ifx))
        if f + (m - c0) * fx < 0.0:
            m -= 1
        if f + (m + 1 - c0) * fx >= 0.0:
            m += 1
        return lo, min(hi, m)
    return (lo, hi) if f >= 0.0 else (lo, lo - 1)

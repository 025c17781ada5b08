"""Lines: segments clipped in homogeneous clip space, then drawn with the midpoint algorithm.

Clipping (Liang-Barsky in clip space) is exact against the near and far planes and uses the
rasterizer's guard band for x and y (:mod:`durer.kernels.clip`), so no segment wraps through
w = 0 and window coordinates stay bounded; pixels outside the image are skipped, which keeps a
segment's pixels the same however much of it is on screen.

Rasterization. A window point's pixel is (floor(y), floor(x)). Between the integer end pixels,
the midpoint (Bresenham) algorithm picks, for each step along the major axis (x when
|dx| >= |dy|), the pixel nearest to the exact line through the end pixels, ties going to the
larger minor coordinate; the end pixels are ordered along the major axis first, so a segment
drawn from either end gives the same pixels.

Depth. Window z is affine along a projected segment; it is interpolated along the major axis.
With a depth buffer, a pixel is drawn when ``z <= depth + bias``: the bias lets an edge lying on
a surface beat that surface's own depth (hidden-line rendering) while surfaces in front of the
edge still hide it. Colours given per end point are interpolated the same way (linearly in
window space, as z: not perspective-correct); equal ends give that colour exactly.

Points. A point drawn ``size`` pixels wide covers the size x size pixels whose centres are
nearest its window position: rows and columns from floor(p - (size - 1) / 2); a point outside
the view volume is not drawn (OpenGL clips points by their centre).
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import njit
from durer.kernels.clip import guard_band, plane_distance  # the same six planes as triangles
from durer.kernels.raster_setup import window_points

__all__ = ["clip_segments_kernel", "draw_lines_kernel", "draw_points", "draw_points_kernel",
           "draw_segments"]


def draw_segments(a, b, color, image, depth=None, bias=0.0, coverage=None, write_depth=False):
    """Clip segments a[e] -> b[e] (clip coordinates, (E, 4) float64 each, finite) and draw them.

    color : (C,) float32 for every segment, or (E, 2, C) float32 at each segment's ends;
    image : (H, W, C) float32 written in place; depth : (H, W) float32 or None (no depth test),
    written where drawn when write_depth; coverage : (H, W) float32 or None, set to 1 on drawn
    pixels.
    """
    height, width = image.shape[:2]
    gx, gy = guard_band(width, height)
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    seg = np.empty((len(a), 2, 4))
    keep = np.empty(len(a), np.bool_)
    clip_segments_kernel(a, b, gx, gy, seg, keep)
    win = window_points(seg[keep].reshape(-1, 4), np.eye(4), width, height, gx, gy)[0].reshape(-1, 2, 4)
    if color.ndim == 1:
        col = np.ascontiguousarray(np.broadcast_to(color, (1, 2, len(color))))  # one row for all
    else:  # the colour where clipping moved an end: t along the segment, from the clipped point
        ak, bk, sk = a[keep], b[keep], seg[keep]
        d = bk - ak
        dd = np.einsum("ij,ij->i", d, d)
        t = np.einsum("ikj,ij->ik", sk - ak[:, None], d) / np.where(dd > 0, dd, 1.0)[:, None]
        c0, c1 = color[keep, 0], color[keep, 1]
        col = (c0[:, None] + (c1 - c0)[:, None] * t[:, :, None]).astype(np.float32)
        same0, same1 = (sk[:, 0] == ak).all(axis=1), (sk[:, 1] == bk).all(axis=1)
        col[same0, 0] = c0[same0]  # ends that clipping left keep their colour exactly
        col[same1, 1] = c1[same1]
    none = np.zeros((1, 1), np.float32)
    draw_lines_kernel(np.ascontiguousarray(win[:, :, :3]), col, depth is not None,
                      none if depth is None else depth, bias, bool(write_depth), image,
                      coverage is not None, none if coverage is None else coverage)


def draw_points(p, color, size, image, depth, bias, coverage):
    """Draw points p (clip coordinates (P, 4) float64, finite), ``size`` pixels wide.

    color : (P, C) float32; image : (H, W, C) float32; depth : (H, W) float32, tested
    (``z <= depth + bias``) and written; coverage : (H, W) float32, set to 1 on drawn pixels.
    """
    height, width = image.shape[:2]
    w = p[:, 3]
    inside = (w > 0) & (np.abs(p[:, 0]) <= w) & (np.abs(p[:, 1]) <= w) & (np.abs(p[:, 2]) <= w)
    win = window_points(np.ascontiguousarray(p[inside]), np.eye(4), width, height, 1.0, 1.0)[0]
    draw_points_kernel(np.ascontiguousarray(win[:, :3]), np.ascontiguousarray(color[inside]),
                       int(size), depth, bias, image, coverage)


@njit
def clip_segments_kernel(a, b, gx, gy, out, keep):
    """Clip segments a[e] -> b[e] (clip coordinates, (E, 4) float64 each).

    out : (E, 2, 4) float64 clipped end points; keep : (E,) bool, False when nothing is left.
    Planes: |x| <= gx w, |y| <= gy w, -w <= z <= w.
    """
    for e in range(a.shape[0]):
        t0 = 0.0
        t1 = 1.0
        ok = True
        for plane in range(6):
            da = plane_distance(plane, a[e, 0], a[e, 1], a[e, 2], a[e, 3], gx, gy)
            db = plane_distance(plane, b[e, 0], b[e, 1], b[e, 2], b[e, 3], gx, gy)
            if da < 0.0 and db < 0.0:
                ok = False
                break
            if da < 0.0:
                t0 = max(t0, da / (da - db))  # entering the half-space
            elif db < 0.0:
                t1 = min(t1, da / (da - db))  # leaving it
        if ok and t0 <= t1:
            for c in range(4):
                d = b[e, c] - a[e, c]
                out[e, 0, c] = a[e, c] + t0 * d if t0 > 0.0 else a[e, c]
                out[e, 1, c] = a[e, c] + t1 * d if t1 < 1.0 else b[e, c]
            keep[e] = out[e, 0, 3] > 0.0 and out[e, 1, 3] > 0.0
        else:
            keep[e] = False


@njit
def draw_lines_kernel(seg, color, use_depth, depth, bias, write_depth, image, use_coverage, coverage):
    """Draw window-space segments into image, in order (a later segment overwrites).

    seg : (E, 2, 3) float64 window (x, y, z) of each segment's end points.
    color : (E, 2, C) float32 at each segment's ends, or (1, 2, C) for all; image : (H, W, C)
    float32; depth : (H, W) float32 read when use_depth (and written where drawn when
    write_depth); coverage : (H, W) float32 set to 1 on drawn pixels when use_coverage.
    """
    height, width = image.shape[0], image.shape[1]
    for e in range(seg.shape[0]):
        k = e if color.shape[0] > 1 else 0
        ka, kb = 0, 1
        xa, ya, za = seg[e, 0, 0], seg[e, 0, 1], seg[e, 0, 2]
        xb, yb, zb = seg[e, 1, 0], seg[e, 1, 1], seg[e, 1, 2]
        if max(xa, xb) < 0.0 or max(ya, yb) < 0.0 or min(xa, xb) >= width or min(ya, yb) >= height:
            continue  # wholly off screen
        ia, ja = np.int64(np.floor(ya)), np.int64(np.floor(xa))
        ib, jb = np.int64(np.floor(yb)), np.int64(np.floor(xb))
        x_major = abs(jb - ja) >= abs(ib - ia)
        # (u: major, v: minor) coordinates, ordered so u grows
        ua, va, ub, vb = (ja, ia, jb, ib) if x_major else (ia, ja, ib, jb)
        if ub < ua:
            ua, va, ub, vb = ub, vb, ua, va
            za, zb = zb, za
            ka, kb = 1, 0
        du = ub - ua
        dv = vb - va
        v = va
        r = du  # remainder of (2 t dv + du) modulo 2 du: v = va + floor((2 t dv + du) / (2 du))
        for u in range(ua, ub + 1):
            i, j = (v, u) if x_major else (u, v)
            if 0 <= i < height and 0 <= j < width:
                f = (u - ua) / du if du > 0 else (0.0 if za <= zb else 1.0)
                z = za + (zb - za) * f if du > 0 else min(za, zb)
                if not use_depth or z <= depth[i, j] + bias:
                    for c in range(image.shape[2]):
                        ca = color[k, ka, c]
                        image[i, j, c] = ca + (color[k, kb, c] - ca) * np.float32(f)
                    if write_depth:
                        depth[i, j] = z
                    if use_coverage:
                        coverage[i, j] = 1.0
            r += 2 * dv
            if dv >= 0 and r >= 2 * du:
                v += 1
                r -= 2 * du
            elif dv < 0 and r < 0:
                v -= 1
                r += 2 * du


@njit
def draw_points_kernel(win, color, size, depth, bias, image, coverage):
    """Draw window-space points into image, in order, each a size x size square.

    win : (P, 3) float64 window (x, y, z); color : (P, C) float32; depth : (H, W) float32
    tested and written; image : (H, W, C) float32; coverage : (H, W) float32 set to 1.
    """
    height, width = image.shape[0], image.shape[1]
    half = (size - 1) * 0.5
    for p in range(win.shape[0]):
        i0 = np.int64(np.floor(win[p, 1] - half))
        j0 = np.int64(np.floor(win[p, 0] - half))
        z = win[p, 2]
        for i in range(max(i0, 0), min(i0 + size, height)):
            for j in range(max(j0, 0), min(j0 + size, width)):
                if z <= depth[i, j] + bias:
                    for c in range(image.shape[2]):
                        image[i, j, c] = color[p, c]
                    depth[i, j] = z
                    coverage[i, j] = 1.0

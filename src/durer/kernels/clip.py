"""Clipping in homogeneous clip space (Sutherland-Hodgman), before the perspective division.

A triangle is clipped against the near and far planes exactly (-w <= z <= w) and against a
guard band in x and y (|x| <= gx w, |y| <= gy w with gx, gy >= 1) instead of the viewport's
sides: the rasterizer only visits pixels inside the viewport anyway, so clipping x and y
exactly would only add vertices, and a triangle outside the viewport but inside the guard band
needs no clipping at all. The guard band keeps window coordinates within ``GUARD_PIXELS`` of
the viewport's centre, which keeps the rasterizer's edge functions exact (see
:mod:`durer.kernels.raster`). Clipping in clip space, before dividing by w, means no part of a
triangle is ever wrapped through w = 0 to the other side of the eye.

Every clipped vertex carries its barycentric coordinates with respect to the source face, so
any varying interpolates correctly; the clipped polygon is emitted as a fan of triangles that
keep the source face's winding.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import inline, njit
from durer.kernels.vertex import (
    OUT_FAR,
    OUT_GUARD_BOTTOM,
    OUT_GUARD_LEFT,
    OUT_GUARD_RIGHT,
    OUT_GUARD_TOP,
    OUT_NEAR,
    OUT_W,
)

__all__ = ["GUARD_PIXELS", "MAX_PIECES", "guard_band", "clip_kernel"]

#: Half-size of the guard band, in pixels from the viewport's centre.
GUARD_PIXELS = 32768.0

#: Most triangles one triangle can be cut into: 3 + 6 plane cuts = 9 polygon vertices, a fan of 7.
MAX_PIECES = 7

_MAX_POLY = 12  # room for the polygon while it grows (3 vertices + one per plane, 7 planes)
_W_MIN = 1e-300  # the seventh plane, w >= _W_MIN, only where a vertex has w <= 0 on every other plane
# the outcode bit of each plane, in the order plane_distance numbers them
_PLANE_BITS = (OUT_GUARD_LEFT, OUT_GUARD_RIGHT, OUT_GUARD_BOTTOM, OUT_GUARD_TOP, OUT_NEAR, OUT_FAR, OUT_W)


def guard_band(width: int, height: int) -> tuple[float, float]:
    """Guard band half-sizes (gx, gy) in NDC units for a width x height viewport (both >= 1)."""
    return 2.0 * GUARD_PIXELS / width, 2.0 * GUARD_PIXELS / height


@inline
def plane_distance(plane, x, y, z, w, gx, gy):
    """Signed distance-like value of a clip-space point to a plane, >= 0 inside."""
    if plane == 0:
        return x + gx * w
    if plane == 1:
        return gx * w - x
    if plane == 2:
        return y + gy * w
    if plane == 3:
        return gy * w - y
    if plane == 4:
        return z + w  # near
    if plane == 5:
        return w - z  # far
    return w - _W_MIN


@inline
def _clip_against(plane, src, n, dst, gx, gy):
    """One Sutherland-Hodgman step: polygon src (n rows of x, y, z, w, b0, b1, b2) into dst.

    Returns the number of vertices written. The intersection on an edge is always computed
    from its inside end towards its outside end, so two triangles sharing that edge get the
    bit-identical vertex and no crack opens between them.
    """
    m = 0
    for i in range(n):
        j = i + 1 if i + 1 < n else 0
        da = plane_distance(plane, src[i, 0], src[i, 1], src[i, 2], src[i, 3], gx, gy)
        db = plane_distance(plane, src[j, 0], src[j, 1], src[j, 2], src[j, 3], gx, gy)
        a_in = da >= 0.0
        b_in = db >= 0.0
        if a_in:
            for c in range(7):
                dst[m, c] = src[i, c]
            m += 1
        if a_in != b_in:
            if a_in:
                p, q, dp, dq = i, j, da, db
            else:
                p, q, dp, dq = j, i, db, da
            t = dp / (dp - dq)  # from the inside end p to the outside end q
            for c in range(7):
                dst[m, c] = src[p, c] + t * (src[q, c] - src[p, c])
            m += 1
    return m


@njit
def clip_kernel(tri, codes, gx, gy, out_clip, out_bary, out_count):
    """Clip triangles given by their corners' clip coordinates.

    tri : (K, 3, 4) float64 clip coordinates of each triangle's corners.
    codes : (K,) int32 union of the corners' outcodes (:mod:`durer.kernels.vertex`): only the
        planes some corner lies outside of are clipped against.
    out_clip : (K * MAX_PIECES, 3, 4) float64 and out_bary : (K * MAX_PIECES, 3, 3) float64
        receive triangle k's pieces in rows [k * MAX_PIECES, k * MAX_PIECES + out_count[k]):
        clip coordinates and barycentrics (w.r.t. the source triangle) of each piece's corners.
    out_count : (K,) int32 number of pieces (0 when nothing is left).
    """
    a = np.empty((_MAX_POLY, 7))
    b = np.empty((_MAX_POLY, 7))
    for k in range(tri.shape[0]):
        for v in range(3):
            for c in range(4):
                a[v, c] = tri[k, v, c]
            for c in range(3):
                a[v, 4 + c] = 1.0 if c == v else 0.0
        n = 3
        code = codes[k]
        for plane in range(7):
            if n >= 3 and code & _PLANE_BITS[plane]:
                n = _clip_against(plane, a, n, b, gx, gy)
                a, b = b, a
        pieces = 0
        if n >= 3:
            for i in range(1, n - 1):
                s = k * MAX_PIECES + pieces
                for c in range(7):
                    _put(out_clip, out_bary, s, 0, c, a[0, c])
                    _put(out_clip, out_bary, s, 1, c, a[i, c])
                    _put(out_clip, out_bary, s, 2, c, a[i + 1, c])
                pieces += 1
        out_count[k] = pieces


@inline
def _put(out_clip, out_bary, s, v, c, value):
    if c < 4:
        out_clip[s, v, c] = value
    else:
        out_bary[s, v, c - 4] = value

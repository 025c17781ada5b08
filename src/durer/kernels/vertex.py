"""Vertex processing: world positions to clip coordinates, window coordinates and outcodes.

One parallel kernel does the three jobs a vertex needs, each optional, so the pipeline reads
the positions once:

* clip coordinates ``clip = clip_from_world @ (x, y, z, 1)`` (or of given homogeneous points),
* window coordinates ``(x_win, y_win, z_win, 1/w)``: x in [0, W) to the right, y in [0, H)
  downward (row 0 is the top of the image), z in [0, 1]; x and y are snapped to 1/256 pixel
  (8 sub-pixel bits, as graphics hardware does) so that edge functions evaluated in integers
  are exact and the fill rule is watertight,
* outcodes: one bit per clip plane the vertex lies outside of (see :mod:`durer.kernels.clip`).
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import inline, pjit, prange

__all__ = ["SUBPIXEL", "vertex_kernel", "window_of", "outcode_of"]

#: Sub-pixel grid of window x and y: 2**8 steps per pixel.
SUBPIXEL = 256.0

# Outcode bits: the guard band's sides (|x| <= gx w, |y| <= gy w), the near and far planes and
# w > 0. A triangle wholly outside one of them is rejected; one with a corner outside any of
# them is clipped. A triangle outside the viewport but inside the guard band needs neither:
# its pixel bounds come out empty.
OUT_GUARD_LEFT = 1
OUT_GUARD_RIGHT = 2
OUT_GUARD_BOTTOM = 4
OUT_GUARD_TOP = 8
OUT_NEAR = 16
OUT_FAR = 32
OUT_W = 64  # w <= 0 (or not a number): never rendered unclipped
REJECT_MASK = OUT_GUARD_LEFT | OUT_GUARD_RIGHT | OUT_GUARD_BOTTOM | OUT_GUARD_TOP | OUT_NEAR | OUT_FAR
CLIP_MASK = REJECT_MASK | OUT_W


@inline
def outcode_of(x, y, z, w, gx, gy):
    """Bit set of the clip planes (x, y, z, w) lies outside; (gx, gy) the guard band in NDC units."""
    gxw = gx * w
    gyw = gy * w
    # one well-predicted test for the common case, every vertex inside
    if (x >= -gxw) & (x <= gxw) & (y >= -gyw) & (y <= gyw) & (z >= -w) & (z <= w) & (w > 0.0):
        return 0
    c = 0
    if x < -gxw:
        c |= OUT_GUARD_LEFT
    if x > gxw:
        c |= OUT_GUARD_RIGHT
    if y < -gyw:
        c |= OUT_GUARD_BOTTOM
    if y > gyw:
        c |= OUT_GUARD_TOP
    if z < -w:
        c |= OUT_NEAR
    if z > w:
        c |= OUT_FAR
    if not w > 0.0:
        c |= OUT_W
    return c


@inline
def window_of(x, y, z, w, width, height):
    """Perspective division and viewport transform of one clip-space point.

    Returns (x_win, y_win, z_win, 1/w), x_win and y_win snapped to 1/SUBPIXEL pixel. For w <= 0
    the values are meaningless (such a vertex is always clipped first).
    """
    iw = 1.0 / w if w != 0.0 else 0.0
    xw = (x * iw + 1.0) * 0.5 * width
    yw = (1.0 - y * iw) * 0.5 * height  # window y grows downward
    zw = (z * iw + 1.0) * 0.5
    return np.rint(xw * SUBPIXEL) / SUBPIXEL, np.rint(yw * SUBPIXEL) / SUBPIXEL, zw, iw


@pjit
def vertex_kernel(src, m, width, height, gx, gy, want_clip, want_window, clip_out, win_out, oc_out):
    """Transform points and fill the requested outputs.

    src : (N, 3) float64 positions (w = 1) or (N, 4) float64 homogeneous points.
    m : (4, 4) float64 matrix applied to them (clip_from_world, or the identity).
    width, height : viewport in pixels; gx, gy : guard band half-sizes in NDC units.
    clip_out : (N, 4) float64 filled when want_clip; win_out : (N, 4) float64 and
    oc_out : (N,) int8 filled when want_window (outcodes need the viewport's guard band).
    Returns the number of points whose clip coordinates are not all finite.
    """
    n = src.shape[0]
    homogeneous = src.shape[1] == 4
    bad = 0
    for i in prange(n):
        px = src[i, 0]
        py = src[i, 1]
        pz = src[i, 2]
        pw = src[i, 3] if homogeneous else 1.0
        x = m[0, 0] * px + m[0, 1] * py + m[0, 2] * pz + m[0, 3] * pw
        y = m[1, 0] * px + m[1, 1] * py + m[1, 2] * pz + m[1, 3] * pw
        z = m[2, 0] * px + m[2, 1] * py + m[2, 2] * pz + m[2, 3] * pw
        w = m[3, 0] * px + m[3, 1] * py + m[3, 2] * pz + m[3, 3] * pw
        if not (np.isfinite(x) and np.isfinite(y) and np.isfinite(z) and np.isfinite(w)):
            bad += 1
        if want_clip:
            clip_out[i, 0] = x
            clip_out[i, 1] = y
            clip_out[i, 2] = z
            clip_out[i, 3] = w
        if want_window:
            oc_out[i] = outcode_of(x, y, z, w, gx, gy)
            xw, yw, zw, iw = window_of(x, y, z, w, width, height)
            win_out[i, 0] = xw
            win_out[i, 1] = yw
            win_out[i, 2] = zw
            win_out[i, 3] = iw
    return bad

"""Camera rays and sample positions of the ray tracer: the per-sample hash, the primary ray
through a window point, and the edge test of adaptive anti-aliasing (POV-Ray's method 1)."""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import inline, njit
from durer.kernels.scalar import clamp01

__all__ = [
    "camera_ray",
    "edge_pixels",
    "hash_uniform",
]


@njit
def _mix32(x):
    """lowbias32 (C. Wellons): a 32-bit integer hash, masked so it runs the same in Python."""
    x = (x ^ (x >> 16)) & 0xFFFFFFFF
    x = (x * 0x7FEB352D) & 0xFFFFFFFF
    x = (x ^ (x >> 15)) & 0xFFFFFFFF
    x = (x * 0x846CA68B) & 0xFFFFFFFF
    return (x ^ (x >> 16)) & 0xFFFFFFFF


@njit
def hash_uniform(seed, pixel, k):
    """A uniform number in [0, 1) from (seed, pixel index, counter): the same on any thread."""
    c = ((pixel >> 32) + 0x9E3779B9 * (k + 1)) & 0xFFFFFFFF  # high bits and counter
    h = _mix32((seed & 0xFFFFFFFF) ^ _mix32((pixel & 0xFFFFFFFF) ^ _mix32(c)))
    return (h >> 8) * (1.0 / 16777216.0)


@inline
def camera_ray(cam, x, y):
    """The primary ray through window point (x, y) (pixels, row 0 at the top), from the near
    plane towards the far one; cam (6, 3): origin = cam[0] + x cam[1] + y cam[2] and far point
    - origin = cam[3] + x cam[4] + y cam[5] (both affine in (x, y) for every durer camera:
    durer.render.rays.camera_table). Returns origin (3), unit direction (3), far distance."""
    ox = cam[0, 0] + x * cam[1, 0] + y * cam[2, 0]
    oy = cam[0, 1] + x * cam[1, 1] + y * cam[2, 1]
    oz = cam[0, 2] + x * cam[1, 2] + y * cam[2, 2]
    dx = cam[3, 0] + x * cam[4, 0] + y * cam[5, 0]
    dy = cam[3, 1] + x * cam[4, 1] + y * cam[5, 1]
    dz = cam[3, 2] + x * cam[4, 2] + y * cam[5, 2]
    far = math.sqrt(dx * dx + dy * dy + dz * dz)
    k = 1.0 / far
    return ox, oy, oz, dx * k, dy * k, dz * k, far


@njit
def edge_pixels(color, width, height, threshold):
    """Pixels whose clamped colour differs from the left or the upper neighbour's by more
    than threshold (summed over the channels): POV-Ray's adaptive anti-aliasing, method 1.

    color (h w, 3) float32. Returns (k,) int64 row-major pixel ids.
    """
    flag = np.zeros(width * height, np.bool_)
    count = 0
    for pix in range(width * height):
        i, j = pix // width, pix % width
        for nb in (pix - 1 if j > 0 else -1, pix - width if i > 0 else -1):
            if nb >= 0 and not flag[pix]:
                d = 0.0
                for c in range(3):
                    d += abs(clamp01(color[pix, c]) - clamp01(color[nb, c]))
                if d > threshold:
                    flag[pix] = True
                    count += 1
    out = np.empty(count, np.int64)
    k = 0
    for pix in range(width * height):
        if flag[pix]:
            out[k] = pix
            k += 1
    return out

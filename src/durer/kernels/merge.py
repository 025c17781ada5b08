"""Output merging and resolve kernels: writing shaded fragments into the framebuffer.

Images are flat: ``color (h * w, 3)``, ``alpha (h * w,)``, index ``row * w + col``.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import njit, pjit, prange


@pjit
def clear(color, alpha, background, depth, depth_value):
    """Start a frame: every pixel background colour, alpha 0, depth ``depth_value``.

    color (h * w, 3) float32; alpha (h * w,) float32; depth (h * w,) float32 or an empty array.
    """
    n = color.shape[0]
    clear_depth = depth.shape[0] == n
    for p in prange(n):
        color[p, 0] = background[0]
        color[p, 1] = background[1]
        color[p, 2] = background[2]
        alpha[p] = 0.0
        if clear_depth:
            depth[p] = depth_value


@pjit
def write_opaque(pixel, rgba, color, alpha):
    """Replace: color[pixel] = rgb, alpha[pixel] = 1 (each pixel appears at most once)."""
    for k in prange(pixel.shape[0]):
        p = pixel[k]
        color[p, 0] = rgba[k, 0]
        color[p, 1] = rgba[k, 1]
        color[p, 2] = rgba[k, 2]
        alpha[p] = 1.0


@njit
def blend_over(pixel, rgba, color, alpha):
    """The "over" operator, fragment after fragment in draw order (back to front).

    c = a src + (1 - a) dst; coverage a_out = a + (1 - a) a_dst. Serial: the order matters.
    """
    for k in range(pixel.shape[0]):
        p = pixel[k]
        a = rgba[k, 3]
        for c in range(3):
            color[p, c] = a * rgba[k, c] + (1.0 - a) * color[p, c]
        alpha[p] = a + (1.0 - a) * alpha[p]


@pjit
def view_depth_from_window(pixel, zwin, near, far, perspective, depth):
    """Metric view depth from window depth z in [0, 1] (OpenGL projection, NDC z = 2 z - 1).

    Perspective: d = 2 n f / ((f + n) - z_ndc (f - n)); orthographic: d = (z_ndc (f - n) + f + n) / 2.
    """
    for k in prange(pixel.shape[0]):
        zn = 2.0 * np.float64(zwin[k]) - 1.0
        if perspective:
            depth[pixel[k]] = 2.0 * near * far / ((far + near) - zn * (far - near))
        else:
            depth[pixel[k]] = 0.5 * (zn * (far - near) + far + near)


@pjit
def scatter_rows(pixel, values, out):
    """out[pixel[k], :] = values[k, :]."""
    for k in prange(pixel.shape[0]):
        for c in range(values.shape[1]):
            out[pixel[k], c] = values[k, c]


@pjit
def scatter_ints(pixel, values, out):
    """out[pixel[k]] = values[k]."""
    for k in prange(pixel.shape[0]):
        out[pixel[k]] = values[k]

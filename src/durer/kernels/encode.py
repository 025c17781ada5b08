"""Encoding linear float colour into 8-bit pixels (sRGB or plain), clamped, round to nearest.

sRGB goes through a table of the IEC 61966-2-1 curve indexed by the rounded input. 4096 entries
would be too coarse near black, where the curve is steep, so the table here has
65536 entries: an input step of 1/65535 moves the output by at most 12.92 / 65535 * 255 = 0.05
of an 8-bit level, so the table's answer is the exact one except within 0.05 of a rounding tie.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import njit, pjit, prange

LUT_SIZE = 65536


def srgb_table() -> np.ndarray:
    """(65536,) uint8: round(255 * sRGB(i / 65535)), the IEC 61966-2-1 transfer function."""
    x = np.arange(LUT_SIZE, dtype=np.float64) / (LUT_SIZE - 1)
    y = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)
    return np.floor(y * 255.0 + 0.5).astype(np.uint8)


@njit(inline="always")
def _encode(v, srgb, table):
    v = 0.0 if not v > 0.0 else (1.0 if v > 1.0 else v)  # clamp; NaN -> 0
    if srgb:
        return table[int(v * (LUT_SIZE - 1) + 0.5)]
    return np.uint8(int(v * 255.0 + 0.5))


@pjit
def encode_sparse8(pixel, rgb, background, srgb, table, with_alpha, out, uniform):
    """Background everywhere, then the covered pixels: out (n, 3 or 4) uint8.

    pixel (k,) int64 flat indices (each at most once); rgb (k, >= 3) float32 linear colours of
    opaque fragments (alpha 1); background (3,) float32 linear (alpha 0); uniform: all three
    background channels are equal, so the background is a plain byte fill.
    """
    b0 = _encode(background[0], srgb, table)
    b1 = _encode(background[1], srgb, table)
    b2 = _encode(background[2], srgb, table)
    if uniform and not with_alpha:
        out.ravel()[:] = b0  # one memset
    else:
        for p in prange(out.shape[0]):
            out[p, 0] = b0
            out[p, 1] = b1
            out[p, 2] = b2
            if with_alpha:
                out[p, 3] = 0
    for k in prange(pixel.shape[0]):
        p = pixel[k]
        for c in range(3):
            out[p, c] = _encode(rgb[k, c], srgb, table)
        if with_alpha:
            out[p, 3] = 255


@pjit
def encode_rgb8(color, alpha, srgb, table, with_alpha, out):
    """color (n, 3) float32 linear -> out (n, 3 or 4) uint8; alpha (n,) float32 coverage."""
    n = color.shape[0]
    for p in prange(n):
        for c in range(3):
            out[p, c] = _encode(color[p, c], srgb, table)
        if with_alpha:
            a = alpha[p]
            a = 0.0 if not a > 0.0 else (1.0 if a > 1.0 else a)
            out[p, 3] = np.uint8(int(a * 255.0 + 0.5))

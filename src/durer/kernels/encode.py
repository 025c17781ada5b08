"""Encoding linear float colour into 8-bit pixels (sRGB or plain), clamped, round to nearest.

sRGB goes through a table of the IEC 61966-2-1 curve indexed by the rounded input. 4096 entries
would be too coarse near black, where the curve is steep, so the table here has
65536 entries: an input step of 1/65535 moves the output by at most 12.92 / 65535 * 255 = 0.05
of an 8-bit level, so the table's answer is the exact one except within 0.05 of a rounding tie.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import inline, pjit, prange

LUT_SIZE = 65536


def srgb_table() -> np.ndarray:
    """(65536,) uint8: round(255 * sRGB(i / 65535)), the IEC 61966-2-1 transfer function."""
    x = np.arange(LUT_SIZE, dtype=np.float64) / (LUT_SIZE - 1)
    y = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)
    return np.floor(y * 255.0 + 0.5).astype(np.uint8)


@inline
def _encode(v, srgb, table):
    v = 0.0 if not v > 0.0 else (1.0 if v > 1.0 else v)  # clamp; NaN -> 0
    if srgb:
        return table[int(v * (LUT_SIZE - 1) + 0.5)]
    return np.uint8(int(v * 255.0 + 0.5))


@pjit
def encode_sparse8(pixel, rgb, background, srgb, table, with_alpha, out, row_start):
    """Background everywhere but at the covered pixels, which get their colour: out (n, 3 or 4) uint8.

    pixel (k,) int64 flat indices, ascending; rgb (k, >= 3) float32 linear colours of opaque
    fragments (alpha 1); background (3,) float32 linear (alpha 0); row_start (h + 1,) int64:
    the first fragment of each output row of out.shape[0] // h pixels. Rows are encoded in
    parallel: each is filled, then its fragments written while it is in cache.
    """
    b0 = _encode(background[0], srgb, table)
    b1 = _encode(background[1], srgb, table)
    b2 = _encode(background[2], srgb, table)
    flat = out.reshape(-1)
    nc = out.shape[1]
    uniform = b0 == b1 and b1 == b2 and nc == 3
    h = row_start.shape[0] - 1
    width = out.shape[0] // h
    for r in prange(h):
        p0 = r * width
        if uniform:
            flat[p0 * 3:(p0 + width) * 3] = b0  # a memset
        else:
            for x in range(p0, p0 + width):
                out[x, 0] = b0
                out[x, 1] = b1
                out[x, 2] = b2
                if nc == 4:
                    out[x, 3] = 0
        for k in range(row_start[r], row_start[r + 1]):
            q = pixel[k]
            for c in range(3):
                out[q, c] = _encode(rgb[k, c], srgb, table)
            if nc == 4:
                out[q, 3] = 255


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

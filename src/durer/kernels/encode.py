"""Encoding linear float colour into 8-bit pixels (sRGB or plain), clamped, round to nearest.

sRGB goes through a table of the IEC 61966-2-1 curve indexed by the rounded input. 4096 entries
would be too coarse near black, where the curve is steep, so the table here has
65536 entries: an input step of 1/65535 moves the output by at most 12.92 / 65535 * 255 = 0.05
of an 8-bit level, so the table's answer is the exact one except within 0.05 of a rounding tie.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import pjit, prange

LUT_SIZE = 65536


def srgb_table() -> np.ndarray:
    """(65536,) uint8: round(255 * sRGB(i / 65535)), the IEC 61966-2-1 transfer function."""
    x = np.arange(LUT_SIZE, dtype=np.float64) / (LUT_SIZE - 1)
    y = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)
    return np.floor(y * 255.0 + 0.5).astype(np.uint8)


@pjit
def encode_rgb8(color, alpha, srgb, table, with_alpha, out):
    """color (n, 3) float32 linear -> out (n, 3 or 4) uint8; alpha (n,) float32 coverage."""
    n = color.shape[0]
    for p in prange(n):
        for c in range(3):
            v = color[p, c]
            v = 0.0 if not v > 0.0 else (1.0 if v > 1.0 else v)  # clamp; NaN -> 0
            if srgb:
                out[p, c] = table[int(v * (LUT_SIZE - 1) + 0.5)]
            else:
                out[p, c] = np.uint8(int(v * 255.0 + 0.5))
        if with_alpha:
            a = alpha[p]
            a = 0.0 if not a > 0.0 else (1.0 if a > 1.0 else a)
            out[p, 3] = np.uint8(int(a * 255.0 + 0.5))

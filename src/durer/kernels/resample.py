"""Supersampling resolve: from s x s samples per pixel down to one value per pixel.

The box filter averages a pixel's own s x s samples. The tent (triangle) filter weighs samples
within one pixel of the pixel's centre by (1 - |dx|)(1 - |dy|), dx, dy in output pixels, which
blurs slightly and removes more aliasing. Both are separable and normalised (weights sum to 1),
so a constant image stays constant. The nearest sample of a pixel (smallest depth) gives its
depth, normal and object id: averaging those would invent surfaces that are not there.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import pjit, prange


@pjit
def downsample_box(src, s, out):
    """src (h*s, w*s, c) float32 -> out (h, w, c): mean of each s x s block."""
    h, w, nc = out.shape
    inv = 1.0 / (s * s)
    for i in prange(h):
        for j in range(w):
            for c in range(nc):
                acc = 0.0
                for a in range(s):
                    for b in range(s):
                        acc += src[i * s + a, j * s + b, c]
                out[i, j, c] = acc * inv


@pjit
def downsample_tent(src, s, out):
    """src (h*s, w*s, c) float32 -> out (h, w, c): triangle filter of radius one output pixel.

    Sample centres in output-pixel units sit at (m + 0.5) / s; the pixel centre at j + 0.5.
    Samples beyond the image edge are left out and the weights renormalised.
    """
    h, w, nc = out.shape
    hs, ws = src.shape[0], src.shape[1]
    for i in prange(h):
        for j in range(w):
            for c in range(nc):
                out[i, j, c] = 0.0
            wsum = 0.0
            for m in range(max(0, (i - 1) * s), min(hs, (i + 2) * s)):
                wy = 1.0 - abs((m + 0.5) / s - (i + 0.5))
                if wy <= 0.0:
                    continue
                for n in range(max(0, (j - 1) * s), min(ws, (j + 2) * s)):
                    wx = 1.0 - abs((n + 0.5) / s - (j + 0.5))
                    if wx <= 0.0:
                        continue
                    wgt = wx * wy
                    wsum += wgt
                    for c in range(nc):
                        out[i, j, c] += wgt * src[m, n, c]
            for c in range(nc):
                out[i, j, c] /= wsum


@pjit
def nearest_sample(depth, s, out_index):
    """depth (h*s, w*s) -> out_index (h, w) int64: flat index of each block's smallest depth."""
    h, w = out_index.shape
    ws = depth.shape[1]
    for i in prange(h):
        for j in range(w):
            best = np.inf
            bi = (i * s) * ws + j * s
            for a in range(s):
                for b in range(s):
                    d = depth[i * s + a, j * s + b]
                    if d < best:
                        best = d
                        bi = (i * s + a) * ws + (j * s + b)
            out_index[i, j] = bi

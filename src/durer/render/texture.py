"""Textures, public side: decoding images to linear RGBA, mipmap pyramids, the texture pack.

An image is an (h, w) or (h, w, c) array with c in 1..4 (grey, grey + alpha, RGB, RGBA), dtype
uint8, uint16 or float, row 0 the top. It becomes linear RGBA float32: integers are scaled to
[0, 1]; colour textures (``srgb=True``) have their RGB decoded from sRGB (alpha stays linear),
data textures (normal and height maps) are kept as they are; grey is copied to RGB and a
missing alpha is 1.

Mipmaps are built in linear space, each level from the one before with an area-weighted box
filter: the new size is floor(w / 2) x floor(h / 2) (at least 1), and every new texel is the
average of the old texels over exactly the area it covers. For even sizes that is the 2x2
box; for odd sizes the edge texels are shared with fractional weights, so every level keeps
the mean of the image exactly. Levels go down to 1 x 1.
"""

from __future__ import annotations

import numpy as np

from durer.errors import RenderError
from durer.kernels.layout import FILTER_NEAREST, FILTER_TRILINEAR, WRAP_CLAMP, WRAP_REPEAT
from durer.kernels.texture import lod_kernel, sample_kernel
from durer.math.color import linear_from_srgb

__all__ = ["to_linear_rgba", "build_mipmaps", "pack_textures", "sample_texture", "texture_lod"]


def to_linear_rgba(image, srgb=True):
    """image : (h, w) or (h, w, c) uint8 / uint16 / float -> (h, w, 4) float32 linear RGBA."""
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[:, :, None]
    if a.ndim != 3 or a.shape[2] not in (1, 2, 3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise RenderError(f"a texture must be (h, w) or (h, w, 1..4) and not empty, got shape {np.shape(image)}")
    if a.dtype == np.uint8 or a.dtype == np.uint16:
        x = a.astype(np.float64) / np.iinfo(a.dtype).max
    elif np.issubdtype(a.dtype, np.floating):
        x = a.astype(np.float64)
        if not np.isfinite(x).all():
            raise RenderError("a texture holds NaN or infinite values")
    else:
        raise RenderError(f"a texture must be uint8, uint16 or float, got {a.dtype}")
    c = x.shape[2]
    rgb = np.repeat(x[:, :, :1], 3, axis=2) if c <= 2 else x[:, :, :3]
    alpha = x[:, :, c - 1 : c] if c in (2, 4) else np.ones(x.shape[:2] + (1,))
    if srgb:
        rgb = linear_from_srgb(rgb)
    return np.concatenate([rgb, alpha], axis=2).astype(np.float32)


def _halve_axis(x, axis):
    """Area-weighted box reduction of axis to floor(n / 2) (at least 1) samples."""
    n = x.shape[axis]
    m = max(n // 2, 1)
    if n == m:
        return x
    if n == 2 * m:  # the common case: the plain 2-tap box
        x = np.moveaxis(x, axis, 0)
        return np.moveaxis(0.5 * (x[0::2] + x[1::2]), 0, axis)
    s = n / m  # each output sample covers [j s, (j + 1) s) of the input, at most 3 texels
    j = np.arange(m)
    lo, hi = j * s, (j + 1) * s
    x = np.moveaxis(x, axis, 0)
    out = np.zeros((m,) + x.shape[1:])
    for k in range(3):
        idx = np.floor(lo).astype(np.int64) + k
        cover = np.clip(np.minimum(hi, idx + 1) - np.maximum(lo, idx), 0.0, None) / s
        idx = np.minimum(idx, n - 1)  # a zero-cover tap past the end reads anything valid
        out += cover.reshape((m,) + (1,) * (x.ndim - 1)) * x[idx]
    return np.moveaxis(out, 0, axis)


def build_mipmaps(image, srgb=True):
    """The mipmap pyramid of an image, in linear space.

    image : an image as in :func:`to_linear_rgba` (or already (h, w, 4) float linear with
    ``srgb=False``). Returns a list of (h_k, w_k, 4) float32 arrays, level 0 first, the last
    1 x 1.
    """
    level = to_linear_rgba(image, srgb).astype(np.float64)
    out = [level.astype(np.float32)]
    while level.shape[0] > 1 or level.shape[1] > 1:
        level = _halve_axis(_halve_axis(level, 0), 1)  # the box is separable
        out.append(level.astype(np.float32))
    return out


def pack_textures(images, srgb=None, mipmaps=True):
    """Pack images into the flat texture arrays the kernels read (see kernels.layout).

    images : sequence of images (see the module docstring); srgb : sequence of bool, one per
    image (True: colour texture, decoded from sRGB); None decodes integer images and keeps
    float images as linear. mipmaps : build the full pyramid (False: level 0 only).
    Returns texels (T, 4) float32, levels (nl, 3) int64 (offset, width, height), textures
    (len(images), 2) int64 (first level, level count). Texture i is id i.
    """
    images = list(images)
    if srgb is None:
        srgb = [not np.issubdtype(np.asarray(im).dtype, np.floating) for im in images]
    srgb = list(srgb)
    if len(srgb) != len(images):
        raise RenderError(f"srgb has {len(srgb)} flags for {len(images)} images")
    chunks, levels, textures = [], [], []
    offset = 0
    for im, s in zip(images, srgb):
        pyramid = build_mipmaps(im, bool(s)) if mipmaps else [to_linear_rgba(im, bool(s))]
        textures.append((len(levels), len(pyramid)))
        for lv in pyramid:
            h, w = lv.shape[:2]
            levels.append((offset, w, h))
            chunks.append(lv.reshape(-1, 4))
            offset += w * h
    texels = np.concatenate(chunks) if chunks else np.zeros((0, 4), np.float32)
    return (
        np.ascontiguousarray(texels, dtype=np.float32),
        np.array(levels, dtype=np.int64).reshape(-1, 3),
        np.array(textures, dtype=np.int64).reshape(-1, 2),
    )


def _check_id(tex, textures):
    if not 0 <= int(tex) < len(textures):
        raise RenderError(f"texture id {tex} not in the pack ({len(textures)} textures)")
    return int(tex)


def texture_lod(tex, duv_dx, duv_dy, levels, textures):
    """Level of detail lambda = log2(rho) per point of texture ``tex``.

    duv_dx, duv_dy : (F, 2) float64 change of (u, v) per pixel step right and down. Returns
    (F,) float64, unclamped (about -1e30 where the derivatives vanish).
    """
    levels = np.ascontiguousarray(levels, dtype=np.int64)
    textures = np.ascontiguousarray(textures, dtype=np.int64)
    tex = _check_id(tex, textures)
    dx = np.ascontiguousarray(duv_dx, dtype=np.float64).reshape(-1, 2)
    dy = np.ascontiguousarray(duv_dy, dtype=np.float64).reshape(-1, 2)
    if dx.shape != dy.shape:
        raise RenderError(f"duv_dx and duv_dy differ in shape: {dx.shape} and {dy.shape}")
    first = textures[tex, 0]
    out = np.empty(len(dx))
    lod_kernel(dx, dy, float(levels[first, 1]), float(levels[first, 2]), out)
    return out


def sample_texture(texels, levels, textures, tex, uv, *, filter=FILTER_NEAREST, wrap=WRAP_REPEAT, lod=None):
    """Sample texture ``tex`` of a pack at points.

    uv : (F, 2) float; filter : FILTER_* id; wrap : WRAP_* id; lod : (F,) levels of detail
    (FILTER_TRILINEAR only; None is level 0). Returns (F, 4) float32 linear RGBA.
    """
    texels = np.ascontiguousarray(texels, dtype=np.float32)
    levels = np.ascontiguousarray(levels, dtype=np.int64)
    textures = np.ascontiguousarray(textures, dtype=np.int64)
    tex = _check_id(tex, textures)
    if int(filter) not in (0, 1, FILTER_TRILINEAR) or int(wrap) not in (WRAP_REPEAT, WRAP_CLAMP):
        raise RenderError(f"unknown filter {filter} or wrap mode {wrap}")
    first, count = textures[tex]
    off, w, h = levels[first + count - 1]
    if off + w * h > len(texels):
        raise RenderError("the texture's levels reach past the texel array")
    uv = np.ascontiguousarray(uv, dtype=np.float64)
    if uv.ndim != 2 or uv.shape[1] != 2:
        raise RenderError(f"uv must have shape (n, 2), got {uv.shape}")
    lam = np.zeros(len(uv)) if lod is None else np.ascontiguousarray(lod, dtype=np.float64)
    if lam.shape != (len(uv),):
        raise RenderError(f"lod must have shape ({len(uv)},), got {lam.shape}")
    out = np.empty((len(uv), 4), dtype=np.float32)
    sample_kernel(texels, levels, textures, tex, uv, lam, int(filter), int(wrap), out)
    return out

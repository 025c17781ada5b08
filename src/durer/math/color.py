"""Colour encoding: linear light <-> sRGB, and floats <-> 8- and 16-bit integers.

Renderers work in linear RGB; images are stored sRGB-encoded. The transfer functions are the
exact piecewise ones of IEC 61966-2-1:

- encode: ``12.92 L`` for ``L <= 0.0031308``, else ``1.055 L^(1/2.4) - 0.055``;
- decode: ``V / 12.92`` for ``V <= 0.04045``, else ``((V + 0.055) / 1.055)^2.4``.

Float functions keep float32 as float32 (computed in float64, rounded once) and give float64
for anything else. Values outside [0, 1] go through the same formulas (negative ones through
the linear segment), NaN stays NaN; only the integer conversions clamp.

Images may carry alpha: with ``alpha=None`` an array of 3 or more dimensions whose last axis
has 2 (grey + alpha) or 4 (RGBA) channels is taken to have alpha in its last channel, which is
linear coverage and never gamma-encoded. Pass ``alpha=True/False`` to say so explicitly.
"""

from __future__ import annotations

import numpy as np

from durer.math._validate import MathError

__all__ = [
    "srgb_from_linear",
    "linear_from_srgb",
    "to_uint8",
    "to_uint16",
    "from_uint8",
    "from_uint16",
]

_LINEAR_KNEE = 0.0031308  # encode: end of the linear segment
_SRGB_KNEE = 0.04045  # decode: the same point, 12.92 * 0.0031308 rounded as the standard has it


def _float_array(x, name: str) -> tuple[np.ndarray, type]:
    """float64 working copy of x and the dtype to return (float32 stays float32)."""
    try:
        a = np.asarray(x)
        out = np.float32 if a.dtype == np.float32 else np.float64
        return a.astype(np.float64), out
    except (TypeError, ValueError) as exc:
        raise MathError(f"{name} must be numeric, got {type(x).__name__}") from exc


def srgb_from_linear(x):
    """sRGB-encode linear values (any shape, float32 or float64; others give float64)."""
    a, out = _float_array(x, "x")
    with np.errstate(invalid="ignore"):  # negative bases are masked out by the where
        high = 1.055 * np.power(np.maximum(a, _LINEAR_KNEE), 1.0 / 2.4) - 0.055
    return np.where(a <= _LINEAR_KNEE, 12.92 * a, high).astype(out)


def linear_from_srgb(x):
    """Decode sRGB values to linear light (any shape, float32 or float64; others float64)."""
    a, out = _float_array(x, "x")
    high = np.power((np.maximum(a, _SRGB_KNEE) + 0.055) / 1.055, 2.4)
    return np.where(a <= _SRGB_KNEE, a / 12.92, high).astype(out)


def _has_alpha(a: np.ndarray, alpha) -> bool:
    if alpha is None:
        return a.ndim >= 3 and a.shape[-1] in (2, 4)
    if alpha and (a.ndim == 0 or a.shape[-1] < 2):
        raise MathError(f"alpha=True needs at least 2 channels on the last axis, got {a.shape}")
    return bool(alpha)


def _to_int(img, gamma: bool, alpha, top: int, dtype) -> np.ndarray:
    a, _ = _float_array(img, "img")
    if gamma:
        if _has_alpha(a, alpha):
            a = np.concatenate([srgb_from_linear(a[..., :-1]), a[..., -1:]], axis=-1)
        else:
            a = srgb_from_linear(a)
    a = np.nan_to_num(a, nan=0.0, posinf=1.0, neginf=0.0)
    return np.floor(np.clip(a, 0.0, 1.0) * top + 0.5).astype(dtype)  # round half up


def to_uint8(img, gamma: bool = True, *, alpha=None) -> np.ndarray:
    """Floats in [0, 1] to uint8 in [0, 255]: sRGB-encoded first when ``gamma``, then clamped
    and rounded to the nearest integer (halves up). NaN gives 0, +inf 255.

    img : any shape (h, w), (h, w, 3), (h, w, 4), ... float. Returns the same shape, uint8.
    """
    return _to_int(img, gamma, alpha, 255, np.uint8)


def to_uint16(img, gamma: bool = True, *, alpha=None) -> np.ndarray:
    """Floats in [0, 1] to uint16 in [0, 65535], like :func:`to_uint8` (a 16-bit depth map
    takes ``gamma=False``)."""
    return _to_int(img, gamma, alpha, 65535, np.uint16)


def _from_int(img, gamma: bool, alpha, top: int, dtype) -> np.ndarray:
    a = np.asarray(img)
    if not np.issubdtype(a.dtype, np.integer):
        raise MathError(f"img must hold integers, got dtype {a.dtype}")
    if a.size and (a.min() < 0 or a.max() > top):
        raise MathError(f"img values must lie in [0, {top}], got [{a.min()}, {a.max()}]")
    f = a.astype(np.float64) / top
    if gamma:
        if _has_alpha(f, alpha):
            f = np.concatenate([linear_from_srgb(f[..., :-1]), f[..., -1:]], axis=-1)
        else:
            f = linear_from_srgb(f)
    return f.astype(dtype)


def from_uint8(img, gamma: bool = True, *, alpha=None, dtype=np.float32) -> np.ndarray:
    """uint8 in [0, 255] to floats in [0, 1], decoded from sRGB to linear when ``gamma``.

    img : any shape, integer values in [0, 255]. Returns the same shape, ``dtype``
    (float32 by default, the framebuffer type).
    """
    return _from_int(img, gamma, alpha, 255, dtype)


def from_uint16(img, gamma: bool = True, *, alpha=None, dtype=np.float32) -> np.ndarray:
    """uint16 in [0, 65535] to floats in [0, 1], like :func:`from_uint8`."""
    return _from_int(img, gamma, alpha, 65535, dtype)

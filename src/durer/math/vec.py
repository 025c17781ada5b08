"""Vector helpers over rows: length, normalisation, dot and cross products, reflection and
refraction.

Every function takes one vector of shape (d,) or a batch of shape (n, d) (more generally
(..., d)) and works on the last axis, broadcasting like numpy. Results are float64.
"""

from __future__ import annotations

import numpy as np

from durer.config import EPS
from durer.math._validate import MathError, as_finite_array, as_vectors

__all__ = ["norm", "normalize", "dot", "cross", "reflect", "refract"]


def norm(v) -> np.ndarray:
    """Euclidean length of each row.

    v : (..., d) float64.
    Returns (...,) float64 (a 0-d value for a single vector).
    """
    a = as_finite_array(v, "v")
    if a.ndim == 0:
        raise MathError("v must be a vector of shape (d,) or (n, d), got a scalar")
    return np.sqrt(np.einsum("...i,...i->...", a, a))


def normalize(v, *, zero: str = "raise") -> np.ndarray:
    """Each row scaled to unit length.

    v : (..., d) float64.
    zero : what to do with rows shorter than ``durer.config.EPS``: ``"raise"`` (the default)
        raises :class:`MathError` naming the first such row; ``"keep"`` returns those rows as
        zero vectors, which suits batches of face normals where degenerate faces are expected.
    Returns (..., d) float64.
    """
    if zero not in ("raise", "keep"):
        raise MathError(f"zero must be 'raise' or 'keep', got {zero!r}")
    a = as_finite_array(v, "v")
    if a.ndim == 0:
        raise MathError("v must be a vector of shape (d,) or (n, d), got a scalar")
    length = np.sqrt(np.einsum("...i,...i->...", a, a))[..., None]
    short = length <= EPS
    if np.any(short):
        if zero == "raise":
            where = "" if a.ndim == 1 else f" (row {int(np.flatnonzero(short.ravel())[0])})"
            raise MathError(f"cannot normalize a zero-length vector{where}")
        return np.where(short, 0.0, a / np.where(short, 1.0, length))
    return a / length


def dot(a, b) -> np.ndarray:
    """Row-wise dot product.

    a, b : (..., d) float64, broadcast against each other.
    Returns (...,) float64.
    """
    x = as_finite_array(a, "a")
    y = as_finite_array(b, "b")
    if x.ndim == 0 or y.ndim == 0 or x.shape[-1] != y.shape[-1]:
        raise MathError(f"a and b must be vectors of equal length, got {x.shape} and {y.shape}")
    return np.einsum("...i,...i->...", x, y)


def cross(a, b) -> np.ndarray:
    """Row-wise cross product of 3-vectors (right-handed: cross(x, y) = z).

    a, b : (..., 3) float64, broadcast against each other.
    Returns (..., 3) float64.
    """
    x = as_vectors(a, 3, "a")
    y = as_vectors(b, 3, "b")
    return np.cross(x, y)


def reflect(d, n) -> np.ndarray:
    """Mirror direction: ``d - 2 (n . d) n``.

    d : (..., 3) float64 incident directions (any length; the result has the same length).
    n : (..., 3) float64 unit surface normals (either side of the surface gives the same result).
    Returns (..., 3) float64.
    """
    x = as_vectors(d, 3, "d")
    m = as_vectors(n, 3, "n")
    return x - 2.0 * np.einsum("...i,...i->...", m, x)[..., None] * m


def refract(d, n, eta) -> tuple[np.ndarray, np.ndarray]:
    """Refracted direction by Snell's law, ``n1 sin(theta1) = n2 sin(theta2)``.

    d : (..., 3) float64 unit incident directions, pointing towards the surface.
    n : (..., 3) float64 unit normals on the incident side (``n . d <= 0``); when a ray leaves a
        medium, pass the flipped normal and the inverse ratio, as GLSL's ``refract`` expects.
    eta : float or (...,) float64, the ratio n1 / n2 of refractive indices (incident over
        transmitted medium).
    Returns (t, tir): t (..., 3) float64 unit transmitted directions, and tir (...,) bool, True
    where total internal reflection happens; there t holds the mirror direction instead, which
    is where the light goes.
    """
    x = as_vectors(d, 3, "d")
    m = as_vectors(n, 3, "n")
    e = as_finite_array(eta, "eta")
    if np.any(e <= 0.0):
        raise MathError("eta must be positive (a ratio of refractive indices)")
    cos_i = -np.einsum("...i,...i->...", m, x)  # cosine of the angle of incidence
    k = 1.0 - e * e * (1.0 - cos_i * cos_i)  # cos^2 of the transmitted angle, < 0 past critical
    tir = k < 0.0
    root = np.sqrt(np.where(tir, 0.0, k))
    t = (e[..., None] * x) + (e * cos_i - root)[..., None] * m
    mirror = x + 2.0 * cos_i[..., None] * m
    return np.where(tir[..., None], mirror, t), tir

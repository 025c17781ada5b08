"""2D homogeneous transforms: builders of (3, 3) float64 matrices and their application.

The same conventions as :mod:`durer.math.transform`, one dimension down: column vectors,
``compose(A, B) = A @ B`` applies B first, angles in radians, positive angles turn +X towards
+Y (counter-clockwise with +Y up).
"""

from __future__ import annotations

import numpy as np

from durer.config import EPS
from durer.math._validate import MathError, as_finite_array, as_matrix, as_scalar, as_vectors
from durer.math.transform import apply_homogeneous

__all__ = [
    "translate2d",
    "scale2d",
    "rotate2d",
    "shear2d",
    "reflect2d",
    "apply_points2d",
    "apply_vectors2d",
]


def _vec2(value, name: str) -> np.ndarray:
    v = as_vectors(value, 2, name)
    if v.shape != (2,):
        raise MathError(f"{name} must have shape (2,), got {v.shape}")
    return v


def _linear2d(lin: np.ndarray, center=None) -> np.ndarray:
    """``[[lin, 0], [0, 1]]``, conjugated by the translation to ``center`` when given."""
    m = np.eye(3)
    m[:2, :2] = lin
    if center is not None:
        c = _vec2(center, "center")
        m[:2, 2] = c - lin @ c  # T(c) @ L @ T(-c)
    return m


def translate2d(offset) -> np.ndarray:
    """Translation by ``offset`` : (2,) float64."""
    m = np.eye(3)
    m[:2, 2] = _vec2(offset, "offset")
    return m


def scale2d(factors, center=None) -> np.ndarray:
    """Scaling by ``factors`` (a scalar, or (2,) per axis) about ``center`` (2,), default the
    origin."""
    f = as_finite_array(factors, "factors")
    if f.shape not in ((), (2,)):
        raise MathError(f"factors must be a scalar or have shape (2,), got {f.shape}")
    return _linear2d(np.diag(np.broadcast_to(f, (2,))), center)


def rotate2d(angle, center=None) -> np.ndarray:
    """Rotation by ``angle`` radians counter-clockwise about ``center`` (2,), default the
    origin: (1, 0) goes to (cos a, sin a)."""
    a = as_scalar(angle, "angle")
    c, s = np.cos(a), np.sin(a)
    return _linear2d(np.array([[c, -s], [s, c]]), center)


def shear2d(x=0.0, y=0.0) -> np.ndarray:
    """Shear: (px, py) goes to (px + x * py, py + y * px)."""
    sx, sy = as_scalar(x, "x"), as_scalar(y, "y")
    return _linear2d(np.array([[1.0, sx], [sy, 1.0]]))


def reflect2d(axis) -> np.ndarray:
    """Mirror across a line through the origin.

    axis : ``"x"`` (the x axis: y flips sign), ``"y"`` (the y axis: x flips sign), or the
        line's direction (2,) of any nonzero length; the matrix is ``2 d d^T - I``.
    """
    if isinstance(axis, str):
        if axis not in ("x", "y"):
            raise MathError(f"axis must be 'x', 'y' or a direction (2,), got {axis!r}")
        d = np.array([1.0, 0.0]) if axis == "x" else np.array([0.0, 1.0])
    else:
        d = _vec2(axis, "axis")
        length = np.linalg.norm(d)
        if length <= EPS:
            raise MathError("mirror line direction must be nonzero")
        d = d / length
    return _linear2d(2.0 * np.outer(d, d) - np.eye(2))


def apply_points2d(m, points) -> np.ndarray:
    """Transform 2D points by ``m`` (3, 3), dividing by w when m is projective.

    points : (2,) or (n, 2) float64. Returns the same shape, float64.
    """
    return apply_homogeneous(m, points, 2)


def apply_vectors2d(m, vectors) -> np.ndarray:
    """Transform 2D directions (w = 0) by the linear part of ``m`` (3, 3).

    vectors : (2,) or (n, 2) float64. Returns the same shape, float64.
    """
    mat = as_matrix(m, 3, "m")
    return as_vectors(vectors, 2, "vectors") @ mat[:2, :2].T

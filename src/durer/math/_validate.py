"""Argument checks shared by the math modules, and the error they raise.

Every function here either returns a float64 array of the promised shape or raises
:class:`MathError` naming the argument, so a caller never sees a bare numpy IndexError.
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError

__all__ = [
    "MathError",
    "as_vectors",
    "as_matrix",
    "as_scalar",
    "as_finite_array",
    "as_rotations",
]


class MathError(DurerError, ValueError):
    """A value handed to :mod:`durer.math` cannot be used: a zero-length vector, a singular or
    non-rigid matrix, an array of the wrong shape."""


def as_finite_array(value, name: str) -> np.ndarray:
    """``value`` as a float64 array, refusing non-numeric, NaN and infinite entries."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise MathError(f"{name} must be numeric, got {value!r}") from exc
    if not np.all(np.isfinite(a)):
        raise MathError(f"{name} must be finite, got {value!r}")
    return a


def as_vectors(value, dim: int, name: str) -> np.ndarray:
    """``value`` as a (..., dim) float64 array: one (dim,) vector or a batch (n, dim).

    Batch axes are kept as they are; every function here works row-wise over the last axis.
    """
    a = as_finite_array(value, name)
    if a.ndim == 0 or a.shape[-1] != dim:
        raise MathError(f"{name} must have shape ({dim},) or (n, {dim}), got {a.shape}")
    return a


def as_matrix(value, size: int, name: str) -> np.ndarray:
    """``value`` as a (size, size) float64 array."""
    m = as_finite_array(value, name)
    if m.shape != (size, size):
        raise MathError(f"{name} must have shape ({size}, {size}), got {m.shape}")
    return m


def as_scalar(value, name: str) -> float:
    """``value`` as a finite Python float."""
    a = as_finite_array(value, name)
    if a.shape != ():
        raise MathError(f"{name} must be a scalar, got shape {a.shape}")
    return float(a)


def as_rotations(value, name: str, tol: float) -> np.ndarray:
    """``value`` as rotation matrices (..., 3, 3): (3, 3), (4, 4) (its linear part) or batches.

    Each must be orthonormal with determinant +1 within ``tol`` (max absolute deviation).
    """
    m = as_finite_array(value, name)
    if m.ndim < 2 or m.shape[-2:] not in ((3, 3), (4, 4)):
        raise MathError(f"{name} must have shape (3, 3), (4, 4) or (n, 3, 3), got {m.shape}")
    m = m[..., :3, :3]
    error = np.max(np.abs(np.swapaxes(m, -1, -2) @ m - np.eye(3)), initial=0.0)
    if error > tol:
        raise MathError(f"{name} is not a rotation: |R^T R - I| = {error:.3g} > {tol:g}")
    if np.any(np.linalg.det(m) < 0.0):
        raise MathError(f"{name} is a reflection (determinant -1), not a rotation")
    return m

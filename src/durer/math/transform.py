"""3D homogeneous transforms: builders of (4, 4) float64 matrices and their application.

Matrices act on column vectors, ``p' = M @ p``, so ``compose(A, B) = A @ B`` applies B first.
Name a transform by the spaces it maps between, ``world_from_local``, and compositions read
right to left: ``clip_from_world = clip_from_view @ view_from_world``. Rows of points are
transformed as ``P @ M[:3, :3].T + M[:3, 3]`` (then divided by w where the matrix is
projective). Angles are in radians, rotations counter-clockwise looking down the axis towards
the origin (right-handed).
"""

from __future__ import annotations

import numpy as np

from durer.config import EPS
from durer.math._validate import MathError, as_finite_array, as_matrix, as_scalar, as_vectors

__all__ = [
    "identity",
    "affine",
    "translate",
    "scale",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "rotate",
    "rotate_about",
    "shear",
    "reflect_plane",
    "frame_to_world",
    "compose",
    "apply_points",
    "apply_vectors",
    "rigid_inverse",
    "normal_matrix",
]


def identity() -> np.ndarray:
    """The (4, 4) float64 identity."""
    return np.eye(4)


def affine(linear=None, translation=None) -> np.ndarray:
    """The (4, 4) matrix ``[[linear, translation], [0, 0, 0, 1]]``.

    linear : (3, 3) float64, default identity; translation : (3,) float64, default zero.
    """
    m = np.eye(4)
    if linear is not None:
        m[:3, :3] = as_matrix(linear, 3, "linear")
    if translation is not None:
        m[:3, 3] = _vec3(translation, "translation")
    return m


def _vec3(value, name: str) -> np.ndarray:
    v = as_vectors(value, 3, name)
    if v.shape != (3,):
        raise MathError(f"{name} must have shape (3,), got {v.shape}")
    return v


def _about(m: np.ndarray, center) -> np.ndarray:
    """``T(c) @ m @ T(-c)``: the same map with ``center`` as its fixed point."""
    if center is None:
        return m
    c = _vec3(center, "center")
    m = m.copy()
    m[:3, 3] += c - m[:3, :3] @ c
    return m


def translate(offset) -> np.ndarray:
    """Translation by ``offset`` : (3,) float64."""
    return affine(translation=offset)


def scale(factors, center=None) -> np.ndarray:
    """Scaling by ``factors`` (a scalar for uniform scaling, or (3,) per axis) about ``center``
    (3,) (default the origin). Zero factors are allowed (a projection onto a plane)."""
    f = as_finite_array(factors, "factors")
    if f.shape not in ((), (3,)):
        raise MathError(f"factors must be a scalar or have shape (3,), got {f.shape}")
    return _about(affine(np.diag(np.broadcast_to(f, (3,)))), center)


def _axis_rotation(axis: int, angle) -> np.ndarray:
    a = as_scalar(angle, "angle")
    c, s = np.cos(a), np.sin(a)
    i, j = (axis + 1) % 3, (axis + 2) % 3  # the plane rotated, in cyclic order
    m = np.eye(4)
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def rotate_x(angle) -> np.ndarray:
    """Rotation by ``angle`` radians about +X (takes +Y towards +Z)."""
    return _axis_rotation(0, angle)


def rotate_y(angle) -> np.ndarray:
    """Rotation by ``angle`` radians about +Y (takes +Z towards +X)."""
    return _axis_rotation(1, angle)


def rotate_z(angle) -> np.ndarray:
    """Rotation by ``angle`` radians about +Z (takes +X towards +Y)."""
    return _axis_rotation(2, angle)


def rotate(axis, angle) -> np.ndarray:
    """Rotation by ``angle`` radians about ``axis`` (3,) through the origin (any nonzero length).

    Rodrigues' formula: ``R = I + sin(a) K + (1 - cos(a)) K^2`` with K the cross-product matrix
    of the unit axis.
    """
    k = _vec3(axis, "axis")
    length = np.linalg.norm(k)
    if length <= EPS:
        raise MathError("rotation axis must be nonzero")
    x, y, z = k / length
    a = as_scalar(angle, "angle")
    kx = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return affine(np.eye(3) + np.sin(a) * kx + (1.0 - np.cos(a)) * (kx @ kx))


def rotate_about(axis, angle, point) -> np.ndarray:
    """Rotation about the line through ``point`` (3,) along ``axis`` (3,): T(c) R T(-c)."""
    return _about(rotate(axis, angle), point)


def shear(xy=0.0, xz=0.0, yx=0.0, yz=0.0, zx=0.0, zy=0.0) -> np.ndarray:
    """Shear: factor ``ab`` adds ``ab`` times coordinate b to coordinate a.

    ``shear(xy=s)`` maps (x, y, z) to (x + s y, y, z). The factor lands in row a, column b of
    the linear part: ``[[1, xy, xz], [yx, 1, yz], [zx, zy, 1]]``.
    """
    f = [as_scalar(v, n) for v, n in ((xy, "xy"), (xz, "xz"), (yx, "yx"), (yz, "yz"), (zx, "zx"), (zy, "zy"))]
    return affine(np.array([[1.0, f[0], f[1]], [f[2], 1.0, f[3]], [f[4], f[5], 1.0]]))


def reflect_plane(normal, point=None) -> np.ndarray:
    """Mirror across the plane through ``point`` (3,) (default the origin) with ``normal`` (3,)
    (any nonzero length): the Householder matrix ``I - 2 n n^T`` about that point."""
    n = _vec3(normal, "normal")
    length = np.linalg.norm(n)
    if length <= EPS:
        raise MathError("plane normal must be nonzero")
    n = n / length
    return _about(affine(np.eye(3) - 2.0 * np.outer(n, n)), point)


def frame_to_world(u, v, w, origin=(0.0, 0.0, 0.0)) -> np.ndarray:
    """The matrix F(u, v, w, o) with columns u, v, w, o: it maps coordinates in the frame
    (origin o, axes u, v, w, each (3,)) to the coordinates the axes are written in.

    Rigid when u, v, w are orthonormal and right-handed (w = u x v); no check is made, so
    skewed frames work too. Its inverse for an orthonormal frame is ``rigid_inverse``.
    """
    m = np.eye(4)
    for col, (value, name) in enumerate(((u, "u"), (v, "v"), (w, "w"), (origin, "origin"))):
        m[:3, col] = _vec3(value, name)
    return m


def compose(*matrices) -> np.ndarray:
    """Product of the matrices in the order written: ``compose(A, B, C) = A @ B @ C``, which
    applies C first, then B, then A. Works for (3, 3) 2D and (4, 4) 3D matrices alike."""
    if not matrices:
        raise MathError("compose needs at least one matrix")
    out = as_finite_array(matrices[0], "matrices[0]")
    if out.ndim != 2 or out.shape[0] != out.shape[1]:
        raise MathError(f"compose takes square matrices, got shape {out.shape}")
    for i, m in enumerate(matrices[1:], start=1):
        out = out @ as_matrix(m, out.shape[0], f"matrices[{i}]")
    return out


def apply_points(m, points) -> np.ndarray:
    """Transform points: ``M @ [p, 1]``, divided by the resulting w when M is projective.

    m : (4, 4) float64. points : (3,) or (n, 3) float64.
    Returns the same shape, float64. Raises :class:`MathError` if a point maps to w = 0 (to
    infinity); clip in homogeneous coordinates first when that can happen.
    """
    return apply_homogeneous(m, points, 3)


def apply_vectors(m, vectors) -> np.ndarray:
    """Transform directions (w = 0): only the linear part acts, ``V @ M[:3, :3].T``.

    m : (4, 4) float64. vectors : (3,) or (n, 3) float64. Returns the same shape, float64.
    Normals need ``normal_matrix(M)`` instead, unless M is rigid.
    """
    mat = as_matrix(m, 4, "m")
    return as_vectors(vectors, 3, "vectors") @ mat[:3, :3].T


def apply_homogeneous(m, points, dim: int) -> np.ndarray:
    """Shared by the 2D and 3D versions: ``dim`` is 2 or 3, m is (dim + 1, dim + 1)."""
    mat = as_matrix(m, dim + 1, "m")
    p = as_vectors(points, dim, "points")
    out = p @ mat[:dim, :dim].T + mat[:dim, dim]
    bottom = mat[dim]
    if np.array_equal(bottom[:dim], np.zeros(dim)) and bottom[dim] == 1.0:
        return out  # affine: w is 1 everywhere, skip the divide
    w = p @ bottom[:dim] + bottom[dim]
    if np.any(w == 0.0):
        raise MathError("a point maps to w = 0 (infinity) under this projective matrix")
    return out / w[..., None]


def rigid_inverse(m, *, tol: float = 1e-6) -> np.ndarray:
    """Inverse of a rigid (rotation + translation) matrix without a general inverse:
    ``[[R^T, -R^T t], [0, 1]]``.

    m : (4, 4) float64 whose linear part is orthonormal (``R^T R = I`` within ``tol``, loose
    enough for matrices that went through float32) and
    whose bottom row is (0, 0, 0, 1); mirrors (det -1) qualify, since the formula holds for
    any orthonormal R. Anything else raises :class:`MathError` (use ``numpy.linalg.inv``).
    """
    mat = as_matrix(m, 4, "m")
    r, t = mat[:3, :3], mat[:3, 3]
    if not np.allclose(mat[3], (0.0, 0.0, 0.0, 1.0), rtol=0.0, atol=tol):
        raise MathError(f"matrix is projective (bottom row {mat[3]}), not rigid")
    error = np.max(np.abs(r.T @ r - np.eye(3)))
    if error > tol:
        raise MathError(f"matrix is not rigid: |R^T R - I| = {error:.3g} > {tol:g}")
    return affine(r.T, -(r.T @ t))


def normal_matrix(m) -> np.ndarray:
    """The (3, 3) matrix that maps surface normals: the inverse transpose of the linear part.

    m : (4, 4) or (3, 3) float64, its linear part invertible. The result is not normalised:
    normals need renormalising after a non-uniform scale. Raises :class:`MathError` when the
    linear part is singular (a normal has no image under a projection).
    """
    mat = as_finite_array(m, "m")
    if mat.shape not in ((3, 3), (4, 4)):
        raise MathError(f"m must have shape (3, 3) or (4, 4), got {mat.shape}")
    lin = mat[:3, :3]
    # singular relative to the size of the columns, so uniformly tiny scales still work
    size = np.prod(np.linalg.norm(lin, axis=0))
    if size == 0.0 or abs(np.linalg.det(lin)) <= 1e-12 * size:
        raise MathError("linear part is singular: normals cannot be transformed")
    return np.linalg.inv(lin).T

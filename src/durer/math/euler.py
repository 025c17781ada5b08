"""Tait-Bryan angles (three distinct axes) <-> rotation matrices.

The order string follows ``scipy.spatial.transform.Rotation``: uppercase letters are
intrinsic rotations (about the axes of the body as it turns), lowercase are extrinsic (about
the fixed world axes); angles are listed in the order of the letters. For angles (a, b, c):

- ``"XYZ"`` (intrinsic): ``R = Rx(a) @ Ry(b) @ Rz(c)``;
- ``"xyz"`` (extrinsic): ``R = Rz(c) @ Ry(b) @ Rx(a)`` (x first, in the fixed frame).

All six orders XYZ, XZY, YXZ, YZX, ZXY, ZYX are accepted in either case. Rotation matrices
here are (3, 3) float64; wrap one with ``durer.math.affine`` for a (4, 4) transform. Angles
are radians; :func:`matrix_to_euler` returns the first and third in (-pi, pi] and the middle
one in [-pi/2, pi/2].

Gimbal lock: when the middle angle is within ``GIMBAL_TOL`` of +-pi/2, only the sum or the
difference of the other two is defined. :func:`matrix_to_euler` then sets the third angle (the
last of the order string) to zero, puts the whole rotation in the first, and warns with
:class:`GimbalLockWarning` (a :class:`durer.errors.DurerWarning`); pass ``warn=False`` to
silence it and ``return_locked=True`` to get a per-rotation flag instead.
"""

from __future__ import annotations

import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.math._validate import MathError, as_rotations, as_vectors

__all__ = ["euler_to_matrix", "matrix_to_euler", "GimbalLockWarning", "GIMBAL_TOL"]

#: Distance in radians of the middle angle from +-pi/2 below which the rotation counts as
#: gimbal-locked (the other two angles are then no longer separately determined).
GIMBAL_TOL = 1e-7

_AXIS = {"x": 0, "y": 1, "z": 2}
_CYCLIC = {(0, 1, 2), (1, 2, 0), (2, 0, 1)}


class GimbalLockWarning(DurerWarning):
    """Euler angles were asked of a gimbal-locked rotation; the third angle was set to 0."""


def _parse_order(order) -> tuple[tuple[int, int, int], bool]:
    """The axes (0, 1, 2 for x, y, z) of an order string, and whether it is extrinsic."""
    if not isinstance(order, str) or len(order) != 3:
        raise MathError(f"order must be a 3-letter string such as 'XYZ' or 'xyz', got {order!r}")
    if not (order.isupper() or order.islower()) or set(order.lower()) - set("xyz"):
        raise MathError(
            f"order must be all uppercase (intrinsic) or all lowercase (extrinsic) letters x, y, z, got {order!r}"
        )
    axes = tuple(_AXIS[ch] for ch in order.lower())
    if len(set(axes)) != 3:
        raise MathError(f"only Tait-Bryan orders (three distinct axes) are supported, got {order!r}")
    return axes, order.islower()


def _elementary(axis: int, angle: np.ndarray) -> np.ndarray:
    """Rotations about one coordinate axis: angle (...,) -> (..., 3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    m = np.zeros(np.shape(angle) + (3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3  # the plane turned, in cyclic order
    m[..., axis, axis] = 1.0
    m[..., i, i], m[..., i, j], m[..., j, i], m[..., j, j] = c, -s, s, c
    return m


def _angle_about(q: np.ndarray, axis: int) -> np.ndarray:
    """Angle of (..., 3, 3) rotations that turn about ``axis`` only.

    Uses both off-diagonal entries and both diagonal ones, so a matrix that is a rotation about
    the axis only up to rounding still gives its best angle.
    """
    i, j = (axis + 1) % 3, (axis + 2) % 3
    return np.arctan2(q[..., j, i] - q[..., i, j], q[..., i, i] + q[..., j, j])


def _t(m: np.ndarray) -> np.ndarray:
    return np.swapaxes(m, -1, -2)


def euler_to_matrix(angles, order: str = "XYZ") -> np.ndarray:
    """Rotation matrices from Tait-Bryan angles.

    angles : (3,) or (n, 3) float64 radians, in the order of the letters of ``order``.
    order : e.g. ``"XYZ"`` (intrinsic) or ``"xyz"`` (extrinsic), see the module docstring.
    Returns (3, 3) or (n, 3, 3) float64.
    """
    axes, extrinsic = _parse_order(order)
    a = as_vectors(angles, 3, "angles")
    r0, r1, r2 = (_elementary(axes[n], a[..., n]) for n in range(3))
    # an extrinsic sequence is the intrinsic one about the same axes, composed the other way
    return r2 @ r1 @ r0 if extrinsic else r0 @ r1 @ r2


def _solve_intrinsic(m, axes, zero_first: bool):
    """Angles (a, b, c) with ``m = Ri(a) @ Rj(b) @ Rk(c)`` for distinct axes (i, j, k), and a
    gimbal-lock flag; locked rotations get a = 0 (``zero_first``) or c = 0."""
    i, j, k = axes
    s = 1.0 if axes in _CYCLIC else -1.0  # sign flip of odd axis orders
    # column k of m is Ri(a) Rj(b) e_k: (sin b) along i, (cos b) turned by a in the j-k plane
    b = np.arctan2(s * m[..., i, k], np.hypot(m[..., j, k], m[..., k, k]))
    locked = np.abs(np.pi / 2 - np.abs(b)) <= GIMBAL_TOL
    a = np.arctan2(-s * m[..., j, k], m[..., k, k])
    rb_t = _t(_elementary(j, b))
    if zero_first:
        a = np.where(locked, 0.0, a)
    else:
        # at the lock Ri(a) Rj(b) Rk(c) = Ri(a +- c) Rj(b): all of it goes into a
        a = np.where(locked, _angle_about(m @ rb_t, i), a)
    # c from what a and b leave over; well conditioned even where a is not
    c = _angle_about(rb_t @ _t(_elementary(i, a)) @ m, k)
    if not zero_first:
        c = np.where(locked, 0.0, c)
    return np.stack([a, b, c], axis=-1), locked


def matrix_to_euler(r, order: str = "XYZ", *, warn: bool = True, return_locked: bool = False, tol: float = 1e-6):
    """Tait-Bryan angles of rotation matrices.

    r : (3, 3), (4, 4) (its linear part is used) or (n, 3, 3) float64 rotations, orthonormal
        with determinant +1 within ``tol``, else :class:`MathError`.
    order : e.g. ``"XYZ"`` (intrinsic) or ``"xyz"`` (extrinsic), see the module docstring.
    warn : warn with :class:`GimbalLockWarning` when any rotation is gimbal-locked.
    return_locked : also return the (...,) bool gimbal-lock flags.
    Returns angles (3,) or (n, 3) float64 radians, in the order of the letters, such that
    ``euler_to_matrix(angles, order)`` gives r back; or (angles, locked).
    """
    axes, extrinsic = _parse_order(order)
    m = as_rotations(r, "r", tol)
    if extrinsic:
        # "ijk" extrinsic with angles (a, b, c) is "KJI" intrinsic with angles (c, b, a); the
        # third extrinsic angle is the first intrinsic one, so that is the one zeroed at a lock
        angles, locked = _solve_intrinsic(m, axes[::-1], zero_first=True)
        angles = angles[..., ::-1]
    else:
        angles, locked = _solve_intrinsic(m, axes, zero_first=False)
    if warn and np.any(locked):
        warnings.warn(
            f"gimbal lock in {int(np.count_nonzero(locked))} rotation(s) for order {order!r}: "
            "the third angle is set to zero and the first carries the whole rotation",
            GimbalLockWarning,
            stacklevel=2,
        )
    angles = np.ascontiguousarray(angles)
    return (angles, locked) if return_locked else angles

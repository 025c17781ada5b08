"""The :class:`Quaternion` value: one rotation as (w, x, y, z), scalar first.

An immutable wrapper over a read-only (4,) float64 array; the arithmetic lives in
:mod:`durer.math.quat_ops` as batched array functions, which batch code should call directly.

``p * q`` is the Hamilton product, and it composes like matrices: ``(p * q).to_matrix() ==
p.to_matrix() @ q.to_matrix()``, q acting first. ``q.rotate(v)`` is ``q v q^-1``.
"""

from __future__ import annotations

import numbers

import numpy as np

from durer.math import quat_ops as ops
from durer.math._validate import MathError, as_vectors
from durer.math.arrays import readonly
from durer.math.euler import euler_to_matrix, matrix_to_euler

__all__ = ["Quaternion", "slerp"]


class Quaternion:
    """A quaternion w + x i + y j + z k; unit ones are rotations (q and -q the same one).

    Build one with ``Quaternion(w, x, y, z)`` (default the identity), ``Quaternion(q)`` or
    ``Quaternion.from_array(q)`` for a (4,) array q, or a ``from_*`` constructor. ``q.array``
    is the read-only (4,) float64 (w, x, y, z), and ``np.asarray(q)`` gives the same values.

    Operators: ``p * q`` Hamilton product (or scaling by a real number), ``-q`` negation,
    ``p == q`` exact equality of the components; :meth:`allclose` compares rotations (up to
    sign) within a tolerance.
    """

    __slots__ = ("_q",)

    def __init__(self, w=1.0, x: float = 0.0, y: float = 0.0, z: float = 0.0):
        if np.ndim(w) == 1 and (x, y, z) == (0.0, 0.0, 0.0):
            q = as_vectors(w, 4, "q")  # Quaternion(array): the (4,) form of from_array
        else:
            q = as_vectors([w, x, y, z], 4, "quaternion")
        self._q = readonly(np.array(q, dtype=np.float64))  # a copy: the caller's array is its own

    @classmethod
    def from_array(cls, q) -> Quaternion:
        """From a (4,) array in (w, x, y, z) order (scipy uses (x, y, z, w): reorder first)."""
        a = as_vectors(q, 4, "q")
        if a.shape != (4,):
            raise MathError(f"q must have shape (4,), got {a.shape}")
        return cls(*a)

    @classmethod
    def identity(cls) -> Quaternion:
        """The identity rotation (1, 0, 0, 0)."""
        return cls()

    @classmethod
    def from_axis_angle(cls, axis, angle: float) -> Quaternion:
        """Rotation by ``angle`` radians about ``axis`` (3,), any nonzero length."""
        return cls.from_array(ops.quat_from_axis_angle(axis, angle))

    @classmethod
    def from_matrix(cls, r) -> Quaternion:
        """From a rotation matrix (3, 3) or a rigid (4, 4) (Shepperd's method, w >= 0)."""
        return cls.from_array(ops.quat_from_matrix(r))

    @classmethod
    def from_rotvec(cls, rotvec) -> Quaternion:
        """From a rotation vector (3,): unit axis times angle in radians."""
        return cls.from_array(ops.quat_from_rotvec(rotvec))

    @classmethod
    def from_euler(cls, angles, order: str = "XYZ") -> Quaternion:
        """From Tait-Bryan angles (3,) in radians; ``order`` as in :mod:`durer.math.euler`
        (uppercase intrinsic, lowercase extrinsic)."""
        return cls.from_matrix(euler_to_matrix(angles, order))

    # components ---------------------------------------------------------------------------
    @property
    def array(self) -> np.ndarray:
        """(4,) float64 (w, x, y, z), read-only."""
        return self._q

    w = property(lambda self: float(self._q[0]), doc="Scalar part.")
    x = property(lambda self: float(self._q[1]), doc="i component.")
    y = property(lambda self: float(self._q[2]), doc="j component.")
    z = property(lambda self: float(self._q[3]), doc="k component.")

    @property
    def vector(self) -> np.ndarray:
        """(3,) float64 vector part (x, y, z)."""
        return self._q[1:].copy()

    def __array__(self, dtype=None, copy=None):
        return np.array(self._q, dtype=dtype)

    def __repr__(self) -> str:
        return f"Quaternion(w={self.w!r}, x={self.x!r}, y={self.y!r}, z={self.z!r})"

    def __eq__(self, other) -> bool:
        if not isinstance(other, Quaternion):
            return NotImplemented
        return bool(np.array_equal(self._q, other._q))

    def __hash__(self) -> int:
        return hash(tuple(self._q.tolist()))

    # arithmetic ---------------------------------------------------------------------------
    def __mul__(self, other):
        if isinstance(other, Quaternion):
            return Quaternion.from_array(ops.quat_multiply(self._q, other._q))
        if isinstance(other, numbers.Real):
            return Quaternion.from_array(self._q * float(other))
        return NotImplemented

    def __rmul__(self, other):
        if isinstance(other, numbers.Real):
            return Quaternion.from_array(self._q * float(other))
        return NotImplemented

    def __neg__(self) -> Quaternion:
        return Quaternion.from_array(-self._q)

    def conjugate(self) -> Quaternion:
        """(w, -x, -y, -z); the inverse rotation for a unit quaternion."""
        return Quaternion.from_array(ops.quat_conjugate(self._q))

    def norm(self) -> float:
        """Euclidean norm sqrt(w^2 + x^2 + y^2 + z^2)."""
        return float(np.linalg.norm(self._q))

    def normalized(self) -> Quaternion:
        """This quaternion scaled to norm 1 (:class:`MathError` for the zero quaternion)."""
        return Quaternion.from_array(ops.quat_normalize(self._q))

    def inverse(self) -> Quaternion:
        """The multiplicative inverse ``q* / |q|^2`` (:class:`MathError` for zero)."""
        n2 = float(self._q @ self._q)
        ops.quat_normalize(self._q)  # raises the clear error for a zero quaternion
        return Quaternion.from_array(ops.quat_conjugate(self._q) / n2)

    def dot(self, other: Quaternion) -> float:
        """Four-dimensional dot product; |dot| of unit quaternions is cos(half the angle
        between the rotations)."""
        return float(self._q @ _as_quat(other).array)

    def allclose(self, other, atol: float = 1e-9) -> bool:
        """Whether both are the same rotation within ``atol`` per component, q and -q alike.

        Compares the normalised quaternions, so scaled copies of a rotation also match."""
        a = ops.quat_normalize(self._q)
        b = ops.quat_normalize(_as_quat(other).array)
        return bool(np.allclose(a, b, rtol=0.0, atol=atol) or np.allclose(a, -b, rtol=0.0, atol=atol))

    # conversions --------------------------------------------------------------------------
    def to_matrix(self) -> np.ndarray:
        """(3, 3) float64 rotation matrix (of the normalised quaternion)."""
        return ops.quat_to_matrix(self._q)

    def to_matrix4(self) -> np.ndarray:
        """(4, 4) float64 homogeneous rotation."""
        m = np.eye(4)
        m[:3, :3] = self.to_matrix()
        return m

    def to_axis_angle(self) -> tuple[np.ndarray, float]:
        """(axis (3,) unit float64, angle in [0, pi]); the identity gives axis (1, 0, 0)."""
        rv = ops.quat_to_rotvec(self._q)
        angle = float(np.linalg.norm(rv))
        if angle == 0.0:
            return np.array([1.0, 0.0, 0.0]), 0.0
        return rv / angle, angle

    def to_rotvec(self) -> np.ndarray:
        """(3,) float64 rotation vector, axis times angle, angle in [0, pi]."""
        return ops.quat_to_rotvec(self._q)

    def to_euler(self, order: str = "XYZ", **kwargs) -> np.ndarray:
        """Tait-Bryan angles (3,) in radians; ``order`` and keywords as in
        :func:`durer.math.euler.matrix_to_euler` (gimbal lock warns)."""
        return matrix_to_euler(self.to_matrix(), order, **kwargs)

    def rotate(self, vectors) -> np.ndarray:
        """Vectors (3,) or (n, 3) float64 turned by this rotation, ``q v q^-1``."""
        return ops.quat_rotate(self._q, vectors)

    def slerp(self, other, t):
        """Spherical interpolation to ``other``; see :func:`slerp`."""
        return slerp(self, other, t)


def _as_quat(q) -> Quaternion:
    return q if isinstance(q, Quaternion) else Quaternion.from_array(q)


def slerp(q0, q1, t):
    """Spherical linear interpolation along the shorter arc (q0 at t = 0, q1 at t = 1).

    q0, q1 : :class:`Quaternion` or (4,) arrays (w, x, y, z); normalised first.
    t : float -> returns a :class:`Quaternion`; (n,) array -> returns (n, 4) float64 unit
        quaternions (w, x, y, z), one row per t.
    """
    a, b = _as_quat(q0).array, _as_quat(q1).array
    out = ops.quat_slerp(a, b, t)
    return Quaternion.from_array(out) if np.ndim(t) == 0 else out

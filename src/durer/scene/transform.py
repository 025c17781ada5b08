"""The Transform node: a group whose children are placed by a translation, a rotation and a scale.

The local matrix is ``T(translation) T(center) R(rotation) S(scale) T(-center)``: scale first,
then rotate, both about ``center``, then translate (VRML's Transform without scaleOrientation,
three.js's position / quaternion / scale). The rotation is stored once, as a unit quaternion;
Euler angles and axis-angle pairs are conversions in and out, never a second state.

A full ``matrix`` may be given instead: one that is a rotation and a scale (a mirror counts as a
negative x scale) is decomposed into the same three parts; anything else (a shear, a projection)
is kept as a general matrix, whose translation can still be moved but which has no rotation or
scale to read or set.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.math.quat import Quaternion
from durer.scene.tree import Group

__all__ = ["Transform"]

_RIGID_TOL = 1e-9


def _vec(name, value, scalar_ok=False):
    try:
        a = np.array(value, dtype=np.float64)  # a copy: the caller's array stays writeable
    except (TypeError, ValueError):
        raise SceneError(f"transform {name} must be numbers, got {value!r}") from None
    if scalar_ok and a.shape == ():
        a = np.full(3, float(a))
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SceneError(f"transform {name} must be 3 finite numbers, got {value!r}")
    a.flags.writeable = False
    return a


def _quat(value) -> Quaternion:
    if isinstance(value, Quaternion):
        q = value.array
    else:
        try:
            q = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            q = np.zeros(0)
        if q.shape != (4,):
            raise SceneError(f"a rotation is a Quaternion or 4 numbers (w, x, y, z), got {value!r}")
    n = float(np.linalg.norm(q))
    if not np.isfinite(n) or n < 1e-12:
        raise SceneError(f"a rotation quaternion must be finite and nonzero, got {value!r}")
    return Quaternion(*(q / n))


def _euler_quat(angles, order: str) -> Quaternion:
    """The rotation of Tait-Bryan ``angles`` (radians) in ``order`` (scipy's strings), as the
    product of three axis quaternions: intrinsic "XYZ" is qx qy qz (R = Rx Ry Rz), extrinsic
    "xyz" the reverse product qz qy qx."""
    if (
        not isinstance(order, str)
        or len(order) != 3
        or not (order.isupper() or order.islower())
        or sorted(order.lower()) != ["x", "y", "z"]
    ):
        raise SceneError(
            f"euler order must be 3 distinct axes, all upper case (intrinsic) or all "
            f"lower case (extrinsic), such as 'XYZ' or 'zyx', got {order!r}"
        )
    parts = []
    for axis, a in zip(order.lower(), angles):
        q = [np.cos(0.5 * a), 0.0, 0.0, 0.0]
        q["xyz".index(axis) + 1] = np.sin(0.5 * a)
        parts.append(q)
    if order.islower():
        parts.reverse()
    w, x, y, z = parts[0]
    for b0, b1, b2, b3 in parts[1:]:  # Hamilton product, composing like the matrices
        w, x, y, z = (
            w * b0 - x * b1 - y * b2 - z * b3,
            w * b1 + x * b0 + y * b3 - z * b2,
            w * b2 - x * b3 + y * b0 + z * b1,
            w * b3 + x * b2 - y * b1 + z * b0,
        )
    return Quaternion(w, x, y, z)


class Transform(Group):
    """A group that places its children: ``parent_from_children`` is the local matrix.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | children | iterable of Node | () | |
    | translation | 3 floats | (0, 0, 0) | position of the children's origin |
    | rotation | Quaternion or (w, x, y, z) | identity | orientation (normalised) |
    | scale | float or 3 floats | 1 | per-axis scale (negative mirrors) |
    | center | 3 floats | (0, 0, 0) | pivot of the rotation and the scale |
    | matrix | (4, 4) | None | the whole local matrix instead of the four above |
    | euler | 3 floats | None | rotation as Tait-Bryan angles instead of ``rotation`` |
    | order | str | "XYZ" | their order (scipy's strings: upper intrinsic, lower extrinsic) |
    | axis_angle | 4 floats (x, y, z, angle) | None | rotation as an axis and an angle |
    | degrees | bool | False | ``euler`` and ``axis_angle`` angles are in degrees |
    | name | str or None | None | |
    """

    type_name = "transform"

    def __init__(
        self,
        children=(),
        *,
        translation=(0.0, 0.0, 0.0),
        rotation=None,
        scale=1.0,
        center=(0.0, 0.0, 0.0),
        matrix=None,
        euler=None,
        order="XYZ",
        axis_angle=None,
        degrees=False,
        name=None,
    ):
        super().__init__(children, name=name)
        given = [
            k
            for k, v in (("rotation", rotation), ("euler", euler), ("axis_angle", axis_angle), ("matrix", matrix))
            if v is not None
        ]
        if len(given) > 1:
            raise SceneError(f"give the rotation once: {' and '.join(given)} were both given")
        self._general = None
        self._local = None
        self._t, self._s, self._c = _vec("translation", translation), _vec("scale", scale, True), _vec("center", center)
        self._q = Quaternion()
        if rotation is not None:
            self.rotation = rotation
        elif euler is not None:
            self.set_euler(euler, order, degrees=degrees)
        elif axis_angle is not None:
            aa = np.asarray(axis_angle, dtype=np.float64)
            if aa.shape != (4,):
                raise SceneError(f"axis_angle must be 4 numbers (x, y, z, angle), got {axis_angle!r}")
            self.set_axis_angle(aa[:3], aa[3], degrees=degrees)
        if matrix is not None:
            self.matrix = matrix

    # --- the local matrix -----------------------------------------------------------------
    @property
    def local_matrix(self) -> np.ndarray:
        """(4, 4) float64 parent_from_node, read-only, rebuilt only after a change."""
        if self._local is None:
            if self._general is not None:
                m = self._general.copy()
            else:
                m = np.eye(4)
                m[:3, :3] = self._q.to_matrix() * self._s  # R @ diag(s): columns scaled
                m[:3, 3] = self._t + self._c - m[:3, :3] @ self._c
            m.flags.writeable = False
            self._local = m
        return self._local

    @property
    def matrix(self) -> np.ndarray:
        return self.local_matrix

    @matrix.setter
    def matrix(self, value):
        m = np.asarray(value, dtype=np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise SceneError(f"a transform matrix must be a finite 4x4 matrix, got shape {m.shape}")
        if abs(np.linalg.det(m)) < 1e-300:
            raise SceneError("a transform matrix must be invertible")
        self._c = _vec("center", (0.0, 0.0, 0.0))
        lin = m[:3, :3]
        s = np.linalg.norm(lin, axis=0)
        rot = lin / s
        if np.linalg.det(rot) < 0:  # a mirror: fold it into the x scale
            s[0], rot[:, 0] = -s[0], -rot[:, 0]
        affine = np.allclose(m[3], (0.0, 0.0, 0.0, 1.0), rtol=0.0, atol=1e-12)
        if affine and np.max(np.abs(rot.T @ rot - np.eye(3))) < _RIGID_TOL:
            self._general = None
            self._q = Quaternion.from_matrix(rot)
            self._s, self._t = _vec("scale", s), _vec("translation", m[:3, 3])
        else:
            self._general = m.copy()
        self._changed()

    def _changed(self):
        self._local = None
        if self._parent is not None:
            self._parent._invalidate()

    def _trs(self, what):
        if self._general is not None:
            raise SceneError(
                f"{self!r} holds a general matrix (a shear or a projection): it has "
                f"no {what} to read or set; set .matrix instead"
            )

    # --- parts ----------------------------------------------------------------------------
    @property
    def is_general(self) -> bool:
        """True when the local matrix is not a rotation and a scale (see the module notes)."""
        return self._general is not None

    @property
    def translation(self) -> np.ndarray:
        """(3,) float64, read-only (assign a new value to move the node)."""
        return self._t if self._general is None else _vec("translation", self._general[:3, 3])

    @translation.setter
    def translation(self, value):
        t = _vec("translation", value)
        if self._general is not None:
            self._general[:3, 3] = t
        else:
            self._t = t
        self._changed()

    @property
    def rotation(self) -> Quaternion:
        self._trs("rotation")
        return self._q

    @rotation.setter
    def rotation(self, value):
        self._trs("rotation")
        self._q = _quat(value)
        self._changed()

    @property
    def scale(self) -> np.ndarray:
        """(3,) float64, read-only."""
        self._trs("scale")
        return self._s

    @scale.setter
    def scale(self, value):
        self._trs("scale")
        self._s = _vec("scale", value, True)
        self._changed()

    @property
    def center(self) -> np.ndarray:
        return self._c

    @center.setter
    def center(self, value):
        self._trs("center")
        self._c = _vec("center", value)
        self._changed()

    # --- rotation conversions -------------------------------------------------------------
    def set_euler(self, angles, order: str = "XYZ", degrees: bool = False) -> Transform:
        """Set the rotation from Tait-Bryan angles (3,) in ``order`` (see durer.math.euler)."""
        a = _vec("euler angles", angles)
        self.rotation = _euler_quat(np.radians(a) if degrees else a, order)
        return self

    def euler(self, order: str = "XYZ", degrees: bool = False) -> np.ndarray:
        """(3,) float64 Tait-Bryan angles of the rotation in ``order`` (gimbal lock warns)."""
        a = self.rotation.to_euler(order)
        return np.degrees(a) if degrees else a

    def set_axis_angle(self, axis, angle: float, degrees: bool = False) -> Transform:
        """Set the rotation to ``angle`` about ``axis`` (3,), any nonzero length."""
        axis = _vec("rotation axis", axis)
        if np.linalg.norm(axis) < 1e-12:
            raise SceneError("a rotation axis must be nonzero")
        angle = float(angle)
        self.rotation = Quaternion.from_axis_angle(axis, np.radians(angle) if degrees else angle)
        return self

    def axis_angle(self, degrees: bool = False):
        """(axis (3,) unit float64, angle in [0, pi] (or degrees)) of the rotation."""
        axis, angle = self.rotation.to_axis_angle()
        return axis, (float(np.degrees(angle)) if degrees else angle)

    def look_at(self, target, up=(0.0, 1.0, 0.0)) -> Transform:
        """Turn so that the node's -Z points at ``target`` (3,) in the parent's frame, its +Y
        towards ``up``: how a camera or a light is aimed."""
        f = _vec("target", target) - self.translation
        u = _vec("up", up)
        s = np.cross(f, u)
        if np.linalg.norm(f) < 1e-12 or np.linalg.norm(s) < 1e-12 * np.linalg.norm(f):
            raise SceneError("look_at: the target is at the node, or up is along the view")
        f, s = f / np.linalg.norm(f), s / np.linalg.norm(s)
        self.rotation = Quaternion.from_matrix(np.column_stack([s, np.cross(s, f), -f]))
        return self

    def params(self) -> dict:
        if self._general is not None:
            return {"matrix": self._general.tolist(), **super().params()}
        return {
            "translation": self._t.tolist(),
            "rotation": self._q.array.tolist(),
            "scale": self._s.tolist(),
            "center": self._c.tolist(),
            **super().params(),
        }

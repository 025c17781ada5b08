"""Quaternion arithmetic on plain arrays, batched: the functions behind
:class:`durer.math.quat.Quaternion`.

A quaternion is a (4,) float64 array (w, x, y, z), scalar first; a batch is (..., 4). Unit
quaternions represent rotations, q and -q the same one. Composition follows matrices:
``quat_to_matrix(quat_multiply(p, q)) == quat_to_matrix(p) @ quat_to_matrix(q)`` (q acts
first), and vectors turn as ``q v q*`` (Hamilton's convention, active rotations).
"""

from __future__ import annotations

import numpy as np

from durer.config import EPS
from durer.math._validate import MathError, as_finite_array, as_rotations, as_vectors

__all__ = [
    "quat_multiply",
    "quat_conjugate",
    "quat_normalize",
    "quat_to_matrix",
    "quat_from_matrix",
    "quat_from_axis_angle",
    "quat_from_rotvec",
    "quat_to_rotvec",
    "quat_rotate",
    "quat_slerp",
]


def _quats(q, name: str = "q") -> np.ndarray:
    return as_vectors(q, 4, name)


def quat_multiply(p, q) -> np.ndarray:
    """Hamilton product ``p q`` of (..., 4) quaternions (broadcast); the rotation q then p."""
    a, b = _quats(p, "p"), _quats(q, "q")
    w1, x1, y1, z1 = np.moveaxis(a, -1, 0)
    w2, x2, y2, z2 = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ],
        axis=-1,
    )


def quat_conjugate(q) -> np.ndarray:
    """(w, -x, -y, -z) of (..., 4) quaternions."""
    return _quats(q) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q) -> np.ndarray:
    """(..., 4) quaternions scaled to unit norm; a zero quaternion raises :class:`MathError`."""
    a = _quats(q)
    n = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(n <= EPS):
        raise MathError("a zero quaternion has no direction (cannot normalize or invert it)")
    return a / n


def quat_to_matrix(q) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of (..., 4) quaternions (normalised first)."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        axis=-2,
    )


def quat_from_matrix(r, *, tol: float = 1e-6) -> np.ndarray:
    """Unit quaternions (..., 4), w >= 0, of rotation matrices (..., 3, 3) or (4, 4).

    Shepperd's method: of the four ways to recover (w, x, y, z) from the matrix, take the one
    whose square root argument (1 + trace, or 1 + 2 R_ii - trace) is largest, so no division
    by a small number ever happens (S. W. Shepperd, J. Guidance and Control 1(3), 1978).
    """
    m = as_rotations(r, "r", tol)
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    trace = m00 + m11 + m22
    # candidates[c] is 4 * (component c) times the quaternion; c = argmax of the diagonal terms
    candidates = np.stack(
        [
            np.stack([1 + trace, m21 - m12, m02 - m20, m10 - m01], -1),
            np.stack([m21 - m12, 1 + 2 * m00 - trace, m01 + m10, m02 + m20], -1),
            np.stack([m02 - m20, m01 + m10, 1 + 2 * m11 - trace, m12 + m21], -1),
            np.stack([m10 - m01, m02 + m20, m12 + m21, 1 + 2 * m22 - trace], -1),
        ],
        axis=-2,
    )
    best = np.argmax(np.stack([trace, m00, m11, m22], -1), axis=-1)
    q = np.take_along_axis(candidates, best[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)  # canonical sign: w >= 0


def quat_from_axis_angle(axis, angle) -> np.ndarray:
    """Unit quaternion (4,) of the rotation by ``angle`` radians about ``axis`` (3,), any
    nonzero length; batches (n, 3) and (n,) broadcast."""
    k = as_vectors(axis, 3, "axis")
    n = np.linalg.norm(k, axis=-1, keepdims=True)
    if np.any(n <= EPS):
        raise MathError("rotation axis must be nonzero")
    half = 0.5 * as_finite_array(angle, "angle")[..., None]
    v = np.sin(half) * k / n
    w = np.broadcast_to(np.cos(half), v.shape[:-1] + (1,))
    return np.concatenate([w, v], axis=-1)


def quat_from_rotvec(rotvec) -> np.ndarray:
    """Unit quaternions (..., 4) of rotation vectors (..., 3): axis times angle in radians."""
    v = as_vectors(rotvec, 3, "rotvec")
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    # sin(angle / 2) / angle, written with sinc so that the zero rotation needs no branch
    factor = 0.5 * np.sinc(angle / (2.0 * np.pi))
    return np.concatenate([np.cos(0.5 * angle), factor * v], axis=-1)


def quat_to_rotvec(q) -> np.ndarray:
    """Rotation vectors (..., 3) of (..., 4) quaternions: axis times angle, angle in [0, pi]."""
    u = quat_normalize(q)
    u = np.where(u[..., :1] < 0.0, -u, u)  # the shorter way round: angle <= pi
    w, v = u[..., 0], u[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, w)
    # angle / s tends to 2 / w (1 - s^2 / (3 w^2)) as s -> 0; the series avoids 0 / 0
    small = s < 1e-6
    ws = np.where(small, w, 1.0)
    ratio = np.where(small, (2.0 / ws) * (1.0 - s * s / (3.0 * ws * ws)), angle / np.where(small, 1.0, s))
    return v * ratio[..., None]


def quat_rotate(q, vectors) -> np.ndarray:
    """Vectors (..., 3) turned by the rotation of q (..., 4): ``q v q^-1``.

    q is normalised first, so a non-unit quaternion rotates without scaling. Computed as
    ``v + 2 w (u x v) + 2 u x (u x v)`` with q = (w, u), which is the expanded product.
    """
    u = quat_normalize(q)
    v = as_vectors(vectors, 3, "vectors")
    w, axis = u[..., :1], u[..., 1:]
    t = 2.0 * np.cross(axis, v)
    return v + w * t + np.cross(axis, t)


def quat_slerp(q0, q1, t) -> np.ndarray:
    """Spherical linear interpolation along the shorter arc, from q0 (t = 0) to q1 (t = 1).

    q0, q1 : (..., 4) quaternions (normalised first); t : float or (...,) array, broadcast.
    Returns (..., 4) unit quaternions. Constant angular speed; t outside [0, 1] extrapolates.
    """
    a, b = quat_normalize(q0), quat_normalize(q1)
    b = np.where(np.sum(a * b, axis=-1, keepdims=True) < 0.0, -b, b)  # q and -q: take nearer
    s = as_finite_array(t, "t")[..., None]
    # the angle between them, from chord lengths: accurate also when they nearly coincide
    theta = 2.0 * np.arctan2(
        np.linalg.norm(b - a, axis=-1, keepdims=True), np.linalg.norm(b + a, axis=-1, keepdims=True)
    )
    # sin(k theta) / sin(theta) = k sinc(k theta) / sinc(theta): no 0 / 0 at theta = 0
    base = np.sinc(theta / np.pi)
    w0 = (1.0 - s) * np.sinc((1.0 - s) * theta / np.pi) / base
    w1 = s * np.sinc(s * theta / np.pi) / base
    out = w0 * a + w1 * b
    return out / np.linalg.norm(out, axis=-1, keepdims=True)

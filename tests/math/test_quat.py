"""Quaternion and quat_ops against scipy.spatial.transform.Rotation (which stores x, y, z, w)
and against the explicit Hamilton product."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation, Slerp

from durer.math import (
    GimbalLockWarning,
    MathError,
    Quaternion,
    euler_to_matrix,
    quat_from_matrix,
    quat_multiply,
    quat_rotate,
    quat_slerp,
    quat_to_matrix,
    slerp,
)

SEED = 4242
component = st.floats(-1.0, 1.0, allow_nan=False)
quat4 = st.tuples(component, component, component, component).filter(lambda q: np.linalg.norm(q) > 0.1)


def _from_scipy(r: Rotation) -> np.ndarray:
    """scipy's (x, y, z, w) -> (w, x, y, z)."""
    return np.roll(r.as_quat(), 1, axis=-1)


def _to_scipy(q) -> Rotation:
    return Rotation.from_quat(np.roll(np.asarray(q, dtype=float), -1, axis=-1))


def _same_rotation(a, b, atol=1e-12):
    a, b = np.asarray(a), np.asarray(b)
    return np.allclose(a, b, atol=atol) or np.allclose(a, -b, atol=atol)


def _hamilton(p, q):
    """Product from the multiplication table i^2 = j^2 = k^2 = ijk = -1 (a slow oracle)."""
    table = {  # (unit, unit) -> (sign, unit) over basis 1, i, j, k = 0, 1, 2, 3
        (0, 0): (1, 0),
        (0, 1): (1, 1),
        (0, 2): (1, 2),
        (0, 3): (1, 3),
        (1, 0): (1, 1),
        (1, 1): (-1, 0),
        (1, 2): (1, 3),
        (1, 3): (-1, 2),
        (2, 0): (1, 2),
        (2, 1): (-1, 3),
        (2, 2): (-1, 0),
        (2, 3): (1, 1),
        (3, 0): (1, 3),
        (3, 1): (1, 2),
        (3, 2): (-1, 1),
        (3, 3): (-1, 0),
    }
    out = np.zeros(4)
    for a in range(4):
        for b in range(4):
            sign, unit = table[(a, b)]
            out[unit] += sign * p[a] * q[b]
    return out


@settings(max_examples=60, deadline=None, derandomize=True)
@given(p=quat4, q=quat4)
def test_product_is_hamiltons_and_composes_like_matrices(p, q):
    qp, qq = Quaternion(*p), Quaternion(*q)
    np.testing.assert_allclose((qp * qq).array, _hamilton(p, q), atol=1e-14)
    up, uq = qp.normalized(), qq.normalized()
    np.testing.assert_allclose((up * uq).to_matrix(), up.to_matrix() @ uq.to_matrix(), atol=1e-12)
    # scipy composes r1 * r2 the same way (r2 first)
    expected = (_to_scipy(up.array) * _to_scipy(uq.array)).as_matrix()
    np.testing.assert_allclose((up * uq).to_matrix(), expected, atol=1e-12)


def test_to_matrix_and_from_matrix_match_scipy():
    rots = Rotation.random(200, random_state=SEED)
    q = _from_scipy(rots)
    np.testing.assert_allclose(quat_to_matrix(q), rots.as_matrix(), atol=1e-12)
    back = quat_from_matrix(rots.as_matrix())
    assert np.all(back[:, 0] >= 0.0)
    for a, b in zip(back, q):
        assert _same_rotation(a, b)
    m = rots[0].as_matrix()
    assert Quaternion.from_matrix(m).allclose(Quaternion.from_array(q[0]))


@pytest.mark.parametrize("axis", [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -2, 3]])
@pytest.mark.parametrize("angle", [np.pi, np.pi - 1e-9, np.pi - 1e-4, 1e-9, 0.0, 2.5])
def test_from_matrix_is_robust_near_half_turns_and_identity(axis, angle):
    # w is near 0 at pi and x, y, z near 0 at the identity: each breaks one naive formula
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    r = Rotation.from_rotvec(a * angle)
    q = quat_from_matrix(r.as_matrix())
    assert _same_rotation(q, _from_scipy(r), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(q), 1.0, atol=1e-15)
    np.testing.assert_allclose(quat_to_matrix(q), r.as_matrix(), atol=1e-12)


def test_rotate_is_q_v_qstar_and_matches_the_matrix_and_scipy():
    rng = np.random.default_rng(SEED)
    q = Quaternion(*rng.normal(size=4))  # not unit: rotate must still not scale
    v = rng.normal(size=(40, 3))
    u = q.normalized()
    sandwich = [_hamilton(_hamilton(u.array, np.r_[0.0, x]), u.conjugate().array)[1:] for x in v]
    np.testing.assert_allclose(q.rotate(v), sandwich, atol=1e-12)
    np.testing.assert_allclose(q.rotate(v), v @ q.to_matrix().T, atol=1e-12)
    np.testing.assert_allclose(q.rotate(v), _to_scipy(q.array).apply(v), atol=1e-12)
    assert q.rotate(v[0]).shape == (3,)


def test_conjugate_inverse_norm_normalized():
    q = Quaternion(1.0, 2.0, -3.0, 0.5)
    assert q.conjugate() == Quaternion(1.0, -2.0, 3.0, -0.5)
    assert q.norm() == pytest.approx(np.sqrt(1 + 4 + 9 + 0.25))
    assert q.normalized().norm() == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose((q * q.inverse()).array, [1, 0, 0, 0], atol=1e-15)
    np.testing.assert_allclose((q.inverse() * q).array, [1, 0, 0, 0], atol=1e-15)
    u = q.normalized()
    np.testing.assert_allclose(u.inverse().array, u.conjugate().array, atol=1e-15)
    zero = Quaternion(0.0, 0.0, 0.0, 0.0)
    for op in (zero.inverse, zero.normalized, zero.to_matrix):
        with pytest.raises(MathError, match="zero quaternion"):
            op()
    assert (2 * q).array.tolist() == [2.0, 4.0, -6.0, 1.0] == (q * 2.0).array.tolist()
    assert (-q).array.tolist() == [-1.0, -2.0, 3.0, -0.5]


@settings(max_examples=50, deadline=None, derandomize=True)
@given(
    axis=st.tuples(component, component, component).filter(lambda a: np.linalg.norm(a) > 0.1),
    angle=st.floats(0.0, np.pi),
)
def test_axis_angle_and_rotvec_match_scipy(axis, angle):
    a = np.asarray(axis) / np.linalg.norm(axis)
    q = Quaternion.from_axis_angle(axis, angle)
    r = Rotation.from_rotvec(a * angle)
    assert _same_rotation(q.array, _from_scipy(r))
    assert Quaternion.from_rotvec(a * angle).allclose(q)
    np.testing.assert_allclose(_to_scipy(q.array).as_rotvec(), q.to_rotvec(), atol=1e-9)
    if 1e-6 < angle < np.pi - 1e-6:  # away from 0 and pi the axis is unique
        axis_back, angle_back = q.to_axis_angle()
        assert angle_back == pytest.approx(angle, abs=1e-12)
        np.testing.assert_allclose(axis_back, a, atol=1e-9)


@pytest.mark.parametrize("angle", [0.0, 1e-14, 1e-10, 1e-7, 1e-3, np.pi - 1e-7, np.pi])
def test_rotvec_is_accurate_for_small_and_half_turn_angles(angle):
    a = np.array([2.0, -1.0, 0.5]) / np.linalg.norm([2.0, -1.0, 0.5])
    rv = a * angle
    q = Quaternion.from_rotvec(rv)
    np.testing.assert_allclose(q.array, _from_scipy(Rotation.from_rotvec(rv)), atol=1e-15)
    back = q.to_rotvec()
    if angle < np.pi:
        np.testing.assert_allclose(back, rv, rtol=1e-9, atol=1e-300)
    else:
        assert np.linalg.norm(back) == pytest.approx(np.pi)  # +axis or -axis: the same turn
    assert np.all(np.isfinite(back))


def test_identity_axis_angle_and_components():
    axis, angle = Quaternion.identity().to_axis_angle()
    assert angle == 0.0 and axis.tolist() == [1.0, 0.0, 0.0]
    q = Quaternion(0.5, 0.5, -0.5, 0.5)
    assert (q.w, q.x, q.y, q.z) == (0.5, 0.5, -0.5, 0.5)
    np.testing.assert_array_equal(q.vector, [0.5, -0.5, 0.5])
    np.testing.assert_array_equal(np.asarray(q), q.array)
    with pytest.raises(ValueError):
        q.array[0] = 2.0  # read-only: a Quaternion is a value
    assert q == Quaternion(0.5, 0.5, -0.5, 0.5) and hash(q) == hash(Quaternion(*q.array))
    assert q != -q and q.allclose(-q) and not q.allclose(Quaternion())
    assert "Quaternion(w=0.5" in repr(q)
    np.testing.assert_allclose(q.to_matrix4()[:3, :3], q.to_matrix())
    np.testing.assert_array_equal(q.to_matrix4()[3], [0, 0, 0, 1])
    assert Quaternion(np.array([0.5, 0.5, -0.5, 0.5])) == q == Quaternion.from_array(q.array)
    with pytest.raises(MathError):
        Quaternion.from_array([1.0, 0.0, 0.0])
    with pytest.raises(MathError):
        Quaternion([1.0, 0.0, 0.0])
    with pytest.raises(MathError):
        Quaternion(np.nan, 0, 0, 0)


def test_slerp_matches_scipy_and_keeps_constant_speed():
    rots = Rotation.random(2, random_state=SEED)
    q0, q1 = (Quaternion.from_array(q) for q in _from_scipy(rots))
    t = np.linspace(0.0, 1.0, 11)
    expected = _from_scipy(Slerp([0.0, 1.0], rots)(t))
    got = slerp(q0, q1, t)
    assert got.shape == (11, 4)
    for a, b in zip(got, expected):
        assert _same_rotation(a, b, atol=1e-12)
    assert slerp(q0, q1, 0.0).allclose(q0) and slerp(q0, q1, 1.0).allclose(q1)
    total = 2.0 * np.arccos(min(1.0, abs(q0.dot(q1))))
    for s, q in zip(t, got):
        part = 2.0 * np.arccos(min(1.0, abs(np.dot(q0.array, q))))
        assert part == pytest.approx(s * total, abs=1e-7)  # arccos near 1 costs digits


def test_slerp_takes_the_shorter_arc_and_survives_identical_inputs():
    q0 = Quaternion.from_axis_angle([0, 0, 1], 0.1)
    q1 = Quaternion.from_axis_angle([0, 0, 1], 0.5)
    mid = slerp(q0, -q1, 0.5)  # -q1 is the same rotation: the path must not go the long way
    assert isinstance(mid, Quaternion)
    assert mid.allclose(Quaternion.from_axis_angle([0, 0, 1], 0.3))
    assert q0.slerp(q1, 0.25).allclose(Quaternion.from_axis_angle([0, 0, 1], 0.2))
    same = quat_slerp(q0.array, q0.array, np.array([0.0, 0.3, 1.0]))
    assert np.all(np.isfinite(same))
    for q in same:
        assert _same_rotation(q, q0.array)
    close = Quaternion.from_axis_angle([0, 0, 1], 0.1 + 1e-12)
    assert slerp(q0, close, 0.5).allclose(q0, atol=1e-12)


def test_euler_conversions_delegate_to_the_euler_module():
    angles = np.array([0.3, -0.7, 1.9])
    for order in ("XYZ", "zyx", "YZX"):
        q = Quaternion.from_euler(angles, order)
        np.testing.assert_allclose(q.to_matrix(), euler_to_matrix(angles, order), atol=1e-12)
        np.testing.assert_allclose(q.to_euler(order), angles, atol=1e-12)
        assert _same_rotation(q.array, _from_scipy(Rotation.from_euler(order, angles)))
    locked = Quaternion.from_euler([0.2, np.pi / 2, 0.1], "XYZ")
    with pytest.warns(GimbalLockWarning):
        locked.to_euler("XYZ")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        locked.to_euler("XYZ", warn=False)


def test_batched_array_functions_match_the_class_row_by_row():
    rng = np.random.default_rng(SEED)
    p, q = rng.normal(size=(2, 25, 4))
    v = rng.normal(size=(25, 3))
    prod = quat_multiply(p, q)
    rot = quat_rotate(q, v)
    for i in range(25):
        np.testing.assert_allclose(prod[i], (Quaternion(*p[i]) * Quaternion(*q[i])).array, atol=1e-14)
        np.testing.assert_allclose(rot[i], Quaternion(*q[i]).rotate(v[i]), atol=1e-14)
    np.testing.assert_allclose(quat_multiply(p, q[0]), [_hamilton(x, q[0]) for x in p], atol=1e-13)

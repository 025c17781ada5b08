"""durer.math.euler against scipy.spatial.transform.Rotation, all 12 Tait-Bryan conventions."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.errors import DurerWarning
from durer.math import (
    GimbalLockWarning,
    MathError,
    euler_to_matrix,
    matrix_to_euler,
    rotate_x,
    rotate_y,
    rotate_z,
)

INTRINSIC = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"]
ORDERS = INTRINSIC + [o.lower() for o in INTRINSIC]
SEED = 77


def _angle_diff(a, b):
    """Differences of angles, folded into (-pi, pi], so pi and -pi count as equal."""
    return np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b))))


def _scipy_euler(matrix, order):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # scipy's own gimbal warning
        return Rotation.from_matrix(matrix).as_euler(order)


@pytest.mark.parametrize("order", ORDERS)
def test_euler_to_matrix_matches_scipy(order):
    rng = np.random.default_rng(SEED)
    angles = rng.uniform(-np.pi, np.pi, size=(300, 3))
    expected = Rotation.from_euler(order, angles).as_matrix()
    np.testing.assert_allclose(euler_to_matrix(angles, order), expected, atol=1e-12)
    np.testing.assert_allclose(euler_to_matrix(angles[0], order), expected[0], atol=1e-12)


@pytest.mark.parametrize("order", ORDERS)
def test_matrix_to_euler_matches_scipy(order):
    rots = Rotation.random(300, random_state=SEED)
    got = matrix_to_euler(rots.as_matrix(), order)
    np.testing.assert_allclose(_angle_diff(got, rots.as_euler(order)), 0.0, atol=1e-9)
    assert got.shape == (300, 3)
    assert np.all(np.abs(got[:, 1]) <= np.pi / 2) and np.all(np.abs(got) <= np.pi)
    np.testing.assert_allclose(euler_to_matrix(got, order), rots.as_matrix(), atol=1e-12)


def test_order_strings_mean_what_the_module_says():
    a, b, c = 0.3, -1.1, 2.0
    rx, ry, rz = (f(t)[:3, :3] for f, t in ((rotate_x, a), (rotate_y, b), (rotate_z, c)))
    np.testing.assert_allclose(euler_to_matrix([a, b, c], "XYZ"), rx @ ry @ rz, atol=1e-15)
    np.testing.assert_allclose(euler_to_matrix([a, b, c], "xyz"), rz @ ry @ rx, atol=1e-15)
    # the extrinsic order is the reversed intrinsic one with reversed angles
    np.testing.assert_allclose(euler_to_matrix([a, b, c], "zyx"), euler_to_matrix([c, b, a], "XYZ"), atol=1e-15)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(order=st.sampled_from(ORDERS), a=st.floats(-3.1, 3.1), b=st.floats(-1.56, 1.56), c=st.floats(-3.1, 3.1))
def test_round_trip_recovers_angles_in_the_canonical_range(order, a, b, c):
    got = matrix_to_euler(euler_to_matrix([a, b, c], order), order)
    np.testing.assert_allclose(got, [a, b, c], atol=1e-9)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("delta", [1e-3, 1e-5, 1e-6])
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_near_gimbal_lock_matches_scipy_without_warning(order, delta, sign):
    angles = np.array([0.4, sign * (np.pi / 2 - delta), -1.3])
    m = Rotation.from_euler(order, angles).as_matrix()
    with warnings.catch_warnings():
        warnings.simplefilter("error", GimbalLockWarning)
        got, locked = matrix_to_euler(m, order, return_locked=True)
    assert not locked
    np.testing.assert_allclose(_angle_diff(got, _scipy_euler(m, order)), 0.0, atol=1e-9)
    # near the lock a and c are ill-conditioned, but the matrix still comes back exactly
    np.testing.assert_allclose(euler_to_matrix(got, order), m, atol=1e-12)
    np.testing.assert_allclose(_angle_diff(got, angles), 0.0, atol=1e-9 / delta)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_gimbal_lock_warns_zeroes_the_third_angle_and_matches_scipy(order, sign):
    m = Rotation.from_euler(order, [0.4, sign * np.pi / 2, -1.3]).as_matrix()
    with pytest.warns(GimbalLockWarning, match="gimbal lock"):
        got = matrix_to_euler(m, order)
    assert got[2] == 0.0
    assert got[1] == pytest.approx(sign * np.pi / 2, abs=1e-7)
    np.testing.assert_allclose(_angle_diff(got, _scipy_euler(m, order)), 0.0, atol=1e-9)
    np.testing.assert_allclose(euler_to_matrix(got, order), m, atol=1e-12)
    assert issubclass(GimbalLockWarning, DurerWarning)


def test_gimbal_lock_flag_and_silence():
    m = Rotation.from_euler("ZYX", [[0.1, np.pi / 2, 0.2], [0.1, 0.2, 0.3]]).as_matrix()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        angles, locked = matrix_to_euler(m, "ZYX", warn=False, return_locked=True)
    np.testing.assert_array_equal(locked, [True, False])
    np.testing.assert_allclose(euler_to_matrix(angles, "ZYX"), m, atol=1e-12)
    # exactly at the lock, the whole rotation lands in the first angle (a - c for +pi/2 here)
    np.testing.assert_allclose(angles[0], [0.1 - 0.2, np.pi / 2, 0.0], atol=1e-12)


def test_accepts_4x4_and_rejects_bad_input():
    r = Rotation.random(random_state=SEED)
    m4 = np.eye(4)
    m4[:3, :3] = r.as_matrix()
    m4[:3, 3] = [1.0, 2.0, 3.0]
    np.testing.assert_allclose(matrix_to_euler(m4, "yzx"), r.as_euler("yzx"), atol=1e-9)
    for bad in ("XYX", "XyZ", "abc", "XY", 3, "XYZW"):
        with pytest.raises(MathError):
            euler_to_matrix([0.0, 0.0, 0.0], bad)
    with pytest.raises(MathError, match="not a rotation"):
        matrix_to_euler(np.diag([1.0, 2.0, 1.0]), "XYZ")
    with pytest.raises(MathError, match="reflection"):
        matrix_to_euler(np.diag([1.0, 1.0, -1.0]), "XYZ")
    with pytest.raises(MathError):
        euler_to_matrix([0.0, 0.0], "XYZ")
    with pytest.raises(MathError):
        matrix_to_euler(np.eye(2), "XYZ")

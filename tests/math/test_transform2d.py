"""durer.math.transform2d against analytic facts and the 3D builders restricted to the plane."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.math import (
    MathError,
    apply_points2d,
    apply_vectors2d,
    compose,
    reflect2d,
    rotate2d,
    rotate_z,
    scale2d,
    shear2d,
    translate2d,
)

angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
coords = st.floats(-50.0, 50.0, allow_nan=False)
vec2 = st.tuples(coords, coords)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(theta=angles)
def test_rotating_the_x_axis_gives_cos_sin(theta):
    np.testing.assert_allclose(apply_points2d(rotate2d(theta), [1.0, 0.0]), [np.cos(theta), np.sin(theta)], atol=1e-15)
    # the plane rotation is the 3D rotation about +Z restricted to z = 0
    m3 = rotate_z(theta)
    np.testing.assert_allclose(rotate2d(theta)[:2, :2], m3[:2, :2], atol=1e-15)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(theta=angles, center=vec2, p=vec2)
def test_rotation_about_a_point_fixes_it_and_keeps_distances(theta, center, p):
    m = rotate2d(theta, center)
    np.testing.assert_allclose(apply_points2d(m, center), center, atol=1e-12)
    q = apply_points2d(m, p)
    c = np.asarray(center)
    assert np.linalg.norm(q - c) == pytest.approx(np.linalg.norm(np.asarray(p) - c), abs=1e-9)
    manual = translate2d(center) @ rotate2d(theta) @ translate2d(-c)
    np.testing.assert_allclose(m, manual, atol=1e-12)


def test_translate_and_scale():
    p = np.array([[1.0, 2.0], [-3.0, 4.0]])
    np.testing.assert_allclose(apply_points2d(translate2d([5.0, -1.0]), p), p + [5.0, -1.0])
    np.testing.assert_allclose(apply_vectors2d(translate2d([5.0, -1.0]), p), p)
    np.testing.assert_allclose(apply_points2d(scale2d(3.0), p), 3.0 * p)
    np.testing.assert_allclose(apply_points2d(scale2d([2.0, -1.0]), p), p * [2.0, -1.0])
    c = np.array([1.0, 1.0])
    m = scale2d([2.0, 3.0], center=c)
    np.testing.assert_allclose(apply_points2d(m, c), c)
    np.testing.assert_allclose(apply_points2d(m, [2.0, 2.0]), [3.0, 4.0])
    with pytest.raises(MathError):
        scale2d([1.0, 2.0, 3.0])


def test_shear2d():
    np.testing.assert_allclose(apply_points2d(shear2d(x=2.0), [1.0, 3.0]), [7.0, 3.0])
    np.testing.assert_allclose(apply_points2d(shear2d(y=-1.0), [1.0, 3.0]), [1.0, 2.0])
    assert np.linalg.det(shear2d(x=5.0)) == pytest.approx(1.0)


def test_reflect2d_about_axes_and_lines():
    p = np.array([2.0, 3.0])
    np.testing.assert_allclose(apply_points2d(reflect2d("x"), p), [2.0, -3.0])
    np.testing.assert_allclose(apply_points2d(reflect2d("y"), p), [-2.0, 3.0])
    np.testing.assert_allclose(apply_points2d(reflect2d([1.0, 1.0]), p), [3.0, 2.0])
    # across the line at angle a: the same as rotate(a) reflect_x rotate(-a)
    a = 0.7
    expected = rotate2d(a) @ reflect2d("x") @ rotate2d(-a)
    np.testing.assert_allclose(reflect2d([np.cos(a), np.sin(a)]), expected, atol=1e-15)
    m = reflect2d([3.0, -1.0])
    np.testing.assert_allclose(m @ m, np.eye(3), atol=1e-15)
    assert np.linalg.det(m) == pytest.approx(-1.0)
    for bad in ("z", [0.0, 0.0], [1.0, 2.0, 3.0]):
        with pytest.raises(MathError):
            reflect2d(bad)


def test_projective_2d_divide_and_shapes():
    m = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 1.0]])  # w = x + 1
    np.testing.assert_allclose(apply_points2d(m, [[1.0, 4.0], [3.0, 8.0]]), [[0.5, 2.0], [0.75, 2.0]])
    with pytest.raises(MathError):
        apply_points2d(m, [-1.0, 0.0])
    assert apply_points2d(np.eye(3), np.zeros((3, 7, 2))).shape == (3, 7, 2)
    with pytest.raises(MathError):
        apply_points2d(np.eye(4), [1.0, 2.0])
    # composition order matches 3D: compose(T, R) rotates first
    np.testing.assert_allclose(
        apply_points2d(compose(translate2d([1.0, 0.0]), rotate2d(np.pi / 2)), [1.0, 0.0]), [1.0, 1.0], atol=1e-15
    )

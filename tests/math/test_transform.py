"""durer.math.transform against scipy, PyGLM, numpy.linalg.inv and the classic facts."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm
from scipy.spatial.transform import Rotation

from durer.math import (
    MathError,
    affine,
    apply_points,
    apply_vectors,
    compose,
    frame_to_world,
    identity,
    normal_matrix,
    reflect_plane,
    rigid_inverse,
    rotate,
    rotate_about,
    rotate_x,
    rotate_y,
    rotate_z,
    scale,
    shear,
    translate,
)

SEED = 20240501
angles = st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False)
coords = st.floats(-100.0, 100.0, allow_nan=False)
vec3 = st.tuples(coords, coords, coords)
axes = vec3.filter(lambda v: np.linalg.norm(v) > 1e-3)


def _hom(p):
    return np.append(p, 1.0)


def _random_rigid(rng):
    r = Rotation.random(random_state=rng).as_matrix()
    return affine(r, rng.normal(size=3) * 10)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(axis=axes, angle=angles)
def test_rotate_matches_scipy_rotvec(axis, angle):
    a = np.asarray(axis) / np.linalg.norm(axis)
    expected = Rotation.from_rotvec(a * angle).as_matrix()
    m = rotate(axis, angle)
    np.testing.assert_allclose(m[:3, :3], expected, atol=1e-12)
    np.testing.assert_array_equal(m[3], [0, 0, 0, 1])
    np.testing.assert_array_equal(m[:3, 3], 0.0)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(axis=axes, angle=angles, offset=vec3)
def test_rotate_and_translate_match_pyglm(axis, angle, offset):
    g = glm.rotate(angle, glm.dvec3(*axis))  # double precision, column-major storage
    np.testing.assert_allclose(rotate(axis, angle), np.array(g), atol=1e-12)
    np.testing.assert_allclose(translate(offset), np.array(glm.translate(glm.dvec3(*offset))))
    # sanity of the conversion: glm's translation sits in our last column
    assert np.array(glm.translate(glm.dvec3(1, 2, 3)))[0, 3] == 1.0


@settings(max_examples=40, deadline=None, derandomize=True)
@given(angle=angles)
def test_rodrigues_agrees_with_axis_rotations(angle):
    np.testing.assert_allclose(rotate([1, 0, 0], angle), rotate_x(angle), atol=1e-14)
    np.testing.assert_allclose(rotate([0, 2, 0], angle), rotate_y(angle), atol=1e-14)
    np.testing.assert_allclose(rotate([0, 0, 0.5], angle), rotate_z(angle), atol=1e-14)


def test_axis_rotations_are_right_handed():
    q = np.pi / 2
    np.testing.assert_allclose(apply_points(rotate_z(q), [1, 0, 0]), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(apply_points(rotate_x(q), [0, 1, 0]), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(apply_points(rotate_y(q), [0, 0, 1]), [1, 0, 0], atol=1e-15)


def test_rotation_then_translation_differs_from_translation_then_rotation():
    r, t = rotate_z(np.pi / 2), translate([1.0, 0.0, 0.0])
    p = np.array([1.0, 0.0, 0.0])
    # compose(t, r) rotates first: (1,0,0) -> (0,1,0) -> (1,1,0)
    np.testing.assert_allclose(apply_points(compose(t, r), p), [1, 1, 0], atol=1e-15)
    # compose(r, t) translates first: (1,0,0) -> (2,0,0) -> (0,2,0)
    np.testing.assert_allclose(apply_points(compose(r, t), p), [0, 2, 0], atol=1e-15)


def test_compose_is_the_matrix_product_applying_the_last_first():
    rng = np.random.default_rng(SEED)
    a, b, c = (rng.normal(size=(4, 4)) for _ in range(3))
    np.testing.assert_allclose(compose(a, b, c), a @ b @ c, rtol=1e-14)
    np.testing.assert_array_equal(compose(a), a)
    s, t = scale(2.0), translate([1.0, 2.0, 3.0])
    p = rng.normal(size=(10, 3))
    np.testing.assert_allclose(apply_points(compose(t, s), p), apply_points(t, apply_points(s, p)), atol=1e-14)
    with pytest.raises(MathError):
        compose()
    with pytest.raises(MathError):
        compose(np.eye(4), np.eye(3))


def test_inverse_of_a_composition_is_the_reversed_composition_of_inverses():
    rng = np.random.default_rng(SEED)
    ms = [compose(_random_rigid(rng), scale(rng.uniform(0.5, 2.0, 3)), shear(xy=0.3)) for _ in range(3)]
    inv = np.linalg.inv
    np.testing.assert_allclose(inv(compose(*ms)), compose(*[inv(m) for m in ms[::-1]]), atol=1e-10)


@settings(max_examples=50, deadline=None, derandomize=True)
@given(axis=axes, angle=angles, point=vec3, s=st.floats(-5.0, 5.0))
def test_rotate_about_fixes_its_axis_line(axis, angle, point, s):
    m = rotate_about(axis, angle, point)
    on_axis = np.asarray(point) + s * np.asarray(axis) / np.linalg.norm(axis)
    np.testing.assert_allclose(apply_points(m, on_axis), on_axis, atol=1e-9)
    manual = translate(point) @ rotate(axis, angle) @ translate(-np.asarray(point))
    np.testing.assert_allclose(m, manual, atol=1e-10)


def test_scale_uniform_nonuniform_and_about_a_point():
    np.testing.assert_array_equal(scale(2.0), np.diag([2.0, 2.0, 2.0, 1.0]))
    np.testing.assert_array_equal(scale([1.0, 2.0, 3.0]), np.diag([1.0, 2.0, 3.0, 1.0]))
    c = np.array([1.0, -2.0, 3.0])
    m = scale([2.0, 3.0, 4.0], center=c)
    np.testing.assert_allclose(apply_points(m, c), c)
    np.testing.assert_allclose(apply_points(m, c + [1.0, 1.0, 1.0]), c + [2.0, 3.0, 4.0])
    with pytest.raises(MathError):
        scale([1.0, 2.0])


def test_shear_adds_the_named_coordinate():
    p = np.array([1.0, 2.0, 3.0])
    np.testing.assert_allclose(apply_points(shear(xy=0.5), p), [2.0, 2.0, 3.0])
    np.testing.assert_allclose(apply_points(shear(zx=2.0), p), [1.0, 2.0, 5.0])
    m = shear(xy=0.1, xz=0.2, yx=0.3, yz=0.4, zx=0.5, zy=0.6)
    np.testing.assert_allclose(m[:3, :3], [[1, 0.1, 0.2], [0.3, 1, 0.4], [0.5, 0.6, 1]])
    assert np.linalg.det(shear(xy=3.0, yz=-2.0)) == pytest.approx(1.0)  # volume kept


@settings(max_examples=50, deadline=None, derandomize=True)
@given(normal=axes, point=vec3, p=vec3)
def test_reflect_plane_is_a_mirror(normal, point, p):
    m = reflect_plane(normal, point)
    n = np.asarray(normal) / np.linalg.norm(normal)
    c, p = np.asarray(point), np.asarray(p)
    expected = p - 2.0 * np.dot(p - c, n) * n
    np.testing.assert_allclose(apply_points(m, p), expected, atol=1e-9)
    np.testing.assert_allclose(m @ m, np.eye(4), atol=1e-12)  # mirror twice: nothing
    assert np.linalg.det(m) == pytest.approx(-1.0)
    np.testing.assert_allclose(apply_points(m, c), c, atol=1e-9)  # the plane stays put


def test_frame_to_world_has_the_axes_as_columns():
    rng = np.random.default_rng(SEED)
    r = Rotation.random(random_state=rng).as_matrix()
    u, v, w = r.T
    o = np.array([3.0, -1.0, 2.0])
    f = frame_to_world(u, v, w, o)
    np.testing.assert_array_equal(f[:3, :3], r)
    np.testing.assert_allclose(apply_points(f, [1, 0, 0]), o + u)
    np.testing.assert_allclose(apply_points(f, [0, 0, 0]), o)
    np.testing.assert_allclose(rigid_inverse(f), np.linalg.inv(f), atol=1e-12)
    np.testing.assert_array_equal(frame_to_world(u, v, w)[:3, 3], 0.0)


def test_apply_points_shapes_and_projective_divide():
    rng = np.random.default_rng(SEED)
    m = rng.normal(size=(4, 4))
    p = rng.normal(size=(20, 3))
    h = np.hstack([p, np.ones((20, 1))]) @ m.T
    np.testing.assert_allclose(apply_points(m, p), h[:, :3] / h[:, 3:], rtol=1e-12)
    single = apply_points(m, p[0])
    assert single.shape == (3,)
    np.testing.assert_allclose(single, h[0, :3] / h[0, 3], rtol=1e-12)
    assert apply_points(m, p.reshape(4, 5, 3)).shape == (4, 5, 3)
    assert apply_points(m, np.zeros((0, 3))).shape == (0, 3)
    singular = np.eye(4)
    singular[3] = [1.0, 0.0, 0.0, 0.0]  # w = x
    with pytest.raises(MathError, match="w = 0"):
        apply_points(singular, [[1.0, 1.0, 1.0], [0.0, 2.0, 3.0]])


def test_apply_vectors_ignores_translation():
    rng = np.random.default_rng(SEED)
    m = compose(translate([5.0, 6.0, 7.0]), rotate_y(0.3), scale([1.0, 2.0, 3.0]))
    v = rng.normal(size=(10, 3))
    np.testing.assert_allclose(apply_vectors(m, v), (m[:3, :3] @ v.T).T, rtol=1e-13)
    np.testing.assert_allclose(apply_vectors(m, v[0]), (m @ np.append(v[0], 0.0))[:3], rtol=1e-13)


def test_rigid_inverse_matches_numpy_and_refuses_non_rigid():
    rng = np.random.default_rng(SEED)
    for _ in range(20):
        m = _random_rigid(rng)
        np.testing.assert_allclose(rigid_inverse(m), np.linalg.inv(m), atol=1e-12)
    # a rigid matrix stored in float32 (as glTF files hold them) still qualifies
    m32 = _random_rigid(rng).astype(np.float32).astype(np.float64)
    np.testing.assert_allclose(rigid_inverse(m32), np.linalg.inv(m32), atol=1e-5)
    mirror = reflect_plane([1.0, 2.0, 3.0], [1.0, 0.0, 0.0])
    np.testing.assert_allclose(rigid_inverse(mirror), np.linalg.inv(mirror), atol=1e-12)
    with pytest.raises(MathError, match="not rigid"):
        rigid_inverse(scale(2.0))
    projective = np.eye(4)
    projective[3, 2] = -1.0
    with pytest.raises(MathError, match="projective"):
        rigid_inverse(projective)


def test_normal_matrix_is_the_inverse_transpose_and_keeps_normals_perpendicular():
    rng = np.random.default_rng(SEED)
    m = compose(_random_rigid(rng), scale([1.0, 5.0, 0.2]), shear(xz=0.7))
    nm = normal_matrix(m)
    np.testing.assert_allclose(nm, np.linalg.inv(m[:3, :3]).T, rtol=1e-12)
    np.testing.assert_allclose(normal_matrix(m[:3, :3]), nm)
    # a normal of the plane spanned by two tangents stays perpendicular to their images
    t1, t2 = rng.normal(size=(2, 50, 3))
    n = np.cross(t1, t2)
    n2 = n @ nm.T
    for t in (t1, t2):
        dots = np.sum(n2 * apply_vectors(m, t), axis=1)
        np.testing.assert_allclose(dots, 0.0, atol=1e-9)
    # tiny but uniform scales are not singular
    np.testing.assert_allclose(normal_matrix(scale(1e-6)), np.eye(4)[:3, :3] * 1e6)
    with pytest.raises(MathError, match="singular"):
        normal_matrix(scale([1.0, 0.0, 1.0]))


def test_builders_validate_their_arguments():
    with pytest.raises(MathError):
        rotate([0.0, 0.0, 0.0], 1.0)
    with pytest.raises(MathError):
        translate([1.0, 2.0])
    with pytest.raises(MathError):
        rotate_x([1.0, 2.0])
    with pytest.raises(MathError):
        apply_points(np.eye(3), [1.0, 2.0, 3.0])
    with pytest.raises(MathError):
        apply_points(np.eye(4), [1.0, 2.0])
    with pytest.raises(MathError):
        reflect_plane([0.0, 0.0, 0.0])
    with pytest.raises(MathError):
        affine(np.eye(4))
    with pytest.raises(MathError):
        translate(["a", "b", "c"])
    np.testing.assert_array_equal(identity(), np.eye(4))

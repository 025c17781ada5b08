"""durer.math.camera against PyGLM, analytic clip-plane facts and OpenCV's pinhole formula.

PyGLM builds projection matrices in float32 only, so those comparisons hold to float32
rounding (rtol 1e-6); look_at has a double-precision PyGLM version and matches to 1e-12.
Analytic checks (near plane to NDC z = -1, pixel centres, OpenCV pixels) hold to 1e-9.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm

from durer.errors import SceneError
from durer.math import (
    apply_points,
    cv_from_gl,
    frustum,
    gl_from_cv,
    intrinsics_to_frustum,
    look_at,
    ortho,
    perspective,
    perspective_from_intrinsics,
    rigid_inverse,
    viewport,
)

SEED = 9001
coords = st.floats(-20.0, 20.0, allow_nan=False)
vec3 = st.tuples(coords, coords, coords)


def _glm(m) -> np.ndarray:
    """A PyGLM matrix as the (4, 4) float64 matrix it means (PyGLM's buffer is row-major)."""
    a = np.array(m, dtype=np.float64)
    assert a.shape == (4, 4)
    return a


@settings(max_examples=50, deadline=None, derandomize=True)
@given(eye=vec3, center=vec3, up=vec3)
def test_look_at_matches_pyglm(eye, center, up):
    f = np.subtract(center, eye)
    if np.linalg.norm(f) < 1e-3 or np.linalg.norm(np.cross(f, up)) < 1e-3 * np.linalg.norm(f):
        return  # degenerate: covered by test_look_at_rejects_degenerate_cameras
    expected = _glm(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*center), glm.dvec3(*up)))
    np.testing.assert_allclose(look_at(eye, center, up), expected, atol=1e-12)


def test_look_at_puts_the_camera_at_the_origin_looking_down_minus_z():
    eye, center, up = np.array([3.0, 4.0, 5.0]), np.array([-1.0, 2.0, 0.0]), [0.0, 1.0, 0.2]
    v = look_at(eye, center, up)
    np.testing.assert_allclose(apply_points(v, eye), 0.0, atol=1e-14)
    dist = np.linalg.norm(center - eye)
    np.testing.assert_allclose(apply_points(v, center), [0.0, 0.0, -dist], atol=1e-13)
    up_view = apply_points(v, eye + np.asarray(up))  # up lands in the y > 0, x = 0 half plane
    assert up_view[1] > 0 and abs(up_view[0]) < 1e-13
    np.testing.assert_allclose(rigid_inverse(v), np.linalg.inv(v), atol=1e-12)  # rigid
    assert np.linalg.det(v[:3, :3]) == pytest.approx(1.0)
    np.testing.assert_allclose(look_at([0, 0, 0], [0, 0, -1]), np.eye(4), atol=1e-15)


def test_look_at_rejects_degenerate_cameras():
    with pytest.raises(SceneError, match="coincide"):
        look_at([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    with pytest.raises(SceneError, match="parallel"):
        look_at([0.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 1.0, 0.0])
    with pytest.raises(SceneError, match="parallel"):
        look_at([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -3.0])
    with pytest.raises(SceneError):
        look_at([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError):  # SceneError is a ValueError
        look_at([0.0, 0.0], [0.0, 0.0, 1.0])


@pytest.mark.parametrize(
    "fovy,aspect,near,far",
    [(0.9, 1.5, 0.1, 100.0), (np.pi / 2, 1.0, 1.0, 2.0), (0.2, 0.5, 0.01, 1e4), (3.0, 2.0, 3, 7)],
)
def test_perspective_matches_pyglm_and_maps_the_clip_planes(fovy, aspect, near, far):
    m = perspective(fovy, aspect, near, far)
    np.testing.assert_allclose(m, _glm(glm.perspective(fovy, aspect, near, far)), rtol=1e-6, atol=1e-6)
    top = near * np.tan(fovy / 2)
    right = top * aspect
    # the corners of the near window go to NDC (+-1, +-1, -1), the far ones to z = +1
    np.testing.assert_allclose(apply_points(m, [right, top, -near]), [1, 1, -1], atol=1e-9)
    np.testing.assert_allclose(apply_points(m, [-right, -top, -near]), [-1, -1, -1], atol=1e-9)
    s = far / near
    np.testing.assert_allclose(apply_points(m, [right * s, -top * s, -far]), [1, -1, 1], atol=1e-9)
    np.testing.assert_allclose(m, frustum(-right, right, -top, top, near, far), atol=1e-12)


def test_infinite_far_plane_is_the_limit():
    m = perspective(1.0, 1.3, 0.5, np.inf)
    np.testing.assert_allclose(m, perspective(1.0, 1.3, 0.5, 1e15), rtol=1e-12, atol=1e-12)
    assert apply_points(m, [0.0, 0.0, -0.5])[2] == pytest.approx(-1.0)
    assert apply_points(m, [0.0, 0.0, -1e12])[2] == pytest.approx(1.0, abs=1e-11)


@pytest.mark.parametrize("lrbtnf", [(-1.0, 2.0, -0.5, 1.5, 0.5, 50.0), (0.1, 0.3, -0.2, -0.1, 0.25, 8.0)])
def test_frustum_matches_pyglm_and_its_window(lrbtnf):
    left, right, bottom, top, near, far = lrbtnf
    m = frustum(*lrbtnf)
    np.testing.assert_allclose(m, _glm(glm.frustum(*lrbtnf)), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(apply_points(m, [left, bottom, -near]), [-1, -1, -1], atol=1e-9)
    np.testing.assert_allclose(apply_points(m, [right, top, -near]), [1, 1, -1], atol=1e-9)


@pytest.mark.parametrize("lrbtnf", [(-2.0, 2.0, -1.0, 1.0, 0.1, 10.0), (0.0, 640.0, 0.0, 480.0, -1.0, 1.0)])
def test_ortho_matches_pyglm_and_maps_its_box(lrbtnf):
    left, right, bottom, top, near, far = lrbtnf
    m = ortho(*lrbtnf)
    np.testing.assert_allclose(m, _glm(glm.ortho(*lrbtnf)), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(apply_points(m, [left, bottom, -near]), [-1, -1, -1], atol=1e-12)
    np.testing.assert_allclose(apply_points(m, [right, top, -far]), [1, 1, 1], atol=1e-12)


def test_viewport_flips_y_and_puts_pixel_centres_at_half_integers():
    w, h = 640, 480
    m = viewport(10, 20, w, h)
    np.testing.assert_allclose(apply_points(m, [-1, 1, -1]), [10, 20, 0])  # top-left, near
    np.testing.assert_allclose(apply_points(m, [1, -1, 1]), [10 + w, 20 + h, 1])
    np.testing.assert_allclose(apply_points(m, [0, 0, 0]), [10 + w / 2, 20 + h / 2, 0.5])
    # the NDC centre of pixel (col, row) of a 4 x 2 image: columns step by 2/4, rows by 2/2
    m = viewport(0, 0, 4, 2)
    col, row = 1, 0
    ndc = [-1 + (col + 0.5) * 2 / 4, 1 - (row + 0.5) * 2 / 2, 0.0]
    np.testing.assert_allclose(apply_points(m, ndc)[:2], [col + 0.5, row + 0.5], atol=1e-15)
    for bad in ((0, 0, 0, 10), (0, 0, 10, -1)):
        with pytest.raises(SceneError):
            viewport(*bad)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(
    fx=st.floats(100.0, 2000.0),
    fy=st.floats(100.0, 2000.0),
    cx=st.floats(-50.0, 700.0),
    cy=st.floats(-50.0, 500.0),
    x=st.floats(-2.0, 2.0),
    y=st.floats(-2.0, 2.0),
    z=st.floats(0.5, 40.0),
)
def test_intrinsics_land_points_on_opencvs_pixels(fx, fy, cx, cy, x, y, z):
    width, height, near, far = 640, 480, 0.1, 100.0
    u, v = fx * x / z + cx, fy * y / z + cy  # OpenCV: camera looks down +Z, y down
    p_gl = apply_points(gl_from_cv(), [x, y, z])
    assert p_gl[2] < 0  # in front of durer's camera
    m = viewport(0, 0, width, height) @ perspective_from_intrinsics(fx, fy, cx, cy, width, height, near, far)
    win = apply_points(m, p_gl)
    # OpenCV puts pixel centres at integers, durer at integer + 0.5
    np.testing.assert_allclose(win[:2], [u + 0.5, v + 0.5], rtol=1e-12, atol=1e-9)
    if abs(u - np.round(u)) < 0.49 and abs(v - np.round(v)) < 0.49:  # clear of pixel edges
        assert (np.floor(win[0]), np.floor(win[1])) == (np.round(u), np.round(v))
    assert 0.0 < win[2] < 1.0 or not (near < z < far)


def test_intrinsics_of_a_centred_camera_give_a_symmetric_frustum():
    fx = fy = 500.0
    width, height, near, far = 640, 480, 0.5, 30.0
    cx, cy = width / 2 - 0.5, height / 2 - 0.5  # the image centre in OpenCV pixels
    left, right, bottom, top = intrinsics_to_frustum(fx, fy, cx, cy, width, height, near)
    assert left == pytest.approx(-right) and bottom == pytest.approx(-top)
    fovy = 2 * np.arctan(height / 2 / fy)
    np.testing.assert_allclose(
        perspective_from_intrinsics(fx, fy, cx, cy, width, height, near, far),
        perspective(fovy, width / height, near, far),
        atol=1e-12,
    )
    with pytest.raises(SceneError):
        intrinsics_to_frustum(0.0, 1.0, 0.0, 0.0, 640, 480, 0.1)
    with pytest.raises(SceneError):
        intrinsics_to_frustum(1.0, 1.0, 0.0, 0.0, 0, 480, 0.1)
    with pytest.raises(SceneError):
        intrinsics_to_frustum(1.0, 1.0, 0.0, 0.0, 640, 480, 0.1, 0.05)


def test_cv_from_gl_flips_y_and_z_and_is_its_own_inverse():
    c = cv_from_gl()
    np.testing.assert_array_equal(c, np.diag([1.0, -1.0, -1.0, 1.0]))
    np.testing.assert_array_equal(c @ gl_from_cv(), np.eye(4))
    assert np.linalg.det(c[:3, :3]) == 1.0  # a half turn about x, not a mirror
    c[0, 0] = 5.0  # a fresh array each call
    assert cv_from_gl()[0, 0] == 1.0


@pytest.mark.parametrize(
    "args,match",
    [
        ((0.0, 1.0, 0.1, 10.0), "fovy"),
        ((np.pi, 1.0, 0.1, 10.0), "fovy"),
        ((1.0, 0.0, 0.1, 10.0), "aspect"),
        ((1.0, 1.0, 0.0, 10.0), "near"),
        ((1.0, 1.0, -1.0, 10.0), "near"),
        ((1.0, 1.0, 1.0, 1.0), "far"),
        ((1.0, 1.0, 1.0, 0.5), "far"),
        ((1.0, 1.0, 1.0, np.nan), "far"),
        ((1.0, 1.0, 1.0, "far"), "far"),
    ],
)
def test_perspective_validates(args, match):
    with pytest.raises(SceneError, match=match):
        perspective(*args)


def test_frustum_and_ortho_validate():
    with pytest.raises(SceneError, match="left < right"):
        frustum(1.0, -1.0, -1.0, 1.0, 0.1, 10.0)
    with pytest.raises(SceneError, match="bottom < top"):
        frustum(-1.0, 1.0, 1.0, 1.0, 0.1, 10.0)
    with pytest.raises(SceneError, match="near"):
        frustum(-1.0, 1.0, -1.0, 1.0, 0.0, 10.0)
    with pytest.raises(SceneError, match="far"):
        ortho(-1.0, 1.0, -1.0, 1.0, 2.0, 1.0)
    with pytest.raises(SceneError, match="far"):
        ortho(-1.0, 1.0, -1.0, 1.0, 0.0, np.inf)
    np.testing.assert_allclose(ortho(-1, 1, -1, 1, -1, 1), np.diag([1.0, 1.0, -1.0, 1.0]))

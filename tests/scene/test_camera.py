import math

import numpy as np
import pytest

from durer.errors import SceneError
from durer.math.camera import viewport
from durer.scene.camera import Camera, frame_bounds


def _project(camera, points, width, height):
    """Window coordinates (x right, y down, in pixels) of world points, by the camera's matrices."""
    clip = np.c_[points, np.ones(len(points))] @ camera.clip_from_world(width / height).T
    ndc = clip[:, :3] / clip[:, 3:4]
    win = np.c_[ndc, np.ones(len(ndc))] @ viewport(0, 0, width, height).T
    return win[:, :2]


def test_look_at_places_eye_and_direction():
    cam = Camera.look_at((1.0, 2.0, 3.0), (1.0, 2.0, -7.0), fov_y_deg=60)
    np.testing.assert_allclose(cam.eye, [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(cam.forward, [0, 0, -1], atol=1e-12)
    # a point straight ahead lands in the image centre
    xy = _project(cam, np.array([[1.0, 2.0, -2.0]]), 640, 480)
    np.testing.assert_allclose(xy, [[320, 240]], atol=1e-9)


def test_view_depth_is_distance_along_the_view_direction():
    cam = Camera.look_at((0, 0, 5), (0, 0, 0))
    np.testing.assert_allclose(cam.view_depth([[0, 0, 0], [3, -1, 2]]), [5, 3], atol=1e-12)


def test_perspective_fov_edge_maps_to_image_edge():
    cam = Camera.look_at((0, 0, 0), (0, 0, -1), fov_y_deg=90, near=0.1, far=10)
    # at depth 1 the top of a 90 degree frustum is y = tan(45 deg) = 1: the top row (window y = 0)
    xy = _project(cam, np.array([[0.0, 1.0, -1.0]]), 200, 100)
    np.testing.assert_allclose(xy, [[100, 0]], atol=1e-9)


def test_intrinsics_match_opencv_pinhole_projection():
    fx, fy, cx, cy, w, h = 500.0, 450.0, 300.0, 220.0, 640, 480
    rng = np.random.default_rng(1)
    # OpenCV extrinsics: a rotation about y and a translation
    a = 0.3
    R = np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])
    cv = np.eye(4)
    cv[:3, :3], cv[:3, 3] = R, [0.1, -0.2, 0.5]
    cam = Camera.from_intrinsics(fx, fy, cx, cy, w, h, near=0.05, far=100, cv_from_world=cv)
    pts_cv = np.c_[rng.uniform(-1, 1, 20), rng.uniform(-1, 1, 20), rng.uniform(2, 6, 20)]
    world = (pts_cv - cv[:3, 3]) @ R  # R^T (p - t)
    u = fx * pts_cv[:, 0] / pts_cv[:, 2] + cx
    v = fy * pts_cv[:, 1] / pts_cv[:, 2] + cy
    # OpenCV puts pixel centres on integers, durer on half-integers
    np.testing.assert_allclose(_project(cam, world, w, h), np.c_[u, v] + 0.5, atol=1e-7)


@pytest.mark.parametrize("kwargs", [
    dict(near=0.0), dict(near=-1.0), dict(near=1.0, far=1.0), dict(fov_y_deg=0.0),
    dict(fov_y_deg=180.0), dict(fov_y_deg=-5.0), dict(kind="fisheye"), dict(aspect=0.0),
])
def test_degenerate_cameras_are_refused(kwargs):
    with pytest.raises(SceneError):
        Camera.look_at((0, 0, 1), (0, 0, 0), **kwargs)


def test_eye_equal_to_target_and_parallel_up_are_refused():
    with pytest.raises(SceneError, match="same point"):
        Camera.look_at((1, 1, 1), (1, 1, 1))
    with pytest.raises(SceneError, match="parallel"):
        Camera.look_at((0, 0, 0), (0, 5, 0), up=(0, 1, 0))
    with pytest.raises(SceneError, match="finite"):
        Camera.look_at((0, np.nan, 0), (0, 0, 0))


def test_orthographic_keeps_sizes():
    cam = Camera.look_at((0, 0, 10), (0, 0, 0), kind="orthographic", left=-2, right=2, bottom=-1, top=1,
                         near=0.1, far=50)
    near_pt, far_pt = _project(cam, np.array([[1.0, 0.5, 5.0], [1.0, 0.5, -20.0]]), 400, 200)
    np.testing.assert_allclose(near_pt, far_pt, atol=1e-9)
    np.testing.assert_allclose(near_pt, [300, 50], atol=1e-9)


def test_frame_bounds_follows_the_benchmark_rule():
    b = np.array([[-1.0, 0.0, -2.0], [3.0, 2.0, 0.0]])
    cam = frame_bounds(b)
    c, d = b.mean(axis=0), np.linalg.norm(b[1] - b[0])
    np.testing.assert_allclose(cam.eye, c + d * np.array([0, 0.2, 1.5]), atol=1e-12)
    assert cam.near == pytest.approx(0.01 * d) and cam.far == pytest.approx(10 * d)
    with pytest.raises(SceneError):
        frame_bounds(np.full((2, 3), np.nan))

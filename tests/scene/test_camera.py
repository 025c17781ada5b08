import math

import numpy as np
import pytest

from durer.errors import SceneError
from durer.math.camera import viewport
from durer.scene.camera import (
    VIEWS,
    Camera,
    frame_bounds,
    look_at_bounds,
    view_direction,
)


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


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(near=0.0),
        dict(near=-1.0),
        dict(near=1.0, far=1.0),
        dict(fov_y_deg=0.0),
        dict(fov_y_deg=180.0),
        dict(fov_y_deg=-5.0),
        dict(kind="fisheye"),
        dict(aspect=0.0),
    ],
)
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
    cam = Camera.look_at(
        (0, 0, 10), (0, 0, 0), kind="orthographic", left=-2, right=2, bottom=-1, top=1, near=0.1, far=50
    )
    near_pt, far_pt = _project(cam, np.array([[1.0, 0.5, 5.0], [1.0, 0.5, -20.0]]), 400, 200)
    np.testing.assert_allclose(near_pt, far_pt, atol=1e-9)
    np.testing.assert_allclose(near_pt, [300, 50], atol=1e-9)


def test_frame_bounds_keeps_the_benchmark_direction_and_fits_the_box():
    b = np.array([[-1.0, 0.0, -2.0], [3.0, 2.0, 0.0]])
    cam = frame_bounds(b)
    # it looks along the benchmark rule's direction, -(0, 0.2, 1.5), from in front of the box
    np.testing.assert_allclose(cam.forward, -np.array([0, 0.2, 1.5]) / np.linalg.norm([0, 0.2, 1.5]), atol=1e-12)
    assert cam.eye[2] > b[1, 2]
    with pytest.raises(SceneError):
        frame_bounds(np.full((2, 3), np.nan))


# --- framing ------------------------------------------------------------------------------------
def _corners(b):
    return np.stack(np.meshgrid(*np.asarray(b).T, indexing="ij"), -1).reshape(-1, 3)


def _ndc(camera, points, aspect):
    clip = np.c_[points, np.ones(len(points))] @ camera.clip_from_world(aspect).T
    return clip[:, :3] / clip[:, 3:4]


@pytest.mark.parametrize("ortho", [False, True])
def test_frame_bounds_fits_every_corner_and_is_tight(ortho):
    rng = np.random.default_rng(7)
    for _ in range(40):
        lo = rng.uniform(-5, 5, 3)
        b = np.stack([lo, lo + rng.uniform(0.01, 8, 3)])
        aspect = rng.uniform(0.3, 3.0)
        direction = rng.normal(size=3)
        fov = rng.uniform(10, 100)
        cam = frame_bounds(
            b,
            fov,
            aspect,
            direction,
            (0, 1, 0) if abs(direction[1]) < 0.9 * np.linalg.norm(direction) else (1, 0, 0),
            ortho=ortho,
        )
        ndc = _ndc(cam, _corners(b), aspect)
        # inside 95 % of the half-image (the margin), between the clip planes
        assert np.abs(ndc[:, :2]).max() <= 0.95 + 1e-9
        assert np.all(np.abs(ndc[:, 2]) < 1)
        # and no farther than needed: the box touches the margin on both sides of one axis
        # (unless a very wide view has the eye at its least distance, 5 % of the diagonal)
        if not ortho and cam.view_depth(_corners(b)).min() < 0.05 * np.linalg.norm(b[1] - b[0]) + 1e-9:
            continue
        binding = np.argmax(np.abs(ndc[:, :2]).max(axis=0))
        assert ndc[:, binding].max() == pytest.approx(0.95, abs=1e-6)
        assert ndc[:, binding].min() == pytest.approx(-0.95, abs=1e-6)
        assert cam.kind == ("orthographic" if ortho else "perspective")


def test_frame_bounds_in_a_wide_image_fits_the_width():
    # a box wide in x, seen from the front in a 2:1 image: the width binds, not the height
    b = np.array([[-4.0, -0.5, -0.5], [4.0, 0.5, 0.5]])
    cam = frame_bounds(b, 40.0, 2.0, (0, 0, 1))
    ndc = _ndc(cam, _corners(b), 2.0)
    assert np.abs(ndc[:, 0]).max() == pytest.approx(0.95)
    assert np.abs(ndc[:, 1]).max() < 0.5
    # analytic: the front face (z = 0.5) reaches x = 4 at tan(fov_x / 2) * 0.95 of its depth
    t = math.tan(math.radians(20.0)) * 2.0 * 0.95
    assert cam.eye[2] == pytest.approx(0.5 + 4.0 / t)


def test_a_very_wide_view_keeps_the_box_in_front_of_the_eye():
    # 170 degrees would fit a cube seen along its diagonal with the eye on its nearest corner
    b = np.array([[0.0, 0, 0], [1, 1, 1]])
    cam = frame_bounds(b, 170.0, 1.0, (1, 1, 1), (0, 1, 0))
    depth = cam.view_depth(_corners(b))
    assert depth.min() > cam.near > 0
    assert np.abs(_ndc(cam, _corners(b), 1.0)[:, :2]).max() <= 0.95


def test_a_single_point_is_framed_in_a_unit_neighbourhood():
    cam = frame_bounds(np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]))
    assert 0.5 < np.linalg.norm(cam.eye - [1, 2, 3]) < 10


def test_named_views_look_from_the_expected_side():
    expected = {
        "front": (0, 0, 1),
        "back": (0, 0, -1),
        "right": (1, 0, 0),
        "left": (-1, 0, 0),
        "top": (0, 1, 0),
        "bottom": (0, -1, 0),
        "iso": np.ones(3) / math.sqrt(3),
    }
    assert set(expected) == set(VIEWS)
    for name, want in expected.items():
        d, up = view_direction(name)
        np.testing.assert_allclose(d, want, atol=1e-12)
        assert abs(d @ up) < 1e-12 and np.linalg.norm(up) == pytest.approx(1)
    # looking straight down, the model's back (-Z) is at the image's top
    np.testing.assert_allclose(view_direction("top")[1], (0, 0, -1), atol=1e-12)
    np.testing.assert_allclose(view_direction("front")[1], (0, 1, 0), atol=1e-12)


def test_azimuth_turns_counter_clockwise_seen_from_above_and_elevation_lifts():
    d, _ = view_direction(azimuth_deg=90, elevation_deg=0)
    np.testing.assert_allclose(d, (1, 0, 0), atol=1e-12)
    d, _ = view_direction("front", azimuth_deg=30)
    np.testing.assert_allclose(d, (math.sin(math.radians(30)), 0, math.cos(math.radians(30))), atol=1e-12)
    d, _ = view_direction(elevation_deg=30)  # azimuth of the default view: 0
    np.testing.assert_allclose(d, (0, 0.5, math.sqrt(3) / 2), atol=1e-12)
    # the default view is the benchmark rule's direction
    d, _ = view_direction()
    np.testing.assert_allclose(d, np.array([0, 0.2, 1.5]) / np.linalg.norm([0, 0.2, 1.5]), atol=1e-12)


def test_z_up_views_put_plus_z_up_and_the_front_at_minus_y():
    for name, want_d, want_up in (
        ("front", (0, -1, 0), (0, 0, 1)),
        ("right", (1, 0, 0), (0, 0, 1)),
        ("top", (0, 0, 1), (0, 1, 0)),
    ):
        d, up = view_direction(name, up_axis="z")
        np.testing.assert_allclose(d, want_d, atol=1e-12)
        np.testing.assert_allclose(up, want_up, atol=1e-12)
    # the z-up frame is a rotation of the y-up one (right-handed, no mirror)
    for az, el in ((10, 20), (200, -40)):
        d, up = view_direction(azimuth_deg=az, elevation_deg=el, up_axis="z")
        dy, upy = view_direction(azimuth_deg=az, elevation_deg=el)
        np.testing.assert_allclose(
            np.cross(d, up), np.cross(dy, upy) @ np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]]), atol=1e-12
        )


def test_bad_views_are_refused():
    with pytest.raises(SceneError, match="unknown view"):
        view_direction("side")
    with pytest.raises(SceneError, match="up axis"):
        view_direction(up_axis="x")
    with pytest.raises(SceneError, match="parallel"):
        frame_bounds(np.array([[0.0, 0, 0], [1, 1, 1]]), direction=(0, 1, 0), up=(0, 1, 0))


@pytest.mark.parametrize("ortho", [False, True])
def test_look_at_bounds_places_the_eye_and_holds_the_box(ortho):
    b = np.array([[-1.0, -1.0, -1.0], [1.0, 2.0, 1.0]])
    cam = look_at_bounds((3.0, 4.0, 5.0), (0.0, 0.5, 0.0), (0, 1, 0), b, 50.0, 1.5, ortho=ortho)
    np.testing.assert_allclose(cam.eye, (3, 4, 5), atol=1e-9)
    f = np.array([0.0, 0.5, 0.0]) - (3, 4, 5)
    np.testing.assert_allclose(cam.forward, f / np.linalg.norm(f), atol=1e-12)
    ndc = _ndc(cam, _corners(b), 1.5)
    assert np.all(np.abs(ndc[:, 2]) < 1)  # near and far hold the box
    if ortho:
        assert np.abs(ndc[:, :2]).max() == pytest.approx(0.95, abs=1e-9)

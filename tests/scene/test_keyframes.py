"""Keyframes, tracks, animations and camera paths."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation, Slerp

from durer.errors import SceneError
from durer.scene.camera_path import KeyframePath, OrbitPath
from durer.scene.graph import Scene
from durer.scene.keyframes import (
    Animation,
    Keyframes,
    ParameterTrack,
    RotationKeyframes,
    RotationTrack,
    ScaleTrack,
    TranslationTrack,
)
from durer.scene.light import PointLight
from durer.scene.material import Material
from durer.scene.node import CameraNode, LightNode, MaterialNode, Shape, Transform

TIMES = np.array([0.0, 1.0, 2.5, 4.0])
VALUES = np.array([[0.0, 0.0, 0.0], [2.0, 1.0, -1.0], [3.0, -2.0, 0.5], [0.0, 4.0, 1.0]])


def test_linear_is_exact_at_keys_and_midpoints():
    k = Keyframes(TIMES, VALUES)
    mids = 0.5 * (TIMES[1:] + TIMES[:-1])
    np.testing.assert_allclose(k(mids), 0.5 * (VALUES[1:] + VALUES[:-1]), atol=1e-15)
    np.testing.assert_allclose(k(TIMES), VALUES, atol=1e-15)
    np.testing.assert_allclose(k(1.75), VALUES[1] + 0.5 * (VALUES[2] - VALUES[1]), atol=1e-15)
    scalar = Keyframes([0.0, 2.0], [1.0, 3.0])
    assert scalar(0.5) == 1.5 and scalar(np.array([0.5, 1.0])).shape == (2,)


def test_step_holds_each_key_until_the_next():
    k = Keyframes(TIMES, VALUES, "step")
    np.testing.assert_array_equal(k(np.array([0.0, 0.99, 1.0, 2.4, 2.5, 3.99, 4.0])), VALUES[[0, 0, 1, 1, 2, 2, 3]])


def test_hermite_equals_scipy_and_catmull_rom_passes_through_the_keys():
    rng = np.random.default_rng(7)
    tangents = rng.normal(size=VALUES.shape)
    k = Keyframes(TIMES, VALUES, "hermite", tangents=tangents)
    t = np.linspace(0.0, 4.0, 97)
    np.testing.assert_allclose(k(t), CubicHermiteSpline(TIMES, VALUES, tangents)(t), atol=1e-12)
    cr = Keyframes(TIMES, VALUES, "catmull-rom")
    np.testing.assert_allclose(cr(TIMES), VALUES, atol=1e-12)
    # its tangents are the central differences over uneven keys (one-sided at the ends)
    m = np.gradient(VALUES, TIMES, axis=0, edge_order=1)
    inner = (VALUES[2:] - VALUES[:-2]) / (TIMES[2:] - TIMES[:-2])[:, None]
    want = np.vstack([m[0], inner, m[-1]])
    np.testing.assert_allclose(cr(t), CubicHermiteSpline(TIMES, VALUES, want)(t), atol=1e-12)
    eps = 1e-6  # the curve is C1 at the keys: the slope there is the tangent
    slope = (cr(TIMES[1] + eps) - cr(TIMES[1] - eps)) / (2 * eps)
    np.testing.assert_allclose(slope, want[1], atol=1e-5)


def test_before_and_after_the_keys():
    k = Keyframes([1.0, 3.0], [0.0, 2.0], before="clamp", after="loop")
    assert k(0.0) == 0.0 and k(-5.0) == 0.0
    assert k(3.5) == pytest.approx(0.5) and k(6.0) == pytest.approx(1.0)
    p = Keyframes([1.0, 3.0], [0.0, 2.0], before="pingpong", after="pingpong")
    assert p(4.0) == pytest.approx(1.0) and p(5.0) == pytest.approx(0.0) and p(6.0) == pytest.approx(1.0)
    assert p(0.5) == pytest.approx(0.5) and p(-1.0) == pytest.approx(2.0)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_slerp_matches_scipy_along_the_shorter_arc(seed):
    rng = np.random.default_rng(seed)
    rots = Rotation.random(4, random_state=rng)
    xyzw = rots.as_quat()
    wxyz = xyzw[:, [3, 0, 1, 2]] * rng.choice([-1.0, 1.0], size=(4, 1))  # either sign of each key
    k = RotationKeyframes(TIMES, wxyz)
    t = np.linspace(0.0, 4.0, 41)
    want = Slerp(TIMES, rots)(t).as_matrix()
    got = Rotation.from_quat(k(t)[:, [1, 2, 3, 0]]).as_matrix()
    np.testing.assert_allclose(got, want, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(k(t), axis=1), 1.0, atol=1e-12)


def test_rotation_keys_take_the_short_way_round():
    a = (1.0, 0.0, 0.0, 0.0)
    b = -Rotation.from_euler("y", 170, degrees=True).as_quat()[[3, 0, 1, 2]]  # the same turn, -q
    half = RotationKeyframes([0.0, 1.0], [a, b])(0.5)
    angle = Rotation.from_quat(half[[1, 2, 3, 0]]).as_euler("xyz", degrees=True)[1]
    assert angle == pytest.approx(85.0)


def _scene():
    scene = Scene()
    car = scene.add(Transform(name="car"))
    car.add(MaterialNode(Material(color=(1.0, 0.0, 0.0)), name="paint"))
    car.add(Shape("box", name="body"))
    scene.add(LightNode(PointLight(name="key_light", intensity=1.0)))
    return scene, car


def test_tracks_drive_transforms_and_parameters():
    scene, car = _scene()
    q1 = Rotation.from_euler("y", 90, degrees=True).as_quat()[[3, 0, 1, 2]]
    scene.animations.append(
        Animation(
            [
                TranslationTrack("car", [0.0, 2.0], [[0, 0, 0], [4, 0, 0]]),
                RotationTrack("root/car", [0.0, 2.0], [(1, 0, 0, 0), q1]),
                ScaleTrack(car, [0.0, 2.0], [1.0, 3.0]),
                ParameterTrack(("key_light", "intensity"), [0.0, 2.0], [1.0, 0.0]),
                ParameterTrack(("paint", "color"), [0.0, 2.0], [[1, 0, 0], [0, 0, 1]]),
            ],
            name="drive",
        )
    )
    assert scene.animations[0].duration == 2.0
    scene.advance(1.0)
    np.testing.assert_allclose(car.translation, [2, 0, 0])
    np.testing.assert_allclose(car.scale, [2, 2, 2])
    np.testing.assert_allclose(car.euler("xyz", degrees=True), [0, 45, 0], atol=1e-9)
    assert scene.find("key_light").light.intensity == pytest.approx(0.5)
    assert scene.find("paint").material.color == pytest.approx((0.5, 0.0, 0.5))
    scene.advance(5.0)  # clamped after the last key
    np.testing.assert_allclose(scene.world_position("car"), [4, 0, 0])
    assert scene.lights()[0].intensity == 0.0


def test_track_errors_are_scene_errors():
    scene, _ = _scene()
    for track in (
        ParameterTrack(("key_light", "brightness"), [0, 1], [0, 1]),
        TranslationTrack("key_light", [0, 1], [[0, 0, 0], [1, 1, 1]]),
        ParameterTrack(("ghost", "intensity"), [0, 1], [0, 1]),
    ):
        with pytest.raises(SceneError):
            track.apply(scene, 0.5)
    with pytest.raises(SceneError):
        Keyframes([0.0, 0.0], [1.0, 2.0])
    with pytest.raises(SceneError):
        Keyframes([0.0, 1.0], [1.0, 2.0], "cubic")
    with pytest.raises(SceneError):
        Keyframes([0.0, 1.0], [[1.0, 2.0]])
    with pytest.raises(SceneError):
        Keyframes([0.0, 1.0], [1.0, 2.0], "hermite")
    with pytest.raises(SceneError):
        ParameterTrack("key_light.intensity", [0, 1], [0, 1])


def test_orbit_path_circles_the_target():
    orbit = OrbitPath(target=(1.0, 0.5, -2.0), radius=4.0, height=3.0, period=8.0)
    for t in np.linspace(0, 8, 9):
        eye = orbit.eye(t)
        a = 2 * np.pi * t / 8.0
        np.testing.assert_allclose(eye, [1 + 4 * np.sin(a), 3.5, -2 + 4 * np.cos(a)], atol=1e-12)
        cam = orbit.camera(t, fov_y_deg=30.0)
        to_target = np.array([1.0, 0.5, -2.0]) - eye
        np.testing.assert_allclose(cam.forward, to_target / np.linalg.norm(to_target), atol=1e-12)
        np.testing.assert_allclose(orbit.world_from_camera(t), cam.world_from_view, atol=1e-12)
    np.testing.assert_allclose(orbit.eye(0.0), orbit.eye(8.0), atol=1e-12)
    with pytest.raises(SceneError):
        OrbitPath(period=0.0)


def test_a_path_drives_a_camera_node_under_a_moved_parent():
    path = KeyframePath([0.0, 1.0, 2.0], [[0, 2, 10], [10, 2, 0], [0, 2, -10]], targets=(0, 0, 0))
    np.testing.assert_allclose(path.eye(1.0), [10, 2, 0], atol=1e-12)
    scene = Scene()
    carrier = scene.add(Transform(translation=(5.0, 0.0, 0.0), euler=(0.0, 0.7, 0.0)))
    rig = carrier.add(path.drive(Transform(name="rig")))
    rig.add(CameraNode(name="cam"))
    for t in (0.0, 0.5, 1.5):
        scene.advance(t)
        cam = scene.camera()
        np.testing.assert_allclose(cam.eye, path.eye(t), atol=1e-9)
        np.testing.assert_allclose(cam.forward, -path.eye(t) / np.linalg.norm(path.eye(t)), atol=1e-9)

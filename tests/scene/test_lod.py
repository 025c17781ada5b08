"""Level of detail: choice by distance and by projected size, and decimated levels."""

import math

import numpy as np
import pytest

from durer.errors import SceneError
from durer.geometry.mesh import MeshMaterial, TriangleMesh, concatenate
from durer.geometry.primitives import box, icosphere
from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.lod import LOD, decimate, projected_diameter
from durer.scene.node import Group, Shape, Transform


def _needs_decimation():
    pytest.importorskip("fast_simplification")


def _measured_diameter(camera, center, radius, width, height, n=200_000, seed=0):
    """Brute force: project many points of the sphere's surface, measure the image's height."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    p = center + radius * d / np.linalg.norm(d, axis=1, keepdims=True)
    clip = camera.clip_from_world(width / height)
    h = p @ clip[:3, :3].T + clip[:3, 3]
    w = p @ clip[3, :3] + clip[3, 3]
    y = (h[:, 1] / w + 1.0) * 0.5 * height  # window y in pixels
    return y.max() - y.min()


@pytest.mark.parametrize("kind", ["perspective", "frustum", "orthographic"])
def test_projected_diameter_matches_the_image_of_a_sphere(kind):
    width, height, radius = 320, 240, 0.7
    if kind == "perspective":
        cam = Camera.look_at((0, 0, 6.0), (0, 0, 0), fov_y_deg=35.0, near=0.1, far=50)
    else:
        box_ = dict(left=-0.08, right=0.08, bottom=-0.06, top=0.06)
        if kind == "orthographic":
            box_ = dict(left=-2.0, right=2.0, bottom=-1.5, top=1.5)
        cam = Camera.look_at((0, 0, 6.0), (0, 0, 0), kind=kind, near=0.1, far=50, **box_)
    want = projected_diameter(cam, np.zeros(3), radius, height)
    got = _measured_diameter(cam, np.zeros(3), radius, width, height)
    assert got == pytest.approx(want, rel=2e-3)
    if kind == "perspective":  # the closed form: 2 f r / sqrt(d^2 - r^2)
        f = 120 / math.tan(math.radians(17.5))
        assert want == pytest.approx(2 * f * radius / math.sqrt(36 - radius**2), rel=1e-12)
        assert projected_diameter(cam, (0, 0, 5.5), radius, height) == math.inf  # eye inside


def _levels():
    return [Shape(icosphere(1.0, k), name=f"L{i}") for i, k in enumerate((3, 2, 1))]


def test_distance_ranges_choose_as_vrml():
    lod = LOD(_levels(), ranges=(5.0, 10.0))
    for d, level in ((0.1, 0), (4.99, 0), (5.0, 1), (9.99, 1), (10.0, 2), (100.0, 2)):
        cam = Camera.look_at((0, 0, d), (0, 0, -1), near=0.01)
        assert lod.select(np.eye(4), cam, 100) == level, d
        assert flatten(lod, cam, 100, 100, cull=False).object_names == (f"L{level}",)
    moved = np.eye(4)
    moved[:3, 3] = (0, 0, -6)  # the distance is to the sphere's centre in the world
    assert lod.select(moved, Camera.look_at((0, 0, 0.5), (0, 0, -1)), 100) == 1


def test_screen_size_thresholds_choose_by_projected_pixels():
    height, fov = 200, 50.0
    f = 0.5 * height / math.tan(math.radians(fov / 2))
    lod = LOD(_levels(), pixels=(120.0, 40.0))
    radius = lod.sphere()[1]
    assert radius == pytest.approx(1.0, abs=1e-12)  # the vertices of an icosphere lie on it

    def distance_for(px):  # invert size = 2 f r / sqrt(d^2 - r^2)
        return math.sqrt((2 * f * radius / px) ** 2 + radius**2)

    for px, level in ((500, 0), (121, 0), (119, 1), (41, 1), (39, 2), (5, 2)):
        cam = Camera.look_at((0, 0, distance_for(px)), (0, 0, 0), fov_y_deg=fov)
        assert lod.select(np.eye(4), cam, height) == level, px
    cam = Camera.look_at((0, 0, distance_for(100)), (0, 0, 0), fov_y_deg=fov)
    assert lod.select(np.eye(4), cam, height) == 1
    lod.radius = 1.5  # a larger sphere given by hand: larger on screen
    assert lod.sphere()[1] == 1.5 and lod.select(np.eye(4), cam, height) == 0
    t = Transform(scale=2.0, children=[LOD(_levels(), pixels=(120.0, 40.0))])
    cam = Camera.look_at((0, 0, distance_for(100)), (0, 0, 0), fov_y_deg=fov)
    assert flatten(t, cam, height, height).object_names == ("L0",)  # twice as big on screen


def test_fewer_children_than_levels_repeat_the_last_and_no_camera_draws_the_finest():
    lod = LOD(_levels()[:2], ranges=(1.0, 2.0, 3.0))
    assert lod.select(np.eye(4), Camera.look_at((0, 0, 50), (0, 0, 0)), 100) == 1
    assert flatten(Group([LOD(_levels(), ranges=(1.0,))])).object_names == ("L0",)
    with pytest.raises(SceneError):
        LOD(ranges=(2.0, 1.0))
    with pytest.raises(SceneError):
        LOD(pixels=(1.0, 2.0))
    with pytest.raises(SceneError):
        LOD(ranges=(1.0,), pixels=(1.0,))


def test_decimate_keeps_the_shape_with_fewer_faces():
    _needs_decimation()
    sphere = icosphere(1.0, 4)  # 5120 faces on the unit sphere
    for ratio in (0.5, 0.25, 0.1):
        low = decimate(sphere, ratio)
        assert abs(low.n_faces - ratio * sphere.n_faces) <= 0.05 * sphere.n_faces
        r = np.linalg.norm(low.vertices, axis=1)
        assert np.all(np.abs(r - 1.0) < 0.05)  # still on the sphere
        assert low.is_closed and low.genus == 0
    assert decimate(sphere, 1.0) is sphere
    for bad in (0.0, 1.5, -1):
        with pytest.raises(SceneError):
            decimate(sphere, bad)


def test_decimate_keeps_each_material_group():
    _needs_decimation()
    a, b = icosphere(1.0, 3), icosphere(1.0, 3).transformed(np.diag([1.0, 1.0, 1.0, 1.0]))
    moved = TriangleMesh(b.vertices + [3, 0, 0], b.faces)
    mesh = concatenate(
        [
            TriangleMesh(
                a.vertices, a.faces, face_groups=np.zeros(a.n_faces), materials=[MeshMaterial("red", kd=(1, 0, 0))]
            ),
            TriangleMesh(
                moved.vertices,
                moved.faces,
                face_groups=np.zeros(b.n_faces),
                materials=[MeshMaterial("blue", kd=(0, 0, 1))],
            ),
        ]
    )
    low = decimate(mesh, 0.25)
    assert [m.name for m in low.materials] == ["red", "blue"]
    for g, cx in ((0, 0.0), (1, 3.0)):  # each group's faces stay on its own sphere
        used = np.unique(low.faces[low.face_groups == g])
        assert abs(np.mean(low.vertices[used, 0]) - cx) < 0.05


def test_decimate_without_the_package_says_what_to_install(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "fast_simplification", None)  # as if not installed
    with pytest.raises(SceneError, match="pip install fast-simplification"):
        decimate(icosphere(1.0, 2), 0.5)


def test_lod_from_mesh_coarsens_with_distance():
    _needs_decimation()
    mesh = icosphere(1.0, 4)
    lod = LOD.from_mesh(mesh, ratios=(1.0, 0.25, 0.05), ranges=(4.0, 12.0), name="ball")
    faces = [c.geometry.n_faces for c in lod.children]
    assert faces[0] == mesh.n_faces and faces[0] > faces[1] > faces[2]
    assert lod.children[0].geometry is mesh
    got = [flatten(lod, Camera.look_at((0, 0, d), (0, 0, 0)), 64, 64).n_faces for d in (3.0, 8.0, 30.0)]
    assert got == faces
    default = LOD.from_mesh(box(1.0), ratios=(1.0, 0.5))
    assert default.pixels == pytest.approx((400 * math.sqrt(0.5),))
    with pytest.raises(SceneError):
        LOD.from_mesh(mesh, ratios=(0.5, 1.0))

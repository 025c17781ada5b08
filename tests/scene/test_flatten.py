"""flatten and RenderScene.from_instances: the RenderScene of the drawn shapes as a slow
per-vertex builder (tests/scene/oracles.py) makes it, and frustum culling."""

import numpy as np
import pytest

from durer.errors import SceneError
from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.geometry.primitives import box, icosphere, plane_grid
from durer.math.transform import rotate_y, scale, translate
from durer.scene.camera import Camera
from durer.scene.flatten import flatten, outside_frustum
from durer.scene.graph import Scene
from durer.scene.light import PointLight
from durer.scene.material import Material
from durer.scene.node import Group, LightNode, MaterialNode, Shape, Transform
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance
from tests.scene.oracles import build_render_scene

ARRAYS = (
    "positions",
    "normals",
    "uvs",
    "colors",
    "faces",
    "face_material",
    "face_object",
    "face_shape",
    "shape_type",
    "shape_world_from_object",
    "shape_material",
    "shape_object",
    "line_positions",
    "line_colors",
    "line_object",
    "point_positions",
    "point_colors",
    "point_object",
)


def assert_matches_oracle(got: RenderScene, instances):
    """``got`` equals the oracle's build of ``instances`` (floats to 1e-12: the oracle
    multiplies homogeneous points, durer adds the translation)."""
    want = build_render_scene(instances)
    for name in ARRAYS:
        a, b = getattr(got, name), want[name]
        assert a.shape == b.shape and a.dtype == b.dtype, name
        if a.dtype.kind == "f":
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, err_msg=name)
        else:
            np.testing.assert_array_equal(a, b, err_msg=name)
        assert not a.flags.writeable, name
    assert got.materials == want["materials"]
    assert got.object_names == want["object_names"] and got.has_uvs == want["has_uvs"]


def _file_mesh():
    """A mesh with two file materials on its faces, vertex colours and UVs."""
    g = plane_grid(2.0, 2.0, 2, 2)
    groups = np.arange(g.n_faces) % 2
    rng = np.random.default_rng(3)
    return TriangleMesh(
        g.vertices,
        g.faces,
        uvs=rng.uniform(size=(g.n_vertices, 2)),
        colors=rng.uniform(size=(g.n_vertices, 4)),
        face_groups=groups,
        materials=[
            MeshMaterial("clay", kd=(0.7, 0.4, 0.3)),
            MeshMaterial("ink", kd=(0.1, 0.1, 0.1), ks=(0.5, 0.5, 0.5), ns=20),
        ],
        name="tile",
    )


def test_flatten_and_from_instances_match_the_oracle():
    ball, tile, cube = icosphere(1.0, 1), _file_mesh(), box(1.0)
    red, blue = Material(color=(1, 0, 0), name="red"), Material(color=(0, 0, 1), name="blue")
    m_a = translate((1.0, 2.0, 3.0)) @ rotate_y(0.4)
    m_b = scale((-1.0, 2.0, 0.5))  # a mirror: windings must flip
    root = Group(
        [
            Shape(ball, name="ball0"),
            Transform(
                matrix=m_a,
                children=[
                    Shape(tile),
                    MaterialNode(red),
                    Shape(ball, name="ball1"),
                    Transform(matrix=m_b, children=[Shape(ball), Shape("sphere", blue), Shape(cube)]),
                    Shape("plane", extent=3.0, name="floor"),
                ],
            ),
            Shape(tile, name="tile2"),
            LightNode(PointLight(position=(0, 3, 0))),
        ]
    )
    drawn = [
        Instance(ball, None, np.eye(4), "ball0"),
        Instance(tile, None, m_a, None),
        Instance(ball, red, m_a, "ball1"),
        Instance(ball, red, m_a @ m_b, None),
        ShapeInstance("sphere", blue, m_a @ m_b, None),
        Instance(cube, red, m_a @ m_b, None),
        ShapeInstance("plane", red, m_a, "floor", extent=3.0),
        Instance(tile, None, np.eye(4), "tile2"),
    ]
    got = flatten(root, cull=False)
    assert_matches_oracle(got, drawn)
    assert len(got.lights) == 1 and np.allclose(got.lights[0].position, [0, 3, 0])
    assert_matches_oracle(RenderScene.from_instances(drawn), drawn)
    assert got.n_faces > 0 and got.materials[0].name == "default"  # ball0 has none


def test_many_placements_of_one_mesh_match_one_at_a_time():
    rng = np.random.default_rng(11)
    ball = icosphere(0.5, 1)
    mats = [
        translate(rng.normal(size=3) * 5) @ rotate_y(rng.uniform(0, 6)) @ scale(rng.uniform(0.5, 2, 3))
        for _ in range(300)
    ]
    root = Group([Transform(matrix=m, children=[Shape(ball)]) for m in mats])
    assert_matches_oracle(flatten(root, cull=False), [Instance(ball, None, m) for m in mats])


def test_empty_scene_flattens_to_an_empty_render_scene():
    got = flatten(Group([Group()]))
    assert_matches_oracle(got, [])
    assert_matches_oracle(RenderScene.from_instances([]), [])


def _frustum_camera():
    return Camera.look_at((0.0, 0.0, 10.0), (0.0, 0.0, 0.0), fov_y_deg=40.0, near=1.0, far=30.0)


def _brute_force_outside(camera, aspect, box_min, box_max):
    """Per-vertex: True when every corner fails the same clip inequality."""
    clip = camera.clip_from_world(aspect)
    corners = [
        np.array([x, y, z, 1.0])
        for x in (box_min[0], box_max[0])
        for y in (box_min[1], box_max[1])
        for z in (box_min[2], box_max[2])
    ]
    h = [clip @ c for c in corners]
    for axis in range(3):
        if all(v[axis] < -v[3] for v in h) or all(v[axis] > v[3] for v in h):
            return True
    return False


def _inside_any(camera, aspect, box_min, box_max, n=7):
    """Whether some point of the box (a grid of n^3 samples) is inside the frustum."""
    clip = camera.clip_from_world(aspect)
    g = [np.linspace(box_min[i], box_max[i], n) for i in range(3)]
    p = np.stack(np.meshgrid(*g, indexing="ij"), -1).reshape(-1, 3)
    h = p @ clip[:3, :3].T + clip[:3, 3]
    w = p @ clip[3, :3] + clip[3, 3]
    return bool(np.any(np.all(np.abs(h) <= w[:, None], axis=1)))


def test_culling_removes_exactly_the_boxes_outside_and_never_a_visible_one():
    rng = np.random.default_rng(5)
    cam = _frustum_camera()
    width, height = 64, 48
    cube = box(1.0)
    centres = rng.uniform(-14, 14, size=(400, 3))
    sizes = rng.uniform(0.2, 3.0, size=(400, 3))
    root = Group(
        [
            Transform(translation=c, scale=s, children=[Shape(cube, name=f"box{i}")])
            for i, (c, s) in enumerate(zip(centres, sizes))
        ]
    )
    kept = set(flatten(root, cam, width, height).object_names)
    outside = {
        f"box{i}"
        for i, (c, s) in enumerate(zip(centres, sizes))
        if _brute_force_outside(cam, width / height, c - s / 2, c + s / 2)
    }
    assert kept == {f"box{i}" for i in range(400)} - outside
    assert 50 < len(outside) < 350  # the draw tests both sides
    for i, (c, s) in enumerate(zip(centres, sizes)):
        if _inside_any(cam, width / height, c - s / 2, c + s / 2):
            assert f"box{i}" in kept


def test_a_whole_group_outside_is_skipped_and_inside_kept(monkeypatch):
    import durer.scene.flatten as fl

    tested = []
    real = fl.outside_frustum
    monkeypatch.setattr(fl, "outside_frustum", lambda m, b: tested.append(np.shape(b)) or real(m, b))
    cam = _frustum_camera()
    cube = box(0.5)
    far_group = Transform(
        translation=(0.0, 40.0, 0.0),
        children=[Transform(translation=(i, 0, 0), children=[Shape(cube)]) for i in range(5)],
    )
    near_group = Group([Transform(translation=(i - 2.0, 0, 0), children=[Shape(cube, name=f"n{i}")]) for i in range(5)])
    lamp = Transform(
        translation=(0.0, -40.0, 0.0), children=[Shape(cube), Shape(cube), LightNode(PointLight(name="lamp"))]
    )  # a light is never culled
    rs = flatten(Group([far_group, near_group, lamp]), cam, 64, 48)
    assert rs.object_names == tuple(f"n{i}" for i in range(5))
    assert [light.name for light in rs.lights] == ["lamp"]
    np.testing.assert_allclose(rs.lights[0].position, [0, -40, 0])
    assert outside_frustum(cam.clip_from_world(64 / 48), [[-1, 39, -1], [1, 41, 1]])
    # the far group was dropped by one test of its box: its 5 shapes never reached the leaf
    # test, which saw the 5 near ones and the lamp group's 2 (a group with a light is walked)
    assert (2, 3) in tested and tested[-1] == (7, 2, 3)


def test_the_scene_active_camera_is_used_by_default():
    scene = Scene()
    scene.add(Shape(box(1.0), name="seen"))
    scene.add(Transform(translation=(0, 0, -50), children=[Shape(box(1.0), name="behind")]))
    scene.add(Transform(translation=(0, 0, 5), children=[Shape(box(1.0), name="behind the eye")]))
    rig = scene.add(Transform(translation=(0, 0, 4)))
    from durer.scene.node import CameraNode

    rig.add(CameraNode(near=0.5, far=20.0))
    assert flatten(scene, width=32, height=32).object_names == ("seen",)
    assert len(flatten(scene, width=32, height=32, cull=False).object_names) == 3


def test_bad_input_raises():
    with pytest.raises(SceneError):
        flatten("scene")
    with pytest.raises(SceneError):
        flatten(Group(), width=0)
    with pytest.raises(SceneError):
        flatten(Group(), camera="cam")
    singular = Transform(scale=(1.0, 0.0, 1.0), children=[Shape(box(1.0))])
    with pytest.raises(SceneError, match="singular"):
        flatten(Group([singular]), cull=False)


def test_points_lines_and_shapes_in_a_tree_match_the_oracle():
    from durer.geometry.pointcloud import LineSet, PointCloud

    rng = np.random.default_rng(8)
    cloud = PointCloud(rng.normal(size=(12, 3)), colors=rng.uniform(size=(12, 3)))
    lines = LineSet(rng.normal(size=(6, 3)), [[0, 1], [2, 3], [4, 5]])
    green = Material(color=(0, 1, 0), emissive=(0.5, 0.5, 0.0))
    m = translate((0.5, -1.0, 2.0)) @ scale((1.0, -1.0, 3.0))
    root = Group(
        [
            Transform(
                matrix=m,
                children=[
                    Shape(cloud),
                    MaterialNode(green),
                    Shape(lines, name="wires"),
                    Shape("box"),
                    Shape(_file_mesh()),
                ],
            )
        ]
    )
    drawn = [
        Instance(cloud, None, m),
        Instance(lines, green, m, "wires"),
        ShapeInstance("box", green, m),
        Instance(root.children[0].children[4].geometry, green, m),
    ]
    assert_matches_oracle(flatten(root, cull=False), drawn)
    assert_matches_oracle(RenderScene.from_instances(drawn), drawn)

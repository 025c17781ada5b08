"""Scene-graph nodes and the Scene: placement, lookup, inheritance, life cycle, descriptions."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.errors import SceneError
from durer.geometry.primitives import box, icosphere
from durer.math.transform import scale, shear, translate
from durer.scene.flatten import flatten
from durer.scene.graph import Scene, node_from_dict
from durer.scene.light import DirectionalLight, PointLight
from durer.scene.material import Material
from durer.scene.node import CameraNode, Group, LightNode, MaterialNode, Shape, Switch, TextureNode, Transform

RNG_SEED = 20240607


def _trs(rng):
    """Random parameters and the matrix built independently: T(t) T(c) R S T(-c), R by scipy."""
    t, c = rng.normal(size=3), rng.normal(size=3)
    s = rng.uniform(0.3, 2.0, 3) * rng.choice([-1.0, 1.0], 3)
    rot = Rotation.random(random_state=rng)
    m = translate(t) @ translate(c)
    r4 = np.eye(4)
    r4[:3, :3] = rot.as_matrix()
    m = m @ r4 @ scale(s) @ translate(-c)
    x, y, z, w = rot.as_quat()  # scipy is scalar last
    return dict(translation=t, rotation=(w, x, y, z), scale=s, center=c), m


def test_world_matrix_is_the_product_of_local_matrices_from_the_root():
    rng = np.random.default_rng(RNG_SEED)
    scene = Scene()
    node, expected = scene.root, np.eye(4)
    for depth in range(6):
        params, m = _trs(rng)
        node = node.add(Transform(name=f"level{depth}", **params))
        node.add(Group(name=f"sibling{depth}"))  # plain groups do not move anything
        expected = expected @ m
        np.testing.assert_allclose(scene.world_matrix(node), expected, atol=1e-12)
    leaf = node.add(Shape("sphere", name="leaf"))
    np.testing.assert_allclose(scene.world_matrix("leaf"), expected, atol=1e-12)
    path = "root/" + "/".join(f"level{d}" for d in range(6)) + "/leaf"
    assert scene.find(path) is leaf and leaf.path == path
    np.testing.assert_allclose(scene.world_position(leaf), expected[:3, 3], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3), st.sampled_from(["XYZ", "ZYX", "YXZ", "xyz", "zxy", "yzx"])
)
def test_euler_angles_convert_like_scipy(angles, order):
    t = Transform().set_euler(angles, order)
    np.testing.assert_allclose(t.local_matrix[:3, :3], Rotation.from_euler(order, angles).as_matrix(), atol=1e-12)
    back = t.euler(order)  # a conversion of the stored quaternion, the same rotation
    np.testing.assert_allclose(Rotation.from_euler(order, back).as_matrix(), t.local_matrix[:3, :3], atol=1e-9)


def test_rotation_is_stored_once_as_a_quaternion():
    t = Transform(euler=(30.0, 45.0, 60.0), order="ZYX", degrees=True)
    expected = Rotation.from_euler("ZYX", [30, 45, 60], degrees=True)
    x, y, z, w = expected.as_quat()
    assert t.rotation.allclose((w, x, y, z), atol=1e-12)
    np.testing.assert_allclose(t.euler("xyz", degrees=True), expected.as_euler("xyz", degrees=True), atol=1e-9)
    t.set_axis_angle((0.0, 0.0, 2.0), 90.0, degrees=True)
    np.testing.assert_allclose(t.local_matrix[:3, :3], Rotation.from_rotvec([0, 0, np.pi / 2]).as_matrix(), atol=1e-12)
    axis, angle = t.axis_angle()
    np.testing.assert_allclose(axis, [0, 0, 1], atol=1e-12)
    assert angle == pytest.approx(np.pi / 2)
    aa = Transform(axis_angle=(1.0, 1.0, 0.0, 120.0), degrees=True)
    np.testing.assert_allclose(
        aa.local_matrix[:3, :3],
        Rotation.from_rotvec(np.radians(120) * np.array([1, 1, 0]) / np.sqrt(2)).as_matrix(),
        atol=1e-12,
    )


def test_a_matrix_decomposes_into_the_same_parts():
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(20):
        params, m = _trs(rng)
        params.pop("center")
        m = Transform(**params).local_matrix
        t = Transform(matrix=m)
        assert not t.is_general
        np.testing.assert_allclose(t.local_matrix, m, atol=1e-12)
        np.testing.assert_allclose(np.abs(t.scale), np.abs(params["scale"]), atol=1e-12)
        assert np.prod(np.sign(t.scale)) == np.prod(np.sign(params["scale"]))  # the mirror kept


def test_parts_are_copies_and_read_only():
    given = np.array([1.0, 2.0, 3.0])
    t = Transform(translation=given)
    given[0] = 9.0  # the caller's array stays theirs
    assert t.translation[0] == 1.0
    with pytest.raises(ValueError):
        t.translation[1] = 5.0  # in-place edits would bypass the cached matrix
    with pytest.raises(ValueError):
        t.local_matrix[0, 3] = 5.0


def test_a_sheared_matrix_is_kept_general():
    m = translate((1.0, 2.0, 3.0)) @ shear(xy=0.5)
    t = Transform(matrix=m)
    assert t.is_general
    np.testing.assert_array_equal(t.local_matrix, m)
    t.translation = (4.0, 5.0, 6.0)
    np.testing.assert_array_equal(t.local_matrix[:3, 3], [4.0, 5.0, 6.0])
    with pytest.raises(SceneError, match="general matrix"):
        _ = t.rotation
    with pytest.raises(SceneError, match="general matrix"):
        t.scale = 2.0


def test_changing_a_transform_moves_what_is_below_and_updates_bounds():
    scene = Scene()
    a = scene.add(Transform(name="a", translation=(1.0, 0.0, 0.0)))
    b = a.add(Transform(name="b", scale=2.0))
    b.add(Shape(box(1.0)))
    np.testing.assert_allclose(scene.bounds(), [[0.0, -1, -1], [2, 1, 1]], atol=1e-12)
    assert scene.root.bounds() is not None
    a.translation = (0.0, 5.0, 0.0)  # the cached boxes above must be dropped
    np.testing.assert_allclose(scene.root.bounds(), [[-1, 4, -1], [1, 6, 1]], atol=1e-12)
    b.scale = (1.0, 1.0, 4.0)
    np.testing.assert_allclose(scene.bounds(), [[-0.5, 4.5, -2], [0.5, 5.5, 2]], atol=1e-12)


def test_scene_bounds_are_exact_and_node_bounds_contain_them():
    rng = np.random.default_rng(RNG_SEED + 2)
    mesh = icosphere(1.0, 2)
    scene = Scene()
    for k in range(6):
        params, _ = _trs(rng)
        outer = scene.add(Transform(**params))
        params, _ = _trs(rng)
        outer.add(Transform(children=[Shape(mesh if k % 2 else "sphere")], **params))
    rs = flatten(scene, cull=False)  # analytic spheres are tessellated: close to the exact box
    exact = scene.bounds()
    assert np.all(rs.bounds[0] >= exact[0] - 1e-9) and np.all(rs.bounds[1] <= exact[1] + 1e-9)
    np.testing.assert_allclose(rs.bounds, exact, atol=0.01 * np.ptp(exact))
    loose = scene.root.bounds()  # boxes of boxes: conservative
    assert np.all(loose[0] <= exact[0] + 1e-9) and np.all(loose[1] >= exact[1] - 1e-9)


def test_instancing_shares_the_mesh():
    mesh = icosphere(1.0, 1)
    group = Group([Transform(translation=(3.0 * i, 0, 0), children=[Shape(mesh)]) for i in range(4)])
    shapes = [n for n in group.traverse() if isinstance(n, Shape)]
    assert all(s.geometry is mesh for s in shapes)
    rs = flatten(group)
    assert rs.n_faces == 4 * mesh.n_faces
    for i in range(4):  # each copy is the mesh moved, the mesh itself untouched
        part = rs.positions[i * mesh.n_vertices : (i + 1) * mesh.n_vertices]
        np.testing.assert_allclose(part, mesh.vertices + [3.0 * i, 0, 0], atol=1e-12)


def test_a_node_has_one_parent_and_no_cycles():
    a, b = Group(name="a"), Group(name="b")
    child = a.add(Shape("box"))
    assert child.parent is a
    with pytest.raises(SceneError, match="already has a parent"):
        b.add(child)
    inner = a.add(Group())
    with pytest.raises(SceneError, match="cycle"):
        inner.add(a)
    a.remove(child)
    assert child.parent is None and b.add(child).parent is b
    with pytest.raises(SceneError):
        a.remove(child)
    with pytest.raises(SceneError):
        a.add("not a node")
    with pytest.raises(SceneError):
        Group(name="a/b")


def test_lookup_by_name_path_and_index():
    scene = Scene()
    car = scene.add(Transform(name="car"))
    car.add(Shape("box"))
    mirror = car.add(Transform(name="mirror"))
    assert scene.find("mirror") is mirror
    assert scene.find("root/car/mirror") is mirror
    assert scene.find("car/mirror") is mirror  # the root's name may be left out
    assert scene.find("root/car/#0") is car.children[0]
    assert car.children[0].path == "root/car/#0"
    assert scene.find_all("car") == [car]
    for missing in ("wheel", "root/car/wheel", "root/#7"):
        with pytest.raises(SceneError):
            scene.find(missing)
    with pytest.raises(SceneError):
        scene.find(Shape("box"))  # not in this scene


def _face_materials(rs):
    """{object name: the material of its faces}."""
    return {
        rs.object_names[o]: rs.materials[int(rs.face_material[rs.face_object == o][0])]
        for o in range(len(rs.object_names))
    }


def test_properties_affect_following_siblings_until_a_group_ends():
    a, b, c = (Material(color=col, name=n) for n, col in (("a", (1, 0, 0)), ("b", (0, 1, 0)), ("c", (0, 0, 1))))
    root = Group(
        [
            Shape("box", name="before"),
            MaterialNode(a),
            Shape("box", name="s1"),
            Transform(
                translation=(0, 1, 0),
                children=[
                    Shape("box", name="s2"),  # inherits a from above
                    MaterialNode(b),
                    Shape("box", name="s3"),  # overridden inside the group
                ],
            ),
            Shape("box", name="s4"),  # the group was a separator: a again
            Shape("box", c, name="s5"),  # its own material wins
            MaterialNode(b),
            Shape("box", name="s6"),
        ]
    )
    got = _face_materials(flatten(root))
    assert got["before"].name == "default"
    assert [got[k] for k in ("s1", "s2", "s3", "s4", "s5", "s6")] == [a, a, b, a, c, b]


def test_a_texture_node_textures_the_inherited_material():
    tex = np.zeros((4, 4, 3), np.uint8)
    tex[::2] = 255
    red = Material(color=(1, 0, 0), name="red")
    own = Material(color=(0, 1, 0), name="own")
    root = Group(
        [
            TextureNode(tex, filter="nearest", name="bricks"),
            Shape("box", name="white"),
            MaterialNode(red),
            Shape("box", name="red1"),
            Shape("box", name="red2"),
            Shape("box", own, name="own"),
        ]
    )
    rs = flatten(root)
    got = _face_materials(rs)
    assert got["white"].texture is tex and got["white"].color == (1.0, 1.0, 1.0)
    assert got["red1"].texture is tex and got["red1"].color == (1.0, 0.0, 0.0)
    assert got["red1"].filter == "nearest" and red.texture is None  # the original is untouched
    assert got["red1"] is got["red2"]  # one textured material shared, not one per shape
    assert got["own"] is own
    with pytest.raises(SceneError):
        TextureNode(np.zeros((2, 2, 7)))


def test_switch_draws_the_chosen_child_or_none():
    sw = Switch([Shape("box", name="zero"), Shape("sphere", name="one")], which=1)
    assert flatten(sw).object_names == ("one",)
    sw.which = 0
    assert flatten(sw).object_names == ("zero",)
    sw.which = -1
    assert flatten(sw).n_faces == 0
    sw.which = 5  # past the end: nothing, as VRML
    assert sw.active is None and flatten(sw).n_faces == 0
    with pytest.raises(SceneError):
        sw.which = -2


def test_cameras_and_lights_are_placed_by_the_transforms_above():
    scene = Scene()
    rig = scene.add(
        Transform(translation=(1.0, 2.0, 3.0), euler=(0.0, 90.0, 0.0), degrees=True, scale=3.0)
    )  # scale is ignored for the view
    rig.add(CameraNode(name="cam", fov_y_deg=30.0))
    rig.add(LightNode(PointLight(position=(0.0, 0.0, -1.0), name="lamp")))
    rig.add(LightNode(DirectionalLight(direction=(0.0, 0.0, -1.0), name="sun")))
    cam = scene.camera()
    np.testing.assert_allclose(cam.eye, [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(cam.forward, [-1, 0, 0], atol=1e-12)  # -Z turned 90 deg about Y
    assert cam.fov_y_deg == 30.0 and scene.active_camera.name == "cam"
    lamp, sun = scene.lights()
    np.testing.assert_allclose(lamp.position, [1 - 3, 2, 3], atol=1e-12)
    np.testing.assert_allclose(sun.direction, [-1, 0, 0], atol=1e-12)
    assert [type(x) for x in flatten(scene).lights] == [PointLight, DirectionalLight]
    with pytest.raises(SceneError):
        scene.active_camera = "lamp"


def test_life_cycle_start_once_then_update_every_frame():
    calls = []

    class Spinner(Transform):
        def start(self):
            calls.append(("start", self.name))

        def update(self, t, dt):
            calls.append(("update", self.name, t, dt))

    scene = Scene()
    scene.add(Spinner(name="a"))
    b = scene.add(Transform(name="b"))
    b.on_update = lambda node, t, dt: calls.append(("update", node.name, t, dt))
    b.on_late_update = lambda node, t, dt: calls.append(("late", node.name, t))
    list(scene.frames(3, fps=4.0, start=1.0))
    assert calls[0] == ("start", "a")
    assert [c for c in calls if c[0] == "start"] == [("start", "a")]  # once only
    ups = [c for c in calls if c[0] == "update"]
    assert ups == [("update", n, t, dt) for t, dt in ((1.0, 0.0), (1.25, 0.25), (1.5, 0.25)) for n in ("a", "b")]
    assert calls.index(("late", "b", 1.0)) > calls.index(("update", "b", 1.0, 0.0))
    late = scene.add(Spinner(name="late"))  # joins the clock at its next frame
    scene.advance(2.0)
    assert ("start", "late") in calls and calls[-2] == ("update", "late", 2.0, 0.5)
    assert late._started


def test_nodes_round_trip_through_dicts():
    mesh = icosphere(1.0, 1)
    root = Group(
        name="root",
        children=[
            MaterialNode(Material(color=(0.2, 0.3, 0.4), name="m")),
            Transform(
                name="t",
                translation=(1, 2, 3),
                euler=(0.1, 0.2, 0.3),
                scale=(1, 2, 3),
                children=[Shape(mesh, name="ball"), Switch([Shape("box")], which=0)],
            ),
            Transform(matrix=shear(xy=0.3), children=[Shape("plane", extent=5.0)]),
            LightNode(PointLight(position=(0, 4, 0), intensity=2.0, name="key")),
            CameraNode(name="cam", kind="orthographic", left=-1, right=1, bottom=-1, top=1),
        ],
    )
    d = root.to_dict()
    assert d["type"] == "group" and d["children"][1]["type"] == "transform"
    back = node_from_dict(d)
    for a, b in zip(root.traverse(), back.traverse()):
        assert type(a) is type(b) and a.name == b.name
        np.testing.assert_allclose(b.world_matrix(), a.world_matrix(), atol=1e-12)
    rs_a, rs_b = flatten(root), flatten(back)
    np.testing.assert_allclose(rs_b.positions, rs_a.positions, atol=1e-12)
    assert rs_b.materials == rs_a.materials and rs_b.lights[0].intensity == 2.0
    scene = Scene.from_dict({"root": d, "active_camera": "cam"})
    assert scene.active_camera.kind == "orthographic"
    with pytest.raises(SceneError, match="unknown node type"):
        node_from_dict({"type": "teapot"})
    with pytest.raises(SceneError, match="no parameter 'colour'"):
        node_from_dict({"type": "material", "material": {"colour": (1, 0, 0)}})
    with pytest.raises(SceneError, match="no parameter 'size'"):
        node_from_dict({"type": "shape", "geometry": "box", "size": 2})
    with pytest.raises(SceneError, match="no children"):
        node_from_dict({"type": "shape", "geometry": "box", "children": []})


@pytest.mark.parametrize(
    "make",
    [
        lambda: Transform(translation="abc"),
        lambda: Transform(translation=(1, 2)),
        lambda: Transform(rotation=(0, 0, 0, 0)),
        lambda: Transform(rotation=(1, 0, 0, 0), euler=(0, 0, 0)),
        lambda: Transform(matrix=np.zeros((4, 4))),
        lambda: Transform(scale=np.nan),
        lambda: Transform(euler=(0, 0, 0), order="XXY"),
        lambda: Transform(euler=(0, 0, 0), order="XyZ"),
        lambda: Shape("teapot"),
        lambda: Shape(np.zeros((3, 3))),
        lambda: Shape("plane", extent=0),
        lambda: Shape("box", material="red"),
        lambda: MaterialNode("red"),
        lambda: LightNode("sun"),
        lambda: CameraNode(fov_y_deg=200),
        lambda: Transform().set_axis_angle((0, 0, 0), 1.0),
    ],
)
def test_bad_input_raises_scene_errors(make):
    with pytest.raises(SceneError):
        make()

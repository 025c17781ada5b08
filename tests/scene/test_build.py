"""Scene files -> scene graphs (load_scene, build_scene) and back (save_scene)."""

import math
import shutil
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

from durer.errors import DurerWarning, SceneError
from durer.geometry import primitives as prim
from durer.io.obj_write import write_obj
from durer.scene.build import build_scene, convert_scene, load_scene, save_scene
from durer.scene.flatten import flatten
from durer.scene.lod import LOD
from durer.scene.node import (
    CameraNode,
    LightNode,
    MaterialNode,
    Shape,
    Switch,
    Transform,
)

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
DATA = ROOT / "tests" / "data"


def write(tmp_path, text, name="scene.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


@pytest.fixture
def scene_dir(tmp_path):
    (tmp_path / "models").mkdir()
    write_obj(prim.icosphere(1.0, 1), tmp_path / "models" / "ball.obj")
    return tmp_path


SCENE = """\
    name: test
    camera: eye
    render: {width: 64, height: 48, background: [0.1, 0.2, 0.3]}
    materials:
      red: {color: [0.9, 0.1, 0.1], ks: 0.5}
    meshes:
      ball: {type: mesh, file: models/ball.obj}
    nodes:
      - type: transform
        name: rig
        translation: [0, 1, 6]
        look_at: [0, 1, 0]
        children:
          - {type: camera, name: eye, fov_y_deg: 50, near: 0.5, far: 40}
      - {type: light, name: key, kind: spot, position: [0, 5, 0], direction: [0, -1, 0], cutoff_deg: 30}
      - {type: material, material: red}
      - type: transform
        name: left
        translation: [-2, 0, 0]
        euler_deg: [10, 20, 30]
        order: xyz
        children:
          - {type: shape, name: ball_a, mesh: ball}
      - type: transform
        name: right
        translation: [2, 0, 0]
        scale: [1, 2, 3]
        children:
          - {type: shape, name: ball_b, mesh: ball, material: {color: [0, 0, 1]}}
          - {type: shape, name: twin, file: models/ball.obj}
      - type: switch
        which: 0
        children: [{type: shape, geometry: box}, {type: shape, geometry: sphere}]
      - type: lod
        ranges: [10]
        children: [{type: shape, geometry: {type: icosphere, subdivisions: 2}},
                   {type: shape, geometry: {type: icosphere, subdivisions: 0}}]
      - {type: texture, texture: missing.png}
      - {type: shape, name: floor, geometry: plane, extent: 5}
    animations:
      - name: move
        tracks:
          - {target: left, property: translation, times: [0, 2], values: [[-2, 0, 0], [-2, 4, 0]]}
          - {target: right, property: euler_deg, times: [0, 1], values: [[0, 0, 0], [0, 90, 0]]}
          - {target: key, property: intensity, times: [0, 1], values: [1, 3]}
          - {target: right, property: scale, times: [0, 1], values: [1, 2]}
    """


@pytest.fixture
def scene(scene_dir):
    with pytest.warns(DurerWarning, match=r"scene.yaml:\d+: texture: texture 'missing.png' not loaded"):
        return load_scene(write(scene_dir, SCENE))


def test_nodes_names_and_paths(scene):
    assert scene.name == "test" and scene.root.name == "root"
    assert isinstance(scene.find("rig"), Transform) and isinstance(scene.find("eye"), CameraNode)
    assert scene.find("root/right/ball_b") is scene.find("ball_b")
    kinds = [type(n).__name__ for n in scene.root.children]
    assert kinds == [
        "Transform",
        "LightNode",
        "MaterialNode",
        "Transform",
        "Transform",
        "Switch",
        "LOD",
        "TextureNode",
        "Shape",
    ]
    assert scene.render_settings == {"width": 64, "height": 48, "background": [0.1, 0.2, 0.3]}


def test_meshes_are_read_once_and_shared(scene, scene_dir):
    a, b, twin = (scene.find(n) for n in ("ball_a", "ball_b", "twin"))
    assert a.geometry is b.geometry is twin.geometry  # one file, one mesh: instancing
    assert a.geometry.n_faces == prim.icosphere(1.0, 1).n_faces
    assert a.material is None and b.material.color == (0.0, 0.0, 1.0)
    assert isinstance(scene.root.children[2], MaterialNode)
    assert scene.root.children[2].material.color == (0.9, 0.1, 0.1)


def test_world_matrices_match_scipy(scene):
    m = scene.world_matrix("ball_a")
    want = np.eye(4)
    want[:3, :3] = Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_matrix()
    want[:3, 3] = (-2, 0, 0)
    assert np.allclose(m, want, atol=1e-12)
    cam = scene.camera()
    assert cam.fov_y_deg == 50 and (cam.near, cam.far) == (0.5, 40)
    assert np.allclose(cam.eye, (0, 1, 6)) and np.allclose(cam.forward, (0, 0, -1), atol=1e-12)


def test_lights_switch_lod(scene):
    key = scene.find("key")
    assert isinstance(key, LightNode) and key.light.cutoff_deg == 30
    assert isinstance(scene.root.children[5], Switch) and scene.root.children[5].which == 0
    lod = scene.root.children[6]
    assert isinstance(lod, LOD) and lod.ranges == (10.0,)
    assert scene.find("floor").geometry == "plane" and scene.find("floor").extent == 5


def test_animation_tracks_follow_their_keys(scene):
    scene.advance(1.0)
    assert np.allclose(scene.find("left").translation, (-2, 2, 0))  # linear: exact at the middle
    assert scene.find("key").light.intensity == pytest.approx(3.0)
    scene.advance(0.5)
    want = Slerp([0, 1], Rotation.from_euler("y", [[0], [90]], degrees=True))([0.5]).as_quat()[0]
    got = scene.find("right").rotation.array
    assert np.allclose(np.roll(got, -1), want, atol=1e-12) or np.allclose(np.roll(got, -1), -want, atol=1e-12)
    assert np.allclose(scene.find("right").scale, 1.5)


def test_flatten_draws_the_file(scene):
    rs = flatten(scene, scene.camera(), 64, 48)
    assert rs.n_faces > 0 and len(rs.lights) == 1
    assert "ball_a" in rs.object_names and "twin" in rs.object_names


# --- errors from the node classes keep the line ------------------------------------------------
def test_constructor_errors_name_the_line(tmp_path):
    desc = {
        "type": "scene",
        "_source": "hand.yaml",
        "root": {
            "type": "group",
            "children": [{"type": "light", "_line": 7, "light": {"type": "point", "attenuation": [0, 0, 0]}}],
        },
    }
    with pytest.raises(SceneError, match=r"^hand.yaml:7: light: point light: attenuation must be"):
        build_scene(desc)
    bad = write(tmp_path, "nodes:\n  - {type: shape, file: nowhere.obj}\n")
    with pytest.raises(SceneError, match=r"scene.yaml:2: shape: mesh file 'nowhere.obj' not found"):
        load_scene(bad)
    bad = write(
        tmp_path,
        "nodes:\n  - {type: shape, geometry: {type: torus, major_radius: 1,\n"
        "      minor_radius: 0.3, major_segments: 2}}\n",
    )
    with pytest.raises(SceneError, match=r"scene.yaml:3: shape torus: major_segments must be an integer >= 3"):
        load_scene(bad)


def test_unknown_formats_and_vrml_is_import_only(tmp_path, scene):
    with pytest.raises(SceneError, match="unknown scene format '.txt'"):
        load_scene(tmp_path / "a.txt")
    with pytest.raises(SceneError, match="VRML scenes can be read but not written"):
        save_scene(scene, tmp_path / "a.wrl")


# --- round trips through files ----------------------------------------------------------------
def drawn(scene):
    """World-space geometry and lights of what is drawn: the truth a file must keep."""
    rs = flatten(scene, None, 64, 48)
    order = np.lexsort(np.round(rs.positions, 5).T)
    return rs, rs.positions[order]


@pytest.mark.parametrize("target", ["copy.yaml", "copy.glb", "copy.gltf"])
def test_save_and_load_keep_what_is_drawn(scene, tmp_path, target):
    path = tmp_path / "out" / target
    path.parent.mkdir()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DurerWarning)  # glTF: no switch / lod / parameter tracks
        save_scene(scene, path)
        back = load_scene(path)
    a, pa = drawn(scene)
    b, pb = drawn(back)
    tol = 1e-12 if target.endswith(".yaml") else 1e-5  # glTF stores float32
    assert pa.shape == pb.shape and np.allclose(pa, pb, atol=tol)
    assert [l.kind for l in a.lights] == [l.kind for l in b.lights]
    for la, lb in zip(a.lights, b.lights):
        assert np.allclose(la.position, lb.position, atol=1e-12) and la.cutoff_deg == pytest.approx(lb.cutoff_deg)
    assert back.camera().fov_y_deg == pytest.approx(50) and np.allclose(back.camera().eye, (0, 1, 6))
    for t in (0.25, 0.5, 0.75):
        scene.advance(t)
        back.advance(t)
        for name in ("left", "right"):
            assert np.allclose(scene.world_matrix(name), back.world_matrix(name), atol=tol), (name, t)


def test_yaml_round_trip_keeps_the_graph(scene, tmp_path):
    save_scene(scene, tmp_path / "copy.yaml")
    back = load_scene(tmp_path / "copy.yaml")
    assert [type(n) for n in back.root.traverse()] == [type(n) for n in scene.root.traverse()]
    assert back.find("ball_a").geometry is back.find("ball_b").geometry
    assert back.find("rig").rotation.allclose(scene.find("rig").rotation, atol=1e-15)
    assert back.root.children[6].ranges == (10.0,) and back.root.children[5].which == 0
    assert back.active_camera.name == "eye"
    assert [len(a.tracks) for a in back.animations] == [4]
    back.advance(1.0)
    assert back.find("key").light.intensity == pytest.approx(3.0)


def test_gltf_to_yaml_and_back(tmp_path):
    shutil.copy(DATA / "spot.obj", tmp_path)
    shutil.copy(DATA / "spot_texture.png", tmp_path)
    src = write(
        tmp_path,
        """\
        nodes:
          - type: transform
            name: cow
            euler_deg: [0, 45, 0]
            children:
              - {type: shape, file: spot.obj, material: {texture: spot_texture.png, color: 1}}
          - {type: light, kind: directional, direction: [0, -1, -1]}
        """,
    )
    first = load_scene(src)
    texture = first.find("cow").children[0].material.texture
    assert texture.shape[:2] == (1024, 1024)
    convert_scene(src, tmp_path / "spot.glb")
    second = convert_scene(tmp_path / "spot.glb", tmp_path / "again.yaml")
    third = load_scene(tmp_path / "again.yaml")
    for s in (second, third):
        shape = next(n for n in s.root.traverse() if isinstance(n, Shape))
        assert np.array_equal(shape.material.texture, texture)  # the texture survived both files
        assert np.allclose(shape.geometry.uvs, first.find("cow").children[0].geometry.uvs, atol=1e-6)
    _, p1 = drawn(first)
    _, p3 = drawn(third)
    assert p1.shape == p3.shape and np.allclose(p1, p3, atol=1e-5)


@pytest.mark.parametrize("name", ["showcase.yaml", "lod.yaml", "animated.yaml"])
def test_examples_load_and_flatten(name):
    scene = load_scene(EXAMPLES / name)
    scene.advance(0.5)
    rs = flatten(scene, scene.camera(), 80, 60)
    assert rs.n_faces > 0 and rs.lights


def test_lod_example_picks_levels_by_distance():
    scene = load_scene(EXAMPLES / "lod.yaml")
    cam = scene.camera()
    lods = [n for n in scene.root.traverse() if isinstance(n, LOD)]
    levels = [lod.select(lod.world_matrix(), cam, 60) for lod in lods]
    dist = [np.linalg.norm(lod.world_matrix()[:3, 3] - cam.eye) for lod in lods]
    assert levels == [0 if d < 8 else 1 if d < 18 else 2 for d in dist] and len(set(levels)) == 3


def test_vrml_scene_loads(tmp_path):
    path = write(
        tmp_path,
        """#VRML V2.0 utf8
        Viewpoint { position 0 0 5 }
        PointLight { location 0 2 2 }
        Transform { translation 1 0 0 children Shape { geometry Sphere { radius 0.5 } } }
        """,
        "w.wrl",
    )
    scene = load_scene(path)
    assert scene.camera().fov_y_deg == pytest.approx(math.degrees(0.785398))
    assert np.allclose(scene.bounds(), [[0.5, -0.5, -0.5], [1.5, 0.5, 0.5]])


def test_parameter_track_reaches_the_node_it_names_among_namesakes():
    lamp = {"type": "light", "name": "lamp", "light": {"type": "point", "intensity": 1.0}}
    desc = {
        "type": "scene",
        "root": {"type": "group", "children": [dict(lamp, id="a"), dict(lamp, id="b")]},
        "animations": [
            {"tracks": [{"target": "b", "property": "intensity", "times": [0, 1], "values": [[2.0], [4.0]]}]}
        ],
    }
    scene = build_scene(desc)
    scene.advance(0.5)
    first, second = scene.root.children
    assert first.light.intensity == 1.0 and second.light.intensity == pytest.approx(3.0)


@pytest.mark.parametrize("target", ["cam.glb", "cam.yaml"])
def test_cameras_project_the_same_after_a_file(tmp_path, target):
    path = write(
        tmp_path,
        """\
        camera: side
        nodes:
          - type: transform
            translation: [1, 2, 9]
            euler_deg: [-10, 15, 0]
            children:
              - {type: camera, name: side, kind: orthographic, left: 0, right: 4, bottom: -1, top: 2,
                 near: 0.5, far: 30}
          - {type: shape, geometry: box}
        """,
    )
    scene = load_scene(path)
    save_scene(scene, tmp_path / target)
    back = load_scene(tmp_path / target)
    pts = np.random.default_rng(2).uniform(-3, 3, (20, 4))
    pts[:, 3] = 1.0
    a, b = scene.camera().clip_from_world(1.5), back.camera().clip_from_world(1.5)
    assert np.allclose(pts @ a.T, pts @ b.T, atol=1e-9)


def test_gltf_cubicspline_follows_the_spec_formula(tmp_path):
    """A hand-written CUBICSPLINE translation, evaluated by the scene graph, against glTF 2.0's
    formula (Appendix C): p(s) = (2s^3 - 3s^2 + 1) v0 + td (s^3 - 2s^2 + s) b0
    + (-2s^3 + 3s^2) v1 + td (s^3 - s^2) a1, with each key's in- and out-tangents equal (durer
    keeps one tangent per key)."""
    import base64
    import json

    times = np.array([0.0, 2.0], np.float32)
    v0, m0, v1, m1 = np.array([1.0, 0, 0]), np.array([2.0, 1, 0]), np.array([4.0, 2, 0]), np.array([0.0, 3, 1])
    out = np.array([m0, v0, m0, m1, v1, m1], np.float32)  # (in-tangent, value, out-tangent) per key
    data = times.tobytes() + out.tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "mover"}],
        "buffers": [{"byteLength": len(data), "uri": "data:;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [{"buffer": 0, "byteLength": 8}, {"buffer": 0, "byteOffset": 8, "byteLength": 72}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 2, "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC3"},
        ],
        "animations": [
            {
                "samplers": [{"input": 0, "output": 1, "interpolation": "CUBICSPLINE"}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
            }
        ],
    }
    path = tmp_path / "spline.gltf"
    path.write_text(json.dumps(doc))
    scene = load_scene(path)
    td = 2.0
    for t in (0.0, 0.5, 1.0, 1.7, 2.0):
        s = t / td
        want = (
            (2 * s**3 - 3 * s**2 + 1) * v0
            + td * (s**3 - 2 * s**2 + s) * m0
            + (-2 * s**3 + 3 * s**2) * v1
            + td * (s**3 - s**2) * m1
        )
        scene.advance(t)
        assert np.allclose(scene.find("mover").translation, want, atol=1e-6), t


def test_switch_out_of_range_is_an_error_naming_file_and_line(tmp_path):
    """A switch whose which is past its children would draw nothing, silently; a scene whose
    only geometry is under it would fail later with no file or line."""
    path = write(
        tmp_path,
        """\
        nodes:
          - {type: light, kind: ambient}
          - type: switch
            name: lamps
            children: [{type: shape, geometry: box}, {type: shape, geometry: sphere}]
            which: 3
        """,
        "s.yaml",
    )
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert str(info.value) == f"{path}:6: switch 'lamps': which 3 is out of range (2 children); -1 draws none"
    path.write_text(path.read_text().replace("which: 3", "which: 1"))
    switch = load_scene(path).find("lamps")
    assert switch.which == 1 and switch.active.geometry == "sphere"

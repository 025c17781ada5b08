"""durer's YAML scene files: parsing with line numbers, the schema, and writing back."""

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.errors import SceneError
from durer.geometry import primitives as prim
from durer.io.ply import read_ply
from durer.io.scene_file import (
    dump_scene_yaml,
    parse_scene_yaml,
    read_scene_yaml,
    write_scene_yaml,
)

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def parse(text):
    return parse_scene_yaml(textwrap.dedent(text), "scene.yaml")


def strip(value):
    """The description without bookkeeping keys, for comparisons."""
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if not k.startswith("_")}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value


def error_of(text):
    with pytest.raises(SceneError) as info:
        parse(text)
    return str(info.value)


# --- what a file describes ---------------------------------------------------------------------
def test_nodes_materials_meshes_and_lines():
    d = parse("""\
        name: demo
        camera: main
        materials:
          red: {color: [0.8, 0.1, 0.1], ks: 0.5}
        meshes:
          ring: {type: torus, major_radius: 1, minor_radius: 0.2}
        nodes:
          - type: transform
            name: rig
            translation: [0, 1, 5]
            children:
              - {type: camera, name: main, fov_y_deg: 40}
          - {type: shape, mesh: ring, material: red}
          - {type: light, name: key, kind: spot, cutoff_deg: 20}
        """)
    assert d["name"] == "demo" and d["active_camera"] == "main"
    assert d["materials"]["red"] == {"_line": 4, "color": [0.8, 0.1, 0.1], "ks": 0.5, "name": "red"}
    assert d["meshes"]["ring"]["type"] == "torus"
    rig, shape, light = d["root"]["children"]
    assert (rig["_line"], shape["_line"], light["_line"]) == (8, 13, 14)
    assert rig["children"][0] == {"type": "camera", "_line": 12, "name": "main", "fov_y_deg": 40.0}
    assert light["light"] == {"type": "spot", "cutoff_deg": 20.0, "name": "key"}
    assert shape["mesh"] == "ring" and shape["material"] == "red"


def test_rotation_forms_agree_with_scipy():
    d = parse("""\
        nodes:
          - {type: transform, euler_deg: [10, 20, 30], order: XYZ}
          - {type: transform, euler_deg: [10, 20, 30], order: zyx}
          - {type: transform, axis_angle_deg: [1, 2, 2, 75]}
          - {type: transform, rotation: [2, 0, 0, 0]}
        """)
    got = [n["rotation"] for n in d["root"]["children"]]
    want = [
        Rotation.from_euler("XYZ", [10, 20, 30], degrees=True),
        Rotation.from_euler("zyx", [10, 20, 30], degrees=True),
        Rotation.from_rotvec(np.radians(75) * np.array([1, 2, 2]) / 3.0),
    ]
    for q, r in zip(got, want):
        assert np.allclose(Rotation.from_quat(np.roll(q, -1)).as_matrix(), r.as_matrix(), atol=1e-12)
    assert got[3] == [1.0, 0.0, 0.0, 0.0]  # normalised


def test_look_at_points_minus_z_at_the_target():
    d = parse("nodes: [{type: transform, translation: [1, 2, 3], look_at: [-2, 0, 1], up: [0, 1, 0]}]")
    q = d["root"]["children"][0]["rotation"]
    r = Rotation.from_quat(np.roll(q, -1)).as_matrix()
    want = np.array([-3.0, -2.0, -2.0]) / math.sqrt(17.0)
    assert np.allclose(r @ [0, 0, -1], want, atol=1e-12)
    assert r @ [0, 1, 0] @ [0, 1, 0] > 0  # +Y stays up


def test_colours_grey_and_srgb_hex():
    d = parse("""\
        materials:
          a: {color: 0.5, emissive: "#ff8000"}
        """)
    a = d["materials"]["a"]
    assert a["color"] == [0.5, 0.5, 0.5]
    c = 128 / 255  # sRGB decoding (IEC 61966-2-1)
    assert np.allclose(a["emissive"], [1.0, ((c + 0.055) / 1.055) ** 2.4, 0.0], atol=1e-12)


def test_shape_shorthands_and_anchor_merges():
    d = parse("""\
        nodes:
          - {type: shape, geometry: sphere}
          - {type: shape, file: bunny.obj}
          - &t {type: transform, name: a, translation: [1, 0, 0], scale: 2}
          - {<<: *t, name: b}
        """)
    s1, s2, a, b = d["root"]["children"]
    assert s1["geometry"]["type"] == "sphere"
    assert s2["geometry"] == {"type": "mesh", "file": "bunny.obj", "_line": 3}
    assert (a["name"], b["name"]) == ("a", "b")
    assert b["translation"] == [1.0, 0.0, 0.0] and b["scale"] == [2.0, 2.0, 2.0]


def test_track_euler_keys_become_quaternions():
    d = parse("""\
        nodes: [{type: transform, name: spin}]
        animations:
          - name: turn
            tracks:
              - {target: spin, property: euler_deg, times: [0, 1], values: [[0, 0, 0], [0, 90, 0]]}
        """)
    track = d["animations"][0]["tracks"][0]
    assert track["property"] == "rotation"
    assert np.allclose(track["values"][1], [math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0])


@pytest.mark.parametrize("name", ["showcase.yaml", "lod.yaml", "animated.yaml"])
def test_examples_parse(name):
    d = read_scene_yaml(EXAMPLES / name)
    assert d["root"]["children"] and d["_source"].endswith(name)


# --- errors name the line ---------------------------------------------------------------------
@pytest.mark.parametrize(
    "text,line,words",
    [
        (
            "nodes:\n  - {type: light, name: key, kind: spot,\n     cutoff_deg: 120}\n",
            3,
            "light 'key': cutoff_deg must be between 0 and 90 degrees, got 120",
        ),
        (
            "nodes:\n  - type: light\n    kind: spot\n    cutof_deg: 12\n",
            4,
            "unknown key 'cutof_deg' (did you mean 'cutoff_deg'?); allowed: attenuation, cast_shadows",
        ),
        ("nodes:\n  - type: light\n    kind: point\n    cutoff_deg: 12\n", 4, "a point light has no key 'cutoff_deg'"),
        ("materials:\n  a: {color: [1, 0, 0]}\n  a: {color: [0, 1, 0]}\n", 3, "duplicate key 'a' (first at line 2)"),
        ("nodes:\n  - {type: shape geometry: sphere}\n", 2, "not valid YAML"),
        ("nodes:\n  - {type: shape, geometry: sphere, material: missing}\n", 2, "no material named 'missing'"),
        ("nodes:\n  - {type: shape, mesh: nothing}\n", 2, "no mesh named 'nothing'"),
        ("nodes:\n  - {type: shape}\n", 2, "exactly one of geometry, mesh"),
        ("nodes:\n  - {type: shape, geometry: cylinder}\n", 2, "not an analytic shape"),
        ("nodes:\n  - {type: shape, geometry: {type: torus, minor: 1}}\n", 2, "unknown key 'minor'"),
        ("nodes:\n  - {type: camera, near: 5, far: 1}\n", 2, "far must be greater than near"),
        ("nodes:\n  - {type: camera, kind: orthographic, left: 1}\n", 2, "needs right, bottom, top"),
        (
            "nodes:\n  - {type: transform, rotation: [1, 0, 0, 0],\n     euler_deg: [0, 0, 0]}\n",
            2,
            "give the rotation once",
        ),
        ("nodes:\n  - {type: transform, scale: [1, 0, 1]}\n", 2, "scale must not be zero"),
        ("nodes:\n  - {type: lod, ranges: [5, 2]}\n", 2, "ranges must be strictly increasing"),
        ("nodes:\n  - {type: lod, ranges: [1], pixels: [9]}\n", 2, "not both"),
        ("nodes:\n  - {type: sprite}\n", 2, "type must be one of group, transform"),
        ("nodes:\n  - {type: shape, geometry: sphere, material: {colour: 1}}\n", 2, "unknown key 'colour'"),
        ("materials:\n  a: {opacity: 2}\n", 2, "material 'a': opacity must be between 0 and 1, got 2"),
        ("materials:\n  a: {color: '#12345'}\n", 2, "color must be linear RGB"),
        ("nodes:\n  - {type: switch, which: -2}\n", 2, "which must be an integer >= -1"),
        (
            (
                "nodes:\n  - type: switch\n    name: lamps\n    children:\n      - {type: shape, geometry: box}\n"
                "      - {type: shape, geometry: sphere}\n    which: 3\n"
            ),
            7,
            "switch 'lamps': which 3 is out of range (2 children)",
        ),
        ("nodes:\n  - {type: switch, which: 0}\n", 2, "switch: which 0 is out of range (0 children)"),
        ("nodes:\n  - {type: group, name: a/b}\n", 2, "name must be a non-empty string without '/'"),
        ("camera: eye\nnodes: []\n", 1, "no camera node has that name"),
        ("scenery: 1\n", 1, "unknown key 'scenery'"),
        (
            (
                "nodes: [{type: transform, name: t}]\nanimations:\n  - tracks:\n"
                "    - {target: t, property: translation, times: [0, 1], values: [[0, 0], [1, 1]]}\n"
            ),
            4,
            "values of translation must each have 3 numbers",
        ),
        (
            (
                "nodes: [{type: transform, name: t}]\nanimations:\n  - tracks:\n"
                "    - {target: u, property: scale, times: [0, 1], values: [1, 2]}\n"
            ),
            4,
            "target 'u': no node",
        ),
        (
            (
                "nodes: [{type: transform, name: t}]\nanimations:\n  - tracks:\n"
                "    - {target: t, property: scale, times: [1, 0], values: [1, 2]}\n"
            ),
            4,
            "strictly increasing",
        ),
    ],
)
def test_errors_name_the_line(text, line, words):
    message = error_of(text)
    assert message.startswith(f"scene.yaml:{line}: "), message
    assert words in message, message


def test_file_level_errors(tmp_path):
    with pytest.raises(SceneError, match="no such scene file"):
        read_scene_yaml(tmp_path / "missing.yaml")
    (tmp_path / "empty.yaml").write_text("# nothing\n")
    with pytest.raises(SceneError, match="empty scene file"):
        read_scene_yaml(tmp_path / "empty.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(SceneError, match="a scene file is a mapping"):
        read_scene_yaml(tmp_path / "list.yaml")
    (tmp_path / "bytes.yaml").write_bytes(b"name: a\nnodes: \xff\n")
    with pytest.raises(SceneError, match=r"bytes.yaml:2: byte 0xff is not UTF-8"):
        read_scene_yaml(tmp_path / "bytes.yaml")


# --- writing ----------------------------------------------------------------------------------
def test_dump_then_parse_gives_the_same_description():
    text = (EXAMPLES / "animated.yaml").read_text()
    d1 = parse_scene_yaml(text, "a.yaml")
    d2 = parse_scene_yaml(dump_scene_yaml(d1), "a.yaml")
    assert strip(d2) == strip(d1)


_num = st.floats(-100, 100, allow_nan=False)
_pos = st.floats(0.01, 10, allow_nan=False)
_vec3 = st.lists(_num, min_size=3, max_size=3)
_light = st.one_of(
    st.fixed_dictionaries({"kind": st.just("point"), "position": _vec3, "intensity": _pos}),
    st.fixed_dictionaries(
        {
            "kind": st.just("spot"),
            "cutoff_deg": st.floats(0.5, 90),
            "exponent": _pos,
            "color": st.lists(_pos, min_size=3, max_size=3),
        }
    ),
)
_transform = st.fixed_dictionaries(
    {
        "translation": _vec3,
        "scale": st.lists(_pos, min_size=3, max_size=3),
        "rotation": st.lists(st.floats(0.1, 1), min_size=4, max_size=4),
    }
)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(transforms=st.lists(_transform, max_size=3), lights=st.lists(_light, max_size=3))
def test_round_trip_of_random_scenes(transforms, lights):
    nodes = [{"type": "transform", **t} for t in transforms] + [{"type": "light", **x} for x in lights]
    import yaml

    d1 = parse_scene_yaml(yaml.safe_dump({"nodes": nodes}), "r.yaml")
    d2 = parse_scene_yaml(dump_scene_yaml(d1), "r.yaml")
    assert strip(d2) == strip(d1)  # exact: floats are written with repr's precision


def test_write_puts_mesh_data_and_images_in_files(tmp_path):
    mesh = prim.torus(1.0, 0.3, 12, 8)
    image = (np.arange(4 * 5 * 3) % 256).astype(np.uint8).reshape(4, 5, 3)
    desc = {
        "type": "scene",
        "materials": {"m": {"color": [1, 0, 0], "texture": image}},
        "meshes": {"ring": {"type": "mesh", "data": mesh}},
        "root": {
            "type": "group",
            "children": [
                {"type": "shape", "mesh": "ring", "material": "m"},
                {"type": "shape", "mesh": "ring"},
                {"type": "texture", "texture": image},
            ],
        },
    }
    path = tmp_path / "out" / "scene.yaml"
    path.parent.mkdir()
    write_scene_yaml(desc, path)
    back = read_scene_yaml(path)
    assert back["meshes"]["ring"]["file"] == "scene_assets/ring.ply"
    got = read_ply(path.parent / back["meshes"]["ring"]["file"])
    assert np.array_equal(got.vertices, mesh.vertices) and np.array_equal(got.faces, mesh.faces)
    texture_ref = back["materials"]["m"]["texture"]
    assert back["root"]["children"][2]["texture"] == texture_ref  # one image, one file
    from durer.io.image import read_image

    assert np.array_equal(read_image(path.parent / texture_ref), image)


def test_write_rebases_file_references(tmp_path):
    (tmp_path / "models").mkdir()
    src = tmp_path / "a.yaml"
    src.write_text("nodes:\n  - {type: shape, file: models/bunny.obj}\n")
    (tmp_path / "deep" / "er").mkdir(parents=True)
    write_scene_yaml(read_scene_yaml(src), tmp_path / "deep" / "er" / "b.yaml")
    back = read_scene_yaml(tmp_path / "deep" / "er" / "b.yaml")
    assert back["root"]["children"][0]["geometry"]["file"] == "../../models/bunny.obj"


def test_track_targets_get_unique_names_when_written():
    desc = {
        "type": "scene",
        "root": {
            "type": "group",
            "children": [
                {"type": "transform", "id": "n1", "name": "twin"},
                {"type": "transform", "id": "n2", "name": "twin"},
            ],
        },
        "animations": [
            {
                "name": "a",
                "tracks": [{"target": "n2", "property": "translation", "times": [0.0], "values": [[1.0, 2.0, 3.0]]}],
            }
        ],
    }
    back = parse_scene_yaml(dump_scene_yaml(desc), "x.yaml")
    second = back["root"]["children"][1]
    assert second["name"] == back["animations"][0]["tracks"][0]["target"] != "twin"
    assert desc["root"]["children"][1]["name"] == "twin"  # the caller's description is untouched


def test_damaged_files_raise_only_scene_errors():
    """Any value of an example replaced by junk: a SceneError or a description, nothing else."""
    import copy
    import random

    import yaml

    base = yaml.safe_load((EXAMPLES / "showcase.yaml").read_text())

    def paths(obj, path=()):
        yield path
        items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
        for k, v in items:
            yield from paths(v, path + (k,))

    every = list(paths(base))[1:]
    junk = [None, -1, 0, 1e9, "x", [], {}, [1, 2], [1, 2, 3], {"a": 1}, True, float("nan"), "#ff00ff"]
    rng = random.Random(11)
    for _ in range(200):
        doc = copy.deepcopy(base)
        path = rng.choice(every)
        target = doc
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = rng.choice(junk)
        try:
            parse_scene_yaml(yaml.safe_dump(doc), "f.yaml")
        except SceneError:
            pass

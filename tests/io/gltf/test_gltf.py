"""glTF 2.0 import and export: files written by trimesh and by hand (pygltflib), durer's own
round trips, and errors that name the JSON path."""

import base64
import io
import json
import math
import struct
import warnings

import numpy as np
import pytest
import trimesh
from PIL import Image
from scipy.spatial.transform import Rotation

from durer.errors import DurerWarning, MeshFormatError, SceneError
from durer.geometry import primitives as prim
from durer.io.gltf import parse_gltf, read_gltf, write_gltf
from durer.io.gltf.material import pbr_from_phong, phong_from_pbr
from durer.io.gltf.mesh import fan_triangles, strip_triangles
from durer.io.gltf.read import spot_exponent

pygltflib = pytest.importorskip("pygltflib")

F32 = {"rtol": 0, "atol": 1e-6}  # glTF stores float32


# --- helpers -----------------------------------------------------------------------------------
def local_matrix(node):
    """(4, 4) of a description transform, composed here from its parts (T R S)."""
    if "matrix" in node:
        return np.asarray(node["matrix"])
    m = np.eye(4)
    if "rotation" in node:
        m[:3, :3] = Rotation.from_quat(np.roll(node["rotation"], -1)).as_matrix()
    m[:3, :3] *= np.broadcast_to(node.get("scale", 1.0), 3)
    m[:3, 3] = node.get("translation", (0, 0, 0))
    return m


def shapes_in_world(desc):
    """[(name of the transform above, world matrix, mesh key)] of every shape."""
    out = []

    def walk(node, world, owner):
        if node["type"] == "transform":
            world, owner = world @ local_matrix(node), node.get("name")
        if node["type"] == "shape":
            out.append((owner, world, node["mesh"]))
        for c in node.get("children", ()):
            walk(c, world, owner)

    walk(desc["root"], np.eye(4), None)
    return out


class Blob:
    """Binary data of a hand-written file: bufferViews and accessors added one by one."""

    def __init__(self):
        self.data, self.views, self.accessors = b"", [], []

    def view(self, raw: bytes, stride=None):
        self.data += b"\0" * (-len(self.data) % 4)
        self.views.append(
            pygltflib.BufferView(buffer=0, byteOffset=len(self.data), byteLength=len(raw), byteStride=stride)
        )
        self.data += raw
        return len(self.views) - 1

    def accessor(self, values, ctype, kind, *, view=None, offset=0, normalized=None, count=None, **kw):
        if view is None:
            view = self.view(np.ascontiguousarray(values).tobytes())
        self.accessors.append(
            pygltflib.Accessor(
                bufferView=view,
                byteOffset=offset,
                componentType=ctype,
                count=count if count is not None else len(values),
                type=kind,
                normalized=normalized,
                **kw,
            )
        )
        return len(self.accessors) - 1

    def gltf(self, **parts):
        g = pygltflib.GLTF2(
            asset=pygltflib.Asset(version="2.0"), bufferViews=self.views, accessors=self.accessors, **parts
        )
        g.buffers = [pygltflib.Buffer(byteLength=len(self.data))]
        g.set_binary_blob(self.data)
        return g


def png_bytes(img):
    out = io.BytesIO()
    Image.fromarray(img).save(out, format="PNG")
    return out.getvalue()


def save_glb(g, path):
    g.save_binary(str(path))
    return path


# --- files written by trimesh ----------------------------------------------------------------
def test_trimesh_hierarchy_world_placement_and_geometry(tmp_path):
    T = trimesh.transformations
    box, ball = trimesh.creation.box((1, 2, 3)), trimesh.creation.icosphere(1)
    sc = trimesh.Scene()
    sc.add_geometry(box, node_name="a", geom_name="box", transform=T.translation_matrix([1, 0, 0]))
    sc.add_geometry(
        ball,
        node_name="b",
        geom_name="ball",
        parent_node_name="a",
        transform=T.rotation_matrix(0.5, [0, 1, 0]) @ T.translation_matrix([0, 2, 0]),
    )
    sc.add_geometry(box, node_name="c", geom_name="box", parent_node_name="b", transform=T.scale_matrix(2.0))
    path = tmp_path / "t.glb"
    path.write_bytes(sc.export(file_type="glb"))
    desc = read_gltf(path)
    placed = {name: (world, key) for name, world, key in shapes_in_world(desc)}
    assert set(placed) == {"a", "b", "c"}
    for name, geom in (("a", box), ("b", ball), ("c", box)):
        world, key = placed[name]
        assert np.allclose(world, sc.graph.get(name)[0], atol=1e-12)
        mesh = desc["meshes"][key]["data"]
        assert np.allclose(mesh.vertices, geom.vertices, **F32)
        assert np.array_equal(mesh.faces, geom.faces)


def test_durer_output_read_by_trimesh(tmp_path):
    torus = prim.torus(1.0, 0.3, 16, 8)
    desc = {
        "type": "scene",
        "meshes": {"ring": {"type": "mesh", "data": torus}},
        "root": {
            "type": "group",
            "children": [
                {
                    "type": "transform",
                    "name": "outer",
                    "translation": [1, 2, 3],
                    "rotation": [0.8, 0.6, 0, 0],
                    "scale": [2, 2, 2],
                    "children": [
                        {"type": "shape", "mesh": "ring"},
                        {
                            "type": "transform",
                            "name": "inner",
                            "translation": [0, 0, -4],
                            "children": [{"type": "shape", "mesh": "ring"}],
                        },
                    ],
                }
            ],
        },
    }
    path = tmp_path / "o.glb"
    write_gltf(desc, path)
    sc = trimesh.load(path)
    dumped = sc.to_geometry()
    want = []
    for _, world, _ in shapes_in_world(desc):
        want.append(torus.vertices @ world[:3, :3].T + world[:3, 3])
    want = np.concatenate(want)
    got = np.asarray(dumped.vertices)
    assert got.shape == want.shape
    assert np.allclose(np.sort(got, axis=0), np.sort(want, axis=0), atol=1e-5)
    raw = pygltflib.GLTF2().load(str(path))
    assert len(raw.meshes) == 1  # the two shapes share one glTF mesh
    try:
        from pygltflib.validator import validate
    except ImportError:
        validate = None
    if validate is not None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the validator calls itself provisional
            validate(raw)
    pos = raw.accessors[raw.meshes[0].primitives[0].attributes.POSITION]
    assert np.allclose(pos.min, torus.vertices.min(axis=0), **F32)  # the spec requires min / max
    assert np.allclose(pos.max, torus.vertices.max(axis=0), **F32)


# --- a file written by hand ------------------------------------------------------------------
@pytest.fixture
def handmade(tmp_path):
    b = Blob()
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    nrm = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    inter = np.hstack([pos, nrm]).astype(np.float32)  # interleaved: byteStride 24
    v = b.view(inter.tobytes(), stride=24)
    p_acc = b.accessor(None, 5126, "VEC3", view=v, count=4, max=[1, 1, 0], min=[0, 0, 0])
    n_acc = b.accessor(None, 5126, "VEC3", view=v, offset=12, count=4)
    col = np.array([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [51, 102, 153, 255]], np.uint8)
    c_acc = b.accessor(col, 5121, "VEC4", normalized=True)
    uv = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], np.float32)
    t_acc = b.accessor(uv, 5126, "VEC2")
    i_acc = b.accessor(np.array([0, 1, 2, 2, 1, 3], np.uint8), 5121, "SCALAR")
    strip_pos = b.accessor(np.array([[x, y, 0] for x in range(3) for y in (1, 0)], np.float32), 5126, "VEC3")
    line_idx = b.accessor(np.array([0, 1], np.uint16), 5123, "SCALAR")
    # a sparse accessor: zeros, with vertices 1 and 2 replaced
    sp_idx = b.view(np.array([1, 2], np.uint16).tobytes())
    sp_val = b.view(np.array([[5, 0, 0], [0, 5, 0]], np.float32).tobytes())
    sparse = b.accessor(
        None,
        5126,
        "VEC3",
        view=None,
        count=3,
        sparse=pygltflib.Sparse(
            count=2,
            indices=pygltflib.AccessorSparseIndices(bufferView=sp_idx, componentType=5123),
            values=pygltflib.AccessorSparseValues(bufferView=sp_val),
        ),
    )
    b.accessors[sparse].bufferView = None
    image = np.zeros((4, 8, 3), np.uint8)
    image[:, :4] = (200, 10, 10)
    img_view = b.view(png_bytes(image))
    # animation data
    times = b.accessor(np.array([0, 1, 2], np.float32), 5126, "SCALAR", min=[0], max=[2])
    move = b.accessor(np.array([[0, 0, 0], [2, 0, 0], [2, 4, 0]], np.float32), 5126, "VEC3")
    quats = Rotation.from_euler("y", [[0], [90], [180]], degrees=True).as_quat().astype(np.float32)  # x y z w
    turn = b.accessor(quats, 5126, "VEC4")
    # CUBICSPLINE: (in-tangent, value, out-tangent) per key
    cubic = np.array(
        [[0, 0, 0], [1, 1, 1], [3, 3, 3], [1, 1, 1], [2, 2, 2], [5, 5, 5], [3, 3, 3], [3, 3, 3], [0, 0, 0]], np.float32
    )
    grow = b.accessor(cubic, 5126, "VEC3")
    G = pygltflib
    g = b.gltf(
        scene=0,
        scenes=[G.Scene(name="hand", nodes=[0, 4, 5, 6, 7])],
        nodes=[
            G.Node(name="quad", mesh=0, translation=[0, 0, -3], children=[1, 2, 3]),
            G.Node(name="strip", mesh=1, rotation=[0, 0, 0.6, 0.8]),
            G.Node(name="copy", mesh=0, scale=[2, 2, 2]),
            G.Node(name="sparse", mesh=2),
            G.Node(name="eye", camera=0, translation=[0, 1, 5]),
            G.Node(name="top", camera=1),
            G.Node(
                name="lamp",
                extensions={"KHR_lights_punctual": {"light": 2}},
                rotation=Rotation.from_euler("x", -90, degrees=True).as_quat().tolist(),
            ),
            G.Node(name="sun", extensions={"KHR_lights_punctual": {"light": 0}}),
        ],
        meshes=[
            G.Mesh(
                name="quad",
                primitives=[
                    G.Primitive(
                        attributes=G.Attributes(POSITION=p_acc, NORMAL=n_acc, COLOR_0=c_acc, TEXCOORD_0=t_acc),
                        indices=i_acc,
                        material=0,
                    )
                ],
            ),
            G.Mesh(
                name="strips",
                primitives=[
                    G.Primitive(attributes=G.Attributes(POSITION=strip_pos), mode=5),
                    G.Primitive(attributes=G.Attributes(POSITION=strip_pos), mode=6),
                    G.Primitive(attributes=G.Attributes(POSITION=strip_pos), indices=line_idx, mode=1),
                ],
            ),
            G.Mesh(primitives=[G.Primitive(attributes=G.Attributes(POSITION=sparse))]),
        ],
        materials=[
            G.Material(
                name="paint",
                pbrMetallicRoughness=G.PbrMetallicRoughness(
                    baseColorFactor=[0.5, 0.25, 1.0, 0.5],
                    metallicFactor=0.0,
                    roughnessFactor=0.5,
                    baseColorTexture=G.TextureInfo(index=0),
                ),
                emissiveFactor=[0.1, 0.2, 0.3],
                alphaMode="BLEND",
                doubleSided=True,
            )
        ],
        textures=[G.Texture(source=0, sampler=0)],
        images=[G.Image(bufferView=img_view, mimeType="image/png")],
        samplers=[G.Sampler(magFilter=9728, minFilter=9728, wrapS=33071, wrapT=33071)],
        cameras=[
            G.Camera(type="perspective", perspective=G.Perspective(yfov=0.8, aspectRatio=1.5, znear=0.1, zfar=50)),
            G.Camera(type="orthographic", orthographic=G.Orthographic(xmag=4, ymag=3, znear=0.5, zfar=20)),
        ],
        extensionsUsed=["KHR_lights_punctual"],
        extensions={
            "KHR_lights_punctual": {
                "lights": [
                    {"type": "directional", "name": "sun", "intensity": 3.0, "color": [1, 0.9, 0.8]},
                    {"type": "point", "intensity": 20.0},
                    {"type": "spot", "name": "lamp", "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.6}},
                ]
            }
        },
        animations=[
            G.Animation(
                name="move",
                samplers=[
                    G.AnimationSampler(input=times, output=move, interpolation="LINEAR"),
                    G.AnimationSampler(input=times, output=turn, interpolation="STEP"),
                    G.AnimationSampler(input=times, output=grow, interpolation="CUBICSPLINE"),
                ],
                channels=[
                    G.AnimationChannel(sampler=0, target=G.AnimationChannelTarget(node=0, path="translation")),
                    G.AnimationChannel(sampler=1, target=G.AnimationChannelTarget(node=1, path="rotation")),
                    G.AnimationChannel(sampler=2, target=G.AnimationChannelTarget(node=2, path="scale")),
                ],
            )
        ],
    )
    path = save_glb(g, tmp_path / "hand.glb")
    return path, image


def by_name(desc):
    out = {}

    def walk(n):
        if n.get("name"):
            out.setdefault(n["name"], n)
        for c in n.get("children", ()):
            walk(c)

    walk(desc["root"])
    return out


def test_handmade_meshes(handmade):
    path, _ = handmade
    with pytest.warns(DurerWarning, match=r"meshes\[1\].primitives\[2\]: lines skipped"):
        desc = read_gltf(path)
    nodes = by_name(desc)
    quad = desc["meshes"][nodes["quad"]["children"][0]["mesh"]]["data"]
    assert np.array_equal(quad.faces, [[0, 1, 2], [2, 1, 3]])
    assert np.allclose(quad.normals, [[0, 0, 1]] * 4)
    assert np.allclose(quad.colors[3], [0.2, 0.4, 0.6, 1.0])  # normalized ubyte / 255
    assert np.allclose(quad.uvs, [[0, 1], [1, 1], [0, 0], [1, 0]])  # v flipped to point up
    copy = nodes["copy"]["children"][0]
    assert copy["mesh"] == nodes["quad"]["children"][0]["mesh"]  # one glTF mesh, one mesh
    strip_shape, fan_shape = [c for c in nodes["strip"]["children"] if c["type"] == "shape"]
    strip = desc["meshes"][strip_shape["mesh"]]["data"]
    fan = desc["meshes"][fan_shape["mesh"]]["data"]
    assert np.array_equal(strip.faces, [[0, 1, 2], [1, 3, 2], [2, 3, 4], [3, 5, 4]])
    assert np.array_equal(fan.faces, [[1, 2, 0], [2, 3, 0], [3, 4, 0], [4, 5, 0]])
    # every strip triangle faces the same way (+Z): the winding alternates correctly
    assert np.all(strip.face_normals[:, 2] > 0.99)
    sparse = desc["meshes"][nodes["sparse"]["children"][0]["mesh"]]["data"]
    assert np.array_equal(sparse.vertices, [[0, 0, 0], [5, 0, 0], [0, 5, 0]])


def test_handmade_material_camera_light(handmade):
    path, image = handmade
    with pytest.warns(DurerWarning):
        desc = read_gltf(path)
    nodes = by_name(desc)
    mat = desc["materials"][nodes["quad"]["children"][0]["material"]]
    assert mat["color"] == [0.5, 0.25, 1.0] and mat["opacity"] == 0.5
    assert mat["kd"] == 1.0 and mat["ks"] == pytest.approx(0.25) and mat["shininess"] == pytest.approx(30.0)
    assert mat["double_sided"] is True and np.allclose(mat["emissive"], [0.1, 0.2, 0.3])
    assert np.array_equal(mat["texture"], image) and (mat["filter"], mat["wrap"]) == ("nearest", "clamp")
    eye = nodes["eye"]["children"][0]
    assert eye["kind"] == "perspective" and eye["fov_y_deg"] == pytest.approx(math.degrees(0.8))
    assert (eye["aspect"], eye["near"], eye["far"]) == (1.5, pytest.approx(0.1), 50.0)
    top = nodes["top"]["children"][0]
    assert (top["left"], top["right"], top["bottom"], top["top"]) == (-4, 4, -3, 3)
    lamp = nodes["lamp"]["children"][0]["light"]
    assert lamp["cutoff_deg"] == pytest.approx(math.degrees(0.6))
    assert math.cos(0.4) ** lamp["exponent"] == pytest.approx(0.5)  # half way: half the light
    assert lamp["direction"] == [0, 0, -1]  # along the node's -Z; the node turns it
    sun = nodes["sun"]["children"][0]["light"]
    assert sun["type"] == "directional" and sun["intensity"] == 3.0 and sun["color"] == [1, 0.9, 0.8]


def test_handmade_animation(handmade):
    path, _ = handmade
    with pytest.warns(DurerWarning):
        desc = read_gltf(path)
    tracks = {t["property"]: t for t in desc["animations"][0]["tracks"]}
    tr = tracks["translation"]
    assert tr["target"] == "nodes[0]" and tr["interpolation"] == "linear"
    assert tr["values"] == [[0, 0, 0], [2, 0, 0], [2, 4, 0]] and tr["times"] == [0, 1, 2]
    rot = tracks["rotation"]
    assert rot["interpolation"] == "step"
    assert np.allclose(rot["values"][1], [math.cos(math.pi / 4), 0, math.sin(math.pi / 4), 0], **F32)  # w first
    sc = tracks["scale"]
    assert sc["interpolation"] == "hermite" and sc["values"] == [[1] * 3, [2] * 3, [3] * 3]
    assert sc["tangents"] == [[1.5] * 3, [3] * 3, [1.5] * 3]  # mean of in- and out-tangents


# --- durer's own round trips -----------------------------------------------------------------
def scene_to_write():
    torus = prim.torus(1.0, 0.3, 12, 6)
    rng = np.random.default_rng(3)
    colours = rng.uniform(0, 1, (torus.n_vertices, 4))
    painted = type(torus)(
        torus.vertices, torus.faces, normals=torus.vertex_normals, uvs=torus.uvs, colors=colours, name="painted"
    )
    tex = rng.integers(0, 256, (6, 5, 3)).astype(np.uint8)
    return {
        "type": "scene",
        "name": "trip",
        "materials": {
            "gold": {
                "color": [0.9, 0.6, 0.1],
                "ka": 0.3,
                "kd": 0.6,
                "ks": 0.7,
                "shininess": 48.0,
                "specular": "blinn",
                "specular_color": [1.0, 0.8, 0.5],
                "texture": tex,
                "filter": "bilinear",
                "wrap": "clamp",
                "name": "gold",
            }
        },
        "meshes": {"ring": {"type": "mesh", "data": painted}},
        "active_camera": "cam",
        "root": {
            "type": "group",
            "children": [
                {"type": "light", "light": {"type": "ambient", "intensity": 0.3, "name": "sky"}, "name": "sky"},
                {
                    "type": "transform",
                    "name": "rig",
                    "id": "r",
                    "translation": [0.5, 1.5, -2.5],
                    "rotation": Rotation.from_euler("xyz", [10, 20, 30], degrees=True).as_quat()[[3, 0, 1, 2]].tolist(),
                    "scale": [1.0, 2.0, 0.5],
                    "children": [
                        {"type": "shape", "mesh": "ring", "material": "gold"},
                        {"type": "camera", "name": "cam", "fov_y_deg": 50.0, "near": 0.2, "far": 80.0},
                        {
                            "type": "light",
                            "name": "key",
                            "light": {
                                "type": "spot",
                                "position": [1.0, 2.0, 3.0],
                                "direction": [0.0, -1.0, 0.5],
                                "cutoff_deg": 25.0,
                                "exponent": 12.0,
                                "attenuation": [1.0, 0.1, 0.01],
                                "name": "key",
                            },
                        },
                    ],
                },
            ],
        },
        "animations": [
            {
                "name": "go",
                "tracks": [
                    {
                        "target": "r",
                        "property": "translation",
                        "times": [0.0, 0.5, 2.0],
                        "values": [[0, 0, 0], [1, 2, 3], [0, 0, 1]],
                        "interpolation": "catmull-rom",
                        "after": "loop",
                    },
                    {
                        "target": "rig",
                        "property": "rotation",
                        "times": [0.0, 1.0],
                        "values": [[1, 0, 0, 0], [0, 0, 1, 0]],
                        "interpolation": "slerp",
                    },
                ],
            }
        ],
    }


@pytest.mark.parametrize("name,embed", [("t.glb", True), ("t.gltf", True), ("t.gltf", False)])
def test_round_trip(tmp_path, name, embed):
    desc = scene_to_write()
    path = tmp_path / name
    write_gltf(desc, path, embed=embed)
    if name.endswith(".gltf"):
        assert (tmp_path / "t.bin").exists() != embed
    back = read_gltf(path)
    nodes = by_name(back)
    rig = nodes["rig"]
    for key in ("translation", "rotation", "scale"):
        assert np.allclose(rig[key], desc["root"]["children"][1][key], rtol=0, atol=1e-15)
    shape = next(c for c in rig["children"] if c["type"] == "shape")
    mesh, src = back["meshes"][shape["mesh"]]["data"], desc["meshes"]["ring"]["data"]
    for a, b in (
        (mesh.vertices, src.vertices),
        (mesh.normals, src.normals),
        (mesh.uvs, src.uvs),
        (mesh.colors, src.colors),
    ):
        assert np.allclose(a, b, **F32)
    assert np.array_equal(mesh.faces, src.faces)
    mat = back["materials"][shape["material"]]
    want = desc["materials"]["gold"]
    for key in ("color", "ka", "kd", "ks", "shininess", "specular", "specular_color", "filter", "wrap"):
        assert mat[key] == want[key], key
    assert np.array_equal(mat["texture"], want["texture"])
    cam = next(c for c in rig["children"] if c["type"] == "camera")
    assert (cam["fov_y_deg"], cam["near"], cam["far"]) == (pytest.approx(50.0), 0.2, 80.0)
    key = nodes["key"]
    light = key["children"][0]["light"] if key["type"] == "transform" else key["light"]
    for k in ("cutoff_deg", "exponent", "attenuation"):
        assert light[k] == pytest.approx(desc["root"]["children"][1]["children"][2]["light"][k])
    assert back["root"]["children"][0]["light"] == {
        "type": "ambient",
        "color": [1.0, 1.0, 1.0],
        "intensity": 0.3,
        "name": "sky",
    }
    assert back["active_camera"] == "cam"
    tracks = back["animations"][0]["tracks"]
    assert tracks[0]["interpolation"] == "catmull-rom" and tracks[0]["after"] == "loop"
    assert tracks[0]["target"] == tracks[1]["target"] == "nodes[0]"
    assert np.allclose(tracks[1]["values"], [[1, 0, 0, 0], [0, 0, 1, 0]])


def test_mesh_file_materials_become_primitives(tmp_path):
    from durer.geometry.mesh import MeshMaterial, concatenate

    a = type(prim.box(1.0))(
        prim.box(1.0).vertices,
        prim.box(1.0).faces,
        materials=[MeshMaterial("red", kd=(1, 0, 0))],
        face_groups=np.zeros(12, int),
    )
    b = type(a)(
        a.vertices + 3, a.faces, materials=[MeshMaterial("blue", kd=(0, 0, 1), ns=50)], face_groups=np.zeros(12, int)
    )
    both = concatenate([a, b])
    desc = {
        "type": "scene",
        "root": {"type": "group", "children": [{"type": "shape", "geometry": {"type": "mesh", "data": both}}]},
    }
    write_gltf(desc, tmp_path / "m.glb")
    back = read_gltf(tmp_path / "m.glb")
    shapes = [c for n in back["root"]["children"] for c in n["children"]]
    assert [back["materials"][s["material"]]["color"] for s in shapes] == [[1, 0, 0], [0, 0, 1]]
    assert [back["meshes"][s["mesh"]]["data"].n_faces for s in shapes] == [12, 12]


def test_bump_maps_travel_in_extras(tmp_path):
    rng = np.random.default_rng(7)
    colours, heights = rng.integers(0, 256, (4, 6, 3)).astype(np.uint8), rng.integers(0, 256, (5, 3)).astype(np.uint8)
    desc = {
        "type": "scene",
        "materials": {
            "rough": {
                "name": "rough",
                "texture": colours,
                "normal_map": heights,
                "normal_map_kind": "bump",
                "bump_scale": 0.3,
                "filter": "nearest",
                "wrap": "clamp",
            }
        },
        "root": {"type": "group", "children": [{"type": "shape", "geometry": {"type": "box"}, "material": "rough"}]},
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        write_gltf(desc, tmp_path / "b.glb")
    doc = pygltflib.GLTF2().load(str(tmp_path / "b.glb"))
    assert doc.materials[0].normalTexture is None  # other programs see no normal map
    (mat,) = read_gltf(tmp_path / "b.glb")["materials"].values()
    assert np.array_equal(mat["texture"], colours) and np.array_equal(mat["normal_map"][:, :, 0], heights)
    assert (mat["normal_map_kind"], mat["bump_scale"], mat["filter"], mat["wrap"]) == ("bump", 0.3, "nearest", "clamp")


def test_mesh_file_materials_keep_how_durer_draws_them(tmp_path):
    from dataclasses import asdict

    from durer.geometry.mesh import MeshMaterial
    from durer.scene.build import load_scene, save_scene
    from durer.scene.graph import Scene
    from durer.scene.material import Material
    from durer.scene.node import Group, Shape

    box = prim.box(1.0)
    shiny = MeshMaterial("shiny", ka=(0.1, 0.05, 0.0), kd=(0.5, 0.2, 0.1), ks=(0.9, 0.8, 0.7), ns=60.0)
    mesh = type(box)(box.vertices, box.faces, materials=[shiny, None], face_groups=np.repeat([0, 1], [6, 6]))
    save_scene(Scene(Group([Shape(mesh)])), tmp_path / "m.glb")
    shapes = [n for n in load_scene(tmp_path / "m.glb").root.traverse() if isinstance(n, Shape)]
    assert [s.geometry.n_faces for s in shapes] == [6, 6]
    assert asdict(shapes[0].material) == asdict(Material.from_mesh_material(shiny))  # as flatten draws it
    assert shapes[1].material is None  # the group without a material: durer's default, as before


# --- the material mapping ---------------------------------------------------------------------
def test_phong_from_pbr_values():
    rough = phong_from_pbr([0.2, 0.4, 0.6], 0.0, 1.0)
    assert rough["ks"] == 0.0 and rough["shininess"] == 1.0 and rough["kd"] == 1.0
    metal = phong_from_pbr([0.8, 0.6, 0.2], 1.0, 0.5)
    assert metal["kd"] == 0.75 and metal["ks"] == 0.5 and metal["shininess"] == 30.0  # kd = 1 - m (1 - r) / 2
    assert phong_from_pbr([1, 1, 1], 1.0, 0.0)["kd"] == 0.5  # a mirror metal: half its light diffuse
    assert metal["specular_color"] == [0.8, 0.6, 0.2]  # metals tint their highlights
    assert phong_from_pbr([1, 1, 1], 0.0, 0.0)["shininess"] == 1024.0
    for n in (2.0, 30.0, 500.0):  # the roughness written gives the shininess back
        r = pbr_from_phong({"shininess": n})["roughnessFactor"]
        assert phong_from_pbr([1, 1, 1], 0, r)["shininess"] == pytest.approx(n)


def test_spot_exponent_halves_the_light_midway():
    for inner, outer in ((0.0, 0.7), (0.3, 0.5), (0.1, 1.5)):
        e = spot_exponent(inner, outer)
        assert math.cos(0.5 * (inner + outer)) ** e == pytest.approx(0.5)
    assert spot_exponent(0.5, 0.5) == 0.0


@pytest.mark.parametrize("n", [3, 4, 7, 10])
def test_strips_and_fans_against_the_spec_formulas(n):
    idx = np.arange(10, 10 + n)
    want_strip = [(idx[i], idx[i + 1 + i % 2], idx[i + 2 - i % 2]) for i in range(n - 2)]
    want_fan = [(idx[i + 1], idx[i + 2], idx[0]) for i in range(n - 2)]
    assert strip_triangles(idx).tolist() == [list(t) for t in want_strip]
    assert fan_triangles(idx).tolist() == [list(t) for t in want_fan]


# --- errors ------------------------------------------------------------------------------------
def minimal(**changes):
    data = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    doc = {
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [
            {"byteLength": 36, "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
        ],
    }
    for path, value in changes.items():
        *head, last = path.split(".")
        target = doc
        for part in head:
            target = target[int(part)] if part.isdigit() else target[part]
        if value is None:
            del target[int(last) if last.isdigit() else last]
        else:
            target[int(last) if last.isdigit() else last] = value
    return json.dumps(doc).encode()


def test_minimal_file_reads():
    desc = parse_gltf(minimal(), "m.gltf")
    assert desc["meshes"]["mesh0"]["data"].n_faces == 1


@pytest.mark.parametrize(
    "changes,error,words",
    [
        (
            {"meshes.0.primitives.0.attributes.POSITION": 7},
            SceneError,
            "m.gltf: meshes[0].primitives[0].attributes.POSITION: accessor 7 out of range (1 accessors)",
        ),
        ({"nodes.0.mesh": 3}, SceneError, "m.gltf: nodes[0]: mesh 3 out of range (1 meshes)"),
        ({"meshes.0.primitives.0.attributes": {}}, SceneError, "meshes[0].primitives[0].attributes: missing POSITION"),
        ({"meshes.0.primitives.0.indices": 0}, SceneError, "indices: must be a SCALAR accessor"),
        ({"accessors.0.count": 4}, MeshFormatError, "accessors[0]: 4 elements need 48 bytes"),
        ({"bufferViews.0.byteLength": 40}, MeshFormatError, "bufferViews[0]: bytes 0..40 lie outside the buffer"),
        ({"accessors.0.componentType": 5127}, SceneError, "accessors[0]: unknown componentType 5127"),
        ({"asset.version": "1.0"}, SceneError, "glTF version 1.0 is not supported"),
        (
            {"extensionsRequired": ["KHR_draco_mesh_compression"]},
            SceneError,
            "KHR_draco_mesh_compression not supported",
        ),
        ({"buffers.0.uri": "missing.bin"}, MeshFormatError, "buffers[0]: cannot read 'missing.bin'"),
        ({"nodes.0.children": [0]}, SceneError, "nodes[0]: is used twice in the hierarchy"),
        ({"meshes.0.primitives.0.mode": 9}, SceneError, "unknown mode 9"),
        (
            {"cameras": [{"type": "perspective", "perspective": {"yfov": "wide", "znear": 0.1}}], "nodes.0.camera": 0},
            SceneError,
            "cameras[0].perspective: yfov must be a finite number, got 'wide'",
        ),
        (
            {"materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0]}}], "meshes.0.primitives.0.material": 0},
            SceneError,
            "materials[0].pbrMetallicRoughness: baseColorFactor must be 4 finite numbers",
        ),
    ],
)
def test_errors_name_the_json_path(changes, error, words):
    with pytest.raises(error) as info:
        parse_gltf(minimal(**changes), "m.gltf")
    assert words in str(info.value), str(info.value)


def test_index_out_of_range_and_container_errors(tmp_path):
    doc = json.loads(minimal())
    idx = np.array([0, 1, 5], np.uint16).tobytes() + b"\0\0"
    pos = base64.b64decode(doc["buffers"][0]["uri"].split(",")[1])
    data = pos + idx
    doc["buffers"][0] = {"byteLength": len(data), "uri": "data:;base64," + base64.b64encode(data).decode()}
    doc["bufferViews"].append({"buffer": 0, "byteOffset": 36, "byteLength": 6})
    doc["accessors"].append({"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"})
    doc["meshes"][0]["primitives"][0]["indices"] = 1
    with pytest.raises(
        MeshFormatError, match=r"meshes\[0\].primitives\[0\].indices: index 5 out of range \(3 vertices\)"
    ):
        parse_gltf(json.dumps(doc).encode(), "i.gltf")
    with pytest.raises(MeshFormatError, match="not valid JSON"):
        parse_gltf(b'{"asset": ', "j.gltf")
    glb = bytearray(struct.pack("<4sII", b"glTF", 2, 100) + struct.pack("<II", 8, 0x4E4F534A) + b"{}      ")
    with pytest.raises(MeshFormatError, match="truncated"):
        parse_gltf(bytes(glb), "t.glb")
    with pytest.raises(SceneError, match="no such glTF file"):
        read_gltf(tmp_path / "none.glb")
    with pytest.raises(SceneError, match=r"end in .gltf or .glb"):
        write_gltf({"type": "scene", "root": {"type": "group"}}, tmp_path / "x.obj")


def test_external_buffer_and_image_files(tmp_path):
    img = np.full((2, 3, 4), 77, np.uint8)
    Image.fromarray(img).save(tmp_path / "tex.png")
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    (tmp_path / "geo.bin").write_bytes(pos.tobytes())
    doc = json.loads(minimal())
    doc["buffers"][0]["uri"] = "geo.bin"
    doc["images"] = [{"uri": "tex.png"}]
    doc["textures"] = [{"source": 0}]
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
    doc["meshes"][0]["primitives"][0]["material"] = 0
    (tmp_path / "e.gltf").write_text(json.dumps(doc))
    desc = read_gltf(tmp_path / "e.gltf")
    assert np.array_equal(desc["meshes"]["mesh0"]["data"].vertices, pos)
    assert np.array_equal(desc["materials"]["material0"]["texture"], img)
    grey = np.arange(12, dtype=np.uint8).reshape(3, 4) * 20
    doc["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(png_bytes(grey)).decode()}]
    desc = parse_gltf(json.dumps(doc).encode(), tmp_path / "d.gltf")
    assert np.array_equal(desc["materials"]["material0"]["texture"][:, :, 0], grey)


def test_writes_are_atomic(tmp_path, monkeypatch):
    path = tmp_path / "keep.glb"
    path.write_bytes(b"old")
    import durer.io.gltf.file as gltf_module

    def boom(doc, data):
        raise RuntimeError("disk full")

    monkeypatch.setattr(gltf_module, "_glb", boom)
    with pytest.raises(RuntimeError):
        write_gltf(scene_to_write(), path)
    assert path.read_bytes() == b"old" and sorted(p.name for p in tmp_path.iterdir()) == ["keep.glb"]


def _json_paths(obj, path=()):
    yield path
    if isinstance(obj, dict):
        for k, v in obj.items():
            if k != "uri":
                yield from _json_paths(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj[:4]):
            yield from _json_paths(v, path + (i,))


def test_damaged_json_raises_only_durer_errors(tmp_path):
    """Any value anywhere replaced by junk: a clear durer error or a scene, never a bare error."""
    import random

    from durer.errors import DurerError
    from durer.scene.build import build_scene

    write_gltf(scene_to_write(), tmp_path / "f.gltf")
    box = {"type": "shape", "geometry": {"type": "box"}}
    write_gltf(
        {
            "type": "scene",
            "root": {
                "type": "group",
                "children": [
                    {"type": "switch", "which": 1, "children": [box, box]},
                    {"type": "lod", "ranges": [3.0], "children": [box, box]},
                    {"type": "light", "name": "lamp", "light": {"type": "point", "name": "lamp"}},
                ],
            },
            "animations": [
                {"tracks": [{"target": "lamp", "property": "intensity", "times": [0, 1], "values": [1, 2]}]}
            ],
        },
        tmp_path / "g.gltf",
    )
    junk = [None, -1, 0, 7, 1e9, "x", [], {}, [1, 2], {"a": 1}, True, 0.5, float("nan")]
    rng = random.Random(5)
    for name in ("f.gltf", "g.gltf"):
        base = json.loads((tmp_path / name).read_text())
        paths = list(_json_paths(base))[1:]
        for _ in range(300):
            doc = json.loads(json.dumps(base))
            path = rng.choice(paths)
            target = doc
            for key in path[:-1]:
                target = target[key]
            target[path[-1]] = rng.choice(junk)
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    build_scene(parse_gltf(json.dumps(doc).encode(), tmp_path / name))
            except DurerError:
                pass


# --- files modelled on the Khronos sample models -------------------------------------------------
class Sample:
    """A .gltf written in the test: JSON with one base64 buffer, accessors added one by one."""

    def __init__(self):
        self.data = b""
        self.doc = {
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": []}],
            "nodes": [],
            "meshes": [],
            "accessors": [],
            "bufferViews": [],
        }

    def accessor(self, values, ctype=5126, kind=None):
        a = np.asarray(values, {5126: np.float32, 5123: np.uint16}[ctype])
        self.data += b"\0" * (-len(self.data) % 4)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": a.nbytes})
        self.data += a.tobytes()
        kind = kind or {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}[a.shape[1] if a.ndim == 2 else 1]
        self.doc["accessors"].append(
            {"bufferView": len(self.doc["bufferViews"]) - 1, "componentType": ctype, "count": len(a), "type": kind}
        )
        return len(self.doc["accessors"]) - 1

    def node(self, **node):
        self.doc["nodes"].append(node)
        self.doc["scenes"][0]["nodes"].append(len(self.doc["nodes"]) - 1)
        return len(self.doc["nodes"]) - 1

    def read(self, path="sample.gltf"):
        doc = dict(
            self.doc,
            buffers=[
                {
                    "byteLength": len(self.data),
                    "uri": "data:application/octet-stream;base64," + base64.b64encode(self.data).decode(),
                }
            ],
        )
        return parse_gltf(json.dumps(doc).encode(), path)


TRIANGLE = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]


def triangle(material=None, indexed=True):
    """Khronos' Triangle (indices) or TriangleWithoutIndices, optionally with a material."""
    s = Sample()
    prim_ = {"attributes": {"POSITION": s.accessor(TRIANGLE)}}
    if indexed:
        prim_["indices"] = s.accessor([0, 1, 2], 5123)
    if material is not None:
        s.doc["materials"] = [material]
        prim_["material"] = 0
    s.doc["meshes"].append({"primitives": [prim_]})
    s.node(mesh=0)
    return s


def only_material(desc):
    (shape,) = [c for n in desc["root"]["children"] for c in n["children"]]
    return {k: v for k, v in desc["materials"][shape["material"]].items() if k != "name"}


def test_primitive_without_material_gets_the_gltf_default_material():
    from durer.scene.material import Material

    for indexed in (True, False):
        got = only_material(triangle(indexed=indexed).read())
        # glTF 2.0, 3.9.6: no material means baseColorFactor (1, 1, 1, 1), metallic 1, roughness 1
        assert got == only_material(triangle({}).read())  # the same as an empty material
        assert got == only_material(
            triangle(
                {"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 1, "roughnessFactor": 1}}
            ).read()
        )
        m = Material(**got)
        assert m.color == (1.0, 1.0, 1.0) and m.kd == 1.0 and m.ks == 0.0  # white, Lambertian
        assert m.color != Material().color  # not durer's grey default


def test_triangle_without_material_renders_white():
    """Lit head on (N.L = 1) by a white light of intensity 1 and no ambient light, a white
    Lambertian surface (kd 1, ks 0) shows its colour: 1 (durer's grey default would give 0.56)."""
    import durer
    from durer.scene.build import build_scene

    desc = triangle().read()
    desc["root"]["children"] += [
        {"type": "light", "light": {"type": "directional", "direction": [0.0, 0.0, -1.0]}},
        {
            "type": "transform",
            "translation": [0.3, 0.3, 2.0],
            "children": [{"type": "camera", "name": "eye", "fov_y_deg": 10.0}],
        },
    ]
    fb = durer.render(build_scene(desc), width=9, height=9)
    assert fb.color[4, 4] == pytest.approx([1.0, 1.0, 1.0], abs=1e-5)


def test_durer_default_material_is_written_and_read_back_as_none(tmp_path):
    from durer.scene.build import build_scene

    desc = {"type": "scene", "root": {"type": "group", "children": [{"type": "shape", "geometry": {"type": "sphere"}}]}}
    write_gltf(desc, tmp_path / "d.gltf")
    doc = json.loads((tmp_path / "d.gltf").read_text())
    (mat,) = doc["materials"]
    assert mat["pbrMetallicRoughness"]["baseColorFactor"] == [0.8, 0.8, 0.8, 1.0]  # what others see
    back = read_gltf(tmp_path / "d.gltf")
    (shape,) = [c for n in back["root"]["children"] for c in n["children"]]
    assert "material" not in shape and back["materials"] == {}
    scene = build_scene(back)
    assert next(n for n in scene.root.traverse() if n.type_name == "shape").material is None


def simple_morph(mesh_weights=None, node_weights=(), animate=False):
    """Khronos' SimpleMorph: a triangle, two POSITION targets moving its top vertex."""
    s = Sample()
    targets = [
        {
            "POSITION": s.accessor([[0, 0, 0], [0, 0, 0], [0, 1, 0]]),
            "NORMAL": s.accessor([[0, 0, 0], [0, 0, 0], [0, 1, -1]]),
        },
        {"POSITION": s.accessor([[0, 0, 0], [0, 0, 0], [1, 0, 0]])},
    ]
    attrs = {"POSITION": s.accessor([[0, 0, 0], [1, 0, 0], [0.5, 0.5, 0]]), "NORMAL": s.accessor([[0, 0, 1]] * 3)}
    mesh = {"primitives": [{"attributes": attrs, "targets": targets}]}
    if mesh_weights is not None:
        mesh["weights"] = mesh_weights
    s.doc["meshes"].append(mesh)
    s.node(mesh=0, name="plain")
    for w in node_weights:
        s.node(mesh=0, weights=w)
    if animate:
        s.doc["animations"] = [
            {
                "samplers": [{"input": s.accessor([[0], [1]]), "output": s.accessor([[0], [1], [1], [0]])}],
                "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}],
            }
        ]
    return s


def drawn_meshes(desc):
    return [desc["meshes"][c["mesh"]]["data"] for n in desc["root"]["children"] for c in n["children"]]


def test_morph_targets_are_drawn_with_the_default_weights():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # static weights are modelled: nothing to warn about
        plain, own, zero = drawn_meshes(simple_morph([0.5, 0.25], [[0.0, 1.0], [0.0, 0.0]]).read())
    # top vertex: (0.5, 0.5, 0) + 0.5 (0, 1, 0) + 0.25 (1, 0, 0)
    assert np.allclose(plain.vertices, [[0, 0, 0], [1, 0, 0], [0.75, 1.0, 0]], **F32)
    # normal: (0, 0, 1) + 0.5 (0, 1, -1) = (0, 0.5, 0.5), renormalised
    assert np.allclose(plain.normals[2], [0, math.sqrt(0.5), math.sqrt(0.5)], **F32)
    assert np.allclose(plain.normals[:2], [[0, 0, 1]] * 2)
    assert np.allclose(own.vertices[2], [1.5, 0.5, 0], **F32)  # the node's weights win
    assert np.allclose(zero.vertices[2], [0.5, 0.5, 0], **F32)  # all zero: the base mesh
    desc = simple_morph(None, [[0.5, 0.25]]).read()
    a, b = [c["mesh"] for n in desc["root"]["children"] for c in n["children"]]
    assert a != b and np.allclose(drawn_meshes(desc)[0].vertices[2], [0.5, 0.5, 0])  # no weights: zeros


def test_morph_weight_animation_is_one_warning_and_bad_weights_an_error():
    with pytest.warns(DurerWarning) as seen:
        desc = simple_morph([1.0, 0.0], animate=True).read()
    assert len(seen) == 1 and "morph-target weights" in str(seen[0].message)
    assert "animations[0].channels[0]" in str(seen[0].message)
    assert np.allclose(drawn_meshes(desc)[0].vertices[2], [0.5, 1.5, 0], **F32)
    with pytest.raises(SceneError, match=r"sample.gltf: meshes\[0\]: weights must be 2 finite numbers"):
        simple_morph([1.0]).read()


def textured_quad(samplers, textures):
    """Khronos' SimpleTexture: a textured quad; ``textures`` [(sampler or None)] one material each."""
    s = Sample()
    png = png_bytes(np.arange(2 * 2 * 3, dtype=np.uint8).reshape(2, 2, 3) * 20)
    s.doc["images"] = [{"uri": "data:image/png;base64," + base64.b64encode(png).decode()}]
    s.doc["samplers"] = samplers
    s.doc["textures"] = [{"source": 0} if t is None else {"source": 0, "sampler": t} for t in textures]
    s.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}} for i in range(len(textures))]
    pos = s.accessor([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    uv = s.accessor([[0, 1], [1, 1], [1, 0], [0, 0]])
    idx = s.accessor([0, 1, 2, 0, 2, 3], 5123)
    s.doc["meshes"].append(
        {
            "primitives": [
                {"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "indices": idx, "material": i}
                for i in range(len(textures))
            ]
        }
    )
    s.node(mesh=0)
    return s


def test_mirrored_repeat_is_one_clear_warning():
    mirror = {"magFilter": 9729, "minFilter": 9987, "wrapS": 33648, "wrapT": 33648}
    with pytest.warns(DurerWarning) as seen:
        desc = textured_quad([mirror], [0, 0]).read()  # two textures, one sampler: noted once
    assert len(seen) == 1
    message = str(seen[0].message)
    assert message.startswith("sample.gltf: MIRRORED_REPEAT") and "drawn as REPEAT" in message
    assert "(1: samplers[0])" in message
    assert {m["wrap"] for m in desc["materials"].values()} == {"repeat"}
    mixed = {"wrapS": 33071, "wrapT": 10497}
    with pytest.warns(DurerWarning, match=r"clamp on one axis and repeat on the other .* \(1: samplers\[1\]\)"):
        desc = textured_quad([{}, mixed], [0, 1, None]).read()
    assert [m["wrap"] for m in desc["materials"].values()] == ["repeat", "clamp", "repeat"]


def test_box_vertex_colors_and_texture_filters_read_without_warnings():
    s = triangle()
    s.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = s.accessor(
        [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 0.5]]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (mesh,) = drawn_meshes(s.read())
        textured_quad([{"wrapS": 33071, "wrapT": 33071}], [0]).read()
    assert np.array_equal(mesh.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 0.5]])


@pytest.mark.parametrize(
    "data,words",
    [
        (b"", "e.glb: not a glTF or GLB file: it is empty"),
        (b"  \n", "not a glTF or GLB file: it holds only white space"),
        (b"\x89PNG\r\n\x1a\n" + bytes(12), r"it starts with b'\x89PNG\r\n\x1a\n\x00\x00"),
        (b"\x89PNG\r\n\x1a\n" + bytes(12), "(it looks like a PNG image)"),
        (b"name: scene\nnodes: []\n", "e.glb: not a glTF or GLB file: it starts with b'name: scene\\nnode'"),
        (bytes(range(200, 230)), "not a glTF or GLB file: it starts with b'\\xc8\\xc9"),
        (b'{"scenes": []}', "not a glTF file: JSON without the 'asset' object"),
    ],
)
def test_not_a_gltf_file_says_so(tmp_path, data, words):
    (tmp_path / "e.glb").write_bytes(data)
    with pytest.raises((SceneError, MeshFormatError)) as info:
        read_gltf(tmp_path / "e.glb")
    assert words in str(info.value) and str(tmp_path / "e.glb") in str(info.value), str(info.value)
    assert "not valid JSON" not in str(info.value)


def test_render_settings_stay_integers(tmp_path):
    desc = {
        "type": "scene",
        "render": {"width": 800, "height": 600, "ssaa": 2, "background": [0, 0.5, 1]},
        "root": {"type": "group", "children": [{"type": "shape", "geometry": {"type": "box"}}]},
    }
    write_gltf(desc, tmp_path / "r.glb")
    render = read_gltf(tmp_path / "r.glb")["render"]
    assert render == {"width": 800, "height": 600, "ssaa": 2, "background": [0.0, 0.5, 1.0]}
    assert all(type(render[k]) is int for k in ("width", "height", "ssaa"))
    doc = json.loads(minimal())
    doc["extras"] = {"durer": {"render": {"width": 640.0, "height": 480}}}
    assert parse_gltf(json.dumps(doc).encode(), "w.gltf")["render"] == {"width": 640, "height": 480}
    doc["extras"]["durer"]["render"]["width"] = 640.5
    with pytest.raises(SceneError, match=r"w.gltf: extras.durer.render: width must be a whole number"):
        parse_gltf(json.dumps(doc).encode(), "w.gltf")


def test_cameras_come_back_exactly(tmp_path):
    desc = {
        "type": "scene",
        "root": {
            "type": "group",
            "children": [
                {"type": "camera", "name": "wide", "fov_y_deg": 29.0, "near": 0.1, "far": 60.0},
                {
                    "type": "camera",
                    "name": "shifted",
                    "kind": "frustum",
                    "left": -0.05,
                    "right": 0.15,
                    "bottom": -0.1,
                    "top": 0.08,
                    "near": 0.1,
                    "far": 50.0,
                },
            ],
        },
    }
    assert math.degrees(math.radians(29.0)) != 29.0  # why the degrees travel in extras
    with pytest.warns(DurerWarning, match="off-axis frustum"):
        write_gltf(desc, tmp_path / "c.glb")
    cams = {
        c["name"]: c
        for n in read_gltf(tmp_path / "c.glb")["root"]["children"]
        for c in [n, *n.get("children", ())]
        if c["type"] == "camera"
    }
    assert cams["wide"]["fov_y_deg"] == 29.0
    shifted = cams["shifted"]
    assert shifted["kind"] == "frustum" and "fov_y_deg" not in shifted
    assert [shifted[k] for k in ("left", "right", "bottom", "top", "near", "far")] == [
        -0.05,
        0.15,
        -0.1,
        0.08,
        0.1,
        50.0,
    ]


def test_switch_and_lod_travel_whole(tmp_path):
    box, ball = {"type": "shape", "geometry": {"type": "box"}}, {"type": "shape", "geometry": {"type": "sphere"}}
    desc = {
        "type": "scene",
        "root": {
            "type": "group",
            "children": [
                {
                    "type": "switch",
                    "name": "lamps",
                    "which": 1,
                    "children": [
                        box,
                        {"type": "transform", "name": "moved", "translation": [0, 2, 0], "children": [ball]},
                        box,
                    ],
                },
                {"type": "switch", "name": "off", "which": -1, "children": [box]},
                {"type": "lod", "name": "detail", "ranges": [5.0, 9.0], "children": [ball, box, ball]},
            ],
        },
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing is lost for durer
        write_gltf(desc, tmp_path / "s.gltf")
    doc = json.loads((tmp_path / "s.gltf").read_text())
    lamps = next(n for n in doc["nodes"] if n.get("name") == "lamps")
    assert len(lamps["children"]) == 1 and doc["nodes"][lamps["children"][0]]["name"] == "moved"  # others see it
    back = by_name(read_gltf(tmp_path / "s.gltf"))
    assert back["lamps"]["type"] == "switch" and back["lamps"]["which"] == 1
    assert [c["type"] for c in back["lamps"]["children"]] == ["transform"] * 3
    assert back["moved"]["translation"] == [0, 2, 0]
    assert back["off"]["which"] == -1 and len(back["off"]["children"]) == 1
    assert back["detail"]["type"] == "lod" and back["detail"]["ranges"] == [5.0, 9.0]
    assert len(back["detail"]["children"]) == 3


def test_parameter_tracks_travel_in_extras_and_the_rest_is_named(tmp_path):
    from durer.scene.build import build_scene, load_scene, save_scene

    scene = build_scene(
        {
            "type": "scene",
            "root": {
                "type": "group",
                "children": [
                    {
                        "type": "group",
                        "children": [
                            {"type": "light", "name": "lamp", "light": {"type": "point"}},
                            {"type": "shape", "geometry": {"type": "box"}, "material": {"opacity": 1.0}},
                        ],
                    }
                ],
            },
            "animations": [
                {
                    "name": "dim",
                    "tracks": [{"target": "lamp", "property": "intensity", "times": [0, 1], "values": [1, 0]}],
                }
            ],
        }
    )
    scene.animations[0].tracks.append(
        type(scene.animations[0].tracks[0])(("root/#0/#1", "material", "opacity"), [0.0, 1.0], [1.0, 0.5], "linear")
    )
    with pytest.warns(DurerWarning) as seen:
        save_scene(scene, tmp_path / "a.glb")
    (message,) = [str(w.message) for w in seen]
    assert "1 track of other things not written" in message
    assert "(material.opacity of 'root/#0/#1' in animation 'dim')" in message and "'n" not in message
    back = load_scene(tmp_path / "a.glb")
    (anim,) = back.animations
    assert len(anim.tracks) == 1
    back.advance(0.25)
    assert back.find("lamp").light.intensity == pytest.approx(0.75)  # the light's track came back

"""VRML 2.0 scenes as durer descriptions: nodes, DEF/USE sharing, lights, viewpoints, errors."""

import math
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from durer.errors import DurerWarning, MeshFormatError
from durer.io.vrml import read_vrml
from durer.io.vrml.scene import parse_vrml_scene, read_vrml_scene

WORLD = """#VRML V2.0 utf8
Viewpoint { position 0 1 8 orientation 1 0 0 -0.2 fieldOfView 0.6 }
DEF Sun DirectionalLight { direction 0 -1 -1 intensity 0.8 ambientIntensity 0.25 color 1 0.9 0.8 }
DEF Rig Transform {
  translation 1 2 3 rotation 0 1 0 1.2 scale 2 2 2 center 0.5 0 0
  children [
    DEF Quad Shape {
      appearance DEF Red Appearance { material Material {
        diffuseColor 1 0 0 specularColor 0.5 0.5 0.5 shininess 0.5 transparency 0.25 ambientIntensity 0.3 } }
      geometry DEF IFS IndexedFaceSet {
        coord Coordinate { point [0 0 0, 1 0 0, 1 1 0, 0 1 0] } coordIndex [0 1 2 3 -1] solid FALSE }
    }
    Transform { translation 0 3 0 children USE Quad }
  ]
}
Switch { whichChoice 1 choice [ Shape { geometry Box { size 1 2 4 } } Shape { geometry Sphere { radius 3 } } ] }
LOD { range [10 20] center 0 1 0 level [ Shape { geometry Cone { bottomRadius 2 height 3 } } Group { } ] }
SpotLight { location 0 5 0 direction 0 -1 0 cutOffAngle 0.5 beamWidth 0.3 attenuation 1 0.5 0 }
PointLight { on FALSE }
Shape {
  appearance Appearance { texture ImageTexture { url ["missing.png" "wood.png"] repeatS FALSE } }
  geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2]
    color Color { color [1 0 0, 0 1 0, 0 0 1] } creaseAngle 1 }
}
Background { skyColor [0.1 0.2 0.3] }
"""


@pytest.fixture
def world(tmp_path):
    (tmp_path / "wood.png").write_bytes(b"")  # only its existence matters here
    path = tmp_path / "world.wrl"
    path.write_text(WORLD)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # everything in this file is modelled: no warning
        return read_vrml_scene(path)


def lin(c):
    """IEC 61966-2-1 sRGB decoding, written out here as the independent truth."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def kids(desc):
    return desc["root"]["children"]


def test_transform_fields_and_lines(world):
    rig = next(n for n in kids(world) if n.get("name") == "Rig")
    assert rig["_line"] == 4
    assert rig["translation"] == [1, 2, 3] and rig["scale"] == [2, 2, 2] and rig["center"] == [0.5, 0, 0]
    want = Rotation.from_rotvec([0, 1.2, 0]).as_quat()
    assert np.allclose(np.roll(rig["rotation"], -1), want, atol=1e-12)


def test_def_use_shares_one_mesh_and_material(world):
    rig = next(n for n in kids(world) if n.get("name") == "Rig")
    first, moved = rig["children"]
    second = moved["children"][0]
    assert first["mesh"] == second["mesh"] == "IFS"
    assert first["material"] == second["material"]
    mesh = world["meshes"]["IFS"]["data"]
    assert mesh.n_faces == 2 and mesh.n_vertices == 4


def test_material_mapping(world):
    rig = next(n for n in kids(world) if n.get("name") == "Rig")
    m = world["materials"][rig["children"][0]["material"]]
    assert m["color"] == [1, 0, 0] and m["ka"] == 0.3 and m["kd"] == 1.0
    assert m["ks"] == 1.0 and m["specular"] == "blinn"
    np.testing.assert_allclose(m["specular_color"], lin([0.5] * 3))  # display values decoded
    assert m["shininess"] == 64.0 and m["opacity"] == 0.75
    assert m["double_sided"] is True  # solid FALSE
    assert m["shading"] == "flat"  # creaseAngle 0 and no normals: faceted, as VRML draws it
    textured = kids(world)[-1]
    t = world["materials"][textured["material"]]
    assert t["texture"] == "wood.png" and t["wrap"] == "clamp"  # the first url that exists
    assert t["shading"] == "unlit" and t["color"] == [1, 1, 1]  # no Material: unlit white
    assert np.array_equal(world["meshes"][textured["mesh"]]["data"].colors, np.eye(3))  # colour per vertex


def test_switch_lod_and_primitives(world):
    switch = next(n for n in kids(world) if n["type"] == "switch")
    assert switch["which"] == 1
    box, ball = switch["children"]
    assert box["type"] == "transform" and box["scale"] == [0.5, 1.0, 2.0]
    assert box["children"][0]["geometry"]["type"] == "box"
    assert ball["scale"] == [3, 3, 3] and ball["children"][0]["geometry"]["type"] == "sphere"
    lod = next(n for n in kids(world) if n["type"] == "lod")
    assert lod["ranges"] == [10, 20] and lod["center"] == [0, 1, 0]
    cone, empty = lod["children"]
    mesh = world["meshes"][cone["mesh"]]["data"]  # VRML's cone: apex at +height / 2
    np.testing.assert_allclose(mesh.vertices.min(axis=0), [-2, -1.5, -2], atol=1e-12)
    np.testing.assert_allclose(mesh.vertices.max(axis=0), [2, 1.5, 2], atol=0.01)
    assert empty["type"] == "group" and empty["children"] == []


def test_lights_viewpoint_background(world):
    lights = [n for n in kids(world) if n["type"] == "light"]
    sun, ambient, spot = lights  # the PointLight is off
    assert sun["name"] == "Sun" and sun["light"]["direction"] == [0, -1, -1]
    assert ambient["light"]["type"] == "ambient" and ambient["light"]["intensity"] == 0.25
    np.testing.assert_allclose(ambient["light"]["color"], lin([1, 0.9, 0.8]))
    s = spot["light"]
    assert s["cutoff_deg"] == pytest.approx(math.degrees(0.5)) and s["attenuation"] == [1, 0.5, 0]
    assert math.cos(0.4) ** s["exponent"] == pytest.approx(0.5)  # half the light midway
    view = kids(world)[0]
    assert view["translation"] == [0, 1, 8]
    assert np.allclose(np.roll(view["rotation"], -1), Rotation.from_rotvec([-0.2, 0, 0]).as_quat())
    cam = view["children"][0]
    assert cam["fov_y_deg"] == pytest.approx(math.degrees(0.6)) and world["active_camera"] == cam["name"]
    np.testing.assert_allclose(world["render"]["background"], lin([0.1, 0.2, 0.3]))
    assert world["headlight"] == {"color": [1.0, 1.0, 1.0], "intensity": 1.0}  # no NavigationInfo


def local(node):
    if "matrix" in node:
        return np.asarray(node["matrix"])
    m = np.eye(4)
    r = Rotation.from_quat(np.roll(node.get("rotation", [1, 0, 0, 0]), -1)).as_matrix()
    s = np.broadcast_to(node.get("scale", 1.0), 3)
    c = np.asarray(node.get("center", (0, 0, 0)), float)
    m[:3, :3] = r * s
    m[:3, 3] = np.asarray(node.get("translation", (0, 0, 0))) + c - (r * s) @ c
    return m


def world_vertices(desc):
    out = []

    def walk(n, m):
        if n["type"] == "transform":
            m = m @ local(n)
        if n["type"] == "shape" and "mesh" in n:
            v = desc["meshes"][n["mesh"]]["data"].vertices
            out.append(v @ m[:3, :3].T + m[:3, 3])
        for c in n.get("children", ()):
            walk(c, m)

    walk(desc["root"], np.eye(4))
    return np.concatenate(out)


def test_placement_agrees_with_the_mesh_reader(tmp_path):
    text = """#VRML V2.0 utf8
    Transform { translation 1 0 0 rotation 1 1 0 0.7 scale 1 2 3 scaleOrientation 0 0 1 0.4
      children [
        DEF A Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 1 1 0, 0 1 1] }
                                              coordIndex [0 1 2 3 -1] } }
        Transform { center 1 1 1 rotation 0 0 1 0.5 scale 0.5 0.5 0.5 children USE A }
      ] }
    """
    path = tmp_path / "p.wrl"
    path.write_text(text)
    desc = read_vrml_scene(path)
    assert "matrix" in desc["root"]["children"][0]  # a scaleOrientation with a non-uniform scale
    got = world_vertices(desc)
    want = read_vrml(path).vertices  # the mesh reader flattens the same file on its own
    assert got.shape == want.shape
    assert np.allclose(np.sort(got, axis=0), np.sort(want, axis=0), atol=1e-12)


def test_skipped_nodes_warn_once():
    text = (
        '#VRML V2.0 utf8\nShape { geometry Text { string "hi" } }\nInline { url "x.wrl" }\n'
        "DEF T TimeSensor { }\nDEF X Transform { }\nROUTE T.fraction_changed TO X.set_translation\n"
    )
    with pytest.warns(DurerWarning) as caught:
        parse_vrml_scene(text, "s.wrl")
    said = [str(w.message) for w in caught]
    assert "s.wrl:3: Inline left out: 'x.wrl': no such file" in said
    assert (
        "s.wrl: skipped what durer does not model: ROUTE TimeSensor.fraction -> Transform.translation x1, Text x1"
        in said
    )


@pytest.mark.parametrize(
    "body,error,words",
    [
        ("Transform { scale 1 0 1 }", MeshFormatError, "s.wrl:2: Transform: scale must not be zero"),
        ("Viewpoint { fieldOfView 4 }", MeshFormatError, "s.wrl:2: Viewpoint: fieldOfView must be between 0 and pi"),
        ("LOD { range [5 1] }", MeshFormatError, "s.wrl:2: LOD: range must be increasing"),
        ("Transform { translation 1 2 }", MeshFormatError, "s.wrl:2: Transform: translation needs 3 finite numbers"),
        (
            "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0] } coordIndex [0 1 2] } }",
            MeshFormatError,
            "coordIndex refers to point 2",
        ),
        ("Transform { children [ Shape { ", MeshFormatError, "expected"),
    ],
)
def test_errors_name_the_line(body, error, words):
    with pytest.raises(error) as info:
        parse_vrml_scene("#VRML V2.0 utf8\n" + body + "\n", "s.wrl")
    assert words in str(info.value), str(info.value)


def test_a_directional_light_scoped_to_its_group_is_warned_only_when_it_matters():
    scoped = "#VRML V2.0 utf8\nGroup { children [ DirectionalLight { } Shape { geometry Box { } } ] }\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_vrml_scene(scoped, "x.wrl")  # its group holds every shape: nothing differs
    with pytest.warns(DurerWarning, match=r"DirectionalLight scoped to its group \(lights every shape\) x1"):
        parse_vrml_scene(scoped + "Shape { geometry Sphere { } }\n", "x.wrl")


def test_solid_false_and_unlit_and_colours_render_as_a_browser_shows_them(tmp_path):
    import durer

    path = tmp_path / "c.wrl"  # seen from behind; no lights at all but the headlight
    path.write_text(
        "#VRML V2.0 utf8\nViewpoint { position 0 0 -4 orientation 0 1 0 3.14159265 }\n"
        "Background { skyColor [0.2 0.4 0.6] }\n"
        "Shape { appearance Appearance { material Material { diffuseColor 0.5 0.5 0.5 ambientIntensity 0 } }\n"
        "  geometry IndexedFaceSet { coord Coordinate { point [-1 -1 0, 1 -1 0, 1 1 0, -1 1 0] }\n"
        "  coordIndex [0 1 2 3] solid FALSE } }\n"
    )
    for renderer in ("raster", "raytrace"):
        fb = durer.render(path, width=32, height=32, renderer=renderer)
        img = fb.to_uint8(True)
        # the background comes out as the file's numbers; the quad's back lit face on by the
        # headlight shows its diffuse colour as written (0.5 -> 128 within rounding)
        assert tuple(img[0, 0]) == (51, 102, 153)
        assert np.abs(img[16, 16].astype(int) - 128).max() <= 1

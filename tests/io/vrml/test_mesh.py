"""VRML meshes: IndexedFaceSet attributes, transforms (checked with scipy), materials."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from durer.errors import DurerWarning, MeshFormatError
from durer.io import read_vrml, write_vrml
from tests.io.conftest import grouped_cube, soup


def lin(c):
    """IEC 61966-2-1 sRGB decoding, written out here as the independent truth."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


HEADER = "#VRML V2.0 utf8\n"
QUAD = """IndexedFaceSet {
  coord DEF C Coordinate { point [ 0 0 0, 1 0 0, 1 1 0, 0 1 0 ] }
  coordIndex [ 0 1 2 3 -1 ]
  %s
}"""


def wrl(tmp_path, body, name="m.wrl"):
    (tmp_path / name).write_text(HEADER + body)
    return tmp_path / name


def test_quad_defaults(tmp_path):
    m = read_vrml(wrl(tmp_path, "Shape { geometry %s }" % (QUAD % "")))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3]])
    assert m.group_names == ["shape0"] and m.materials[0].illum == 0  # no Material: unlit white


def _rot(r):
    return Rotation.from_rotvec(np.asarray(r[:3]) / np.linalg.norm(r[:3]) * r[3]).as_matrix()


def test_nested_transforms_match_the_vrml_formula(tmp_path):
    t, c, s = np.array([1.0, -2.0, 0.5]), np.array([0.5, 0.5, 0.0]), np.array([2.0, 1.0, 3.0])
    r, so = [0.3, 1.0, -0.2, 0.7], [1.0, 0.0, 1.0, 0.4]
    body = (
        f"Transform {{ translation 0 0 -5 rotation 0 0 1 1.5707963267948966 children [\n"
        f"  Transform {{ translation {' '.join(map(str, t))} center {' '.join(map(str, c))}"
        f" scale {' '.join(map(str, s))} rotation {' '.join(map(str, r))}"
        f" scaleOrientation {' '.join(map(str, so))} children [\n"
        f"    Shape {{ geometry {QUAD % ''} }} ] }} ] }}"
    )
    m = read_vrml(wrl(tmp_path, body))
    p = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    sr = _rot(so)
    inner = (((p - c) @ sr) * s) @ sr.T  # SR S SR^-1 (points as rows)
    inner = inner @ _rot(r).T + c + t
    outer = inner @ _rot([0, 0, 1, np.pi / 2]).T + [0, 0, -5]
    np.testing.assert_allclose(m.vertices, outer, atol=1e-12)


@pytest.mark.parametrize(
    "transform, ccw, flipped",
    [
        ("", "TRUE", False),
        ("", "FALSE", True),
        ("scale -1 1 1", "TRUE", True),
        ("scale -1 1 1", "FALSE", False),
    ],
)
def test_winding_follows_ccw_and_mirrors(tmp_path, transform, ccw, flipped):
    body = f"Transform {{ {transform} children Shape {{ geometry {QUAD % ('ccw ' + ccw)} }} }}"
    c = soup(read_vrml(wrl(tmp_path, body)))
    z = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])[:, 2]
    sign = -1 if "-1" in transform else 1  # the mirror itself turns the quad over
    assert np.all(np.sign(z) == (-sign if flipped else sign))


def test_attribute_indexing_rules(tmp_path):
    attrs = """texCoord TextureCoordinate { point [ 0 0, 1 0, 1 1, 0 1, 0.5 0.5 ] }
      texCoordIndex [ 4 1 2 3 -1 ]
      normal Normal { vector [ 0 0 1, 0 0 -1 ] } normalPerVertex FALSE normalIndex [ 1 ]
      color Color { color [ 1 0 0, 0 1 0 ] } colorPerVertex FALSE"""
    m = read_vrml(wrl(tmp_path, "Shape { geometry %s }" % (QUAD % attrs)))
    np.testing.assert_array_equal(m.uvs[m.faces], [[[0.5, 0.5], [1, 0], [1, 1]], [[0.5, 0.5], [1, 1], [0, 1]]])
    np.testing.assert_array_equal(m.normals, np.tile([0, 0, -1.0], (4, 1)))
    np.testing.assert_array_equal(m.colors, np.tile([1, 0, 0.0], (4, 1)))


def test_materials_textures_and_use(tmp_path):
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "tex.png")
    body = f"""
    DEF Left Transform {{ translation -2 0 0 children DEF Part Shape {{
      appearance Appearance {{
        material DEF Red Material {{ diffuseColor 1 0 0 specularColor 0.5 0.5 0.5
                                      emissiveColor 0 0 0.1 shininess 0.25 transparency 0.2
                                      ambientIntensity 0.5 }}
        texture ImageTexture {{ url [ "missing.png" "tex.png" ] }} }}
      geometry DEF G {QUAD % ""} }} }}
    Transform {{ translation 2 0 0 children USE Part }}
    Shape {{ geometry Sphere {{ }} }}
    """
    m = read_vrml(wrl(tmp_path, body))
    assert m.group_names == ["Part", "Part", "shape2"]  # the Sphere tessellated, as a browser draws it
    ball = m.vertices[m.faces[m.face_groups == 2]].reshape(-1, 3)
    np.testing.assert_allclose(np.linalg.norm(ball, axis=1), 1.0)  # radius 1 by default
    assert (m.face_groups < 2).sum() == 4
    mat = m.materials[0]
    # VRML colours are display values: durer holds linear light
    assert mat.name == "Red" and mat.kd == (1.0, 0.0, 0.0) and mat.ka == (0.5, 0.0, 0.0)
    np.testing.assert_allclose(mat.ks, lin([0.5] * 3))
    np.testing.assert_allclose(mat.ke, lin([0, 0, 0.1]))
    assert mat.ns == 32.0 and mat.opacity == pytest.approx(0.8)
    assert mat.diffuse_map == str(tmp_path / "tex.png") and mat.diffuse_image.shape == (2, 2, 3)
    np.testing.assert_array_equal(m.vertices[:4, 0], [-2, -1, -1, -2])
    np.testing.assert_array_equal(m.vertices[4:8, 0], [2, 3, 3, 2])


def test_missing_texture_warns(tmp_path):
    body = f'Shape {{ appearance Appearance {{ texture ImageTexture {{ url "no.png" }} }} geometry {QUAD % ""} }}'
    with pytest.warns(DurerWarning, match="no.png"):
        m = read_vrml(wrl(tmp_path, body))
    assert m.materials[0].diffuse_image is None


@pytest.mark.parametrize(
    "body, line, words",
    [
        (
            "Shape {\n geometry IndexedFaceSet {\n coord Coordinate { point [ 0 0 0 ] }\n coordIndex [ 0 0 5 -1 ] } }",
            3,
            "coordIndex refers to point 5",
        ),
        (
            "Shape { geometry\n IndexedFaceSet { coord Coordinate { point [ 0 0 0 1 0 0 0 1 0 ] }\n"
            " coordIndex [ 0 1 2 -1 ] normal Normal { vector [ 0 0 1 ] } normalIndex [ 0 0 ] } }",
            3,
            "normalIndex has 2 entries for 3",
        ),
        ("Shape { geometry IndexedFaceSet {\n coord Coordinate {\n point [ 0 0 0 1 ] } } }", 3, "not a multiple of 3"),
        ("Transform {\n translation 1 2 children [ ] }", 2, "translation needs 3"),
    ],
)
def test_bad_geometry_names_the_node_line(tmp_path, body, line, words):
    with pytest.raises(MeshFormatError, match=words) as e:
        read_vrml(wrl(tmp_path, body))
    assert e.value.line == line


def test_no_faces_at_all(tmp_path):
    with pytest.raises(MeshFormatError, match="no geometry with faces"):
        read_vrml(wrl(tmp_path, "WorldInfo { }"))
    with pytest.warns(DurerWarning, match="Text x1"), pytest.raises(MeshFormatError, match="no geometry with faces"):
        read_vrml(wrl(tmp_path, 'Shape { geometry Text { string "hi" } }'))


@pytest.mark.parametrize(
    "body,area,volume",
    [
        ("Box { size 1 2 3 }", 2 * (2 + 6 + 3), 6.0),
        ("Cylinder { radius 1 height 2 top FALSE bottom FALSE }", None, None),
    ],
)
def test_primitives_are_meshes(tmp_path, body, area, volume):
    m = read_vrml(wrl(tmp_path, f"Shape {{ geometry {body} }}"))
    tri = m.vertices[m.faces]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    if area is not None:
        assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(area)
        assert np.einsum("ij,ij->", tri[:, 0], cross) / 6 == pytest.approx(volume)  # outward faces
    else:  # the side alone: an open tube, its side area 2 pi r h within the tessellation's error
        assert 0.5 * np.linalg.norm(cross, axis=1).sum() == pytest.approx(4 * np.pi, rel=0.01)
        assert np.abs(tri[..., 1]).max() == pytest.approx(1.0)


def test_write_read_keeps_groups_and_materials(tmp_path):
    mesh = grouped_cube()
    write_vrml(mesh, tmp_path / "c.wrl")
    back = read_vrml(tmp_path / "c.wrl")
    assert back.group_names == ["front", "back"]
    for g in (0, 1):
        np.testing.assert_array_equal(soup(back)[back.face_groups == g], soup(mesh)[mesh.face_groups == g])
        a, b = back.materials[g], mesh.materials[g]
        for got, want in ((a.kd, b.kd), (a.ks, b.ks), (a.ke, b.ke)):  # sRGB in the file, linear here
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
        assert a.opacity == b.opacity
        assert a.ns == pytest.approx(max(b.ns, 1.0))  # the exponent is read as at least 1

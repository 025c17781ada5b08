"""OBJ reading: every index form, relative indices, polygons, groups, colours, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from durer.errors import DurerWarning, MeshFormatError
from durer.io import read_obj, write_obj
from tests.io.conftest import grouped_cube, soup

SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"


def obj(tmp_path, text, name="m.obj"):
    p = tmp_path / name
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return p


@pytest.mark.parametrize(
    "faces",
    [
        "f 1 2 3\nf 1 3 4\n",
        "f 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
        "f 1//1 2//1 3//1\nf 1//1 3//1 4//1\n",
        "f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n",
        "f -4 -3 -2\nf -4 -2 -1\n",
        "f 1 2 3 4\n",
        "f 1/1 2/2 3/3 4/4\n",
    ],
)
def test_index_forms_give_the_same_triangles(tmp_path, faces):
    text = SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n" + faces
    m = read_obj(obj(tmp_path, text))
    want = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    np.testing.assert_array_equal(soup(m).reshape(-1, 3), want)
    if "/" in faces.split("//")[0] and "//" not in faces:
        np.testing.assert_array_equal(m.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]])
    if "//" in faces or faces.count("/") == 12:
        np.testing.assert_array_equal(m.normals, np.tile([0.0, 0.0, 1.0], (4, 1)))


def test_relative_indices_count_back_from_where_they_stand(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nv 6 5 5\nv 5 6 5\nf -3 -2 -1\n"
    m = read_obj(obj(tmp_path, text))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [3, 4, 5]])


def test_uv_seams_split_vertices(tmp_path):
    # position 1 has two texture coordinates: it becomes two vertices
    text = SQUARE + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nf 1/1 2/2 3/3\nf 1/5 3/3 4/4\n"
    m = read_obj(obj(tmp_path, text))
    assert m.n_vertices == 5
    np.testing.assert_array_equal(m.uvs[m.faces], [[[0, 0], [1, 0], [1, 1]], [[0.5, 0.5], [1, 1], [0, 1]]])
    np.testing.assert_array_equal(soup(m)[:, :, :2], [[[0, 0], [1, 0], [1, 1]], [[0, 0], [1, 1], [0, 1]]])


def test_non_convex_pentagon_is_ear_clipped(tmp_path):
    # an arrow-head: corner 4 (1-based) is reflex, a fan from corner 1 would leave the outline
    text = "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 2 1 0\nv 0 4 0\nf 1 2 3 4 5\n"
    m = read_obj(obj(tmp_path, text))
    c = soup(m)
    areas = 0.5 * np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])[:, 2]
    assert m.n_faces == 3
    assert np.all(areas > 0)  # the polygon's winding, no folded triangle
    assert areas.sum() == pytest.approx(16 - 0.5 * 4 * 3)  # square minus the notch


def test_groups_and_materials(tmp_path):
    (tmp_path / "m.mtl").write_text("newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n")
    text = (
        "mtllib m.mtl\n" + SQUARE + "v 0 0 1\n"
        "g top\nusemtl red\nf 1 2 3\nusemtl blue\nf 1 3 4\ng side\nf 1 2 5\n"
        "g top\nusemtl red\nf 2 3 5\n"
    )
    m = read_obj(obj(tmp_path, text))
    assert m.group_names == ["top", "top", "side"]
    assert [mat.name for mat in m.materials] == ["red", "blue", "blue"]
    np.testing.assert_array_equal(m.face_groups, [0, 1, 2, 0])
    assert m.materials[0].kd == (1.0, 0.0, 0.0)


def test_vertex_colours(tmp_path):
    text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n"
    m = read_obj(obj(tmp_path, text))
    np.testing.assert_array_equal(m.colors, np.eye(3))


def test_comments_blank_lines_crlf_and_indentation(tmp_path):
    text = "# a comment\r\n\r\n  v 0 0 0 # inline\r\nv 1 0 0\r\n\tv 0 1 0\r\nf 1 2 3 # done\r\n"
    m = read_obj(obj(tmp_path, text))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])
    np.testing.assert_array_equal(m.vertices[1], [1, 0, 0])


def test_unused_vertices_are_kept(tmp_path):
    m = read_obj(obj(tmp_path, SQUARE + "v 9 9 9\nf 1 2 3\n"))
    assert m.n_vertices == 5 and m.n_faces == 1


def test_write_then_read_is_exact_with_groups(tmp_path):
    mesh = grouped_cube()
    write_obj(mesh, tmp_path / "c.obj")
    back = read_obj(tmp_path / "c.obj")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_array_equal(back.face_groups, mesh.face_groups)
    assert back.group_names == ["front", "back"]
    for a, b in zip(back.materials, mesh.materials):
        assert (a.name, a.kd, a.ks, a.ke, a.ns, a.opacity) == (b.name, b.kd, b.ks, b.ke, b.ns, b.opacity)


def test_written_floats_round_trip_bit_for_bit(tmp_path):
    rng = np.random.default_rng(7)
    v = rng.normal(size=(50, 3)) * 10.0 ** rng.integers(-12, 12, size=(50, 1))
    from durer.geometry.mesh import TriangleMesh

    mesh = TriangleMesh(v, rng.integers(0, 50, size=(40, 3)))
    write_obj(mesh, tmp_path / "r.obj")
    np.testing.assert_array_equal(read_obj(tmp_path / "r.obj").vertices, v)


# --- bad input: the error names the file, the line and what is wrong -------------------------


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("v 0 0 0\nv 1 x 0\nv 0 1 0\nf 1 2 3\n", 2, "'x'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", 4, "index 9 out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", 4, "index 0"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", 4, "index -4 out of range"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n", 5, "at least 3"),
        ("v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n", 2, "got 2 numbers"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n", 5, "texture coordinate index 2"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", 4, "'a'"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nvn 0 0\n", 5, "'vn' needs x y z"),
        ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n", 4, "99999999999999999999999"),
    ],
)
def test_malformed_lines_are_named(tmp_path, text, line, words):
    p = obj(tmp_path, text)
    with pytest.raises(MeshFormatError) as e:
        read_obj(p)
    assert e.value.line == line
    assert words in str(e.value)
    assert str(p) in str(e.value) and f":{line}:" in str(e.value)


def test_latin1_names_and_comments_are_read_with_a_warning_naming_the_line(tmp_path):
    p = obj(
        tmp_path,
        b"# export\xe9 par Ma\xeetre\nv 0 0 0\nv 1 0 0\ng caf\xe9 cr\xe8me\n"
        b"v 0 1 0\ng \xc3\xa9t\xc3\xa9\nf 1 2 3\ng caf\xe9 cr\xe8me\nf 1 3 2\n",
    )
    with pytest.warns(
        DurerWarning,
        match=r"m.obj:1: text that is not UTF-8 read as Latin-1 "
        r"\(3 lines\)",
    ) as record:
        m = read_obj(p)
    assert len(record) == 1 and str(p) in str(record[0].message)
    assert m.group_names == ["\u00e9t\u00e9", "caf\u00e9 cr\u00e8me"]  # UTF-8 lines stay UTF-8
    assert m.n_faces == 2


def test_binary_bytes_are_still_refused(tmp_path):
    p = obj(tmp_path, b"v 0 0 0\nv 1 0 0\nv 0 \x00\xff\xfe 0\nf 1 2 3\n")
    with pytest.raises(MeshFormatError, match="0xff") as e:
        read_obj(p)
    assert e.value.line == 3


@pytest.mark.parametrize(
    "content, words",
    [
        (b"", "empty"),
        (b"  \n\n", "empty"),
        (b"hello world\nthis is text\n", "not an OBJ"),
    ],
)
def test_not_a_mesh(tmp_path, content, words):
    with pytest.raises(MeshFormatError, match=words):
        read_obj(obj(tmp_path, content))


def test_missing_file_is_a_mesh_format_error(tmp_path):
    with pytest.raises(MeshFormatError, match="no such file") as e:
        read_obj(tmp_path / "nope.obj")
    assert isinstance(e.value, ValueError) and e.value.path == str(tmp_path / "nope.obj")


def test_missing_mtl_and_texture_warn_but_load(tmp_path):
    p = obj(tmp_path, "mtllib gone.mtl\n" + SQUARE + "usemtl x\nf 1 2 3\n")
    with pytest.warns(DurerWarning, match="gone.mtl"):
        m = read_obj(p)
    assert m.n_faces == 1 and m.materials[0].name == "x"
    (tmp_path / "t.mtl").write_text("newmtl x\nKd 1 1 1\nmap_Kd missing.png\n")
    p = obj(tmp_path, "mtllib t.mtl\n" + SQUARE + "usemtl x\nf 1 2 3\n", "t.obj")
    with pytest.warns(DurerWarning, match="missing.png"):
        m = read_obj(p)
    assert m.materials[0].diffuse_map == str(tmp_path / "missing.png")
    assert m.materials[0].diffuse_image is None


def test_unknown_statements_warn(tmp_path):
    with pytest.warns(DurerWarning, match="unknown OBJ statement 'xyz'"):
        m = read_obj(obj(tmp_path, SQUARE + "xyz 1 2\nf 1 2 3\n"))
    assert m.n_faces == 1


def test_clean_file_gives_no_warning(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_obj(obj(tmp_path, "o thing\ns off\n" + SQUARE + "l 1 2\nf 1 2 3\n"))


def test_non_finite_positions_are_refused(tmp_path):
    with pytest.raises(MeshFormatError, match="finite") as e:
        read_obj(obj(tmp_path, "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n"))
    assert e.value.line == 2

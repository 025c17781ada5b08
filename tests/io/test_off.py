"""OFF and its variants: header forms, colours, normals, polygons, comments, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io import detect_format, load, read_off, write_off
from tests.io.conftest import cube, soup


def off(tmp_path, text):
    p = tmp_path / "m.off"
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return p


def test_plain_off_with_comments_and_polygons(tmp_path):
    text = (
        "OFF # a square and a triangle\n# vertex count line next\n5 2 0\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0 # fourth\n\n0.5 0.5 1\n4 0 1 2 3\n3 0 1 4\n"
    )
    m = read_off(off(tmp_path, text))
    assert (m.n_vertices, m.n_faces) == (5, 3)
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3], [0, 1, 4]])


def test_counts_on_the_header_line_and_no_keyword(tmp_path):
    a = read_off(off(tmp_path, "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    b = read_off(off(tmp_path, "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


def test_coff_colours_integer_and_float(tmp_path):
    text = "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n"
    ints = read_off(off(tmp_path, text))
    np.testing.assert_array_equal(ints.colors, np.hstack((np.eye(3), np.ones((3, 1)))))
    faced = read_off(off(tmp_path, text.replace("3 0 1 2\n", "3 0 1 2 10 20 30\n")))
    np.testing.assert_allclose(faced.colors, np.tile([10 / 255, 20 / 255, 30 / 255, 1], (3, 1)))
    floats = read_off(off(tmp_path, "COFF\n3 1 0\n0 0 0 1 0 0\n1 0 0 0 1 0\n0 1 0 0 0 1\n3 0 1 2\n"))
    np.testing.assert_array_equal(floats.colors, np.eye(3))


def test_stcnoff_columns(tmp_path):
    text = (
        "STCNOFF\n3 1 0\n"
        "0 0 0  0 0 1  1 0 0 1  0.1 0.2\n"
        "1 0 0  0 0 1  0 1 0 1  0.3 0.4\n"
        "0 1 0  0 0 1  0 0 1 1  0.5 0.6\n3 0 1 2\n"
    )
    m = read_off(off(tmp_path, text))
    np.testing.assert_array_equal(m.normals, np.tile([0, 0, 1.0], (3, 1)))
    np.testing.assert_array_equal(m.uvs, [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    np.testing.assert_array_equal(m.colors[:, :3], np.eye(3))


def test_round_trip_exact(tmp_path):
    rng = np.random.default_rng(3)
    mesh = TriangleMesh(
        rng.normal(size=(30, 3)),
        rng.integers(0, 30, (20, 3)),
        normals=rng.normal(size=(30, 3)),
        colors=rng.random((30, 3)),
        uvs=rng.random((30, 2)),
    )
    write_off(mesh, tmp_path / "r.off")
    back = read_off(tmp_path / "r.off")
    for f in ("vertices", "faces", "normals", "colors", "uvs"):
        np.testing.assert_array_equal(getattr(back, f), getattr(mesh, f))
    write_off(cube(), tmp_path / "c.off")
    np.testing.assert_array_equal(soup(read_off(tmp_path / "c.off")), soup(cube()))


@pytest.mark.parametrize(
    "text, line, words",
    [
        ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", 4, "needs 3 numbers"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", 6, "out of range"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 y 0\n3 0 1 2\n", 5, "'y'"),
        ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 6, "n >= 3"),
        ("OFF\nthree 1 0\n", 2, "nvertices"),
        ("4OFF\n3 1 0\n", 1, "not supported"),
    ],
)
def test_bad_lines_are_named(tmp_path, text, line, words):
    with pytest.raises(MeshFormatError, match=words) as e:
        read_off(off(tmp_path, text))
    assert e.value.line == line


def test_file_ending_early(tmp_path):
    with pytest.raises(MeshFormatError, match="promises 4 vertices and 2 faces"):
        read_off(off(tmp_path, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))


@pytest.mark.parametrize(
    "content", [b"", b"# only a comment\n", b"ply\nformat ascii 1.0\n", b"\x89PNG\r\n\x1a\n\x00\x00"]
)
def test_not_an_off_file(tmp_path, content):
    with pytest.raises(MeshFormatError):
        read_off(off(tmp_path, content))


# --- colours, headers and wrappers as files in the wild write them ---------------------------

SQUARE = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n"


def face_colour(mesh, f):
    """The colour of face ``f``: its three corners must agree, as a face has one colour."""
    c = mesh.colors[mesh.faces[f]]
    np.testing.assert_array_equal(c, np.broadcast_to(c[0], c.shape))
    return c[0]


def test_per_face_colours_present_on_some_lines_and_missing_on_others(tmp_path):
    text = (
        "OFF\n5 4 0\n" + SQUARE + "0.5 0.5 1\n"
        "3 0 1 4 255 0 0\n"  # 0..255 integers
        "3 1 2 4\n"  # no colour
        "3 2 3 4 0 0.5 1\n"  # floats in 0..1
        "3 3 0 4 0 255 0 255\n"
    )  # rgba integers
    m = read_off(off(tmp_path, text))
    assert m.n_faces == 4 and m.colors.shape[1] == 4
    np.testing.assert_array_equal(face_colour(m, 0), [1, 0, 0, 1])
    np.testing.assert_array_equal(face_colour(m, 1), [0.666, 0.666, 0.666, 1])  # geomview grey
    np.testing.assert_array_equal(face_colour(m, 2), [0, 0.5, 1, 1])
    np.testing.assert_array_equal(face_colour(m, 3), [0, 1, 0, 1])
    # the shape is the file's: the same triangles as a reading without any colour
    plain = read_off(off(tmp_path, "OFF\n5 4 0\n" + SQUARE + "0.5 0.5 1\n3 0 1 4\n3 1 2 4\n3 2 3 4\n3 3 0 4\n"))
    np.testing.assert_array_equal(soup(m), soup(plain))
    assert m.welded.n_vertices == 5 and m.euler_characteristic == plain.euler_characteristic


def test_faces_of_one_colour_share_their_vertices(tmp_path):
    # a quad of two triangles, both blue: its shared edge's vertices are not split
    m = read_off(off(tmp_path, "OFF\n4 1 0\n" + SQUARE + "4 0 1 2 3 0 0 255\n"))
    assert m.n_vertices == 4 and m.n_faces == 2
    np.testing.assert_array_equal(m.colors, np.tile([0.0, 0.0, 1.0], (4, 1)))


def test_face_colours_over_vertex_colours(tmp_path):
    text = "COFF\n4 2 0\n0 0 0 1 1 0\n1 0 0 1 1 0\n1 1 0 1 1 0\n0 1 0 1 1 0\n3 0 1 2 1 0 0\n3 0 2 3\n"
    m = read_off(off(tmp_path, text))
    np.testing.assert_array_equal(face_colour(m, 0), [1, 0, 0])
    np.testing.assert_array_equal(face_colour(m, 1), [1, 1, 0])  # the vertices' own colour
    assert m.n_vertices == 6  # vertices 0 and 2 split once: red for face 0, yellow for face 1


def test_integer_colour_files_are_0_to_255_throughout(tmp_path):
    # in a file of whole-number colours, '0 0 1' is 1/255 blue, not full blue
    m = read_off(off(tmp_path, "OFF\n4 2 0\n" + SQUARE + "3 0 1 2 0 0 1\n3 0 2 3 0 128 255\n"))
    np.testing.assert_allclose(face_colour(m, 0), [0, 0, 1 / 255])
    np.testing.assert_allclose(face_colour(m, 1), [0, 128 / 255, 1])
    f = read_off(off(tmp_path, "OFF\n4 2 0\n" + SQUARE + "3 0 1 2 0 0 1\n3 0 2 3 0 0.5 1\n"))
    np.testing.assert_array_equal(face_colour(f, 0), [0, 0, 1])


def test_per_face_colours_are_what_renders(tmp_path):
    from durer import render
    from durer.scene.camera import Camera
    from durer.scene.material import Material

    m = read_off(off(tmp_path, "OFF\n4 2 0\n-1 -1 0\n1 -1 0\n1 1 0\n-1 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n"))
    cam = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=60.0)
    fb = render(m, camera=cam, material=Material(color=(1, 1, 1)), width=32, height=32, shading="unlit")
    rgb = fb.color[..., :3]
    # face 0 is below the diagonal from (-1, -1) to (1, 1), face 1 above it (row 0: the top)
    np.testing.assert_allclose(rgb[24, 20], [1, 0, 0], atol=1e-6)
    np.testing.assert_allclose(rgb[8, 12], [0, 1, 0], atol=1e-6)


def test_colormap_indices_and_alpha_warn(tmp_path):
    with pytest.warns(DurerWarning, match=r"m.off:6: face colours of 1 number \(a colormap"):
        m = read_off(off(tmp_path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 7\n"))
    assert m.colors is None
    with pytest.warns(DurerWarning, match="1 colour with alpha below 1"):
        m = read_off(off(tmp_path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 1 0 0 0.5\n"))
    np.testing.assert_array_equal(face_colour(m, 0), [1, 0, 0, 0.5])  # kept, drawn opaque
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # opaque alpha is nothing to mention
        read_off(off(tmp_path, "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0 255\n"))


def test_counts_glued_to_the_keyword_as_modelnet_writes(tmp_path):
    cube_text = (
        "OFF8 6 12\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
        "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n"
    )
    m = read_off(off(tmp_path, cube_text))
    assert (m.n_vertices, m.n_faces, m.is_closed) == (8, 12, True)
    assert m.volume == pytest.approx(1.0)
    p = tmp_path / "modelnet.dat"  # no extension to go by: the content tells
    p.write_text(cube_text)
    assert detect_format(p) == "off"


def test_geomview_appearance_wrapper_is_stripped(tmp_path):
    text = "{ appearance { +edge\n  material { diffuse 1 0 0 } }\nOFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n}\n"
    with pytest.warns(DurerWarning, match=r"m.off:1: geomview appearance ignored"):
        m = read_off(off(tmp_path, text))
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])
    (tmp_path / "wrapped.dat").write_text(text)
    assert detect_format(tmp_path / "wrapped.dat") == "off"  # the wrapper tells the format
    bare = "appearance { shading flat }\nOFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"
    with pytest.warns(DurerWarning), pytest.raises(MeshFormatError, match="out of range") as e:
        read_off(off(tmp_path, bare))
    assert e.value.line == 6  # line numbers are the file's, the wrapper blanked in place
    for bad, words in [
        ("{ OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "not closed"),
        ("appearance { { }\nOFF\n3 1 0\n", "not closed"),
    ]:
        with pytest.raises(MeshFormatError, match=words):
            read_off(off(tmp_path, bad))


def test_latin1_comments_do_not_refuse_the_file(tmp_path):
    m = read_off(off(tmp_path, b"OFF # mod\xe8le export\xe9\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    assert m.n_faces == 1


# --- winding: load() turns an inside-out closed mesh the right way out -----------------------

INWARD_CUBE = (
    "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 1 2 3\n4 7 6 5 4\n4 4 5 1 0\n4 6 7 3 2\n4 5 6 2 1\n4 3 7 4 0\n"
)


def test_an_inward_wound_cube_loads_outward(tmp_path):
    p = off(tmp_path, INWARD_CUBE)
    raw = read_off(p)
    assert raw.volume == pytest.approx(-1.0)  # the file as written
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the fix is quiet
        m = load(p)
    assert m.volume == pytest.approx(1.0) and m.is_closed and m.is_manifold
    assert sorted(map(sorted, m.faces.tolist())) == sorted(map(sorted, raw.faces.tolist()))
    kept = load(p, orient=False)
    np.testing.assert_array_equal(kept.faces, raw.faces)


def test_an_open_inward_mesh_is_left_as_written(tmp_path):
    text = INWARD_CUBE.replace("8 6 0", "8 5 0").rsplit("4 3 7 4 0\n", 1)[0]  # no -x side
    p = off(tmp_path, text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = load(p)
    assert not m.is_closed
    np.testing.assert_array_equal(m.faces, read_off(p).faces)

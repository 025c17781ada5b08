"""OFF and its variants: header forms, colours, normals, polygons, comments, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io import read_off, write_off
from tests.io.conftest import cube, soup


def off(tmp_path, text):
    p = tmp_path / "m.off"
    p.write_bytes(text.encode() if isinstance(text, str) else text)
    return p


def test_plain_off_with_comments_and_polygons(tmp_path):
    text = ("OFF # a square and a triangle\n# vertex count line next\n5 2 0\n"
            "0 0 0\n1 0 0\n1 1 0\n0 1 0 # fourth\n\n0.5 0.5 1\n4 0 1 2 3\n3 0 1 4\n")
    m = read_off(off(tmp_path, text))
    assert (m.n_vertices, m.n_faces) == (5, 3)
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 2, 3], [0, 1, 4]])


def test_counts_on_the_header_line_and_no_keyword(tmp_path):
    a = read_off(off(tmp_path, "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    b = read_off(off(tmp_path, "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.faces, b.faces)


def test_coff_colours_integer_and_float(tmp_path):
    ints = read_off(off(tmp_path, "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                  "0 1 0 0 0 255 255\n3 0 1 2 10 20 30\n"))
    np.testing.assert_array_equal(ints.colors, np.hstack((np.eye(3), np.ones((3, 1)))))
    floats = read_off(off(tmp_path, "COFF\n3 1 0\n0 0 0 1 0 0\n1 0 0 0 1 0\n0 1 0 0 0 1\n"
                                    "3 0 1 2\n"))
    np.testing.assert_array_equal(floats.colors, np.eye(3))


def test_stcnoff_columns(tmp_path):
    text = ("STCNOFF\n3 1 0\n" "0 0 0  0 0 1  1 0 0 1  0.1 0.2\n" "1 0 0  0 0 1  0 1 0 1  0.3 0.4\n"
            "0 1 0  0 0 1  0 0 1 1  0.5 0.6\n3 0 1 2\n")
    m = read_off(off(tmp_path, text))
    np.testing.assert_array_equal(m.normals, np.tile([0, 0, 1.0], (3, 1)))
    np.testing.assert_array_equal(m.uvs, [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]])
    np.testing.assert_array_equal(m.colors[:, :3], np.eye(3))


def test_round_trip_exact(tmp_path):
    rng = np.random.default_rng(3)
    mesh = TriangleMesh(rng.normal(size=(30, 3)), rng.integers(0, 30, (20, 3)),
                        normals=rng.normal(size=(30, 3)), colors=rng.random((30, 3)),
                        uvs=rng.random((30, 2)))
    write_off(mesh, tmp_path / "r.off")
    back = read_off(tmp_path / "r.off")
    for f in ("vertices", "faces", "normals", "colors", "uvs"):
        np.testing.assert_array_equal(getattr(back, f), getattr(mesh, f))
    write_off(cube(), tmp_path / "c.off")
    np.testing.assert_array_equal(soup(read_off(tmp_path / "c.off")), soup(cube()))


@pytest.mark.parametrize("text, line, words", [
    ("OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n", 4, "needs 3 numbers"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", 6, "out of range"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 y 0\n3 0 1 2\n", 5, "'y'"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 6, "n >= 3"),
    ("OFF\nthree 1 0\n", 2, "nvertices"),
    ("4OFF\n3 1 0\n", 1, "not supported"),
])
def test_bad_lines_are_named(tmp_path, text, line, words):
    with pytest.raises(MeshFormatError, match=words) as e:
        read_off(off(tmp_path, text))
    assert e.value.line == line


def test_file_ending_early(tmp_path):
    with pytest.raises(MeshFormatError, match="promises 4 vertices and 2 faces"):
        read_off(off(tmp_path, "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"))


@pytest.mark.parametrize("content", [b"", b"# only a comment\n", b"ply\nformat ascii 1.0\n",
                                     b"\x89PNG\r\n\x1a\n\x00\x00"])
def test_not_an_off_file(tmp_path, content):
    with pytest.raises(MeshFormatError):
        read_off(off(tmp_path, content))

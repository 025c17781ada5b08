"""STL: ASCII and binary told apart by content, welding, float32 precision, bad input."""

from __future__ import annotations

import struct

import numpy as np
import pytest
import trimesh

from durer.errors import MeshFormatError
from durer.io import read_stl, write_stl
from durer.io.stl import weld
from tests.io.conftest import DATA, cube, soup

ASCII = """solid tri
facet normal 0 0 1
  outer loop
    vertex 0 0 0
    vertex 1 0 0
    vertex 0 1 0
  endloop
endfacet
facet normal 0 0 1
  outer loop
    vertex 1 0 0
    vertex 1 1 0
    vertex 0 1 0
  endloop
endfacet
endsolid tri
"""


BINARY_HEADER = b"binary".ljust(80)


def _binary(tris, header=BINARY_HEADER):
    out = [header, struct.pack("<I", len(tris))]
    for t in tris:
        out.append(struct.pack("<3f", 0, 0, 0) + struct.pack("<9f", *np.ravel(t)) + b"\0\0")
    return b"".join(out)


def test_ascii_welds_shared_corners(tmp_path):
    (tmp_path / "a.stl").write_text(ASCII)
    m = read_stl(tmp_path / "a.stl")
    assert (m.n_vertices, m.n_faces, m.name) == (4, 2, "tri")
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [1, 3, 2]])  # first-use order


def test_binary_that_starts_with_solid(tmp_path):
    tris = [[[0, 0, 0], [1, 0, 0], [0, 1, 0]]]
    (tmp_path / "b.stl").write_bytes(_binary(tris, b"solid but binary".ljust(80)))
    m = read_stl(tmp_path / "b.stl")
    np.testing.assert_array_equal(soup(m), tris)


def test_binary_matches_trimesh(tmp_path):
    t = trimesh.load(str(DATA / "teapot.obj"), process=False)
    t.export(str(tmp_path / "teapot.stl"))
    m = read_stl(tmp_path / "teapot.stl")
    back = trimesh.load(str(tmp_path / "teapot.stl"), process=False)
    np.testing.assert_array_equal(soup(m), back.vertices[back.faces])
    assert m.n_vertices == len(np.unique(back.vertices[back.faces].reshape(-1, 3), axis=0))


def test_weld_is_exact_and_keeps_first_use_order():
    p = np.array([[1, 2, 3], [0, 0, 0], [1, 2, 3], [-0.0, 0, 0], [1, 2, 3 + 1e-15]])
    u, inv = weld(p)
    np.testing.assert_array_equal(u, [[1, 2, 3], [0, 0, 0], [1, 2, 3 + 1e-15]])
    np.testing.assert_array_equal(inv, [0, 1, 0, 1, 2])
    np.testing.assert_array_equal(u[inv], p)


@pytest.mark.parametrize("ascii", [False, True])
def test_write_read(tmp_path, ascii):
    mesh = cube(name="box")
    write_stl(mesh, tmp_path / "c.stl", ascii=ascii)
    data = (tmp_path / "c.stl").read_bytes()
    assert data.startswith(b"solid box") == ascii
    if not ascii:
        assert len(data) == 84 + 50 * 12
        normals = np.frombuffer(data, np.dtype([("n", "<f4", 3), ("v", "<f4", 9), ("a", "<u2")]), 12, 84)["n"]
        c = soup(mesh)
        want = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
        np.testing.assert_allclose(normals, want / np.linalg.norm(want, axis=1)[:, None])
    back = read_stl(tmp_path / "c.stl")
    np.testing.assert_array_equal(soup(back), soup(mesh))
    assert back.n_vertices == 8


def test_truncated_binary_names_the_offset(tmp_path):
    data = _binary([np.eye(3)] * 3)
    (tmp_path / "t.stl").write_bytes(data[:-20])
    with pytest.raises(MeshFormatError, match="truncated: 3 triangles need 234 bytes") as e:
        read_stl(tmp_path / "t.stl")
    assert e.value.offset == len(data) - 20


def test_short_file(tmp_path):
    (tmp_path / "s.stl").write_bytes(b"\x00" * 40)
    with pytest.raises(MeshFormatError, match="too short") as e:
        read_stl(tmp_path / "s.stl")
    assert e.value.offset == 40


@pytest.mark.parametrize(
    "old, new, line, words",
    [
        ("vertex 1 1 0", "vertex 1 q 0", 12, "'q'"),
        ("  endloop\nendfacet\nendsolid", "endfacet\nendsolid", 14, "endloop"),
        (
            "    vertex 0 1 0\n  endloop\nendfacet\nendsolid",
            "    vertex 0 1 0\n    vertex 0 1 0\n  endloop\nendfacet\nendsolid",
            14,
            "endloop",
        ),
        ("endfacet\nendsolid", "endfacet\ngarbage\nendsolid", 16, "'facet' or 'endsolid'"),
    ],
)
def test_bad_ascii_names_the_line(tmp_path, old, new, line, words):
    assert old in ASCII
    (tmp_path / "x.stl").write_text(ASCII.replace(old, new))
    with pytest.raises(MeshFormatError, match=words) as e:
        read_stl(tmp_path / "x.stl")
    assert e.value.line == line


def test_ascii_without_endsolid(tmp_path):
    (tmp_path / "e.stl").write_text(ASCII.replace("endsolid tri\n", ""))
    with pytest.raises(MeshFormatError, match="endsolid"):
        read_stl(tmp_path / "e.stl")


def test_empty(tmp_path):
    (tmp_path / "z.stl").write_bytes(b"")
    with pytest.raises(MeshFormatError, match="empty"):
        read_stl(tmp_path / "z.stl")


def test_ascii_with_a_non_utf8_byte_names_its_line(tmp_path):
    (tmp_path / "u.stl").write_bytes(ASCII.replace("endloop", "endl\xe9op", 2).encode("latin-1"))
    with pytest.raises(MeshFormatError, match="0xe9") as e:
        read_stl(tmp_path / "u.stl")
    assert e.value.line == 7

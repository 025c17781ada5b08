"""PLY: every scalar type and byte order, lists of any size, strips, skipped extras, bad input.

Files are built here by hand from the PLY specification (header text + numpy records), so
the reader is checked against the format, not against durer's own writer.
"""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import MeshFormatError
from durer.io import read_ply, write_ply
from durer.io.ply.read import decode_tristrips
from tests.io.conftest import DATA, cube, soup

TYPES = {
    "char": "i1",
    "uchar": "u1",
    "short": "i2",
    "ushort": "u2",
    "int": "i4",
    "uint": "u4",
    "float": "f4",
    "double": "f8",
    "int8": "i1",
    "uint8": "u1",
    "int16": "i2",
    "uint16": "u2",
    "int32": "i4",
    "uint32": "u4",
    "float32": "f4",
    "float64": "f8",
}
ORDERS = {"ascii": "<", "binary_little_endian": "<", "binary_big_endian": ">"}


def ply_file(path, fmt, elements):
    """Write a PLY: elements = [(name, [(prop, type) | (prop, 'list', count t, item t)], rows)]
    with rows a list of tuples (lists given as Python lists)."""
    head = ["ply", f"format {fmt} 1.0", "comment built by the test"]
    body = []
    o = ORDERS[fmt]
    for name, props, rows in elements:
        head.append(f"element {name} {len(rows)}")
        for p in props:
            head.append(f"property list {p[2]} {p[3]} {p[0]}" if p[1] == "list" else f"property {p[1]} {p[0]}")
        for row in rows:
            if fmt == "ascii":
                body.append(
                    (
                        " ".join(
                            " ".join(map(str, [len(v)] + list(v))) if p[1] == "list" else repr(v)
                            for p, v in zip(props, row)
                        )
                        + "\n"
                    ).encode()
                )
                continue
            for p, v in zip(props, row):
                if p[1] == "list":
                    body.append(np.array([len(v)], o + TYPES[p[2]]).tobytes())
                    body.append(np.array(v, o + TYPES[p[3]]).tobytes())
                else:
                    body.append(np.array([v], o + TYPES[p[1]]).tobytes())
    path.write_bytes(("\n".join(head) + "\nend_header\n").encode() + b"".join(body))
    return path


XYZ = [("x", "float"), ("y", "float"), ("z", "float")]
TRI_V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 1.0, 0.0)]
FACES = [("vertex_indices", "list", "uchar", "int")]


@pytest.mark.parametrize("fmt", list(ORDERS))
@pytest.mark.parametrize("t", list(TYPES))
def test_every_scalar_type_and_format(tmp_path, fmt, t):
    values = [(1, 2, 3), (4, 5, 6), (7, 8, 100)]
    props = [("x", t), ("y", t), ("z", t)]
    p = ply_file(tmp_path / "t.ply", fmt, [("vertex", props, values), ("face", FACES, [([0, 1, 2],)])])
    m = read_ply(p)
    np.testing.assert_array_equal(m.vertices, values)
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])


@pytest.mark.parametrize("fmt", list(ORDERS))
@pytest.mark.parametrize("count, index", [("uchar", "int"), ("int", "uint"), ("ushort", "short")])
def test_mixed_polygon_sizes_and_list_types(tmp_path, fmt, count, index):
    faces = [([0, 1, 2],), ([0, 1, 3, 2],), ([1, 3, 2],)]
    p = ply_file(
        tmp_path / "q.ply", fmt, [("vertex", XYZ, TRI_V), ("face", [("vertex_index", "list", count, index)], faces)]
    )
    m = read_ply(p)
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [0, 1, 3], [0, 3, 2], [1, 3, 2]])


@pytest.mark.parametrize("fmt", list(ORDERS))
def test_extras_are_skipped_and_attributes_read(tmp_path, fmt):
    vprops = XYZ + [
        ("confidence", "float"),
        ("nx", "float"),
        ("ny", "float"),
        ("nz", "float"),
        ("texture_u", "float"),
        ("texture_v", "float"),
        ("red", "uchar"),
        ("green", "uchar"),
        ("blue", "uchar"),
        ("alpha", "uchar"),
        ("tags", "list", "uchar", "int"),
    ]
    rows = [xyz + (0.5, 0.0, 0.0, 1.0, 0.25 * i, 0.5, 255, 0, 51, 255, [i] * i) for i, xyz in enumerate(TRI_V[:3])]
    p = ply_file(
        tmp_path / "e.ply",
        fmt,
        [
            ("material", [("name_len", "list", "uchar", "char")], [([65, 66],)]),
            ("vertex", vprops, rows),
            ("edge", [("vertex1", "int"), ("vertex2", "int")], [(0, 1)]),
            (
                "face",
                [("flags", "uchar")] + FACES + [("texcoord", "list", "uchar", "float")],
                [(7, [0, 1, 2], [0.0] * 6)],
            ),
        ],
    )
    m = read_ply(p)
    np.testing.assert_array_equal(m.vertices, TRI_V[:3])
    np.testing.assert_array_equal(m.faces, [[0, 1, 2]])
    np.testing.assert_array_equal(m.normals, np.tile([0, 0, 1.0], (3, 1)))
    np.testing.assert_array_equal(m.uvs, [[0, 0.5], [0.25, 0.5], [0.5, 0.5]])
    np.testing.assert_allclose(m.colors, np.tile([1.0, 0.0, 0.2, 1.0], (3, 1)))


def test_float_colours_are_kept(tmp_path):
    props = XYZ + [("red", "float"), ("green", "float"), ("blue", "float")]
    rows = [v + (0.25, 0.5, 0.75) for v in TRI_V[:3]]
    m = read_ply(ply_file(tmp_path / "c.ply", "binary_little_endian", [("vertex", props, rows)]))
    np.testing.assert_array_equal(m.colors, np.tile([0.25, 0.5, 0.75], (3, 1)))
    assert m.n_faces == 0


def test_vertex_only_file_reads_as_a_point_cloud_on_request(tmp_path):
    from durer.geometry.pointcloud import PointCloud

    props = XYZ + [
        ("nx", "float"),
        ("ny", "float"),
        ("nz", "float"),
        ("red", "uchar"),
        ("green", "uchar"),
        ("blue", "uchar"),
    ]
    rows = [v + (0.0, 0.0, 1.0, 255, 51, 0) for v in TRI_V]
    for fmt in ("ascii", "binary_big_endian"):
        path = ply_file(tmp_path / f"p_{fmt}.ply", fmt, [("vertex", props, rows)])
        cloud = read_ply(path, points=True)
        assert isinstance(cloud, PointCloud) and cloud.name == f"p_{fmt}"
        np.testing.assert_array_equal(cloud.points, TRI_V)
        np.testing.assert_array_equal(cloud.normals, np.tile([0, 0, 1.0], (4, 1)))
        np.testing.assert_allclose(cloud.colors, np.tile([1.0, 0.2, 0.0], (4, 1)))
        assert read_ply(path).n_faces == 0  # by default still a mesh without faces
    with_faces = ply_file(tmp_path / "f.ply", "ascii", [("vertex", XYZ, TRI_V[:3]), ("face", FACES, [([0, 1, 2],)])])
    assert read_ply(with_faces, points=True).n_faces == 1
    empty = ply_file(tmp_path / "e.ply", "ascii", [("vertex", XYZ, [])])
    assert read_ply(empty, points=True).n_vertices == 0  # nothing to be a cloud of


def test_tristrips_by_hand():
    strips = [0, 1, 2, 3, 4, -1, 5, 6, 6, 7, -1, 8, 9]
    # strip 1: (0 1 2) (2 1 3) (2 3 4); strip 2: all degenerate but (6 ... ) none; strip 3 short
    np.testing.assert_array_equal(decode_tristrips(strips), [[0, 1, 2], [2, 1, 3], [2, 3, 4]])
    np.testing.assert_array_equal(decode_tristrips([0, 1, 2, 2, 3, 4, 5]), [[0, 1, 2], [3, 2, 4], [3, 4, 5]])


@pytest.mark.parametrize("fmt", list(ORDERS))
def test_tristrips_element(tmp_path, fmt):
    p = ply_file(
        tmp_path / "s.ply",
        fmt,
        [
            ("vertex", XYZ, TRI_V),
            ("tristrips", [("vertex_indices", "list", "int", "int")], [([0, 1, 2, 3],), ([3, 2, 1],)]),
        ],
    )
    m = read_ply(p)
    np.testing.assert_array_equal(m.faces, [[0, 1, 2], [2, 1, 3], [3, 2, 1]])


def test_reads_what_trimesh_writes(tmp_path):
    t = trimesh.load(str(DATA / "cow.obj"), process=False)
    for enc in ("binary", "ascii"):
        (tmp_path / f"cow_{enc}.ply").write_bytes(t.export(file_type="ply", encoding=enc))
        m = read_ply(tmp_path / f"cow_{enc}.ply")
        np.testing.assert_allclose(soup(m), t.vertices[t.faces], rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("ascii", [False, True])
def test_write_read(tmp_path, ascii):
    mesh = cube(colors=np.linspace(0, 1, 24).reshape(8, 3), normals=np.ones((8, 3)))
    write_ply(mesh, tmp_path / "w.ply", ascii=ascii)
    back = read_ply(tmp_path / "w.ply")
    np.testing.assert_array_equal(back.vertices, mesh.vertices)  # exact in float32 too
    np.testing.assert_array_equal(back.faces, mesh.faces)
    np.testing.assert_allclose(back.colors, mesh.colors, atol=0.5 / 255)
    t = trimesh.load(str(tmp_path / "w.ply"), process=False)
    np.testing.assert_array_equal(t.faces, mesh.faces)


# --- bad input ---------------------------------------------------------------------------------


def _tri(tmp_path, fmt="binary_little_endian", faces=([0, 1, 2],)):
    return ply_file(tmp_path / "b.ply", fmt, [("vertex", XYZ, TRI_V[:3]), ("face", FACES, [(f,) for f in faces])])


def test_truncated_binary_names_the_offset(tmp_path):
    p = _tri(tmp_path)
    data = p.read_bytes()
    p.write_bytes(data[:-6])
    with pytest.raises(MeshFormatError, match="file ends inside element 'face'") as e:
        read_ply(p)
    body = data.index(b"end_header\n") + 11
    assert e.value.offset == body + 36 + 1  # after the vertices and the list length


def test_truncated_vertices(tmp_path):
    p = _tri(tmp_path)
    data = p.read_bytes()
    body = data.index(b"end_header\n") + 11
    p.write_bytes(data[: body + 30])
    with pytest.raises(MeshFormatError, match="'vertex'") as e:
        read_ply(p)
    assert e.value.offset == body + 24  # the first incomplete row


def test_index_out_of_range(tmp_path):
    with pytest.raises(MeshFormatError, match="vertex index 5 out of range") as e:
        read_ply(_tri(tmp_path, faces=([0, 1, 2], [0, 1, 5])))
    body = (tmp_path / "b.ply").read_bytes().index(b"end_header\n") + 11
    assert e.value.offset == body + 36 + 13  # the second face's row
    with pytest.raises(MeshFormatError, match="out of range") as e:
        read_ply(_tri(tmp_path, "ascii", faces=([0, 1, 2], [0, 1, 5])))
    assert e.value.line == 15  # 10 header lines, 3 vertices, then the faces


@pytest.mark.parametrize(
    "header, line, words",
    [
        (
            "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float128 x\n",
            4,
            "unknown PLY type 'float128'",
        ),
        ("ply\nformat middle_endian 1.0\n", 2, "unknown PLY format"),
        ("ply\nformat ascii 1.0\nproperty float x\n", 3, "before any 'element'"),
        ("ply\nformat ascii 1.0\nelement vertex many\n", 3, "element <name> <count>"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nproperty list float int x\n", 4, "list length"),
        ("ply\nformat ascii 1.0\nelement vertex 1\nbogus\n", 4, "unknown header statement"),
    ],
)
def test_bad_headers_name_the_line(tmp_path, header, line, words):
    (tmp_path / "h.ply").write_bytes(header.encode() + b"end_header\n")
    with pytest.raises(MeshFormatError, match=words) as e:
        read_ply(tmp_path / "h.ply")
    assert e.value.line == line


def test_bad_ascii_number_names_the_line(tmp_path):
    p = _tri(tmp_path, "ascii")
    p.write_text(p.read_text().replace("1.0 0.0 0.0", "1.0 zero 0.0"))
    with pytest.raises(MeshFormatError, match="'zero'") as e:
        read_ply(p)
    assert e.value.line == 12


@pytest.mark.parametrize(
    "content, words",
    [
        (b"", "empty"),
        (b"ply\nformat ascii 1.0\n", "end_header"),
        (b"PLY\n", "'ply'"),
        (b"ply\nformat ascii 1.0\nend_header\n", "no 'vertex' element"),
        (
            b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
            b"property float z\nend_header\n1 2 3\n",
            "ends inside element 'vertex'",
        ),
    ],
)
def test_not_a_whole_ply(tmp_path, content, words):
    (tmp_path / "n.ply").write_bytes(content)
    with pytest.raises(MeshFormatError, match=words):
        read_ply(tmp_path / "n.ply")


def _strips_oracle(indices):
    tris, strip = [], []
    for i in list(indices) + [-1]:
        if i >= 0:
            strip.append(i)
            continue
        for j in range(len(strip) - 2):
            a, b, c = strip[j : j + 3]
            if len({a, b, c}) == 3:
                tris.append((a, b, c) if j % 2 == 0 else (b, a, c))
        strip = []
    return np.array(tris, dtype=np.int64).reshape(-1, 3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-1, 6), max_size=40))
def test_tristrips_match_a_plain_walk(indices):
    np.testing.assert_array_equal(decode_tristrips(np.array(indices, np.int64)), _strips_oracle(indices))


@pytest.mark.parametrize("fmt", ["ascii", "binary_big_endian"])
def test_non_finite_vertex(tmp_path, fmt):
    rows = [(0.0, 0.0, 0.0), (1.0, float("nan"), 0.0), (0.0, 1.0, 0.0)]
    p = ply_file(tmp_path / "n.ply", fmt, [("vertex", XYZ, rows)])
    with pytest.raises(MeshFormatError, match="vertex 1 has a non-finite position") as e:
        read_ply(p)
    body = p.read_bytes().index(b"end_header\n") + 11
    assert (e.value.line == 10) if fmt == "ascii" else (e.value.offset == body + 12)


# --- the fast paths agree with plain readings ----------------------------------------------


@settings(max_examples=80, deadline=None)
@given(st.lists(st.integers(-3, 6), max_size=60), st.sampled_from(["<i4", ">i4", "<i8", "<i2"]))
def test_tristrips_of_any_integer_type_match_a_plain_walk(indices, dtype):
    got = decode_tristrips(np.array(indices, dtype))
    assert got.dtype == np.dtype(dtype).newbyteorder("=") and got.dtype.isnative
    np.testing.assert_array_equal(got, _strips_oracle(indices))


def test_tristrips_rows_end_their_last_strip(tmp_path):
    rows = [([0, 1, 2, 3],), ([1, 2, 3, -1, 0, 1, 2],), ([3, 2, 1, 0],)]
    p = ply_file(
        tmp_path / "r.ply",
        "binary_big_endian",
        [("vertex", XYZ, TRI_V), ("tristrips", [("vertex_indices", "list", "int", "int")], rows)],
    )
    flat = [i for r in rows for i in r[0] + [-1]]  # the strips laid end to end
    np.testing.assert_array_equal(read_ply(p).faces, _strips_oracle(flat))


@pytest.mark.parametrize("order", [("x", "y", "z"), ("z", "x", "y"), ("x", "w", "y", "z")])
@pytest.mark.parametrize("fmt", ["binary_little_endian", "binary_big_endian", "ascii"])
def test_positions_whatever_the_property_order(tmp_path, order, fmt):
    rng = np.random.default_rng(3)
    xyz = rng.normal(size=(50, 3))
    cols = {"x": xyz[:, 0], "y": xyz[:, 1], "z": xyz[:, 2], "w": rng.normal(size=50)}
    rows = [tuple(float(cols[n][i]) for n in order) for i in range(50)]
    p = ply_file(tmp_path / "o.ply", fmt, [("vertex", [(n, "double") for n in order], rows)])
    np.testing.assert_array_equal(read_ply(p).vertices, xyz)


def test_huge_finite_positions_are_not_taken_for_infinite(tmp_path):
    rows = [(1e308, 1e308, 1e308)] * 3  # their sum overflows; each one is finite
    m = read_ply(
        ply_file(tmp_path / "h.ply", "binary_little_endian", [("vertex", [(n, "double") for n in "xyz"], rows)])
    )
    assert np.all(m.vertices == 1e308)


@pytest.mark.parametrize("index, bad", [("int", -1), ("uint", 2**32 - 1), ("short", -2)])
def test_negative_or_huge_index_names_its_row(tmp_path, index, bad):
    faces = [("vertex_indices", "list", "uchar", index)]
    p = ply_file(
        tmp_path / "n.ply",
        "binary_little_endian",
        [("vertex", XYZ, TRI_V[:3]), ("face", faces, [([0, 1, 2],), ([0, bad, 1],)])],
    )
    with pytest.raises(MeshFormatError, match="face 1: vertex index") as e:
        read_ply(p)
    size = 1 + 3 * np.dtype(TYPES[index]).itemsize
    assert e.value.offset == p.read_bytes().index(b"end_header\n") + 11 + 36 + size


def test_a_mesh_keeps_no_view_of_the_reused_read_buffer(tmp_path):
    # double x y z only: the rows are the (n, 3) float64 positions themselves, and a list of
    # one row is its values: both would be views of the file's bytes if not copied out
    xyz = [(float(i), 2.0 * i, -1.0 * i) for i in range(6)]
    props = [(n, "double") for n in "xyz"]
    a = ply_file(
        tmp_path / "a.ply",
        "binary_little_endian",
        [("vertex", props, xyz), ("tristrips", [("vertex_indices", "list", "int", "int")], [([0, 1, 2, 3, 4, 5],)])],
    )
    b = ply_file(
        tmp_path / "b.ply",
        "binary_little_endian",
        [("vertex", props, [(9.0, 9.0, 9.0)] * 6), ("face", FACES, [([5, 4, 3],)] * 4)],
    )
    assert b.stat().st_size > a.stat().st_size
    read_ply(b)  # the buffer grows to b's size
    first = read_ply(a)
    read_ply(b)  # and b's bytes overwrite a's
    np.testing.assert_array_equal(first.vertices, xyz)
    np.testing.assert_array_equal(first.faces, _strips_oracle(range(6)))


def test_a_header_longer_than_the_first_read(tmp_path):
    p = _tri(tmp_path)
    data = p.read_bytes()
    notes = b"".join(b"comment %05d end_header is not here\n" % i for i in range(400))
    at = data.index(b"element")
    p.write_bytes(data[:at] + notes + data[at:])  # a 15 kB header
    np.testing.assert_array_equal(read_ply(p).faces, [[0, 1, 2]])

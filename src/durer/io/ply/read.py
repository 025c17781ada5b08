"""PLY (Stanford polygon files): ASCII, binary little- and big-endian, read and write.

Vertex properties read: x y z; nx ny nz; u v, s t, texture_u texture_v or texture_s texture_t;
red green blue [alpha] (integers scaled to [0, 1], floats kept). Faces: ``vertex_indices`` or
``vertex_index`` lists of any size (triangulated); ``tristrips`` elements (strips split by -1,
alternate winding, degenerate triangles dropped). Other properties and elements are skipped.
A file of vertices only (a scan, a point cloud) reads as a mesh without faces, or, with
``points=True``, as a :class:`~durer.geometry.pointcloud.PointCloud` with its normals and colours.
"""

from __future__ import annotations

import os

import numpy as np

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import PointCloud
from durer.io._polygon import triangulate_polygons
from durer.io._text import read_reused
from durer.io.ply.body import AsciiBody, PlyList, read_binary_element, side_by_side
from durer.io.ply.header import parse_header

__all__ = ["read_ply", "decode_tristrips"]

_UV_NAMES = [("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")]
_COLOUR_NAMES = [
    ("red", "green", "blue", "alpha"),
    ("r", "g", "b", "a"),
    ("diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"),
]


def decode_tristrips(indices: np.ndarray) -> np.ndarray:
    """Triangles of triangle strips.

    indices : (k,) integer strips laid end to end, each ended (or separated) by a negative
    value. Returns (m, 3) of the same integer type (native byte order): triangle j of a strip
    is (s[j], s[j+1], s[j+2]) for even j and (s[j+1], s[j], s[j+2]) for odd j, so all share the
    strip's winding; triangles with a repeated vertex (the strip's stitches) are dropped.
    """
    a = np.asarray(indices)
    if a.dtype.kind not in "iu":
        a = a.astype(np.int64)
    a = np.require(a, a.dtype.newbyteorder("="), ["C", "A"])  # unaligned input is much slower
    n = len(a)
    if n < 3:
        return np.zeros((0, 3), a.dtype)
    sep = a < 0
    # window j is a triangle when it holds no separator and no vertex twice
    ne = a[1:] != a[:-1]
    keep = ne[:-1] & ne[1:]
    keep &= a[2:] != a[:-2]
    sep3 = sep[:-2] | sep[1:-1]
    sep3 |= sep[2:]
    keep &= ~sep3
    # flip[j] = (j - first index of j's strip) & 1, as (first & 1) spread over each strip by
    # np.repeat (one value per strip), then xor (j & 1)
    first = np.flatnonzero(sep) + 1
    first = np.concatenate(([0], first))
    flip = np.repeat((first & 1).astype(bool), np.diff(first, append=n))[: n - 2]
    flip[1::2] ^= True
    s0, s1 = a[:-2][keep], a[1:-1][keep]
    swap = s0 ^ s1
    swap *= flip[keep]  # s0 ^ swap, s1 ^ swap: s0 and s1 trade places on the odd triangles
    out = np.empty((len(s0), 3), a.dtype)
    np.bitwise_xor(s0, swap, out=out[:, 0])
    np.bitwise_xor(s1, swap, out=out[:, 1])
    out[:, 2] = a[2:][keep]
    return out


def _elements(data, header, path):
    """{element name: {property name: column}} plus the per-element locations."""
    out, where = {}, {}
    if header.format == "ascii":
        body = AsciiBody(data, header.body, path)
        for e in header.elements:
            where.setdefault(e.name, ("ascii", body, body.cursor))
            out.setdefault(e.name, body.read(e))
        return out, where
    offset = header.body
    for e in header.elements:
        where.setdefault(e.name, ("binary", offset, offset))
        cols, offset = read_binary_element(data, e, offset, path)
        out.setdefault(e.name, cols)
    return out, where


def _raise_at(where, row_start, message, path):
    kind, ref, _ = where
    if kind == "binary":
        raise MeshFormatError(message, path, offset=int(row_start))
    raise MeshFormatError(message, path, line=ref.line_of_token(int(row_start)))


def _scaled_colour(col: np.ndarray) -> np.ndarray:
    """Colour channel in [0, 1]: integer types divided by their unsigned maximum."""
    if col.dtype.kind in "iu":
        return col.astype(np.float64) / float(np.iinfo(col.dtype.str.replace("i", "u")).max)
    return col.astype(np.float64)


def _row_start(where, elem, row: int) -> int:
    """Byte offset (binary) or token index (ASCII) of a row of a list-free element."""
    if where[0] == "binary":
        return where[2] + row * sum(p.type.itemsize for p in elem.properties)
    return where[2] + row * len(elem.properties)


def _vertex_columns(vertex: dict, path, where, elem):
    """(positions, normals, uvs, colours) from the vertex element's columns."""
    missing = [n for n in "xyz" if n not in vertex]
    if missing:
        raise MeshFormatError(f"the vertex element has no property {missing[0]!r}", path)
    if any(isinstance(vertex[n], PlyList) for n in "xyz"):
        raise MeshFormatError("vertex x / y / z must be scalar properties", path)
    block = side_by_side([vertex[n] for n in "xyz"])
    if block is not None:
        pos = block.astype(np.float64)  # one pass over the rows, converted on the way
    else:
        pos = np.empty((len(vertex["x"]), 3), np.float64)
        for k, n in enumerate("xyz"):
            pos[:, k] = vertex[n]  # one strided copy per column
    with np.errstate(over="ignore"):  # huge but finite values can sum to inf
        finite = np.isfinite(pos.sum())  # a nan or inf anywhere makes the sum one
    if not finite:
        bad = ~np.isfinite(pos).all(axis=1)
        if bad.any():  # else the sum overflowed: all finite
            row = int(np.argmax(bad))
            _raise_at(where, _row_start(where, elem, row), f"vertex {row} has a non-finite position", path)
    normals = uvs = colours = None
    if all(n in vertex for n in ("nx", "ny", "nz")):
        normals = np.stack([np.asarray(vertex[n], np.float64) for n in ("nx", "ny", "nz")], 1)
    for u, v in _UV_NAMES:
        if u in vertex and v in vertex:
            uvs = np.stack([np.asarray(vertex[u], np.float64), np.asarray(vertex[v], np.float64)], 1)
            break
    for names in _COLOUR_NAMES:
        if all(n in vertex for n in names[:3]):
            chans = [n for n in names if n in vertex]
            colours = np.stack([_scaled_colour(np.asarray(vertex[n])) for n in chans], axis=1)
            break
    return pos, normals, uvs, colours


def _in_range(values: np.ndarray, nv: int) -> bool:
    """Whether ``values`` are integers in [0, nv): one reduction, as negative integers read
    as unsigned are above any vertex count."""
    if values.dtype.kind not in "iu":
        return False
    return len(values) == 0 or int(values.view(values.dtype.str.replace("i", "u")).max()) < nv


def _check_indices(values, lengths, row_starts, nv, where, path, what):
    """``values`` as integers in [0, nv), or a MeshFormatError naming the row of the first bad
    one."""
    if _in_range(values, nv):
        return values  # the common case
    ints = values.astype(np.int64) if values.dtype.kind == "f" else values
    bad = (ints < 0) | (ints >= nv)
    if values.dtype.kind == "f":
        bad |= values != ints
    if np.any(bad):
        k = int(np.argmax(bad))
        row = int(np.searchsorted(np.cumsum(lengths), k, side="right"))
        _raise_at(
            where, row_starts[row], f"{what} {row}: vertex index {values[k]:g} out of range ({nv} vertices)", path
        )
    return ints.astype(np.int64)


def _strip_indices(strips: PlyList, nv, where, path) -> np.ndarray:
    """The tristrips list's values, integers below nv (negative ones end strips), with a -1
    added at the end of each row but the last, as a row also ends its last strip."""
    flat = strips.values
    if not (flat.dtype.kind in "iu" and flat.max() < nv):  # one reduction in the common case
        ints = flat if flat.dtype.kind in "iu" else flat.astype(np.int64)
        bad = ints >= nv
        if flat.dtype.kind == "f":
            bad |= ints != flat
        if np.any(bad):
            k = int(np.argmax(bad))
            row = int(np.searchsorted(np.cumsum(strips.lengths), k, side="right"))
            _raise_at(
                where,
                strips.row_starts[row],
                f"tristrips {row}: vertex index {flat[k]:g} out of range ({nv} vertices)",
                path,
            )
        flat = ints
    if len(strips.lengths) > 1:
        flat = np.insert(flat, np.cumsum(strips.lengths)[:-1], -1)
    return flat


def _faces(elements, where, pos, path):
    """(m, 3) integer triangles from the face and tristrips elements, every index checked
    against the vertex count."""
    parts, nv = [], len(pos)
    face = elements.get("face", {})
    lst = face.get("vertex_indices", face.get("vertex_index"))
    if isinstance(lst, PlyList) and len(lst.lengths):
        short = lst.lengths < 3 if lst.same_length is None else np.full(1, lst.same_length < 3)
        if np.any(short):
            row = int(np.argmax(short))
            _raise_at(
                where["face"],
                lst.row_starts[row],
                f"face {row} has {int(lst.lengths[row])} vertices (at least 3 needed)",
                path,
            )
        vi = _check_indices(lst.values, lst.lengths, lst.row_starts, nv, where["face"], path, "face")
        n = lst.uniform()
        if n == 3:
            parts.append(vi.reshape(-1, 3))
        else:
            tris, _ = triangulate_polygons(lst.lengths, pos[vi])
            parts.append(vi[tris])
    strips = elements.get("tristrips", {}).get("vertex_indices")
    if isinstance(strips, PlyList) and len(strips.values):
        parts.append(decode_tristrips(_strip_indices(strips, nv, where["tristrips"], path)))
    if len(parts) == 1:
        return parts[0]
    return np.concatenate(parts) if parts else np.zeros((0, 3), np.int64)


def read_ply(path, *, points: bool = False) -> TriangleMesh | PointCloud:
    """Read the PLY file at ``path``. Raises MeshFormatError naming the header line, the ASCII
    body line or the binary byte offset of bad input.

    points : a file with vertices and no faces is returned as a PointCloud (positions, normals,
    colours) rather than as a TriangleMesh without faces.
    """
    buf = read_reused(path)  # overwritten by the next read: nothing below may keep a view of it
    header = parse_header(buf, path)
    data = buf.tobytes() if header.format == "ascii" else buf
    elements, where = _elements(data, header, path)
    if "vertex" not in elements:
        raise MeshFormatError("no 'vertex' element", path)
    vertex = next(e for e in header.elements if e.name == "vertex")
    arrays = _vertex_columns(elements["vertex"], path, where["vertex"], vertex)
    faces = _faces(elements, where, arrays[0], path)
    # each array is converted or copied out of the file's bytes; copy any that is not
    pos, normals, uvs, colours, faces = (
        a.copy() if a is not None and np.may_share_memory(a, buf) else a for a in (*arrays, faces)
    )
    mesh = TriangleMesh(
        pos,
        faces,
        normals=normals,
        uvs=uvs,
        colors=colours,
        name=os.path.splitext(os.path.basename(os.fspath(path)))[0],
        _faces_in_range=True,
    )  # _faces checked every index
    return PointCloud.from_mesh(mesh) if points and mesh.n_faces == 0 and mesh.n_vertices else mesh

"""PLY (Stanford polygon files): ASCII, binary little- and big-endian, read and write.

Vertex properties read: x y z; nx ny nz; u v, s t, texture_u texture_v or texture_s texture_t;
red green blue [alpha] (integers scaled to [0, 1], floats kept). Faces: ``vertex_indices`` or
``vertex_index`` lists of any size (triangulated); ``tristrips`` elements (strips split by -1,
alternate winding, degenerate triangles dropped). Other properties and elements are skipped.
"""

from __future__ import annotations

import os

import numpy as np

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io._polygon import triangulate_polygons
from durer.io._text import read_bytes
from durer.io.ply_body import AsciiBody, PlyList, read_binary_element
from durer.io.ply_header import parse_header

__all__ = ["read_ply", "decode_tristrips"]

_UV_NAMES = [("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")]
_COLOUR_NAMES = [("red", "green", "blue", "alpha"), ("r", "g", "b", "a"),
                 ("diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha")]


def decode_tristrips(indices: np.ndarray) -> np.ndarray:
    """Triangles of triangle strips.

    indices : (k,) int64 strips laid end to end, each ended (or separated) by a negative value.
    Returns (m, 3) int64: triangle j of a strip is (s[j], s[j+1], s[j+2]) for even j and
    (s[j+1], s[j], s[j+2]) for odd j, so all share the strip's winding; triangles with a
    repeated vertex (the strip's stitches) are dropped.
    """
    a = np.asarray(indices)
    if a.dtype.kind not in "iu":
        a = a.astype(np.int64)
    n = len(a)
    if n < 3:
        return np.zeros((0, 3), a.dtype)
    sep = a < 0
    # parity of position j within its strip, (j - first) & 1, as (j & 1) ^ (first & 1): the
    # second term changes only at separators, so it is a running xor of few changes
    first = np.flatnonzero(sep) + 1
    phase = (first & 1).astype(np.uint8)
    change = np.zeros(n, np.uint8)
    change[first[first < n]] = (phase ^ np.concatenate(([0], phase[:-1])).astype(np.uint8))[
        first < n]
    odd = np.zeros(n, np.uint8)
    odd[1::2] = 1
    odd ^= np.bitwise_xor.accumulate(change)
    a0, a1, a2 = a[:-2], a[1:-1], a[2:]
    keep = ~(sep[:-2] | sep[1:-1] | sep[2:])
    keep &= (a0 != a1) & (a1 != a2) & (a0 != a2)
    j = np.flatnonzero(keep)
    o = odd[j]
    return np.stack([a[j + o], a[j + 1 - o], a[j + 2]], axis=1)


def _elements(data: bytes, path):
    """{element name: {property name: column}} plus the header and per-element locations."""
    header = parse_header(data, path)
    out, where = {}, {}
    if header.format == "ascii":
        body = AsciiBody(data, header.body, path)
        for e in header.elements:
            where.setdefault(e.name, ("ascii", body, body.cursor))
            out.setdefault(e.name, body.read(e))
        return header, out, where
    offset = header.body
    for e in header.elements:
        where.setdefault(e.name, ("binary", offset, offset))
        cols, offset = read_binary_element(data, e, offset, path)
        out.setdefault(e.name, cols)
    return header, out, where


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
    pos = np.empty((len(vertex["x"]), 3), np.float64)
    for k, n in enumerate("xyz"):
        pos[:, k] = vertex[n]  # one strided copy per column, converted on the way
    if not np.isfinite(pos).all():
        row = int(np.argmax(~np.all(np.isfinite(pos), axis=1)))
        _raise_at(where, _row_start(where, elem, row), f"vertex {row} has a non-finite "
                  "position", path)
    normals = uvs = colours = None
    if all(n in vertex for n in ("nx", "ny", "nz")):
        normals = np.stack([np.asarray(vertex[n], np.float64) for n in ("nx", "ny", "nz")], 1)
    for u, v in _UV_NAMES:
        if u in vertex and v in vertex:
            uvs = np.stack([np.asarray(vertex[u], np.float64), np.asarray(vertex[v],
                                                                          np.float64)], 1)
            break
    for names in _COLOUR_NAMES:
        if all(n in vertex for n in names[:3]):
            chans = [n for n in names if n in vertex]
            colours = np.stack([_scaled_colour(np.asarray(vertex[n])) for n in chans], axis=1)
            break
    return pos, normals, uvs, colours


def _check_indices(values, lengths, row_starts, nv, where, path, what):
    if values.dtype.kind in "iu" and (len(values) == 0 or (values.min() >= 0 and values.max() < nv)):
        return values  # the common case: two reductions, no temporary arrays
    ints = values.astype(np.int64) if values.dtype.kind == "f" else values
    bad = (ints < 0) | (ints >= nv)
    if values.dtype.kind == "f":
        bad |= values != ints
    if np.any(bad):
        k = int(np.argmax(bad))
        row = int(np.searchsorted(np.cumsum(lengths), k, side="right"))
        _raise_at(where, row_starts[row], f"{what} {row}: vertex index {values[k]:g} out of "
                  f"range ({nv} vertices)", path)
    return ints.astype(np.int64)


def _faces(elements, where, pos, path):
    """(m, 3) int64 triangles from the face and tristrips elements."""
    parts, nv = [], len(pos)
    face = elements.get("face", {})
    lst = face.get("vertex_indices", face.get("vertex_index"))
    if isinstance(lst, PlyList) and len(lst.lengths):
        short = lst.lengths < 3 if lst.same_length is None else np.full(1, lst.same_length < 3)
        if np.any(short):
            row = int(np.argmax(short))
            _raise_at(where["face"], lst.row_starts[row],
                      f"face {row} has {int(lst.lengths[row])} vertices (at least 3 needed)", path)
        vi = _check_indices(lst.values, lst.lengths, lst.row_starts, nv, where["face"], path,
                            "face")
        n = lst.uniform()
        if n == 3:
            parts.append(vi.reshape(-1, 3))
        else:
            tris, _ = triangulate_polygons(lst.lengths, pos[vi])
            parts.append(vi[tris])
    strips = elements.get("tristrips", {}).get("vertex_indices")
    if isinstance(strips, PlyList) and len(strips.values):
        flat = strips.values
        ints = flat if flat.dtype.kind in "iu" else flat.astype(np.int64)
        bad = ints >= nv  # negative values separate strips
        if flat.dtype.kind == "f":
            bad |= ints != flat
        if np.any(bad):
            k = int(np.argmax(bad))
            row = int(np.searchsorted(np.cumsum(strips.lengths), k, side="right"))
            _raise_at(where["tristrips"], strips.row_starts[row], f"tristrips {row}: vertex "
                      f"index {flat[k]:g} out of range ({nv} vertices)", path)
        # the end of a row also ends its last strip
        parts.append(decode_tristrips(np.insert(ints, np.cumsum(strips.lengths), -1)))
    return np.concatenate(parts) if parts else np.zeros((0, 3), np.int64)


def read_ply(path) -> TriangleMesh:
    """Read the PLY file at ``path``. Raises MeshFormatError naming the header line, the ASCII
    body line or the binary byte offset of bad input."""
    data = read_bytes(path)
    header, elements, where = _elements(data, path)
    if "vertex" not in elements:
        raise MeshFormatError("no 'vertex' element", path)
    vertex = next(e for e in header.elements if e.name == "vertex")
    pos, normals, uvs, colours = _vertex_columns(elements["vertex"], path, where["vertex"],
                                                 vertex)
    faces = _faces(elements, where, pos, path)
    return TriangleMesh(pos, faces, normals=normals, uvs=uvs, colors=colours,
                        name=os.path.splitext(os.path.basename(os.fspath(path)))[0])

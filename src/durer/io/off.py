"""Geomview OFF (``[ST][C][N]OFF``): read and write.

One vertex per line (``x y z [nx ny nz] [r g b [a]] [s t]`` as the header's prefixes say),
one face per line (``n i0 .. i(n-1) [colour]``), ``#`` comments anywhere. Polygons are
triangulated; per-face colours are read and dropped (the mesh holds per-vertex colours only).
The ``OFF`` keyword itself is optional, as the format allows.
"""

from __future__ import annotations

import os
import re

import numpy as np

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io._polygon import triangulate_polygons
from durer.io._text import (LineIndex, blank_comments, check_utf8, numbers_of_lines, read_bytes,
                            token_layout)
from durer.io.atomic import atomic_write

__all__ = ["read_off", "write_off"]

_HEADER = re.compile(rb"^(ST)?(C)?(N)?(4)?(n)?OFF$")


def _content_lines(data: bytes, path) -> tuple[LineIndex, np.ndarray]:
    """Lines with '#' comments blanked, and the indices of the non-blank ones."""
    if not data.strip():
        raise MeshFormatError("empty file", path)
    check_utf8(data, path)
    data = data.replace(b"\r", b" ")
    data = blank_comments(data)
    lines = LineIndex(data)
    buf, starts = lines.gather(np.arange(len(lines)))
    return lines, np.flatnonzero(token_layout(buf, starts)[1] > 0)


def _header(lines, keep, path):
    """(flags dict, nv, nf, index of the first vertex line in ``keep``)."""
    if len(keep) == 0:
        raise MeshFormatError("empty file", path)
    first = lines.line(keep[0]).split()
    m = _HEADER.match(first[0])
    flags = dict(st=False, c=False, n=False)
    rest = first[1:] if m else first  # counts on the keyword's line, or no keyword at all
    pos = 1
    if m:
        if m.group(4) or m.group(5) or rest[:1] == [b"BINARY"]:
            raise MeshFormatError(f"'{first[0].decode()}' files are not supported (4D, "
                                  "n-dimensional or binary OFF)", path, line=int(keep[0]) + 1)
        flags = dict(st=bool(m.group(1)), c=bool(m.group(2)), n=bool(m.group(3)))
    elif not re.match(rb"^[0-9]", first[0]):
        raise MeshFormatError(f"not an OFF file: starts with {first[0].decode()!r}", path,
                              line=int(keep[0]) + 1)
    if not rest:
        if pos >= len(keep):
            raise MeshFormatError("missing the vertex / face counts line", path)
        rest, pos = lines.line(keep[pos]).split(), pos + 1
    line = int(keep[pos - 1]) + 1
    if len(rest) not in (2, 3) or not all(t.isdigit() for t in rest):
        raise MeshFormatError("expected 'nvertices nfaces nedges'", path, line=line)
    return flags, int(rest[0]), int(rest[1]), pos


def _vertex_table(lines, idx, flags, path):
    """(positions, normals or None, colours or None, uvs or None) of the vertex lines."""
    base = 3 + 3 * flags["n"]
    k = base + 3 * flags["c"] + 2 * flags["st"]
    values, counts = numbers_of_lines(lines, idx, 0, np.float64, path, "vertex")
    ok = (counts == k) | (flags["c"] & (counts == k + 1))
    if not np.all(ok):
        j = int(np.argmax(~ok))
        raise MeshFormatError(f"a vertex here needs {k} numbers, got {int(counts[j])}", path,
                              line=int(idx[j]) + 1)
    width = int(counts[0]) if len(counts) else k
    if len(counts) and np.any(counts != width):
        raise MeshFormatError("vertices with and without alpha mixed", path,
                              line=int(idx[np.argmax(counts != width)]) + 1)
    t = values.reshape(len(idx), width)
    finite = np.all(np.isfinite(t[:, :3]), axis=1)
    if not np.all(finite):
        raise MeshFormatError("a vertex position must be finite", path,
                              line=int(idx[np.argmax(~finite)]) + 1)
    normals = t[:, 3:6] if flags["n"] else None
    colours = uvs = None
    if flags["c"]:
        colours = t[:, base:base + (width - k) + 3]
        if colours.size and colours.max() > 1.0:  # 0..255 integers
            colours = colours / 255.0
    if flags["st"]:
        uvs = t[:, width - 2:]
    return np.ascontiguousarray(t[:, :3]), normals, colours, uvs


def _face_table(lines, idx, nv, path):
    """(sizes (f,), corner vertex indices (sum(sizes),)) of the face lines."""
    values, counts = numbers_of_lines(lines, idx, 0, "auto", path, "face")
    offsets = np.cumsum(counts) - counts
    sizes = values[offsets] if len(idx) else np.zeros(0)  # every kept line has a token
    extra = counts - 1 - sizes
    bad = (sizes < 3) | (sizes != np.floor(sizes)) | (extra < 0) | (extra > 4)  # ints or floats
    if np.any(bad):
        j = int(np.argmax(bad))
        raise MeshFormatError(f"a face needs 'n i0 .. i(n-1) [colour]' with n >= 3, got "
                              f"{int(counts[j])} numbers", path, line=int(idx[j]) + 1)
    sizes = sizes.astype(np.int64)
    first = np.repeat(offsets + 1, sizes)
    corner = first + np.arange(len(first)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    vi = values[corner]
    bad = (vi < 0) | (vi >= nv)
    if vi.dtype.kind == "f":
        bad |= vi != np.floor(vi)
    if np.any(bad):
        j = int(np.argmax(bad))
        line = int(np.repeat(idx, sizes)[j]) + 1
        raise MeshFormatError(f"vertex index {vi[j]:g} out of range (0..{nv - 1})", path,
                              line=line)
    return sizes, vi.astype(np.int64)


def read_off(path) -> TriangleMesh:
    """Read the OFF file at ``path``. Raises MeshFormatError naming the line of bad input."""
    data = read_bytes(path)
    lines, keep = _content_lines(data, path)
    flags, nv, nf, pos = _header(lines, keep, path)
    if len(keep) < pos + nv + nf:
        raise MeshFormatError(f"file ends early: the header promises {nv} vertices and {nf} "
                              f"faces, the file has {len(keep) - pos} more lines", path,
                              line=len(lines))
    v_idx, f_idx = keep[pos:pos + nv], keep[pos + nv:pos + nv + nf]
    vertices, normals, colours, uvs = _vertex_table(lines, v_idx, flags, path)
    sizes, vi = _face_table(lines, f_idx, nv, path)
    tris, _ = triangulate_polygons(sizes, vertices[vi])
    return TriangleMesh(vertices, vi[tris], normals=normals, uvs=uvs, colors=colours,
                        name=os.path.splitext(os.path.basename(os.fspath(path)))[0])


def write_off(mesh: TriangleMesh, path, *, normals: bool = True, colors: bool = True,
              uvs: bool = True) -> None:
    """Write ``mesh`` as an OFF file (``[ST][C][N]OFF`` as it has those attributes), atomically.

    Floats are written at repr precision: reading back gives the same float64 values.
    """
    cols = [mesh.vertices]
    prefix = ""
    if uvs and mesh.uvs is not None:
        prefix += "ST"
    if colors and mesh.colors is not None:
        prefix += "C"
    if normals and mesh.normals is not None:
        prefix += "N"
        cols.append(mesh.normals)
    if "C" in prefix:
        cols.append(mesh.colors)  # r g b [a], as the mesh has them
    if "ST" in prefix:
        cols.append(mesh.uvs)
    table = np.hstack(cols)
    out = [f"{prefix}OFF\n# written by durer\n{mesh.n_vertices} {mesh.n_faces} 0\n"]
    if len(table):
        out.append(((" ".join(["%r"] * table.shape[1]) + "\n") * len(table))
                   % tuple(table.ravel().tolist()))
    if mesh.n_faces:
        out.append(("3 %d %d %d\n" * mesh.n_faces) % tuple(mesh.faces.ravel().tolist()))
    with atomic_write(path, "w", newline="\n") as f:
        f.write("".join(out))

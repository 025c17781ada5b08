"""Geomview OFF (``[ST][C][N]OFF``): read and write.

One vertex per line (``x y z [nx ny nz] [r g b [a]] [s t]`` as the header's prefixes say),
one face per line (``n i0 .. i(n-1) [colour]``), ``#`` comments anywhere. Polygons are
triangulated. The ``OFF`` keyword itself is optional, as the format allows; the counts may
follow it on its line or be glued to it (``OFF490 518 0``, as ModelNet writes). Geomview's
OOGL wrapper ``{ appearance { ... } OFF ... }`` is stripped (the appearance is a
DurerWarning: durer does not read it). ``4OFF``, ``nOFF`` and ``OFF BINARY`` are refused.

Colours: a vertex colour (COFF) or a face colour of 3 or 4 numbers (r g b [a]) is in 0..1,
or in 0..255 where a component exceeds 1, as geomview reads them; in a file whose colours
are all whole numbers, one above 1 puts every colour in 0..255 (so ``0 0 1`` there is a
dark blue). A face colour of 1 number (a colormap index) or 2 is ignored with a DurerWarning.
The mesh holds per-vertex colours only, so a coloured face gets vertices of its own colour:
a vertex is split once per distinct colour of the faces around it (faces without a colour
keep the vertex's own colour, else geomview's default grey 0.666). Alpha, where given, is
kept as the colours' fourth column; the renderers draw vertex colours opaque, so an alpha
below 1 is a DurerWarning.
"""

from __future__ import annotations

import os
import re
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io._polygon import triangulate_polygons
from durer.io._text import (
    LineIndex,
    blank_comments,
    check_utf8,
    numbers_of_lines,
    read_bytes,
    token_layout,
)
from durer.io.atomic import atomic_write

__all__ = ["read_off", "write_off"]

_HEADER = re.compile(rb"^(ST)?(C)?(N)?(4)?(n)?OFF([0-9]+)?$")
_SPACE = re.compile(rb"\s*")
_BRACE = re.compile(rb"[{}]")
_NOT_NEWLINE = re.compile(rb"[^\n]")


def _blank(data: bytearray, start: int, end: int) -> None:
    """Spaces over ``data[start:end]``, its newlines kept (so line numbers hold)."""
    data[start:end] = _NOT_NEWLINE.sub(b" ", bytes(data[start:end]))


def _strip_wrapper(data: bytes, path) -> bytes:
    """``data`` with geomview's ``{ appearance {...} ... }`` wrapper blanked (comments already
    blanked); a DurerWarning names the first appearance block's line."""
    pos = _SPACE.match(data).end()
    if data[pos : pos + 1] != b"{" and not data.startswith(b"appearance", pos):
        return data
    out = bytearray(data)
    if out[pos : pos + 1] == b"{":
        close = len(out.rstrip())
        if out[close - 1 : close] != b"}":
            raise MeshFormatError(
                "the '{' that opens the file is not closed at its end", path, line=data.count(b"\n", 0, pos) + 1
            )
        out[pos : pos + 1], out[close - 1 : close] = b" ", b" "
        pos = _SPACE.match(out, pos).end()
    first = None
    while out.startswith(b"appearance", pos):
        start, pos = pos, _SPACE.match(out, pos + len(b"appearance")).end()
        line = data.count(b"\n", 0, start) + 1
        if out[pos : pos + 1] != b"{":
            raise MeshFormatError("'appearance' needs a '{ ... }' block", path, line=line)
        depth = 0
        for m in _BRACE.finditer(out, pos):  # to the brace that closes the block
            depth += 1 if m.group() == b"{" else -1
            if depth == 0:
                break
        if depth:
            raise MeshFormatError("the appearance block is not closed", path, line=line)
        _blank(out, start, m.end())
        first = first or line
        pos = _SPACE.match(out, m.end()).end()
    if first is not None:
        warnings.warn(f"{path}:{first}: geomview appearance ignored", DurerWarning, stacklevel=4)
    return bytes(out)


def _content_lines(data: bytes, path) -> tuple[LineIndex, np.ndarray]:
    """Lines with '#' comments and a geomview wrapper blanked, and the indices of the
    non-blank ones."""
    if not data.strip():
        raise MeshFormatError("empty file", path)
    data = blank_comments(data)
    check_utf8(data, path)  # after the comments: a Latin-1 comment is no reason to refuse
    data = _strip_wrapper(data.replace(b"\r", b" "), path)
    lines = LineIndex(data)
    buf, starts = lines.gather(np.arange(len(lines)))
    return lines, np.flatnonzero(token_layout(buf, starts)[1] > 0)


def _header(lines, keep, path):
    """(flags dict, nv, nf, index of the first vertex line in ``keep``)."""
    if len(keep) == 0:
        raise MeshFormatError("empty file", path)
    first = lines.line(keep[0]).split()
    m = _HEADER.match(first[0])
    flags = {"st": False, "c": False, "n": False}
    rest = first[1:] if m else first  # counts on the keyword's line, or no keyword at all
    if m and m.group(6):  # 'OFF490 518 0': the vertex count glued to the keyword
        rest = [m.group(6)] + rest
    pos = 1
    if m:
        if m.group(4) or m.group(5) or rest[:1] == [b"BINARY"]:
            # 4OFF means homogeneous x y z w to geomview but 4-D polytopes to Stella4D: refused
            raise MeshFormatError(
                f"'{first[0].decode()}' files are not supported (4OFF: 4-D "
                "or homogeneous vertices; nOFF: n-D; binary OFF)",
                path,
                line=int(keep[0]) + 1,
            )
        flags = {"st": bool(m.group(1)), "c": bool(m.group(2)), "n": bool(m.group(3))}
    elif not re.match(rb"^[0-9]", first[0]):
        raise MeshFormatError(f"not an OFF file: starts with {first[0].decode()!r}", path, line=int(keep[0]) + 1)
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
        raise MeshFormatError(f"a vertex here needs {k} numbers, got {int(counts[j])}", path, line=int(idx[j]) + 1)
    width = int(counts[0]) if len(counts) else k
    if len(counts) and np.any(counts != width):
        raise MeshFormatError(
            "vertices with and without alpha mixed", path, line=int(idx[np.argmax(counts != width)]) + 1
        )
    t = values.reshape(len(idx), width)
    finite = np.all(np.isfinite(t[:, :3]), axis=1)
    if not np.all(finite):
        raise MeshFormatError("a vertex position must be finite", path, line=int(idx[np.argmax(~finite)]) + 1)
    normals = t[:, 3:6] if flags["n"] else None
    colours = uvs = None
    if flags["c"]:
        colours = _unit_colours(t[:, base : base + (width - k) + 3])
    if flags["st"]:
        uvs = t[:, width - 2 :]
    return np.ascontiguousarray(t[:, :3]), normals, colours, uvs


def _unit_colours(c: np.ndarray) -> np.ndarray:
    """OFF colours ``c`` : (k, 3 | 4) float64 (NaN where a row gives fewer) in 0..1.

    A row is in 0..255 where a component exceeds 1; if every value is a whole number and one
    row is, all rows are (a file of integer colours).
    """
    given = ~np.isnan(c)
    if not given.any():
        return c
    big = np.nanmax(np.where(given, c, -np.inf), axis=1) > 1.0
    if big.any() and np.all(c[given] == np.floor(c[given])):
        big[:] = True
    return np.where(big[:, None], c / 255.0, c)


def _face_table(lines, idx, nv, path):
    """(sizes (f,), corner vertex indices (sum(sizes),), face colours (f, 4) float64 in 0..1,
    NaN where a face has none (alpha NaN where it has 3 numbers), or None) of the face lines."""
    values, counts = numbers_of_lines(lines, idx, 0, "auto", path, "face")
    offsets = np.cumsum(counts) - counts
    sizes = values[offsets] if len(idx) else np.zeros(0)  # every kept line has a token
    extra = counts - 1 - sizes
    bad = (sizes < 3) | (sizes != np.floor(sizes)) | (extra < 0) | (extra > 4)  # ints or floats
    if np.any(bad):
        j = int(np.argmax(bad))
        raise MeshFormatError(
            f"a face needs 'n i0 .. i(n-1) [colour]' with n >= 3, got {int(counts[j])} numbers",
            path,
            line=int(idx[j]) + 1,
        )
    sizes, extra = sizes.astype(np.int64), extra.astype(np.int64)
    first = np.repeat(offsets + 1, sizes)
    corner = first + np.arange(len(first)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    vi = values[corner]
    bad = (vi < 0) | (vi >= nv)
    if vi.dtype.kind == "f":
        bad |= vi != np.floor(vi)
    if np.any(bad):
        j = int(np.argmax(bad))
        line = int(np.repeat(idx, sizes)[j]) + 1
        raise MeshFormatError(f"vertex index {vi[j]:g} out of range (0..{nv - 1})", path, line=line)
    return sizes, vi.astype(np.int64), _face_colours(values, offsets + 1 + sizes, extra, idx, path)


def _face_colours(values, at, extra, idx, path) -> np.ndarray | None:
    """(f, 4) colours of the faces whose colour has 3 or 4 numbers starting at ``values[at]``;
    a colormap index (1 number) or 2 numbers is ignored with a DurerWarning. None when no
    face has a colour."""
    if not extra.any():  # the usual file: skip the table
        return None
    colours = np.full((len(extra), 4), np.nan)
    for k in (3, 4):
        rows = np.flatnonzero(extra == k)
        colours[rows, :k] = values[at[rows, None] + np.arange(k)]
    odd = np.flatnonzero((extra == 1) | (extra == 2))
    if len(odd):
        n = len(odd)
        warnings.warn(
            f"{path}:{int(idx[odd[0]]) + 1}: face colours of 1 number (a colormap "
            f"index) or 2 are ignored ({n} face{'s' * (n > 1)})",
            DurerWarning,
            stacklevel=4,
        )
    return _unit_colours(colours)


#: geomview's colour of the uncoloured faces of a file where other faces have one
_GEOMVIEW_GREY = 0.666


def _split_by_face_colour(vi, sizes, face_colours, own, nv):
    """Give coloured faces vertices of their colour: one copy of a vertex per distinct colour
    of the faces around it; the corners of uncoloured faces keep the vertex itself.

    vi : (c,) corner vertex indices; face_colours : (f, 4) (NaN rows: no colour, NaN alpha:
    none given); own : (nv, 3 | 4) vertex colours or None.
    Returns (corner vertex indices (c,), source vertex of each new vertex (n,), colours (n, 3|4)).
    """
    has = ~np.isnan(face_colours[:, 0])
    width = 4 if (own is not None and own.shape[1] == 4) or not np.all(np.isnan(face_colours[has, 3])) else 3
    table, cid = np.unique(np.nan_to_num(face_colours[has, :width], nan=1.0), axis=0, return_inverse=True)
    face_id = np.full(len(has), -1, np.int64)
    face_id[has] = cid.reshape(-1)
    k = len(table) + 1
    keys, inverse = np.unique(vi * k + np.repeat(face_id, sizes) + 1, return_inverse=True)
    kv, kc = keys // k, keys % k - 1  # each (vertex, colour id) pair; -1: the vertex's own
    first = np.concatenate(([True], kv[1:] != kv[:-1]))
    slot = np.where(first, kv, nv + np.cumsum(~first) - 1)  # a vertex's first pair keeps it
    source = np.concatenate((np.arange(nv), kv[~first]))
    base = np.ones((nv, width))  # alpha 1 where none is given
    if own is None:
        base[:, :3] = _GEOMVIEW_GREY
    else:
        base[:, : own.shape[1]] = own
    colours = base[source]
    coloured = kc >= 0
    colours[slot[coloured]] = table[kc[coloured]]
    return slot[inverse.reshape(-1)], source, colours


def _warn_alpha(vertex_colours, face_colours, path) -> None:
    """One DurerWarning when some colour of the file has alpha below 1 (drawn opaque)."""
    # NaN alpha (a colour of 3 numbers) compares False
    n = 0 if face_colours is None else int(np.count_nonzero(face_colours[:, 3] < 1.0))
    if vertex_colours is not None and vertex_colours.shape[1] == 4:
        n += int(np.count_nonzero(vertex_colours[:, 3] < 1.0))
    if n:
        warnings.warn(
            f"{path}: {n} colour{'s' * (n > 1)} with alpha below 1: kept as the mesh "
            "colours' 4th column, but durer draws vertex and face colours opaque",
            DurerWarning,
            stacklevel=3,
        )


def read_off(path) -> TriangleMesh:
    """Read the OFF file at ``path``. Raises MeshFormatError naming the line of bad input.

    The faces keep the file's winding; :func:`durer.io.load` turns an inside-out closed mesh
    the right way out (``orient=False`` keeps it).
    """
    data = read_bytes(path)
    lines, keep = _content_lines(data, path)
    flags, nv, nf, pos = _header(lines, keep, path)
    if len(keep) < pos + nv + nf:
        raise MeshFormatError(
            f"file ends early: the header promises {nv} vertices and {nf} "
            f"faces, the file has {len(keep) - pos} more lines",
            path,
            line=len(lines),
        )
    v_idx, f_idx = keep[pos : pos + nv], keep[pos + nv : pos + nv + nf]
    vertices, normals, colours, uvs = _vertex_table(lines, v_idx, flags, path)
    sizes, vi, face_colours = _face_table(lines, f_idx, nv, path)
    tris, _ = triangulate_polygons(sizes, vertices[vi])
    _warn_alpha(colours, face_colours, path)
    if face_colours is not None and not np.all(np.isnan(face_colours[:, 0])):
        vi, source, colours = _split_by_face_colour(vi, sizes, face_colours, colours, nv)
        vertices = vertices[source]
        normals, uvs = (None if a is None else a[source] for a in (normals, uvs))
    return TriangleMesh(
        vertices,
        vi[tris],
        normals=normals,
        uvs=uvs,
        colors=colours,
        name=os.path.splitext(os.path.basename(os.fspath(path)))[0],
    )


def write_off(mesh: TriangleMesh, path, *, normals: bool = True, colors: bool = True, uvs: bool = True) -> None:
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
        out.append(((" ".join(["%r"] * table.shape[1]) + "\n") * len(table)) % tuple(table.ravel().tolist()))
    if mesh.n_faces:
        out.append(("3 %d %d %d\n" * mesh.n_faces) % tuple(mesh.faces.ravel().tolist()))
    with atomic_write(path, "w", newline="\n") as f:
        f.write("".join(out))

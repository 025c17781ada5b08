"""STL, ASCII and binary: read (kind told by content) and write (binary unless asked).

A binary file is one whose size is exactly 84 + 50 n, n being the triangle count in bytes
80..84, whatever its first bytes say (binary headers often begin with "solid" too). The
stored facet normals are ignored (the mesh derives its own), and corners are welded into
shared vertices by exact position, in order of first use.
"""

from __future__ import annotations

import os
import re

import numpy as np

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io._text import check_utf8, parse_block, read_bytes
from durer.io.atomic import atomic_write

__all__ = ["read_stl", "write_stl", "is_binary_stl", "weld"]

_RECORD = np.dtype([("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
# token offsets, relative to "facet", of the words a facet must have
_FACET_WORDS = {
    1: b"normal",
    5: b"outer",
    6: b"loop",
    7: b"vertex",
    11: b"vertex",
    15: b"vertex",
    19: b"endloop",
    20: b"endfacet",
}
_FACET_NUMBERS = [2, 3, 4, 8, 9, 10, 12, 13, 14, 16, 17, 18]


def weld(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge exactly equal points (-0.0 equal to 0.0).

    points : (k, 3) float64. Returns (unique : (n, 3) float64 in order of first occurrence,
    inverse : (k,) int64 with ``unique[inverse] == points``).
    """
    if len(points) == 0:
        return np.zeros((0, 3)), np.zeros(0, np.int64)
    p = np.ascontiguousarray(points, dtype=np.float64) + 0.0  # -0.0 + 0.0 is +0.0
    bits = p.view(np.uint64)
    # sort by a 64-bit mix of the three bit patterns (one argsort, not a 3-key lexsort) ...
    key = (
        (bits[:, 0] * np.uint64(0x9E3779B97F4A7C15))
        ^ (bits[:, 1] * np.uint64(0xC2B2AE3D27D4EB4F))
        ^ (bits[:, 2] * np.uint64(0x165667B19E3779F9))
    )
    order = np.argsort(key, kind="stable")
    s, ks = bits[order], key[order]
    same_key = ks[1:] == ks[:-1]
    same_row = (s[1:, 0] == s[:-1, 0]) & (s[1:, 1] == s[:-1, 1]) & (s[1:, 2] == s[:-1, 2])
    if np.any(same_key & ~same_row):  # ... unless two different points share a key
        order = np.lexsort((bits[:, 2], bits[:, 1], bits[:, 0]))
        s = bits[order]
        same_row = (s[1:, 0] == s[:-1, 0]) & (s[1:, 1] == s[:-1, 1]) & (s[1:, 2] == s[:-1, 2])
    new = np.ones(len(s), dtype=bool)
    new[1:] = ~same_row
    group = np.cumsum(new) - 1  # sorted group of each sorted point
    first = order[new]  # first occurrence (lexsort is stable) of each group
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    inverse = np.empty(len(p), dtype=np.int64)
    inverse[order] = rank[group]
    return points[np.sort(first)], inverse


def is_binary_stl(data: bytes) -> bool:
    """True if the size of ``data`` is exactly what its binary triangle count says."""
    if len(data) < 84:
        return False
    n = int.from_bytes(data[80:84], "little")
    return len(data) == 84 + 50 * n


def _mesh(corners: np.ndarray, name: str) -> TriangleMesh:
    vertices, inverse = weld(corners.reshape(-1, 3))
    return TriangleMesh(vertices, inverse.reshape(-1, 3), name=name)


def _read_binary(data: bytes, path, name) -> TriangleMesh:
    if len(data) < 84:
        raise MeshFormatError(
            f"too short for a binary STL ({len(data)} bytes, the header alone is 84)", path, offset=len(data)
        )
    n = int.from_bytes(data[80:84], "little")
    want = 84 + 50 * n
    if len(data) != want:
        at = min(len(data), want)
        what = "truncated" if len(data) < want else "has extra bytes"
        raise MeshFormatError(
            f"binary STL {what}: {n} triangles need {want} bytes, the file has {len(data)} (or it is not an STL file)",
            path,
            offset=at,
        )
    rec = np.frombuffer(data, dtype=_RECORD, count=n, offset=84)
    corners = rec["corners"].astype(np.float64)
    if not np.all(np.isfinite(corners)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(corners.reshape(n, 9)), axis=1))[0])
        raise MeshFormatError(f"triangle {bad} has a non-finite coordinate", path, offset=84 + 50 * bad + 12)
    return _mesh(corners, name)


def _token_line(data: bytes, k: int) -> int:
    """Line number of the k-th whitespace-separated token of ``data`` (error path only)."""
    for i, m in enumerate(re.finditer(rb"\S+", data)):
        if i == k:
            return data.count(b"\n", 0, m.start()) + 1
    return data.count(b"\n") + 1


def _ascii_structure(tokens: np.ndarray, data: bytes, path) -> np.ndarray:
    """Token index of every ``facet``, after checking each facet's words; names a bad line."""
    facet = np.flatnonzero(tokens == b"facet")
    n_tok = len(tokens)
    for off, word in _FACET_WORDS.items():
        at = facet + off
        bad = (at >= n_tok) | (tokens[np.minimum(at, n_tok - 1)] != word)
        if np.any(bad):
            k = int(min(at[np.argmax(bad)], n_tok - 1))
            raise MeshFormatError(f"expected '{word.decode()}' in a facet", path, line=_token_line(data, k))
    after = facet + 21  # what follows a facet: another one, or the end of the solid
    follower = tokens[np.minimum(after, n_tok - 1)]
    bad = (after >= n_tok) | ((follower != b"facet") & (follower != b"endsolid"))
    if np.any(bad):
        k = int(min(after[np.argmax(bad)], n_tok - 1))
        raise MeshFormatError("expected 'facet' or 'endsolid' after 'endfacet'", path, line=_token_line(data, k))
    n_vertex = int(np.count_nonzero(tokens == b"vertex"))
    if n_vertex != 3 * len(facet):
        extra = np.flatnonzero(tokens == b"vertex")
        inside = np.isin(extra, np.concatenate([facet + o for o in (7, 11, 15)]))
        k = int(extra[np.argmax(~inside)])
        raise MeshFormatError("a facet must have exactly 3 vertices", path, line=_token_line(data, k))
    return facet


def _read_ascii(data: bytes, path, name) -> TriangleMesh:
    check_utf8(data, path)
    low = data.lower()
    tokens = np.array(low.split())
    if len(tokens) == 0 or tokens[0] != b"solid":
        raise MeshFormatError("not an STL file: ASCII STL starts with 'solid'", path, line=1)
    if b"endsolid" not in low:
        raise MeshFormatError("ASCII STL ends early: no 'endsolid'", path, line=data.count(b"\n") + 1)
    facet = _ascii_structure(tokens, data, path)
    at = (facet[:, None] + np.array(_FACET_NUMBERS)).ravel()
    raw = tokens[at].tolist()
    values = parse_block(b" ".join(raw), np.float64, len(raw))
    if values is None or not np.all(np.isfinite(values)):
        for j, t in enumerate(raw):
            v = parse_block(t, np.float64, 1)
            if v is None or not np.isfinite(v[0]):
                raise MeshFormatError(
                    f"{t.decode()!r} is not a finite number", path, line=_token_line(data, int(at[j]))
                )
    corners = values.reshape(-1, 4, 3)[:, 1:, :]
    first = data.split(b"\n", 1)[0].split()
    solid = b" ".join(first[1:]).decode("utf-8", "replace") if len(first) > 1 else ""
    return _mesh(corners, solid or name)


def read_stl(path) -> TriangleMesh:
    """Read the STL file at ``path`` (ASCII or binary, told apart by content).

    Raises MeshFormatError naming the line (ASCII) or byte offset (binary) of bad input.
    """
    data = read_bytes(path)
    name = os.path.splitext(os.path.basename(os.fspath(path)))[0]
    if not data:
        raise MeshFormatError("empty file", path)
    if is_binary_stl(data):
        return _read_binary(data, path, name)
    if data.lstrip()[:5].lower() == b"solid":
        # ASCII if it reads like ASCII; else a binary header that happens to say "solid"
        head, tail = data[:1024].lower(), data[-1024:].lower()
        if b"facet" in head or b"endsolid" in tail or len(data) < 84:
            return _read_ascii(data, path, name)
    return _read_binary(data, path, name)


def _face_normals(corners: np.ndarray) -> np.ndarray:
    """(m, 3) unit normals of (m, 3, 3) triangles, zero for degenerate ones."""
    n = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def write_stl(mesh: TriangleMesh, path, *, ascii: bool = False) -> None:
    """Write ``mesh`` as STL at ``path``, atomically.

    Binary (float32, the default) or ASCII (``ascii=True``, floats at repr precision, so
    reading back gives the same float64 values). Only triangles are kept: no normals, uvs,
    colours or groups.
    """
    corners = mesh.vertices[mesh.faces]
    normals = _face_normals(corners)
    if ascii:
        name = "_".join(str(mesh.name or "durer").split())
        rows = np.concatenate((normals[:, None, :], corners), axis=1).reshape(len(corners), 12)
        facet = "facet normal %r %r %r\n  outer loop\n" + "    vertex %r %r %r\n" * 3 + "  endloop\nendfacet\n"
        body = (facet * len(rows)) % tuple(rows.ravel().tolist()) if len(rows) else ""
        with atomic_write(path, "w", newline="\n") as f:
            f.write(f"solid {name}\n{body}endsolid {name}\n")
        return
    rec = np.zeros(len(corners), dtype=_RECORD)
    rec["normal"] = normals
    rec["corners"] = corners
    header = b"binary STL written by durer".ljust(80, b" ")
    with atomic_write(path, "wb") as f:
        f.write(header)
        f.write(np.uint32(len(rec)).tobytes())
        f.write(rec.tobytes())

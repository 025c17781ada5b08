"""Wavefront OBJ reader.

Reads ``v`` (with optional ``r g b`` after xyz), ``vt``, ``vn``, ``f`` in every index form
(``v``, ``v/vt``, ``v//vn``, ``v/vt/vn``, negative = relative), polygons of any size
(triangulated), ``o`` / ``g`` / ``usemtl`` groups and ``mtllib`` materials. Numbers are parsed
in bulk per statement kind; a line-by-line pass runs only to name the line of an error.

Groups: one per distinct (group or object name, material) pair, in order of first use;
``face_groups`` indexes both ``group_names`` and ``materials``.

Text is UTF-8; a line that is not (a Latin-1 name or comment from an older exporter) is read
as Latin-1 with a DurerWarning naming the file and line. A file that is not UTF-8 and holds
NUL bytes is binary: MeshFormatError.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.io._corners import rows_at, split_corners
from durer.io._polygon import triangulate_polygons
from durer.io._text import (
    IS_SPACE,
    LineIndex,
    blank_comments,
    number,
    numbers_of_lines,
    parse_block,
    read_bytes,
    resolve,
    token_layout,
    utf8_or_latin1,
)
from durer.io.mtl import read_mtl

__all__ = ["read_obj"]

_SKIP, _V, _VT, _VN, _F, _OTHER = range(6)
# statements that are valid OBJ but carry nothing a triangle mesh keeps
_IGNORED = {
    "s",
    "l",
    "p",
    "vp",
    "mg",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "bevel",
    "c_interp",
    "d_interp",
    "lod",
    "shadow_obj",
    "trace_obj",
    "ctech",
    "stech",
    "maplib",
    "usemap",
    "call",
    "csh",
}


def _prepare(data: bytes, path) -> LineIndex:
    """Validate the text and index its lines (CR as space, so line numbers hold)."""
    if not data.strip():
        raise MeshFormatError("empty file", path)
    data = utf8_or_latin1(data, path, stacklevel=4)  # Latin-1 from older exporters: a warning
    if b"\r" in data:
        data = data.replace(b"\r", b" ")
    if b"\\\n" in data:  # a continued line: join it to the next
        data = data.replace(b"\\\n", b"  ")
    data = blank_comments(data, inline_only=True)  # 'f 1 2 3 # note' parses in bulk
    lines = LineIndex(data)
    c0 = lines.head(1)[:, 0]
    spaced = np.flatnonzero(IS_SPACE[c0] & (c0 != 10)).tolist()
    if any(lines.line(i).strip() for i in spaced):  # indented statements: strip them
        lines = LineIndex(b"\n".join(s.lstrip(b" \t\v\f") for s in data.split(b"\n")))
    return lines


def _classify(lines: LineIndex) -> np.ndarray:
    """(n,) int8 statement kind of every line."""
    h = lines.head(3)
    c0, c1, c2 = h[:, 0], h[:, 1], h[:, 2]
    kind = np.full(len(lines), _OTHER, dtype=np.int8)
    kind[(c0 == ord("#")) | IS_SPACE[c0]] = _SKIP
    v = c0 == ord("v")
    kind[v & IS_SPACE[c1]] = _V
    kind[v & (c1 == ord("t")) & IS_SPACE[c2]] = _VT
    kind[v & (c1 == ord("n")) & IS_SPACE[c2]] = _VN
    kind[(c0 == ord("f")) & IS_SPACE[c1]] = _F
    return kind


def _bad_count(lines, idx, counts, ok, path, message):
    bad = np.flatnonzero(~ok)
    if len(bad):
        i = int(idx[bad[0]])
        raise MeshFormatError(message.format(n=int(counts[bad[0]])), path, line=i + 1)


def _rows(values, counts, width, fill) -> np.ndarray:
    """(lines, width) table of per-line values, short lines padded with ``fill``."""
    if len(counts) and np.all(counts == counts[0]) and counts[0] >= width:
        return values.reshape(len(counts), -1)[:, :width]
    out = np.full((len(counts), width), fill, dtype=np.float64)
    row = np.repeat(np.arange(len(counts)), counts)
    col = np.arange(len(values)) - np.repeat(np.cumsum(counts) - counts, counts)
    keep = col < width
    out[row[keep], col[keep]] = values[keep]
    return out


def _vertices(lines, kind, path):
    """(positions (n, 3), colours (n, 3|4) or None) from the ``v`` lines."""
    idx = np.flatnonzero(kind == _V)
    values, counts = numbers_of_lines(lines, idx, 1, np.float64, path, "vertex")
    _bad_count(
        lines,
        idx,
        counts,
        np.isin(counts, (3, 4, 6, 7)),
        path,
        "'v' needs x y z [w] or x y z r g b [a], got {n} numbers",
    )
    table = _rows(values, counts, 7, np.nan)
    _bad_count(lines, idx, counts, np.all(np.isfinite(table[:, :3]), axis=1), path, "a vertex position must be finite")
    colours = None
    if np.any(counts >= 6):
        colours = np.where(np.isnan(table[:, 3:7]), 1.0, table[:, 3:7])
        colours = colours if np.any(counts == 7) else colours[:, :3]
        if colours.size and colours.max() > 1.0:  # written as 0..255
            colours = colours / 255.0
    return np.ascontiguousarray(table[:, :3]), colours, idx


def _attributes(lines, kind, which, path):
    """``vt`` (n, 2) or ``vn`` (n, 3) table, and the line numbers it came from."""
    idx = np.flatnonzero(kind == which)
    what = "texture coordinate" if which == _VT else "normal"
    values, counts = numbers_of_lines(lines, idx, 2, np.float64, path, what)
    if which == _VT:
        _bad_count(lines, idx, counts, (counts >= 1) & (counts <= 3), path, "'vt' needs u [v [w]], got {n} numbers")
        return _rows(values, counts, 2, 0.0), idx
    _bad_count(lines, idx, counts, counts == 3, path, "'vn' needs x y z, got {n} numbers")
    return values.reshape(-1, 3), idx


def _face_fast(buf, line_starts):
    """Corner indices of a uniform block (every corner written the same way), else None.

    Returns (fields : (t, k) int64 with columns v[, vt][, vn], has_vt, has_vn, counts).
    """
    tok_start, counts = token_layout(buf, line_starts)
    ntok = int(counts.sum())
    slash = np.flatnonzero(buf == ord("/"))
    has_vt, has_vn = False, False
    if len(slash):
        per_tok = np.bincount(np.searchsorted(tok_start, slash, side="right") - 1, minlength=ntok)
        double = int(np.count_nonzero(buf[slash + 1] == ord("/")))
        if np.all(per_tok == 1) and double == 0:
            has_vt = True
        elif np.all(per_tok == 2) and double == 0:
            has_vt = has_vn = True
        elif np.all(per_tok == 2) and double == ntok:
            has_vn = True
            buf[slash[buf[slash + 1] == ord("/")]] = 32  # 'v//vn' -> 'v /vn'
        else:
            return None
        buf[slash] = 32
    k = 1 + has_vt + has_vn
    values = parse_block(buf.tobytes(), np.int64, ntok * k)
    if values is None:
        return None
    return values.reshape(ntok, k), has_vt, has_vn, counts


def _face_slow(lines, idx, path):
    """Line-by-line corner indices (0 where a corner has no vt / vn), naming a bad line."""
    rows, counts = [], np.zeros(len(idx), dtype=np.int64)
    for j, i in enumerate(idx.tolist()):
        tokens = lines.line(i)[1:].split(b"#", 1)[0].split()
        for t in tokens:
            parts = t.split(b"/")
            if len(parts) > 3 or parts[0] == b"":
                raise MeshFormatError(f"bad face corner {t.decode()!r}", path, line=i + 1)
            ints = [number(p, path, i + 1, "face index", int) if p else 0 for p in parts]
            if 0 in [v for v, p in zip(ints, parts) if p]:
                raise MeshFormatError("face index 0 (OBJ indices start at 1)", path, line=i + 1)
            rows.append((ints + [0, 0])[:3])
        counts[j] = len(tokens)
    table = np.array(rows, dtype=np.int64).reshape(-1, 3)
    return table, bool(np.any(table[:, 1])), bool(np.any(table[:, 2])), counts


def _resolve(raw, tok_line, defined_lines, n, path, what):
    """0-based indices from 1-based / negative ones (-1 where raw is 0: no index given)."""
    before = np.searchsorted(defined_lines, tok_line)  # elements defined above each corner
    out = np.where(raw > 0, raw - 1, np.where(raw < 0, raw + before, -1))
    bad = (raw != 0) & ((out < 0) | (out >= n))
    if np.any(bad):
        j = int(np.argmax(bad))
        raise MeshFormatError(f"{what} index {int(raw[j])} out of range ({n} defined)", path, line=int(tok_line[j]) + 1)
    return out


def _faces(lines, kind, path):
    """Per-line corner counts, corner line indices and raw (v, vt, vn) columns of ``f``."""
    idx = np.flatnonzero(kind == _F)
    buf, line_starts = lines.gather(idx, 1)
    fast = _face_fast(buf, line_starts)
    table, has_vt, has_vn, counts = fast if fast is not None else _face_slow(lines, idx, path)
    if fast is not None and table.size and np.any(table == 0):
        bad = int(np.flatnonzero(np.any(table == 0, axis=1))[0])
        line = int(np.repeat(idx, counts)[bad]) + 1
        raise MeshFormatError("face index 0 (OBJ indices start at 1)", path, line=line)
    _bad_count(lines, idx, counts, counts >= 3, path, "a face needs at least 3 vertices, got {n}")
    # the fast table has columns v[, vt][, vn]; the slow one always v, vt, vn
    n_col = table[:, -1] if fast is not None else table[:, 2]
    cols = [table[:, 0], table[:, 1] if has_vt else None, n_col if has_vn else None]
    return counts, np.repeat(idx, counts), cols


def _statements(lines, kind, path, materials, load_textures):
    """Walk the few non-numeric lines: group / material events, material libraries."""
    folder = os.path.dirname(os.path.abspath(path))
    events, libs, unknown, cache = [], {}, [], {}
    libs_ok = True
    name, mtl, first_object = None, None, None
    for i in np.flatnonzero(kind == _OTHER).tolist():
        parts = lines.text(i).split("#", 1)[0].split()
        if not parts:
            continue
        key, rest = parts[0], " ".join(parts[1:])
        if key in ("o", "g"):
            name = rest or "default"
            first_object = first_object or (name if key == "o" else None)
            events.append((i, name, mtl))
        elif key == "usemtl":
            mtl = rest or None
            events.append((i, name, mtl))
        elif key == "mtllib":
            if materials:
                libs_ok &= _load_libraries(rest, folder, libs, load_textures, cache, path)
        elif key not in _IGNORED:
            unknown.append((i, key))
    return events, libs, libs_ok, first_object, unknown


def _load_libraries(rest, folder, libs, load_textures, cache, path) -> bool:
    """Read the MTL file(s) of one ``mtllib`` line; False (and a warning) if one is missing."""
    whole = resolve(folder, rest)
    names = [whole] if os.path.isfile(whole) else [resolve(folder, n) for n in rest.split()]
    ok = True
    for lib in names:
        if not os.path.isfile(lib):
            warnings.warn(
                f"{path}: material library {lib!r} not found; default materials used", DurerWarning, stacklevel=4
            )
            ok = False
            continue
        libs.update(read_mtl(lib, textures=load_textures, cache=cache))
    return ok


def _groups(events, libs, libs_ok, face_lines, path):
    """(face_groups (p,) of each polygon, group_names, materials), or (None, [], []) when all
    faces share one group that names no material."""
    if not events:
        return None, [], []
    event_lines = np.array([e[0] for e in events])
    state = np.searchsorted(event_lines, face_lines) - 1  # -1: before the first event
    keys = [(None, None)] + [(e[1], e[2]) for e in events]
    key_id = {}
    state_key = np.array([key_id.setdefault(k, len(key_id)) for k in keys])
    face_key = state_key[state + 1]
    used, first = np.unique(face_key, return_index=True)
    order = used[np.argsort(first)]
    remap = np.zeros(len(key_id), dtype=np.int64)
    remap[order] = np.arange(len(order))
    by_id = {v: k for k, v in key_id.items()}
    if len(order) == 1 and by_id[int(order[0])][1] is None:
        return None, [], []  # one unnamed-material group (an 'o' line, say): nothing to keep
    names, mats = [], []
    for kid in order.tolist():
        gname, mname = by_id[kid]
        names.append(gname or "default")
        mat = libs.get(mname) if mname else None
        if mat is None:
            if mname and libs_ok:
                warnings.warn(f"{path}: material {mname!r} is not defined; default used", DurerWarning, stacklevel=4)
            mat = MeshMaterial(name=mname or "default")
        mats.append(mat)
    return remap[face_key], names, mats


def read_obj(path, *, materials: bool = True, textures: bool = True) -> TriangleMesh:
    """Read the OBJ file at ``path``.

    materials : read the ``mtllib`` files (a missing one is a DurerWarning).
    textures : decode the materials' texture images (a missing one is a DurerWarning).
    Raises MeshFormatError (naming the file and line) on malformed input.
    """
    lines = _prepare(read_bytes(path), path)
    kind = _classify(lines)
    vertices, colours, v_lines = _vertices(lines, kind, path)
    uv_table, vt_lines = _attributes(lines, kind, _VT, path)
    normal_table, vn_lines = _attributes(lines, kind, _VN, path)
    counts, corner_line, (raw_v, raw_t, raw_n) = _faces(lines, kind, path)
    if len(vertices) == 0:
        raise MeshFormatError("no vertex ('v') lines: not an OBJ file", path)
    events, libs, libs_ok, first_object, unknown = _statements(lines, kind, path, materials, textures)
    if unknown:
        warnings.warn(
            f"{path}:{unknown[0][0] + 1}: unknown OBJ statement {unknown[0][1]!r} ignored ({len(unknown)} such lines)",
            DurerWarning,
            stacklevel=2,
        )
    vi = _resolve(raw_v, corner_line, v_lines, len(vertices), path, "vertex")
    ti = None if raw_t is None else _resolve(raw_t, corner_line, vt_lines, len(uv_table), path, "texture coordinate")
    ni = None if raw_n is None else _resolve(raw_n, corner_line, vn_lines, len(normal_table), path, "normal")
    if ni is not None and np.any(ni < 0):
        ni = None  # some corners have no normal: let the mesh derive them all
    tris, poly = triangulate_polygons(counts, vertices[vi])
    corner_v, vpos, vattr = split_corners(len(vertices), vi, [ti, ni])
    faces = corner_v[tris]
    got = iter(vattr)  # split_corners returns the attributes that were given, in order
    uvs = None if ti is None else rows_at(uv_table, next(got))
    normals = None if ni is None else rows_at(normal_table, next(got))
    groups, names, mats = _groups(events, libs, libs_ok, np.flatnonzero(kind == _F), path)
    name = first_object or os.path.splitext(os.path.basename(os.fspath(path)))[0]
    return TriangleMesh(
        vertices[vpos],
        faces,
        normals=normals,
        uvs=uvs,
        colors=None if colours is None else colours[vpos],
        face_groups=None if groups is None else groups[poly],
        group_names=names,
        materials=mats,
        name=name,
    )

"""Decoding PLY element data (ASCII or binary) into columns, in bulk where rows are alike.

Each element becomes {property name: array}: a scalar property gives (n,) values, a list
property a ``PlyList`` (flat values, per-row lengths). Rows whose lists all have the same
lengths (the common case: all triangles) are read with one numpy structured dtype (binary) or
one reshape (ASCII); others fall back to a row-by-row walk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from durer.errors import MeshFormatError
from durer.io._text import IS_SPACE, parse_block
from durer.io.ply.header import PlyElement

__all__ = ["PlyList", "read_binary_element", "AsciiBody", "side_by_side"]


@dataclass
class PlyList:
    """A list property: ``values`` (t,) laid row after row, ``lengths`` (n,) per row."""

    values: np.ndarray
    lengths: np.ndarray
    row_starts: object  # (n,) where each row starts: byte offset, or ASCII token index
    same_length: int | None = None  # every row has this length (known when read as one block)

    def uniform(self) -> int | None:
        """The common row length, if every row has the same one."""
        if self.same_length is not None:
            return self.same_length
        if len(self.lengths) and np.all(self.lengths == self.lengths[0]):
            return int(self.lengths[0])
        return None


@dataclass(frozen=True)
class RowStarts:
    """Where row i of a block of equal rows starts: offset + i * stride, computed when asked."""

    offset: int
    stride: int

    def __getitem__(self, i):
        return self.offset + int(i) * self.stride


def _truncated(elem: PlyElement, path, at: int, need: int, have: int):
    return MeshFormatError(
        f"file ends inside element '{elem.name}' ({elem.size} rows): needs {need} more bytes, has {have}",
        path,
        offset=at,
    )


def _uniform_dtype(elem: PlyElement, lengths: list[int]) -> np.dtype:
    fields = []
    for j, p in enumerate(elem.properties):
        if p.count is None:
            fields.append((f"p{j}", p.type))
        else:
            fields.append((f"n{j}", p.count))
            fields.append((f"p{j}", p.type, (lengths[j],)))
    return np.dtype(fields)


def _first_row_lengths(data, elem, offset, path) -> list[int]:
    """List lengths of the element's first row (0 for scalar properties)."""
    lengths, at = [], offset
    for p in elem.properties:
        if p.count is None:
            lengths.append(0)
            at += p.type.itemsize
            continue
        if at + p.count.itemsize > len(data):
            raise _truncated(elem, path, at, p.count.itemsize, len(data) - at)
        n = int(np.frombuffer(data, p.count, 1, at)[0])
        if n < 0:
            raise MeshFormatError(f"negative list length {n} in '{elem.name}'", path, offset=at)
        lengths.append(n)
        at += p.count.itemsize + n * p.type.itemsize
    return lengths


def _binary_walk(data, elem, offset, path):
    """Row-by-row decoding of an element with lists of varying lengths (slow path)."""
    cols = {p.name: [] for p in elem.properties}
    lens = {p.name: [] for p in elem.properties if p.count is not None}
    starts, at = [], offset
    for _ in range(elem.size):
        starts.append(at)
        for p in elem.properties:
            n, width = 1, p.type.itemsize
            if p.count is not None:
                if at + p.count.itemsize > len(data):
                    raise _truncated(elem, path, at, p.count.itemsize, len(data) - at)
                n = int(np.frombuffer(data, p.count, 1, at)[0])
                if n < 0:
                    raise MeshFormatError(f"negative list length {n}", path, offset=at)
                at += p.count.itemsize
                lens[p.name].append(n)
            if at + n * width > len(data):
                raise _truncated(elem, path, at, n * width, len(data) - at)
            cols[p.name].append(np.frombuffer(data, p.type, n, at))
            at += n * width
    out = {}
    for p in elem.properties:
        flat = np.concatenate(cols[p.name]) if cols[p.name] else np.zeros(0, p.type)
        if p.count is None:
            out[p.name] = flat
        else:
            out[p.name] = PlyList(flat, np.array(lens[p.name], np.int64), np.array(starts))
    return out, at


def read_binary_element(data: bytes, elem: PlyElement, offset: int, path):
    """Decode ``elem`` starting at byte ``offset``; returns ({name: column}, next offset)."""
    if elem.size == 0:
        return {
            p.name: (
                np.zeros(0, p.type)
                if p.count is None
                else PlyList(np.zeros(0, p.type), np.zeros(0, np.int64), np.zeros(0))
            )
            for p in elem.properties
        }, offset
    lengths = _first_row_lengths(data, elem, offset, path) if elem.has_lists else None
    dt = _uniform_dtype(elem, lengths or [0] * len(elem.properties))
    need = dt.itemsize * elem.size
    if offset + need <= len(data) or not elem.has_lists:
        if offset + need > len(data):  # name the first row that is not all there
            whole = (len(data) - offset) // dt.itemsize
            raise MeshFormatError(
                f"file ends inside element '{elem.name}': row {whole} of "
                f"{elem.size} is incomplete ({need} bytes needed, "
                f"{len(data) - offset} left)",
                path,
                offset=offset + whole * dt.itemsize,
            )
        rows = np.frombuffer(data, dt, elem.size, offset)
        same = all(
            np.all(rows[f"n{j}"] == n)
            for j, (p, n) in enumerate(zip(elem.properties, lengths or []))
            if p.count is not None
        )
        if same:
            starts = RowStarts(offset, dt.itemsize)  # only error messages ask for one
            out = {}
            for j, p in enumerate(elem.properties):
                out[p.name] = (
                    rows[f"p{j}"]
                    if p.count is None
                    else PlyList(  # a view, read-only
                        _list_values(rows, j, p.type, lengths[j]),
                        np.broadcast_to(np.int64(lengths[j]), (elem.size,)),  # no copy
                        starts,
                        lengths[j],
                    )
                )
            return out, offset + need
    return _binary_walk(data, elem, offset, path)


def _list_values(rows: np.ndarray, j: int, dtype: np.dtype, n: int) -> np.ndarray:
    """(len(rows) * n,) the values of list property ``j`` of equal-length rows, row after row.

    A fresh, aligned array: the rows' bytes of the list are copied as one opaque ``V`` field
    (a memcpy per row), several times faster than copying the (n,) subarray field value by
    value, and the file's bytes are not kept.
    """
    if n == 0:
        return np.zeros(0, dtype)
    raw = np.dtype(
        {
            "names": ["v"],
            "formats": [f"V{n * dtype.itemsize}"],
            "offsets": [rows.dtype.fields[f"p{j}"][1]],
            "itemsize": rows.dtype.itemsize,
        }
    )
    return rows.view(raw)["v"].copy().view(dtype)


def side_by_side(cols: list[np.ndarray]) -> np.ndarray | None:
    """(n, k) view of k (n,) columns of one dtype that lie next to each other in each row of
    one structured array (x, y, z of a binary vertex element), or None where they do not."""
    first = cols[0]
    if first.ndim != 1 or first.base is None:
        return None
    at = first.__array_interface__["data"][0]
    for k, c in enumerate(cols):
        if (
            c.dtype != first.dtype
            or c.shape != first.shape
            or c.strides != first.strides
            or c.base is not first.base
            or c.__array_interface__["data"][0] != at + k * first.itemsize
        ):
            return None
    # element (i, k) is element i of cols[k]: the view reads only the columns' own bytes
    return np.lib.stride_tricks.as_strided(
        first, (len(first), len(cols)), (first.strides[0], first.itemsize), writeable=False
    )


class AsciiBody:
    """All numbers of an ASCII body, parsed at once, read element by element with a cursor."""

    def __init__(self, data: bytes, start: int, path):
        self.data, self.start, self.path = data, start, path
        buf = np.frombuffer(data, np.uint8, offset=start)
        is_tok = ~IS_SPACE[buf]
        begins = is_tok.copy()
        begins[1:] &= ~is_tok[:-1]
        self.token_at = np.flatnonzero(begins) + start  # byte offset of each token
        body = data[start:]
        self.values = parse_block(body, np.float64, len(self.token_at))
        if self.values is None:
            self._locate_bad_token()
        self.cursor = 0

    def _locate_bad_token(self):
        for k, at in enumerate(self.token_at.tolist()):
            end = at
            while end < len(self.data) and not IS_SPACE[self.data[end]]:
                end += 1
            if parse_block(self.data[at:end], np.float64, 1) is None:
                tok = self.data[at:end].decode("utf-8", "replace")
                raise MeshFormatError(f"{tok!r} is not a number", self.path, line=self.line_of_token(k))
        raise MeshFormatError("unreadable ASCII body", self.path)

    def line_of_token(self, k: int) -> int:
        at = int(self.token_at[min(k, len(self.token_at) - 1)]) if len(self.token_at) else 0
        return self.data.count(b"\n", 0, at) + 1

    def _typed(self, values: np.ndarray, tokens: np.ndarray, dtype: np.dtype, elem) -> np.ndarray:
        """``values`` as the property's type; an integer type must hold integers in range."""
        if dtype.kind == "f":
            return values.astype(dtype)
        info = np.iinfo(dtype)
        bad = (values != np.floor(values)) | (values < info.min) | (values > info.max)
        if np.any(bad):
            k = int(np.argmax(bad))
            raise MeshFormatError(
                f"{values[k]:g} is not a valid {dtype.name} in element '{elem.name}'",
                self.path,
                line=self.line_of_token(int(tokens[k])),
            )
        return values.astype(dtype)

    def _need(self, elem, k):
        if k > len(self.values):
            raise MeshFormatError(
                f"file ends inside element '{elem.name}' ({elem.size} rows)", self.path, line=self.data.count(b"\n") + 1
            )

    def read(self, elem: PlyElement):
        """Decode the next element; returns {name: column}."""
        v, c = self.values, self.cursor
        if elem.size == 0:
            return {
                p.name: np.zeros(0, p.type)
                if p.count is None
                else PlyList(np.zeros(0, p.type), np.zeros(0, np.int64), np.zeros(0, np.int64))
                for p in elem.properties
            }
        if not elem.has_lists:
            k = len(elem.properties)
            self._need(elem, c + k * elem.size)
            table = v[c : c + k * elem.size].reshape(elem.size, k)
            tokens = c + np.arange(k * elem.size).reshape(elem.size, k)
            self.cursor = c + k * elem.size
            return {p.name: self._typed(table[:, j], tokens[:, j], p.type, elem) for j, p in enumerate(elem.properties)}
        layout, width = [], 0  # first row: offset of each property, and the row's length
        for p in elem.properties:
            self._need(elem, c + width + 1)
            layout.append(width)
            width += 1 if p.count is None else 1 + int(v[c + width])
        rows = np.arange(elem.size) * width + c
        same = (
            (c + width * elem.size <= len(v))
            and elem.size > 0
            and all(
                np.all(v[rows + off] == v[c + off]) for p, off in zip(elem.properties, layout) if p.count is not None
            )
        )
        if not same:
            return self._walk(elem)
        self.cursor = c + width * elem.size
        out = {}
        for p, off in zip(elem.properties, layout):
            if p.count is None:
                out[p.name] = self._typed(v[rows + off], rows + off, p.type, elem)
            else:
                n = int(v[c + off])
                at = ((rows + off + 1)[:, None] + np.arange(n)).reshape(-1)
                out[p.name] = PlyList(self._typed(v[at], at, p.type, elem), np.full(elem.size, n, np.int64), rows + off)
        return out

    def _walk(self, elem: PlyElement):
        """Row-by-row decoding (lists of varying lengths)."""
        v = self.values
        cols = {p.name: [] for p in elem.properties}
        lens = {p.name: [] for p in elem.properties if p.count is not None}
        starts = {p.name: [] for p in elem.properties if p.count is not None}
        c = self.cursor
        at = {p.name: [] for p in elem.properties}  # token index of every value
        for _ in range(elem.size):
            for p in elem.properties:
                self._need(elem, c + 1)
                if p.count is None:
                    cols[p.name].append(v[c : c + 1])
                    at[p.name].append(np.arange(c, c + 1))
                    c += 1
                    continue
                n = v[c]
                if n < 0 or n != int(n):
                    raise MeshFormatError(
                        f"bad list length {n:g} in '{elem.name}'", self.path, line=self.line_of_token(c)
                    )
                starts[p.name].append(c)
                self._need(elem, c + 1 + int(n))
                cols[p.name].append(v[c + 1 : c + 1 + int(n)])
                at[p.name].append(np.arange(c + 1, c + 1 + int(n)))
                lens[p.name].append(int(n))
                c += 1 + int(n)
        self.cursor = c
        out = {}
        for p in elem.properties:
            flat = np.concatenate(cols[p.name]) if cols[p.name] else np.zeros(0)
            tokens = np.concatenate(at[p.name]) if at[p.name] else np.zeros(0, np.int64)
            flat = self._typed(flat, tokens, p.type, elem)
            out[p.name] = (
                flat
                if p.count is None
                else PlyList(flat, np.array(lens[p.name], np.int64), np.array(starts[p.name], np.int64))
            )
        return out

"""Shared machinery of the text readers: reading a file, lines as offsets, numbers in bulk.

Numbers are parsed for a whole block of lines at once (numpy's C parser over the joined bytes);
when that fails, the caller re-parses line by line, which is slow but names the bad line.
"""

from __future__ import annotations

import os
import stat
import threading
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError

__all__ = [
    "IS_SPACE",
    "LineIndex",
    "blank_comments",
    "check_utf8",
    "count_tokens",
    "not_utf8",
    "parse_block",
    "read_bytes",
    "read_file",
    "read_reused",
    "token_layout",
    "utf8_or_latin1",
]

#: True for the bytes that separate tokens in every text format here (space, \t, \n, \v, \f, \r).
IS_SPACE = np.zeros(256, dtype=bool)
IS_SPACE[[9, 10, 11, 12, 13, 32]] = True


def read_file(path, into=None, *, kind: str = "file", error=None):
    """``into(f)`` on ``path`` opened for binary reading (by default all its bytes).

    An OSError becomes the durer error ``error(message)`` (default: a MeshFormatError naming
    ``path``), the message one of: ``no such {kind}``, ``is a folder, not a file``,
    ``cannot read the {kind} ({reason})``. Scene readers pass an error that puts the path first.
    """
    try:
        with open(path, "rb") as f:
            return f.read() if into is None else into(f)
    except OSError as e:
        if isinstance(e, FileNotFoundError):
            message = f"no such {kind}"
        elif isinstance(e, IsADirectoryError):
            message = "is a folder, not a file"
        else:
            message = f"cannot read the {kind} ({e.strerror or e})"
        raise (error or (lambda m: MeshFormatError(m, path)))(message) from None


def not_utf8(data: bytes, e: UnicodeDecodeError) -> tuple[int, str]:
    """The line (1-based) of the byte ``e`` stopped at, and a message naming that byte."""
    return data.count(b"\n", 0, e.start) + 1, f"byte 0x{data[e.start]:02x} is not UTF-8 text"


def read_bytes(path) -> bytes:
    """The whole file at ``path``, or a MeshFormatError saying why it cannot be read."""
    return read_file(path)


#: files up to this size go into one buffer per thread, kept for the next read (see read_reused)
REUSE_MAX = 32 << 20


class _Scratch(threading.local):
    array = np.zeros(0, np.uint8)


_scratch = _Scratch()


def read_reused(path) -> np.ndarray:
    """The whole file at ``path`` as a read-only (n,) uint8 array that the next call in this
    thread overwrites, for readers that copy out everything they keep.

    The buffer (files up to REUSE_MAX bytes; larger ones get a fresh array) stays allocated
    between reads, so a read skips the page faults of fresh memory, which cost a PLY reader
    more than the read itself. MeshFormatError as :func:`read_bytes`.
    """

    def into(f):
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode):  # a pipe or device: its size is not known up front
            return np.frombuffer(f.read(), np.uint8)
        buf = _scratch.array
        if st.st_size > REUSE_MAX:
            buf = np.empty(st.st_size, np.uint8)
        elif len(buf) < st.st_size:
            buf = _scratch.array = np.empty(st.st_size, np.uint8)
        got, view = 0, memoryview(buf)
        while got < st.st_size:  # the size at open: a file that grows meanwhile is cut there
            k = f.readinto(view[got : st.st_size])
            if not k:
                break
            got += k
        out = buf[:got]
        out.flags.writeable = False
        return out

    return read_file(path, into)


def check_utf8(data: bytes, path, start: int = 0) -> None:
    """Raise a MeshFormatError naming the line of the first byte that is not UTF-8."""
    try:
        data.decode("utf-8") if start == 0 else data[start:].decode("utf-8")
    except UnicodeDecodeError as e:
        at = start + e.start
        line = data.count(b"\n", 0, at) + 1
        raise MeshFormatError(
            f"byte 0x{data[at]:02x} at offset {at} is not UTF-8 text (is this a binary file?)", path, line=line
        ) from None


def blank_comments(data: bytes, inline_only: bool = False) -> bytes:
    """``data`` with every '#' comment (to the end of its line) turned into spaces.

    Offsets and line numbers stay as they were. inline_only: leave comments that start a line
    alone (a reader that skips such lines itself need not pay for them).
    """
    arr = np.frombuffer(data, dtype=np.uint8)
    hashes = np.flatnonzero(arr == 35)
    if inline_only and len(hashes):
        hashes = hashes[(hashes > 0) & (arr[np.maximum(hashes - 1, 0)] != 10)]
    if len(hashes) == 0:
        return data
    nl = np.flatnonzero(arr == 10)
    ends = np.append(nl, len(arr))[np.searchsorted(nl, hashes)]
    if len(hashes) < 4096:  # the usual few: blank slice by slice
        out = bytearray(data)
        for h, e in zip(hashes.tolist(), ends.tolist()):
            out[h:e] = b" " * (e - h)
        return bytes(out)
    mark = np.zeros(len(arr) + 1, dtype=np.int32)  # +1 where a comment starts, -1 where it ends
    np.add.at(mark, hashes, 1)
    np.add.at(mark, ends, -1)
    out = arr.copy()
    out[np.cumsum(mark[:-1]) > 0] = 32
    return out.tobytes()


def count_tokens(data: bytes) -> int:
    """Number of whitespace-separated tokens in ``data``."""
    if not data:
        return 0
    is_tok = ~IS_SPACE[np.frombuffer(data, dtype=np.uint8)]
    return int(is_tok[0]) + int(np.count_nonzero(is_tok[1:] & ~is_tok[:-1]))


class LineIndex:
    """Where each line of a text file starts and ends, as arrays, without one object per line.

    data : the file's bytes (``\\r`` already turned into spaces).
    starts, ends : (n,) int64 offsets; line i is ``data[starts[i]:ends[i]]`` (no newline).
    Line numbers in messages are ``i + 1``.
    """

    def __init__(self, data: bytes):
        self.data = data
        self.arr = np.frombuffer(data, dtype=np.uint8)
        nl = np.flatnonzero(self.arr == 10)
        self.starts = np.concatenate(([0], nl + 1)).astype(np.int64)
        self.ends = np.concatenate((nl, [len(data)])).astype(np.int64)
        if len(self.starts) > 1 and self.starts[-1] == len(data):  # no line after a final \n
            self.starts, self.ends = self.starts[:-1], self.ends[:-1]

    def __len__(self) -> int:
        return len(self.starts)

    def line(self, i: int) -> bytes:
        return self.data[self.starts[i] : self.ends[i]]

    def text(self, i: int) -> str:
        return self.line(i).decode("utf-8", "replace")

    def head(self, k: int) -> np.ndarray:
        """(n, k) uint8: the first k bytes of every line, padded with newlines."""
        padded = np.concatenate((self.arr, np.full(k, 10, dtype=np.uint8)))
        # past a line's end, min() lands on its own newline (or the padding after the last line)
        return np.stack([padded[np.minimum(self.starts + j, self.ends)] for j in range(k)], axis=1)

    def line_of_offset(self, offset: int) -> int:
        """1-based number of the line holding byte ``offset``."""
        return int(np.searchsorted(self.starts, offset, side="right"))

    def gather(self, idx: np.ndarray, skip: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """The lines ``idx`` (ascending) joined by newlines, their first ``skip`` bytes blanked.

        Returns (buf : (b,) uint8 writable, line_starts : (len(idx),) int64 offsets in buf).
        Runs of consecutive lines are copied as one slice, so a file written block by block
        (all ``v`` lines, then all ``f`` lines) costs a few copies, not one per line.
        """
        s, e = self.starts[idx], self.ends[idx]
        if len(idx) == 0:
            return np.zeros(0, np.uint8), np.zeros(0, np.int64)
        brk = np.flatnonzero(np.diff(idx) != 1) + 1
        first = np.concatenate(([0], brk)).tolist()
        last = (np.concatenate((brk, [len(idx)])) - 1).tolist()
        d = self.data
        sl, el = s.tolist(), e.tolist()
        joined = b"\n".join([d[sl[a] : el[b]] for a, b in zip(first, last)]) + b"\n"
        buf = np.frombuffer(joined, dtype=np.uint8).copy()
        lengths = e - s
        line_starts = np.concatenate(([0], np.cumsum(lengths + 1)[:-1])).astype(np.int64)
        if skip:
            pos = line_starts[:, None] + np.arange(skip)
            buf[pos[pos < len(buf)]] = 32
        return buf, line_starts


def token_layout(buf: np.ndarray, line_starts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Token starts and per-line token counts of a block made by :meth:`LineIndex.gather`.

    Returns (token_start : (t,) int64 offsets, counts : (lines,) int64).
    """
    is_tok = ~IS_SPACE[buf]
    begins = is_tok.copy()
    begins[1:] &= ~is_tok[:-1]
    token_start = np.flatnonzero(begins)
    per_line = np.searchsorted(token_start, line_starts, side="left")
    counts = np.diff(np.concatenate((per_line, [len(token_start)])))
    return token_start, counts


def parse_block(block: bytes, dtype, expected: int) -> np.ndarray | None:
    """Parse ``expected`` whitespace-separated numbers from ``block``; None if that fails.

    Integers beyond +-2**62 count as failures (numpy saturates them silently).
    """
    if expected == 0:
        return np.zeros(0, dtype=dtype)
    try:
        values = np.fromstring(block, dtype=dtype, sep=" ")
    except ValueError:
        return None
    if len(values) != expected:
        return None
    if np.issubdtype(values.dtype, np.integer) and len(values):
        if values.max() > 2**62 or values.min() < -(2**62):
            return None
    return values


def number(token: bytes | str, path, line: int, what: str, kind=float):
    """One number for the slow, line-by-line paths, or a MeshFormatError naming the line."""
    try:
        value = kind(token)
        if kind is int and abs(value) > 2**62:
            raise OverflowError
        return value
    except (ValueError, OverflowError):
        t = token.decode("utf-8", "replace") if isinstance(token, bytes) else token
        noun = "an integer" if kind is int else "a number"
        raise MeshFormatError(f"{what}: {t!r} is not {noun}", path, line=line) from None


def resolve(folder: str, name: str) -> str:
    """A file named inside a mesh file, relative to that file's folder ('\\' read as '/')."""
    name = name.strip().strip('"')
    if os.sep == "/":
        name = name.replace("\\", "/")
    return name if os.path.isabs(name) else os.path.normpath(os.path.join(folder, name))


def numbers_of_lines(lines: LineIndex, idx: np.ndarray, skip: int, dtype, path, what: str):
    """The numbers on lines ``idx`` after their first ``skip`` bytes, and how many on each.

    dtype "auto" gives int64 where every token is an integer, float64 otherwise.
    Returns (values : (t,) dtype, counts : (len(idx),) int64). Fast path: one bulk parse;
    on failure (a bad token, an inline '#' comment) the lines are parsed one by one, which
    either succeeds or raises a MeshFormatError naming the first bad line.
    """
    buf, line_starts = lines.gather(idx, skip)
    _, counts = token_layout(buf, line_starts)
    block = buf.tobytes()
    if dtype == "auto":  # integers if every token is one (faster to parse), else floats
        values = parse_block(block, np.int64, int(counts.sum()))
        if values is not None:
            return values, counts
        dtype = np.float64
    values = parse_block(block, dtype, int(counts.sum()))
    if values is not None:
        return values, counts
    kind = int if np.issubdtype(np.dtype(dtype), np.integer) else float
    out, counts = [], np.zeros(len(idx), dtype=np.int64)
    for j, i in enumerate(idx.tolist()):
        tokens = lines.line(i)[skip:].split(b"#", 1)[0].split()
        out.extend(number(t, path, i + 1, what, kind) for t in tokens)
        counts[j] = len(tokens)
    return np.array(out, dtype=dtype), counts


def utf8_or_latin1(data: bytes, path, stacklevel: int = 3) -> bytes:
    """``data`` as UTF-8 text, its lines that are not UTF-8 transcoded from Latin-1.

    One DurerWarning names the file, the first such line and how many there are; the other
    lines' bytes and every line number stay as they were. A file that is not UTF-8 and holds
    NUL bytes is binary: MeshFormatError naming the first byte that is not UTF-8
    (:func:`check_utf8`).
    """
    try:
        data.decode("utf-8")
        return data
    except UnicodeDecodeError:
        if b"\0" in data:
            check_utf8(data, path)
    arr = np.frombuffer(data, dtype=np.uint8)
    nl = np.flatnonzero(arr == 10)
    starts, ends = np.concatenate(([0], nl + 1)), np.append(nl, len(data))
    pieces, pos, bad = [], 0, []
    for i in np.unique(np.searchsorted(nl, np.flatnonzero(arr >= 0x80))).tolist():
        s, e = int(starts[i]), int(ends[i])  # only lines with bytes above 0x7f can be bad
        try:
            data[s:e].decode("utf-8")
        except UnicodeDecodeError:
            pieces += [data[pos:s], data[s:e].decode("latin-1").encode("utf-8")]
            pos = e
            bad.append(i + 1)
    pieces.append(data[pos:])
    n = len(bad)
    warnings.warn(
        f"{path}:{bad[0]}: text that is not UTF-8 read as Latin-1 ({n} line{'s' * (n > 1)})",
        DurerWarning,
        stacklevel=stacklevel,
    )
    return b"".join(pieces)

"""The PLY header: format, elements and their properties, and where the body starts."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from durer.errors import MeshFormatError

__all__ = ["PlyProperty", "PlyElement", "PlyHeader", "parse_header", "SCALAR_TYPES"]

#: every PLY scalar type name, old and new spellings, as a numpy type code (byte order apart)
SCALAR_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
}
_FORMATS = {"ascii": "", "binary_little_endian": "<", "binary_big_endian": ">"}


@dataclass
class PlyProperty:
    """One property: a scalar (``count`` None) or a list (``count`` the length's type)."""

    name: str
    type: np.dtype  # the value's type, in the file's byte order
    count: np.dtype | None = None  # the list length's type, for list properties


@dataclass
class PlyElement:
    """One element (``vertex``, ``face``, ``tristrips``, ...) and its properties, in order."""

    name: str
    size: int
    line: int  # header line of the 'element' statement
    properties: list[PlyProperty] = field(default_factory=list)

    @property
    def has_lists(self) -> bool:
        return any(p.count is not None for p in self.properties)

    def index(self, *names: str) -> int | None:
        """Position of the first property called one of ``names``, or None."""
        for n in names:
            for i, p in enumerate(self.properties):
                if p.name == n:
                    return i
        return None


@dataclass
class PlyHeader:
    format: str  # 'ascii', 'binary_little_endian' or 'binary_big_endian'
    elements: list[PlyElement]
    body: int  # byte offset of the first byte after the header
    lines: int  # number of header lines (ASCII bodies number their lines after these)


def _type(name: str, order: str, path, line: int) -> np.dtype:
    code = SCALAR_TYPES.get(name)
    if code is None:
        raise MeshFormatError(f"unknown PLY type {name!r}", path, line=line)
    return np.dtype(order + code if code[1] != "1" else code)


def _end_of_header(data: bytes, complete: bool = True) -> int | None:
    """Offset just past the line 'end_header', or None if there is none (in the first bytes
    of a file, ``complete`` False: none whose line is all there yet)."""
    at = 0
    while True:
        at = data.find(b"end_header", at)
        if at < 0:
            return None
        if at > 0 and data[at - 1 : at] in (b"\n", b"\r"):
            end = data.find(b"\n", at)
            if end < 0:
                return len(data) if complete else None
            if data[at + 10 : end].strip() == b"":
                return end + 1
        at += 10


def _head(buf: np.ndarray) -> bytes:
    """The first bytes of the file in ``buf`` (uint8), enough to hold its header, else all."""
    size = 4096
    while size < len(buf):
        head = buf[:size].tobytes()
        if _end_of_header(head, complete=False) is not None:
            return head
        size *= 16
    return buf.tobytes()


def _property(words, order, path, n) -> PlyProperty:
    if len(words) >= 2 and words[1] == "list":
        if len(words) != 5:
            raise MeshFormatError("expected 'property list <count type> <type> <name>'", path, line=n)
        count = _type(words[2], order, path, n)
        if count.kind == "f":
            raise MeshFormatError(f"a list length cannot be of type {words[2]!r}", path, line=n)
        return PlyProperty(words[4], _type(words[3], order, path, n), count)
    if len(words) != 3:
        raise MeshFormatError("expected 'property <type> <name>'", path, line=n)
    return PlyProperty(words[2], _type(words[1], order, path, n))


def parse_header(data: bytes, path) -> PlyHeader:
    """Parse the header of the PLY file whose bytes are ``data`` (bytes, or a uint8 array)."""
    if not isinstance(data, bytes):
        data = _head(np.asarray(data))
    if not data:
        raise MeshFormatError("empty file", path)
    if not (data.startswith(b"ply\n") or data.startswith(b"ply\r\n") or data == b"ply"):
        raise MeshFormatError("not a PLY file: it must start with the line 'ply'", path, line=1)
    body = _end_of_header(data)
    if body is None:
        raise MeshFormatError("no 'end_header' line: truncated or not a PLY file", path)
    try:
        text = data[:body].decode("ascii")
    except UnicodeDecodeError:
        text = data[:body].decode("latin-1")  # only comments can hold such bytes
    fmt, order, elements = None, "", []
    lines = text.splitlines()
    for n, raw in enumerate(lines[1:], start=2):
        words = raw.split()
        if not words or words[0] in ("comment", "obj_info"):
            continue
        key = words[0]
        if key == "format":
            if len(words) != 3 or words[1] not in _FORMATS:
                raise MeshFormatError(f"unknown PLY format {' '.join(words[1:])!r}", path, line=n)
            if words[2] not in ("1.0", "1"):
                raise MeshFormatError(f"PLY version {words[2]} is not supported", path, line=n)
            fmt, order = words[1], _FORMATS[words[1]]
        elif key == "element":
            if len(words) != 3 or not words[2].isdigit():
                raise MeshFormatError("expected 'element <name> <count>'", path, line=n)
            elements.append(PlyElement(words[1], int(words[2]), n))
        elif key == "property":
            if not elements:
                raise MeshFormatError("'property' before any 'element'", path, line=n)
            elements[-1].properties.append(_property(words, order, path, n))
        elif key == "end_header":
            break
        else:
            raise MeshFormatError(f"unknown header statement {key!r}", path, line=n)
    if fmt is None:
        raise MeshFormatError("the header has no 'format' line", path, line=2)
    if order:  # properties read before 'format' got no byte order: rebuild them
        for e in elements:
            for p in e.properties:
                p.type = p.type.newbyteorder(order) if p.type.itemsize > 1 else p.type
                if p.count is not None and p.count.itemsize > 1:
                    p.count = p.count.newbyteorder(order)
    return PlyHeader(fmt, elements, body, len(lines))

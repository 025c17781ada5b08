"""glTF 2.0 containers and binary data: .gltf (JSON) and .glb files, buffers, accessors.

A :class:`GltfFile` holds the parsed JSON and lazily loads its buffers (the GLB binary chunk,
``data:`` URIs, or files beside the .gltf). Every lookup names where it was asked from, so that
errors read ``scene.gltf: meshes[2].primitives[0]: accessor 7 out of range (5 accessors)``.
Structure errors (a missing property, an index out of range) raise SceneError; errors in the
binary data (a truncated buffer, an accessor running past its view) raise MeshFormatError.
"""

from __future__ import annotations

import base64
import binascii
import json
import os
import struct
import urllib.parse
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError, SceneError

__all__ = ["BIN_CHUNK", "COMPONENTS", "GLB_MAGIC", "JSON_CHUNK", "WIDTHS", "GltfFile"]

GLB_MAGIC = b"glTF"
JSON_CHUNK, BIN_CHUNK = 0x4E4F534A, 0x004E4942
#: componentType -> numpy dtype (little-endian, as glTF stores everything)
COMPONENTS = {
    5120: np.dtype("i1"),
    5121: np.dtype("u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
#: accessor type -> components per element
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
# normalized integers -> [0, 1] or [-1, 1] (glTF 2.0, 3.11: c / max, signed clamped at -1)
_NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0, 5125: 4294967295.0}


def _split_glb(data: bytes, path):
    """(JSON text, BIN chunk or None) of a GLB file."""
    if len(data) < 20:
        raise MeshFormatError("too short for a GLB file (no header and JSON chunk)", path)
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    if magic != GLB_MAGIC:
        raise MeshFormatError("not a GLB file (no 'glTF' magic)", path, offset=0)
    if version != 2:
        raise MeshFormatError(f"GLB version {version} is not supported (only 2)", path, offset=4)
    if length > len(data):
        raise MeshFormatError(f"truncated: the header says {length} bytes, the file has {len(data)}", path, offset=8)
    chunks, at = [], 12
    while at + 8 <= length:
        size, kind = struct.unpack_from("<II", data, at)
        if at + 8 + size > length:
            raise MeshFormatError(f"chunk of {size} bytes runs past the end of the file", path, offset=at)
        chunks.append((kind, data[at + 8 : at + 8 + size]))
        at += 8 + size + (-size % 4)
    if not chunks or chunks[0][0] != JSON_CHUNK:
        raise MeshFormatError("the first GLB chunk must be JSON", path, offset=12)
    binary = chunks[1][1] if len(chunks) > 1 and chunks[1][0] == BIN_CHUNK else None
    return chunks[0][1].decode("utf-8", errors="strict"), binary


#: What a file that is not glTF may be, by its first bytes (for the message that says so).
_OTHER_FORMATS = (
    (b"\x89PNG", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"PK\x03\x04", "a ZIP archive"),
    (b"\x1f\x8b", "gzip-compressed data"),
    (b"ply", "a PLY mesh"),
    (b"solid", "an ASCII STL mesh"),
    (b"#VRML", "a VRML file"),
    (b"OFF", "an OFF mesh"),
    (b"BM", "a BMP image"),
)


def _not_gltf(data: bytes, path) -> MeshFormatError:
    """The error for bytes that are neither GLB ('glTF' magic) nor glTF JSON (an object)."""
    if not data.strip():
        what = "it is empty" if not data else "it holds only white space"
        return MeshFormatError(f"not a glTF or GLB file: {what}", path)
    head = data[:16]
    kind = next((name for magic, name in _OTHER_FORMATS if data.startswith(magic)), None)
    return MeshFormatError(
        f"not a glTF or GLB file: it starts with {head!r}"
        f"{f' (it looks like {kind})' if kind else ''}; a .glb starts with "
        "b'glTF' and a .gltf is a JSON object, starting with '{'",
        path,
    )


def _json_text(data: bytes, path) -> str:
    """The text of a .gltf file, refused early when it cannot be a JSON object."""
    body = data[3:] if data.startswith(b"\xef\xbb\xbf") else data  # a UTF-8 byte order mark
    if not body.lstrip(b" \t\r\n").startswith(b"{"):
        raise _not_gltf(data, path)
    return data.decode("utf-8-sig")


class GltfFile:
    """A parsed .gltf or .glb file.

    path : where it was read from (messages, and the folder external URIs are relative to).
    json : the top-level JSON object.
    """

    def __init__(self, data: bytes, path):
        self.path = os.fspath(path) if path is not None else "<gltf>"
        self.folder = os.path.dirname(os.path.abspath(self.path))
        self.binary = None
        try:
            if data[:4] == GLB_MAGIC:
                text, self.binary = _split_glb(data, self.path)
            else:
                text = _json_text(data, self.path)
            self.json = json.loads(text)
        except UnicodeDecodeError as e:
            raise MeshFormatError(f"the JSON is not UTF-8 text ({e.reason})", self.path) from None
        except json.JSONDecodeError as e:
            raise MeshFormatError(f"not valid JSON: {e.msg}", self.path, line=e.lineno) from None
        if not isinstance(self.json, dict):
            raise self.error("", "the top level must be a JSON object")
        if "asset" not in self.json:
            raise self.error(
                "", "not a glTF file: JSON without the 'asset' object every glTF file has (it names the glTF version)"
            )
        version = str(self.dict_of(self.json, "asset", "").get("version", ""))
        if not version.startswith("2"):
            raise self.error("asset", f"glTF version {version or 'missing'} is not supported (only 2.0)")
        self._buffers = {}
        self._accessors = {}
        self._notes = {}  # what durer does not model -> where it was met, warned once per kind

    # --- warnings -------------------------------------------------------------------------
    def note(self, what: str, where: str) -> None:
        """Remember that ``what`` (something durer does not model) happens at ``where``."""
        self._notes.setdefault(what, []).append(where)

    def warn_notes(self) -> None:
        """One warning per kind of note, with its count and where the first ones are."""
        for what, wheres in self._notes.items():
            shown = ", ".join(wheres[:3]) + (f" and {len(wheres) - 3} more" if len(wheres) > 3 else "")
            warnings.warn(f"{self.path}: {what} ({len(wheres)}: {shown})", DurerWarning, stacklevel=4)
        self._notes.clear()

    # --- structure ------------------------------------------------------------------------
    def error(self, where: str, message: str) -> SceneError:
        return SceneError(f"{self.path}: {where + ': ' if where else ''}{message}")

    def data_error(self, where: str, message: str) -> MeshFormatError:
        return MeshFormatError(f"{where}: {message}" if where else message, self.path)

    def items(self, kind: str) -> list:
        v = self.json.get(kind, [])
        if not isinstance(v, list):
            raise self.error(kind, "must be a JSON array")
        return v

    def item(self, kind: str, index, where: str, what: str | None = None) -> dict:
        """``json[kind][index]``, checked: an integer in range, an object."""
        items = self.items(kind)
        what = what or kind[:-1]
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(items):
            raise self.error(where, f"{what} {index!r} out of range ({len(items)} {kind})")
        obj = items[index]
        if not isinstance(obj, dict):
            raise self.error(f"{kind}[{index}]", "must be a JSON object")
        return obj

    def dict_of(self, obj: dict, key: str, where: str) -> dict:
        """``obj[key]``, which must be a JSON object when present ({} when absent)."""
        v = obj.get(key, {}) if isinstance(obj, dict) else {}
        if not isinstance(v, dict):
            raise self.error(where, f"{key} must be a JSON object, got {v!r}")
        return v

    def list_of(self, obj: dict, key: str, where: str) -> list:
        """``obj[key]``, which must be a JSON array when present ([] when absent)."""
        v = obj.get(key, []) if isinstance(obj, dict) else []
        if not isinstance(v, list):
            raise self.error(where, f"{key} must be a JSON array, got {v!r}")
        return v

    def required(self, obj: dict, key: str, where: str):
        if not isinstance(obj, dict):
            raise self.error(where, f"must be a JSON object, got {obj!r}")
        if key not in obj:
            raise self.error(where, f"missing the required property {key!r}")
        return obj[key]

    def number(self, obj: dict, key: str, where: str, default=None) -> float:
        """``obj[key]`` as a finite float (required when ``default`` is None)."""
        if not isinstance(obj, dict):
            raise self.error(where, f"must be a JSON object, got {obj!r}")
        v = self.required(obj, key, where) if default is None else obj.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            raise self.error(where, f"{key} must be a finite number, got {v!r}")
        return float(v)

    def numbers(self, obj: dict, key: str, n: int, where: str, default) -> list:
        """``obj[key]`` as n finite floats, or ``default``."""
        if not isinstance(obj, dict):
            raise self.error(where, f"must be a JSON object, got {obj!r}")
        v = self.required(obj, key, where) if default is None else obj.get(key, default)
        if (
            not isinstance(v, list)
            or len(v) != n
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in v)
        ):
            raise self.error(where, f"{key} must be {n} finite numbers, got {v!r}")
        return [float(x) for x in v]

    # --- bytes ----------------------------------------------------------------------------
    def uri_bytes(self, uri: str, where: str) -> bytes:
        """The bytes a URI names: a ``data:`` URI or a file relative to the .gltf."""
        if not isinstance(uri, str):
            raise self.error(where, f"uri must be a string, got {uri!r}")
        if uri.startswith("data:"):
            head, _, body = uri.partition(",")
            try:
                if head.endswith(";base64"):
                    return base64.b64decode(body, validate=False)
                return urllib.parse.unquote_to_bytes(body)
            except (binascii.Error, ValueError) as e:
                raise self.data_error(where, f"bad data: URI ({e})") from None
        file = os.path.join(self.folder, urllib.parse.unquote(uri))
        try:
            with open(file, "rb") as f:
                return f.read()
        except OSError as e:
            raise self.data_error(where, f"cannot read {uri!r} ({e.strerror or e})") from None

    def buffer(self, index, where="bufferView") -> bytes:
        b = self.item("buffers", index, where, "buffer")
        if index not in self._buffers:
            where = f"buffers[{index}]"
            if "uri" in b:
                data = self.uri_bytes(b["uri"], where)
            elif index == 0 and self.binary is not None:
                data = self.binary
            else:
                raise self.error(where, "has no uri and is not a GLB's binary chunk")
            size = b.get("byteLength", len(data))
            if not isinstance(size, int) or size > len(data):
                raise self.data_error(where, f"byteLength {size} but only {len(data)} bytes")
            self._buffers[index] = data[:size]
        return self._buffers[index]

    def view(self, index, where: str):
        """(bytes of the buffer view, its byteStride or None)."""
        v = self.item("bufferViews", index, where, "bufferView")
        here = f"bufferViews[{index}]"
        data = self.buffer(self.required(v, "buffer", here), here)
        start, length = v.get("byteOffset", 0), self.required(v, "byteLength", here)
        stride = v.get("byteStride")
        if stride is not None and (isinstance(stride, bool) or not isinstance(stride, int) or stride < 1):
            raise self.error(here, f"byteStride must be a positive integer, got {stride!r}")
        if not all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in (start, length)):
            raise self.error(here, f"byteOffset and byteLength must be integers >= 0, got {start!r}, {length!r}")
        if start + length > len(data):
            raise self.data_error(here, f"bytes {start}..{start + length} lie outside the buffer ({len(data)} bytes)")
        return data[start : start + length], stride

    # --- accessors ------------------------------------------------------------------------
    def accessor(self, index, where: str, *, normalize: bool = True) -> np.ndarray:
        """(count, width) float64 (or int64 for unnormalized integers) values of an accessor."""
        a = self.item("accessors", index, where, "accessor")
        key = (index, normalize)
        if key not in self._accessors:
            out = self._read_accessor(a, f"accessors[{index}]", normalize)
            out.flags.writeable = False
            self._accessors[key] = out
        return self._accessors[key]

    def _read_accessor(self, a, here, normalize):
        ctype, kind = self.required(a, "componentType", here), self.required(a, "type", here)
        count = self.required(a, "count", here)
        if not isinstance(ctype, int) or not isinstance(kind, str) or ctype not in COMPONENTS or kind not in WIDTHS:
            raise self.error(here, f"unknown componentType {ctype!r} or type {kind!r}")
        if isinstance(count, bool) or not isinstance(count, int) or count < 0:
            raise self.error(here, f"count must be a non-negative integer, got {count!r}")
        dtype, width = COMPONENTS[ctype], WIDTHS[kind]
        if kind.startswith("MAT") and dtype.itemsize < 4:
            raise self.error(here, f"{kind} of {dtype.itemsize}-byte components is not supported")
        if "bufferView" in a:
            data, stride = self.view(a["bufferView"], here)
            values = _strided(
                data, a.get("byteOffset", 0), stride, count, dtype, width, lambda msg: self.data_error(here, msg)
            )
        else:
            values = np.zeros((count, width), dtype)
        if "sparse" in a:
            values = self._sparse(values.copy(), a["sparse"], dtype, width, here)
        if np.issubdtype(dtype, np.integer):
            if a.get("normalized") and normalize:
                return np.maximum(values.astype(np.float64) / _NORM[ctype], -1.0)
            return values.astype(np.int64)
        return values.astype(np.float64)

    def _sparse(self, values, sparse, dtype, width, here):
        n = self.required(sparse, "count", f"{here}.sparse")
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise self.error(f"{here}.sparse", f"count must be an integer >= 0, got {n!r}")
        idx_spec = self.required(sparse, "indices", f"{here}.sparse")
        val_spec = self.required(sparse, "values", f"{here}.sparse")
        ctype = self.required(idx_spec, "componentType", f"{here}.sparse.indices")
        itype = COMPONENTS.get(ctype) if isinstance(ctype, int) else None
        if itype is None or not np.issubdtype(itype, np.unsignedinteger):
            raise self.error(f"{here}.sparse.indices", "componentType must be an unsigned integer")
        err = lambda msg: self.data_error(f"{here}.sparse", msg)
        d, _ = self.view(self.required(idx_spec, "bufferView", f"{here}.sparse.indices"), here)
        idx = _strided(d, idx_spec.get("byteOffset", 0), None, n, itype, 1, err)[:, 0]
        d, _ = self.view(self.required(val_spec, "bufferView", f"{here}.sparse.values"), here)
        vals = _strided(d, val_spec.get("byteOffset", 0), None, n, dtype, width, err)
        if len(idx) and int(idx.max()) >= len(values):
            raise err(f"index {int(idx.max())} out of range ({len(values)} elements)")
        values[idx.astype(np.int64)] = vals
        return values


def _strided(data: bytes, offset, stride, count, dtype, width, error) -> np.ndarray:
    """(count, width) elements starting at ``offset``, ``stride`` bytes apart (None: packed)."""
    elem = dtype.itemsize * width
    stride = stride or elem
    if not isinstance(offset, int) or offset < 0 or stride < elem:
        raise error(f"bad byteOffset {offset!r} or byteStride {stride!r} for {elem}-byte elements")
    if count == 0:
        return np.zeros((0, width), dtype)
    end = offset + stride * (count - 1) + elem
    if end > len(data):
        raise error(f"{count} elements need {end} bytes of the buffer view, which holds {len(data)}")
    if stride == elem:
        return np.frombuffer(data, dtype, count * width, offset).reshape(count, width)
    return np.ndarray((count, width), dtype, buffer=data, offset=offset, strides=(stride, dtype.itemsize))


class BufferBuilder:
    """Collects binary data for a file being written: buffer views and accessors in one buffer.

    ``json`` is the document's top-level object, to which bufferViews and accessors are added.
    """

    def __init__(self, json_doc: dict):
        self.json = json_doc
        self.parts: list[bytes] = []
        self.size = 0

    def view(self, data: bytes, target: int | None = None) -> int:
        """Append ``data`` (4-byte aligned) as a new bufferView; returns its index."""
        pad = -self.size % 4
        if pad:
            self.parts.append(b"\0" * pad)
            self.size += pad
        view = {"buffer": 0, "byteOffset": self.size, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.parts.append(data)
        self.size += len(data)
        views = self.json.setdefault("bufferViews", [])
        views.append(view)
        return len(views) - 1

    def accessor(self, values, *, dtype=np.float32, kind=None, target=None, bounds=False) -> int:
        """Append ``values`` (n,) or (n, k) as a tightly packed accessor; returns its index."""
        a = np.ascontiguousarray(values, dtype=dtype)
        a2 = a.reshape(len(a), -1)
        kind = kind or {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}[a2.shape[1]]
        ctype = next(c for c, d in COMPONENTS.items() if d == np.dtype(dtype).newbyteorder("<"))
        acc = {
            "bufferView": self.view(a.astype(np.dtype(dtype).newbyteorder("<")).tobytes(), target),
            "componentType": ctype,
            "count": len(a2),
            "type": kind,
        }
        if bounds and len(a2):
            acc["min"] = a2.min(axis=0).astype(np.float64).tolist()
            acc["max"] = a2.max(axis=0).astype(np.float64).tolist()
        accessors = self.json.setdefault("accessors", [])
        accessors.append(acc)
        return len(accessors) - 1

    def data(self) -> bytes:
        return b"".join(self.parts) + b"\0" * (-self.size % 4)

"""glTF files in and out: the .gltf (JSON; buffers embedded as data URIs or beside it) and .glb
(a JSON chunk and a binary chunk) containers around the document of :mod:`durer.io.gltf.read`
and :mod:`durer.io.gltf.write`."""

from __future__ import annotations

import base64
import json
import os
import struct

from durer.errors import SceneError
from durer.io._text import read_file
from durer.io.atomic import atomic_write
from durer.io.gltf.data import BIN_CHUNK, GLB_MAGIC, JSON_CHUNK, GltfFile
from durer.io.gltf.read import read_description
from durer.io.gltf.write import build_document

__all__ = ["parse_gltf", "read_gltf", "write_gltf"]


def parse_gltf(data: bytes, path=None) -> dict:
    """The plain scene description of glTF bytes (JSON or GLB); ``path`` names the file in
    messages and is the folder external buffers and images are relative to."""
    return read_description(GltfFile(data, path))


def read_gltf(path) -> dict:
    """The plain scene description of the .gltf or .glb file at ``path``."""
    data = read_file(path, kind="glTF file", error=lambda message: SceneError(f"{path}: {message}"))
    return parse_gltf(data, path)


def _glb(doc: dict, data: bytes) -> bytes:
    text = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    text += b" " * (-len(text) % 4)  # chunks are 4-byte aligned; JSON pads with spaces
    body = struct.pack("<II", len(text), JSON_CHUNK) + text
    if data:
        data += b"\0" * (-len(data) % 4)
        body += struct.pack("<II", len(data), BIN_CHUNK) + data
    return struct.pack("<4sII", GLB_MAGIC, 2, 12 + len(body)) + body


def write_gltf(description: dict, path, *, embed: bool = True) -> None:
    """Write a scene description as glTF 2.0, atomically: a .glb file (one binary chunk), or a
    .gltf file whose buffer is embedded as a base64 ``data:`` URI (``embed=True``) or written
    beside it as ``<name>.bin``."""
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".gltf", ".glb"):
        raise SceneError(f"{path}: glTF files end in .gltf or .glb, not {ext or 'nothing'!r}")
    doc, data = build_document(description)
    if ext == ".glb":
        with atomic_write(path, "wb") as f:
            f.write(_glb(doc, data))
        return
    if data and embed:
        doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode("ascii")
    elif data:
        name = os.path.splitext(os.path.basename(path))[0] + ".bin"
        doc["buffers"][0]["uri"] = name
        with atomic_write(os.path.join(os.path.dirname(os.path.abspath(path)), name), "wb") as f:
            f.write(data)
    with atomic_write(path, "w") as f:
        json.dump(doc, f, indent=1)

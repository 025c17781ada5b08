"""Choosing a reader or writer: by the format named, else by content, else by extension.

``load`` looks at a file's first bytes first, so a mesh with a wrong or missing extension
still loads; the extension decides only where the content says nothing (an OFF file without
its optional keyword, say).
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from durer.errors import MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.orient import orient_outward
from durer.io._text import read_file
from durer.io.obj import read_obj
from durer.io.obj_write import write_obj
from durer.io.off import read_off, write_off
from durer.io.ply import read_ply, write_ply
from durer.io.stl import read_stl, write_stl
from durer.io.vrml import read_vrml, write_vrml

__all__ = ["FORMATS", "SCENE_FORMATS", "SCENE_SUFFIXES", "SCENE_WRITE_SUFFIXES", "detect_format", "load", "save"]

#: Scene files (nodes, lights, cameras; read with durer.scene.build) by extension -> format.
SCENE_FORMATS = {".yaml": "yaml", ".yml": "yaml", ".gltf": "gltf", ".glb": "gltf", ".wrl": "vrml"}
#: File extensions read as whole scenes rather than as one mesh.
SCENE_SUFFIXES = tuple(SCENE_FORMATS)
#: Scene file extensions that can be written too (VRML scenes are import only).
SCENE_WRITE_SUFFIXES = tuple(ext for ext, fmt in SCENE_FORMATS.items() if fmt != "vrml")


@dataclass(frozen=True)
class MeshFormat:
    name: str
    extensions: tuple
    read: Callable
    write: Callable


FORMATS = {
    f.name: f
    for f in (
        MeshFormat("obj", (".obj",), read_obj, write_obj),
        MeshFormat("off", (".off", ".coff", ".noff"), read_off, write_off),
        MeshFormat("stl", (".stl",), read_stl, write_stl),
        MeshFormat("ply", (".ply",), read_ply, write_ply),
        MeshFormat("vrml", (".wrl", ".vrml"), read_vrml, write_vrml),
    )
}
_BY_EXT = {ext: f.name for f in FORMATS.values() for ext in f.extensions}
# 'OFF8 6 12' (counts glued on) and geomview's '{ appearance {...} OFF ...}' wrapper count too
_OFF = re.compile(rb"^\s*(\{\s*)?(appearance\s*\{|(ST)?C?N?4?n?OFF(\s|$|[0-9]))")
_OBJ_LINE = re.compile(rb"^(v|vt|vn|f|o|g|usemtl|mtllib|s)[ \t]", re.MULTILINE)


def _head(path, size: int = 4096) -> tuple[bytes, int]:
    """The first ``size`` bytes of the file at ``path`` and its length in bytes."""

    def into(f):
        head = f.read(size)
        f.seek(0, os.SEEK_END)
        return head, f.tell()

    return read_file(path, into)


def _sniff(head: bytes, size: int) -> str | None:
    """The format the first bytes show, or None."""
    if head.startswith(b"ply") and head[3:4] in (b"\n", b"\r"):
        return "ply"
    if head.lstrip(b"\xef\xbb\xbf").startswith(b"#VRML"):
        return "vrml"
    if size >= 84 and len(head) >= 84 and 84 + 50 * int.from_bytes(head[80:84], "little") == size:
        return "stl"
    text = head.lstrip()
    if text[:5].lower() == b"solid" and (b"facet" in head.lower() or size < 4096):
        return "stl"
    body = b"\n".join(s for s in head.split(b"\n") if not s.lstrip().startswith(b"#"))
    if _OFF.match(body):
        return "off"
    if _OBJ_LINE.search(b"\n" + head):
        return "obj"
    return None


def detect_format(path) -> str:
    """Name of the mesh format of the file at ``path``: its content's, else its extension's.

    Raises MeshFormatError when neither tells (the file is not a mesh durer reads).
    """
    head, size = _head(path)
    if size == 0:
        raise MeshFormatError("empty file", path)
    found = _sniff(head, size)
    if found is None:
        found = _BY_EXT.get(os.path.splitext(os.fspath(path))[1].lower())
    if found is None:
        raise MeshFormatError(
            "not a mesh file durer reads (OBJ, OFF, STL, PLY, VRML 2.0): "
            "neither its content nor its extension tells the format",
            path,
        )
    return found


def load(path, format: str | None = None, *, orient: bool = True, **options) -> TriangleMesh:
    """Read the mesh file at ``path``.

    format : "obj", "off", "stl", "ply" or "vrml"; by default told from the file's content,
        then its extension. ``options`` go to the reader (e.g. ``textures=False`` for OBJ).
    orient : turn a mesh that is inside out (closed, consistently wound, negative volume:
        every face clockwise seen from outside) the right way out, quietly; open meshes are
        left as they are (see :func:`durer.geometry.orient.orient_outward`). False keeps the
        file's winding.
    Raises MeshFormatError naming the file (and line or byte offset) on any bad input.
    """
    name = format.lower() if format else detect_format(path)
    if name not in FORMATS:
        raise MeshFormatError(f"unknown mesh format {format!r} (known: {', '.join(FORMATS)})", path)
    mesh = FORMATS[name].read(path, **options)
    return orient_outward(mesh) if orient else mesh


def save(mesh: TriangleMesh, path, format: str | None = None, **options) -> None:
    """Write ``mesh`` to ``path`` (atomically) in ``format``, by default the extension's.

    ``options`` go to the writer (e.g. ``ascii=True`` for STL and PLY).
    """
    if format:
        name = format.lower()
    else:
        ext = os.path.splitext(os.fspath(path))[1].lower()
        name = _BY_EXT.get(ext)
        if name is None:
            raise MeshFormatError(
                f"cannot tell the mesh format from the extension {ext!r}; pass format= (one of {', '.join(FORMATS)})",
                path,
            )
    if name not in FORMATS:
        raise MeshFormatError(f"unknown mesh format {format!r} (known: {', '.join(FORMATS)})", path)
    _check_writable(mesh, name, path)
    FORMATS[name].write(mesh, path, **options)


#: The largest coordinate a float32 holds: STL and PLY (as durer writes them) store float32.
_FLOAT32_MAX = float(np.finfo(np.float32).max)


def _check_writable(mesh, name, path) -> None:
    """Refuse what the file could not hold, rather than write a file durer would then refuse:
    values that are not finite, and (STL, PLY) coordinates beyond float32."""
    for what, a in (
        ("vertex", mesh.vertices),
        ("normal", mesh.normals),
        ("texture coordinate", mesh.uvs),
        ("colour", mesh.colors),
    ):
        if a is None or not len(a):
            continue
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.flatnonzero(bad.any(axis=-1) if a.ndim > 1 else bad)[0])
            raise MeshFormatError(f"not written: {what} {i} is not finite ({a[i].tolist()})", path)
        if what == "vertex" and name in ("stl", "ply") and np.abs(a).max() > _FLOAT32_MAX:
            i = int(np.argmax(np.abs(a).max(axis=1)))
            raise MeshFormatError(
                f"not written: vertex {i} ({a[i].tolist()}) is beyond the float32 "
                f"range {name.upper()} stores (|x| <= {_FLOAT32_MAX:.3g})",
                path,
            )

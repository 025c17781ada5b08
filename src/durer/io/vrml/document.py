"""The files one VRML document draws on: reading (plain or gzip), Inline, EXTERNPROTO.

A relative URL is resolved against the folder of the file it is written in (for a node from a
PROTO body, the file holding the PROTO). Only local files are read: a remote URL (http:,
https:, urn:, ...) or a missing file is one DurerWarning per cause and the thing is left out,
counted in the document's ``dropped``. A file that inlines itself, directly or through others,
is a MeshFormatError naming the chain. EXTERNPROTO files are looked up on first instance and
parsed once per load.

The grammar lives in :mod:`durer.io.vrml.parse`, which hands its parse function in.
"""

from __future__ import annotations

import gzip
import os
import re
import warnings
import zlib
from urllib.parse import unquote

from durer.errors import DurerWarning, MeshFormatError
from durer.io._text import not_utf8, read_bytes, resolve
from durer.io.vrml.proto import ExternProto, Proto, extern_mismatch

__all__ = ["Files", "decode_vrml"]

_SCHEME = re.compile(r"([a-zA-Z][a-zA-Z0-9+.\-]+):")  # two letters at least: C: is a drive


def decode_vrml(data: bytes | str, path) -> str:
    """The text of a VRML 2.0 file: gunzipped if it starts with the gzip magic (1f 8b),
    decoded as UTF-8, its header checked. MeshFormatError naming the line otherwise."""
    if isinstance(data, bytes):
        if data[:2] == b"\x1f\x8b":
            try:
                data = gzip.decompress(data)
            except (OSError, EOFError, zlib.error) as e:
                raise MeshFormatError(f"gzip data cannot be read ({e})", path) from None
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            line, message = not_utf8(data, e)
            raise MeshFormatError(message, path, line=line) from None
    else:
        text = data
    text = text.lstrip("\ufeff")
    if not text.strip():
        raise MeshFormatError("empty file", path)
    first = text.split("\n", 1)[0]
    if not first.startswith("#VRML V2.0"):
        what = (
            "VRML 1.0 is not supported"
            if first.startswith("#VRML V1.0")
            else "not a VRML 2.0 file: the first line must be '#VRML V2.0 utf8'"
        )
        raise MeshFormatError(what, path, line=1)
    return text


class Files:
    """One load: the files being parsed (the cycle guard), EXTERNPROTO files parsed so far,
    what was dropped and which causes were warned.

    parse : ``parse(text, path, files) -> VrmlDocument``, the grammar's entry point.
    """

    def __init__(self, parse):
        self.parse = parse
        self.chain: list = []  # absolute paths of the files being parsed, outermost first
        self.protos: dict = {}  # absolute path -> VrmlDocument parsed for its PROTOs
        self.dropped: dict = {}
        self._warned: set = set()

    def load(self, path, data=None, source=None, line=None):
        """The VrmlDocument of the file at ``path`` (of ``data`` if given, ``path`` then only
        naming it); ``source``, ``line``: where it is referred to, for the cycle error."""
        key = None if path is None else os.path.abspath(path)
        if key is not None and key in self.chain:
            names = " -> ".join(os.path.basename(p) for p in self.chain[self.chain.index(key) :])
            raise MeshFormatError(
                f"files that refer to each other in a loop: {names} -> {os.path.basename(key)}",
                source or path,
                line=line,
            )
        text = decode_vrml(read_bytes(path) if data is None else data, path)
        self.chain.append(key)
        try:
            return self.parse(text, path, self)
        finally:
            self.chain.pop()

    def drop(self, what: str):
        self.dropped[what] = self.dropped.get(what, 0) + 1

    def warn(self, key, message: str):
        """Warn ``message`` unless a warning for ``key`` (the same cause) was given before."""
        if key not in self._warned:
            self._warned.add(key)
            warnings.warn(message, DurerWarning, stacklevel=2)

    def find(self, urls: list, source, line, what: str):
        """(path, '#' fragment) of the first local file among ``urls``, or None, warned."""
        folder = os.path.dirname(os.path.abspath(source)) if source else None
        reasons = []
        for url in urls:
            name, _, fragment = url.strip().partition("#")
            scheme = _SCHEME.match(name)
            if scheme and scheme.group(1).lower() == "file":
                name = re.sub(r"^file:(//)?", "", name)
            elif scheme:
                reasons.append(f"{url!r} is remote (not fetched)")
                continue
            if not name:
                reasons.append(f"{url!r} names no file")
            elif folder is None and not os.path.isabs(name):
                reasons.append(f"{url!r} is relative to a file not known (no path given)")
            else:
                for candidate in dict.fromkeys((resolve(folder or "", name), resolve(folder or "", unquote(name)))):
                    if os.path.isfile(candidate):
                        return candidate, fragment
                reasons.append(f"{url!r}: no such file")
        where = f"{source or '<data>'}:{line}"
        self.warn((what, source, tuple(urls)), f"{where}: {what} left out: " + ("; ".join(reasons) or "no url"))
        return None

    def inline(self, node) -> list:
        """Turn an Inline node into a Group of the inlined file's top-level nodes, in place;
        the inlined file's ROUTEs. Not found: an empty Group, warned and counted."""
        node.type = "Group"
        node.fields["children"] = []
        found = self.find(node.strings("url"), node.source, node.line, "Inline")
        if found is None:
            self.drop("Inline")
            return []
        doc = self.load(found[0], source=node.source, line=node.line)
        node.fields["children"] = doc.nodes
        return doc.routes

    def extern(self, ext: ExternProto) -> Proto | None:
        """The PROTO an EXTERNPROTO stands for, looked up once; None (warned) if not found."""
        if ext.state == "resolving":
            raise MeshFormatError(f"EXTERNPROTO {ext.name} leads back to itself", ext.source, line=ext.line)
        if ext.state == "new":
            ext.state = "resolving"
            try:
                ext.target = self._resolve(ext)
            finally:
                ext.state = "done"
        return ext.target

    def _resolve(self, ext: ExternProto) -> Proto | None:
        found = self.find(ext.urls, ext.source, ext.line, f"EXTERNPROTO {ext.name}")
        if found is None:
            return None
        path, name = found
        key = os.path.abspath(path)
        if key not in self.protos:
            self.protos[key] = self.load(path, source=ext.source, line=ext.line)
        protos = self.protos[key].protos
        target = protos.get(name) if name else next(iter(protos.values()), None)
        if target is None:
            self.warn(
                (ext.name, path),
                f"{ext.source or '<data>'}:{ext.line}: EXTERNPROTO "
                f"{ext.name} left out: {path} declares no PROTO {name or 'at all'}",
            )
            return None
        if isinstance(target, ExternProto):
            target = self.extern(target)
            if target is None:
                return None
        problem = extern_mismatch(ext, target)
        if problem:
            raise MeshFormatError(f"{problem} in {path}", ext.source, line=ext.line)
        return target

"""What a folder of frames was made from, so that a second run reuses only what is still valid.

The inputs are the files the frames are made from (:func:`named_files`, :func:`vrml_files`,
:func:`gltf_files`: a scene's meshes, textures, material libraries, Inlines, buffers) and every
option that changes a pixel (:func:`plain` makes them comparable JSON). :class:`Frames` keeps,
beside the frames, a manifest (``.NAME.json``, written atomically after every frame) of their
SHA-256 digest and of the frames made from it, and removes on failure what a run created.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
from dataclasses import fields, is_dataclass
from types import ModuleType

import numpy as np

from durer.io.atomic import write_text_atomic
from durer.io.image import write_png

__all__ = ["Frames", "frame_done", "gltf_files", "named_files", "plain", "sha256", "vrml_files"]


def named_files(desc: dict) -> set:
    """Mesh and texture files a plain description names (and an OBJ's mtllib files)."""
    from durer.io.scene_file.geometry import resolve_path, source_folder

    folder, out, stack = source_folder(desc), set(), [desc]
    while stack:
        d = stack.pop()
        items = d.items() if isinstance(d, dict) else enumerate(d)
        for k, v in items:
            if isinstance(v, (dict, list)):
                stack.append(v)
            elif k in ("file", "texture", "normal_map") and isinstance(v, str):
                out.add(resolve_path(v, folder))
    for p in [p for p in out if p.lower().endswith(".obj")]:
        out |= _mtl_libraries(p)
    return out


def _mtl_libraries(obj_path: str) -> set:
    """The material libraries an OBJ file's ``mtllib`` lines name (as durer.io.obj reads them)."""
    from durer.io import referenced_path as resolve

    folder, out = os.path.dirname(obj_path), set()
    with contextlib.suppress(OSError), open(obj_path, "rb") as f:
        for line in f:
            key, _, rest = line.strip().partition(b" ")
            if key == b"mtllib" and rest.strip():
                rest = rest.decode("utf-8", "replace").strip()
                whole = resolve(folder, rest)
                out |= {whole} if os.path.isfile(whole) else {resolve(folder, n) for n in rest.split()}
    return out


def vrml_files(nodes) -> set:
    """Files a parsed VRML tree came from or names: each node's file, local urls."""
    out, seen, stack = set(), set(), list(nodes)
    while stack:
        n = stack.pop()
        if not hasattr(n, "fields") or id(n) in seen:
            continue
        seen.add(id(n))
        folder = os.path.dirname(os.path.abspath(n.source)) if n.source else os.getcwd()
        out |= {os.path.abspath(n.source)} if n.source else set()
        out |= {
            os.path.normpath(os.path.join(folder, u.partition("#")[0]))
            for u in n.strings("url")
            if u.partition("#")[0] and "://" not in u and not u.startswith("data:")
        }
        for v in [*n.fields.values(), n.hidden]:
            stack.extend(v if isinstance(v, list) else [v])
    return out


def gltf_files(path: str) -> set:
    """The external buffer and image files of a .gltf or .glb file."""
    import urllib.parse

    from durer.io.gltf.data import GltfFile

    with open(path, "rb") as f:
        doc = GltfFile(f.read(), path)
    uris = [o.get("uri") for kind in ("buffers", "images") for o in doc.json.get(kind, []) if isinstance(o, dict)]
    return {
        os.path.normpath(os.path.join(doc.folder, urllib.parse.unquote(u)))
        for u in uris
        if isinstance(u, str) and not u.startswith("data:")
    }


def sha256(path: str) -> str | None:
    """The SHA-256 of a file's bytes, or None when it cannot be read (missing)."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def plain(v, depth=0):
    """A JSON stand-in of an option's value, equal when the value is: what the digest compares."""
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return (
            v.tolist()
            if v.size <= 64
            else hashlib.sha256(repr((v.shape, v.dtype.str)).encode() + np.ascontiguousarray(v).tobytes()).hexdigest()
        )
    if isinstance(v, (list, tuple)):
        return [plain(x, depth) for x in v]
    if isinstance(v, dict):
        return {str(k): plain(x, depth) for k, x in v.items()}
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    if depth > 3:
        return type(v).__qualname__
    if is_dataclass(v):
        return {f.name: plain(getattr(v, f.name), depth + 1) for f in fields(v)}
    if callable(v):  # a function by its name; a bound method with its object's parameters
        name = getattr(v, "__qualname__", None) or type(v).__qualname__
        name = f"{getattr(v, '__module__', None) or type(v).__module__}.{name}"
        owner = getattr(v, "__self__", None)
        return name if owner is None or isinstance(owner, ModuleType) else [name, plain(owner, depth + 1)]
    if hasattr(v, "__dict__"):
        return {k: plain(x, depth + 1) for k, x in vars(v).items() if not k.startswith("_")}
    return type(v).__qualname__


# --- the frame folder -------------------------------------------------------------------------
def _ranges(indices) -> list:
    """[[a, b), ...] of a set of frame numbers."""
    out = []
    for i in sorted(indices):
        if out and out[-1][1] == i:
            out[-1][1] = i + 1
        else:
            out.append([i, i + 1])
    return out


def _indices(ranges) -> set:
    try:
        return {i for a, b in ranges for i in range(int(a), int(b))}
    except (TypeError, ValueError):
        return set()


def _changed(old, new) -> list:
    old = old if isinstance(old, dict) else {}
    return [k for k in sorted(set(old) | set(new)) if old.get(k) != new.get(k)]


class Frames:
    """One run's frames, the folders it made, and the manifest beside the frames
    (``.NAME.json``): the digest of the inputs and options, the frames made from them.
    ``plan`` names the frames' folder, their %d pattern ``name`` and the ``hidden`` folder of a
    GIF's or video's frames (None for PNG frames)."""

    def __init__(self, plan, n: int, inputs: dict, options: dict):
        self.plan, self.inputs, self.options = plan, inputs, options
        self.paths = [str(plan.folder / (plan.name % i)) for i in range(n)]
        self.manifest = plan.folder / f".{plan.name}.json"
        text = json.dumps({"inputs": inputs, "options": options}, sort_keys=True)
        self.digest = hashlib.sha256(text.encode()).hexdigest()
        try:
            before = json.loads(self.manifest.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            before = None
        self.before = before if isinstance(before, dict) else None  # put back on failure
        self.done, self.written, self.created = set(), set(), None

    def reusable(self, width: int, height: int) -> list:
        """Per frame, whether it is there and was made from these inputs and options."""
        b = self.before
        valid = _indices(b.get("done")) if b is not None and b.get("digest") == self.digest else ()
        return [i in valid and frame_done(p, width, height) for i, p in enumerate(self.paths)]

    def why_not_reused(self) -> str | None:
        """Why the frames already there are rendered again (None when there are none)."""
        b, again = self.before, f"rendering all {len(self.paths)} again"
        if b is None:
            if any(os.path.isfile(p) for p in self.paths):
                return f"the frames in {self.plan.folder} have no record of how they were made: {again}"
            return None
        if b.get("digest") == self.digest or not _indices(b.get("done")):
            return None
        files = [os.path.basename(p) for p in _changed(b.get("inputs"), self.inputs)]
        keys = _changed(b.get("options"), self.options)
        what = (
            f"the scene ({', '.join(files)})"
            if files
            else f"the options ({', '.join(keys)})"
            if keys
            else "what the frames are made from"
        )
        return f"{what} changed since the frames were made: {again}"

    def start(self, done: list):
        """Make the folders, and write the manifest of the frames done."""
        missing, p = [], self.plan.folder
        while not p.exists():
            missing.append(p)
            p = p.parent
        if missing:
            self.plan.folder.mkdir(parents=True)
            self.created = missing[-1]
        self.done = {i for i, d in enumerate(done) if d}
        self._save()

    def write(self, i: int, image: np.ndarray):
        self.written.add(i)
        write_png(self.paths[i], image)
        self.done.add(i)
        self._save()

    def _save(self, record=None, done=None):
        """Write the manifest (atomically): this run's, or ``record`` with the frames ``done``."""
        record = record or {"digest": self.digest, "inputs": self.inputs, "options": self.options}
        record = {**record, "format": "durer animate frames 1", "done": _ranges(self.done if done is None else done)}
        write_text_atomic(self.manifest, json.dumps(record, indent=1, sort_keys=True) + "\n")

    def undo(self):
        """Remove what this run made; frames of earlier runs and their record stay."""
        for i in self.written:
            with contextlib.suppress(OSError):
                os.unlink(self.paths[i])
        if self.created is not None:
            shutil.rmtree(self.created, ignore_errors=True)
        elif self.before is None:
            with contextlib.suppress(OSError):
                self.manifest.unlink()
        else:
            with contextlib.suppress(OSError):
                self._save(self.before, _indices(self.before.get("done")) - self.written)

    def finish(self, keep_frames: bool) -> list:
        """The frames left, once a GIF's or a video's are removed (unless ``keep_frames``)."""
        if self.plan.hidden is None or keep_frames:
            return self.paths
        shutil.rmtree(self.plan.hidden, ignore_errors=True)
        return []


def frame_done(path: str, width: int, height: int) -> bool:
    """Whether a finished frame of the right size is there (writes are atomic: no half frames)."""
    if not os.path.isfile(path):
        return False
    from PIL import Image

    try:
        with Image.open(path) as im:
            return im.size == (width, height)
    except OSError:
        return False

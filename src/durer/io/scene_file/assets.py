"""The files beside a written scene: meshes and images held in a description as data become
files, and file references are made relative to where the scene is written."""

from __future__ import annotations

import copy
import os
import re

import numpy as np

from durer.geometry.mesh import TriangleMesh

__all__ = ["copy_description", "externalize", "image_uint8", "rebase", "safe_name"]


def safe_name(name, fallback: str) -> str:
    """A file-name-safe version of ``name`` (letters, digits, '-', '_')."""
    s = re.sub(r"[^A-Za-z0-9_-]+", "_", str(name or "")).strip("_")
    return s or fallback


def rebase(ref: str, source_folder: str, folder: str) -> str:
    """A file reference written relative to ``source_folder`` rewritten relative to ``folder``."""
    if os.path.isabs(ref) or "://" in ref:
        return ref
    full = os.path.normpath(os.path.join(source_folder, ref))
    return os.path.relpath(full, folder).replace(os.sep, "/")


def image_uint8(img) -> np.ndarray:
    """An image array as uint8 (floats are taken as [0, 1]); 16-bit images keep 16 bits."""
    a = np.asarray(img)
    if a.dtype in (np.uint8, np.uint16):
        return a
    return np.clip(np.rint(np.asarray(a, dtype=np.float64) * 255.0), 0, 255).astype(np.uint8)


class _Writer:
    def __init__(self, source_folder, folder, assets):
        self.source_folder, self.folder, self.assets = source_folder, folder, assets
        self.written = {}  # id(object) -> reference, so a shared mesh or image is written once
        self.used = set()

    def _file(self, name, ext):
        base = safe_name(name, "item")
        stem, k = base, 1
        while stem + ext in self.used:
            k += 1
            stem = f"{base}_{k}"
        self.used.add(stem + ext)
        os.makedirs(self.assets, exist_ok=True)
        return os.path.join(self.assets, stem + ext)

    def ref(self, path):
        return os.path.relpath(path, self.folder).replace(os.sep, "/")

    def mesh(self, mesh: TriangleMesh, name) -> str:
        from durer.io.ply.write import write_ply

        if id(mesh) not in self.written:
            path = self._file(name or mesh.name, ".ply")
            write_ply(mesh, path, double=True)
            self.written[id(mesh)] = self.ref(path)
        return self.written[id(mesh)]

    def image(self, img, name) -> str:
        from durer.io.image import write_png

        if id(img) not in self.written:
            path = self._file(name, ".png")
            a = image_uint8(img)
            write_png(path, a if a.dtype == np.uint8 or a.ndim == 2 else a[..., 0])
            self.written[id(img)] = self.ref(path)
        return self.written[id(img)]

    def texture(self, value, name):
        if isinstance(value, str):
            return rebase(value, self.source_folder, self.folder)
        return self.image(value, name)

    def material(self, m: dict, name):
        for key in ("texture", "normal_map"):
            if m.get(key) is not None:
                m[key] = self.texture(m[key], f"{name}_{key}")

    def geometry(self, g: dict, name):
        if g.get("type") != "mesh":
            return g
        if "data" in g:
            out = {"type": "mesh", "file": self.mesh(g["data"], name)}
            if "uv_scale" in g:
                out["uv_scale"] = g["uv_scale"]
            return out
        return {**g, "file": rebase(g["file"], self.source_folder, self.folder)}


def _nodes(node):
    yield node
    for c in node.get("children", ()):
        yield from _nodes(c)


def copy_description(desc):
    """A copy deep enough to edit (dicts and lists), sharing meshes and images."""
    memo = {}
    for v in _leaves(desc):
        memo[id(v)] = v
    return copy.deepcopy(desc, memo)


def _leaves(value):
    if isinstance(value, dict):
        for v in value.values():
            yield from _leaves(v)
    elif isinstance(value, list):
        for v in value:
            yield from _leaves(v)
    elif isinstance(value, (TriangleMesh, np.ndarray)):
        yield value


def externalize(description: dict, folder: str, assets: str) -> dict:
    """A copy of ``description`` with every mesh and image held as data written under
    ``assets`` and every file reference relative to ``folder``."""
    d = copy_description(description)
    src = d.get("_source")
    w = _Writer(os.path.dirname(os.path.abspath(src)) if src else os.getcwd(), folder, assets)
    for name, m in d.get("materials", {}).items():
        w.material(m, name)
    d["meshes"] = {name: w.geometry(g, name) for name, g in d.get("meshes", {}).items()}
    for i, node in enumerate(_nodes(d["root"])):
        label = node.get("name") or f"{node['type']}{i}"
        if isinstance(node.get("material"), dict):
            w.material(node["material"], node["material"].get("name") or label)
        if node["type"] == "texture" and node.get("texture") is not None:
            node["texture"] = w.texture(node["texture"], label)
        if isinstance(node.get("geometry"), dict):
            node["geometry"] = w.geometry(node["geometry"], label)
    return d

"""VRML 2.0 as one mesh: the file's scene (see :mod:`durer.io.vrml.scene`) merged in world space.

The scene reader is the one walk over the VRML nodes; this module places what it found by
its transforms and merges it: every shape becomes a face group named after its Shape (or
geometry) DEF name, its material a MeshMaterial. A Switch contributes its chosen child and an
LOD its first level, as a browser seen from close by would draw them. Lights, viewpoints and
animation are the scene's and are left out; analytic Box and Sphere shapes are tessellated.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.io.mtl import load_texture
from durer.io.vrml.geometry import box as _box
from durer.io.vrml.geometry import sphere as _sphere
from durer.io.vrml.scene import read_vrml_scene
from durer.math.quat import Quaternion
from durer.math.transform import normal_matrix, scale, translate

__all__ = ["read_vrml", "mesh_of_description"]


def _local(d: dict) -> np.ndarray:
    """(4, 4) parent_from_local of a description transform: T C R S C^-1, or its matrix."""
    if "matrix" in d:
        return np.asarray(d["matrix"], np.float64)
    c = np.asarray(d.get("center", (0, 0, 0)), np.float64)
    r = Quaternion.from_array(d.get("rotation", (1, 0, 0, 0))).to_matrix4()
    s = np.broadcast_to(np.asarray(d.get("scale", 1.0), np.float64), 3)
    return translate(d.get("translation", (0, 0, 0))) @ translate(c) @ r @ scale(s) @ translate(-c)


def _material(m: dict | None, source, folder: str, textures: bool, cache: dict) -> MeshMaterial:
    """The MeshMaterial of a description material (linear colours, Blinn-Phong terms)."""
    m = m or {}
    color = np.asarray(m.get("_file_color", m.get("color", (1.0, 1.0, 1.0))), np.float64)
    ks = float(m.get("ks", 0.0)) * np.asarray(m.get("specular_color", (1.0, 1.0, 1.0)), np.float64)
    mat = MeshMaterial(
        name=m.get("name", "material"),
        kd=tuple((float(m.get("kd", 1.0)) * color).tolist()),
        ka=tuple((float(m.get("ka", 0.0)) * color).tolist()),
        ks=tuple(ks.tolist()),
        ke=tuple(m.get("emissive", (0.0, 0.0, 0.0))),
        ns=float(m.get("shininess", 1.0)),
        opacity=float(m.get("opacity", 1.0)),
        illum=0 if m.get("shading") == "unlit" else 2,
    )
    if m.get("texture"):
        path = os.path.join(folder, m["texture"])
        mat.diffuse_map = path
        if not os.path.isfile(path):
            warnings.warn(f"{source}: texture {m['texture']!r} not found", DurerWarning, stacklevel=5)
        elif textures:
            mat.diffuse_image = load_texture(path, cache)
    return mat


class _Merger:
    def __init__(self, desc: dict, textures: bool):
        self.desc, self.textures = desc, textures
        source = desc.get("_source") or "."
        self.folder = os.path.dirname(os.path.abspath(source))
        self.parts, self.materials, self.cache = [], {}, {}

    def walk(self, d: dict, world: np.ndarray):
        kind = d.get("type")
        if kind == "transform":
            world = world @ _local(d)
        kids = d.get("children", [])
        if kind == "switch":
            which = d.get("which", -1)
            kids = kids[which : which + 1] if 0 <= which < len(kids) else []
        elif kind == "lod":
            kids = kids[:1]
        elif kind == "shape":
            self.shape(d, world)
        for c in kids:
            self.walk(c, world)

    def shape(self, d: dict, world: np.ndarray):
        if "mesh" in d:
            entry = self.desc["meshes"][d["mesh"]]
            if entry["type"] != "mesh":
                return  # lines and points have no faces
            mesh = entry["data"]
            v, f, n, uv, col = mesh.vertices, mesh.faces, mesh.normals, mesh.uvs, mesh.colors
        else:
            kind = d["geometry"]["type"]
            g = _box((2.0, 2.0, 2.0)) if kind == "box" else _sphere(1.0, 48, 24)
            v, f, n, uv, col = g.positions, g.faces, g.normals, g.uvs, None
        linear = world[:3, :3]
        if np.linalg.det(linear) < 0:
            f = f[:, [0, 2, 1]]  # a mirror turns the faces inside out: turn them back
        if n is not None and not np.array_equal(linear, np.eye(3)):
            n = n @ normal_matrix(world).T
            length = np.linalg.norm(n, axis=1, keepdims=True)
            n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
        key = d.get("material")
        if key not in self.materials:
            self.materials[key] = _material(
                self.desc["materials"].get(key), self.desc.get("_source"), self.folder, self.textures, self.cache
            )
        name = d.get("name") or d.get("_group") or f"shape{len(self.parts)}"
        self.parts.append((v @ linear.T + world[:3, 3], f, n, uv, col, self.materials[key], name))


def mesh_of_description(desc: dict, *, textures: bool = True, name: str = "vrml") -> TriangleMesh:
    """One TriangleMesh of a VRML scene description: shapes placed in world space, a face group
    and a material each. Raises MeshFormatError when nothing in it has faces."""
    m = _Merger(desc, textures)
    m.walk(desc["root"], np.eye(4))
    parts = m.parts
    if not parts:
        raise MeshFormatError("no geometry with faces in the file", desc.get("_source"))
    offsets = np.cumsum([0] + [len(p[0]) for p in parts])

    def stack(i, width, fill):
        if all(p[i] is None for p in parts):
            return None
        return np.concatenate(
            [p[i] if p[i] is not None else np.broadcast_to(fill(p), (len(p[0]), width)) for p in parts]
        )

    normals = np.concatenate([p[2] for p in parts]) if all(p[2] is not None for p in parts) else None
    return TriangleMesh(
        np.concatenate([p[0] for p in parts]),
        np.concatenate([p[1] + o for p, o in zip(parts, offsets)]),
        normals=normals,
        uvs=stack(3, 2, lambda p: np.zeros(2)),
        colors=stack(4, 3, lambda p: np.asarray(p[5].kd, np.float64)),
        face_groups=np.concatenate([np.full(len(p[1]), i) for i, p in enumerate(parts)]),
        group_names=[p[6] for p in parts],
        materials=[p[5] for p in parts],
        name=name,
    )


def read_vrml(path, *, textures: bool = True) -> TriangleMesh:
    """Every shape with faces of the VRML 2.0 file at ``path`` as one TriangleMesh (module notes).

    Raises MeshFormatError (naming the line) on bad syntax or bad fields, and when nothing in
    the file has faces.
    """
    desc = read_vrml_scene(path)
    return mesh_of_description(desc, textures=textures, name=os.path.splitext(os.path.basename(os.fspath(path)))[0])

"""The resources of a glTF document being written: materials, images and meshes, each once.

:class:`ResourceWriter` turns a description's materials (names or fields, images as arrays or
file names) and geometry (meshes, mesh files, analytic shapes, tessellated) into glTF materials,
images and meshes, one per distinct object, so that what shares a mesh or a material in durer
shares it in the file; :mod:`durer.io.gltf.write` places them in the node hierarchy.
"""

from __future__ import annotations

import io

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.shapes import tessellate
from durer.io.gltf.data import BufferBuilder
from durer.io.gltf.material import write_default_material, write_material
from durer.io.gltf.mesh import write_primitive
from durer.io.scene_file.assets import image_uint8
from durer.io.scene_file.geometry import geometry_mesh, resolve_path, source_folder

__all__ = ["ResourceWriter"]


def _png(img) -> bytes:
    """PNG bytes of an image array (glTF images are 8-bit PNG or JPEG)."""
    from PIL import Image

    a = image_uint8(img)
    if a.dtype == np.uint16:
        a = (a >> 8).astype(np.uint8)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(a)).save(out, format="PNG")
    return out.getvalue()


class ResourceWriter:
    """The document (``doc``, with ``buf`` its binary data) and its materials and meshes."""

    def __init__(self, desc: dict):
        self.desc = desc
        self.doc = {"asset": {"version": "2.0", "generator": "durer"}, "nodes": []}
        self.buf = BufferBuilder(self.doc)
        self.folder = source_folder(desc)
        self.images, self.meshes, self.materials, self.cache = {}, {}, {}, {}
        self.used_ext = set()

    # --- resources ------------------------------------------------------------------------
    def default_material(self) -> int:
        """Index of durer's default material (written once)."""
        if "default material" not in self.cache:
            self.doc.setdefault("materials", []).append(write_default_material())
            self.cache["default material"] = len(self.doc["materials"]) - 1
        return self.cache["default material"]

    def material(self, mat) -> int | None:
        if mat is None:
            return None
        if isinstance(mat, str):
            if mat not in self.desc.get("materials", {}):
                raise SceneError(f"no material named {mat!r} in the scene's materials")
            mat = self.desc["materials"][mat]
        if id(mat) not in self.materials:
            fields = dict(mat)
            for key in ("texture", "normal_map"):
                if isinstance(fields.get(key), str):
                    fields[key] = self.image_file(fields[key])
            entry = write_material(self.buf, fields, self.images, _png)
            self.used_ext.update(entry.get("extensions", {}))
            self.doc.setdefault("materials", []).append(entry)
            self.materials[id(mat)] = len(self.doc["materials"]) - 1
        return self.materials[id(mat)]

    def image_file(self, ref):
        from durer.io.image import read_image

        key = ("file", ref)
        if key not in self.cache:
            self.cache[key] = read_image(resolve_path(ref, self.folder))
        return self.cache[key]

    def geometry(self, shape) -> TriangleMesh:
        geom = shape.get("geometry")
        if geom is None:
            name = shape.get("mesh")
            if name not in self.desc.get("meshes", {}):
                raise SceneError(f"no mesh named {name!r} in the scene's meshes")
            geom = self.desc["meshes"][name]
        kind = geom.get("type")
        key = (
            (kind, float(shape.get("extent", 100.0)) if kind == "plane" else 0.0) if kind in SHAPE_KINDS else id(geom)
        )  # every sphere is one tessellation, one glTF mesh
        if key not in self.cache:
            self.cache[key] = (
                tessellate(*key) if kind in SHAPE_KINDS else geometry_mesh(geom, self.folder, cache=self.cache)
            )
            if geom.get("_materials") is not None:  # its file materials as durer draws them
                self.cache[("drawn materials", id(self.cache[key]))] = geom["_materials"]
        return self.cache[key]

    def mesh(self, shapes) -> int:
        """Index of the glTF mesh drawing ``shapes`` [(TriangleMesh, material index)]."""
        key = tuple((id(m), mat) for m, mat in shapes)
        if key not in self.meshes:
            prims = []
            for mesh, mat in shapes:
                prims += self.primitives(mesh, mat)
            self.doc.setdefault("meshes", []).append({"primitives": prims})
            name = next((m.name for m, _ in shapes if m.name), None)
            if name:
                self.doc["meshes"][-1]["name"] = str(name)
            self.meshes[key] = len(self.doc["meshes"]) - 1
        return self.meshes[key]

    def primitives(self, mesh: TriangleMesh, mat) -> list:
        """Primitives of ``mesh`` drawn with material index ``mat``; None: with the mesh file's
        own materials where it has them, else durer's default."""
        if mat is not None or mesh.face_groups is None or not mesh.materials:
            p = write_primitive(self.buf, mesh)
            p["material"] = mat if mat is not None else self.default_material()
            return [p]
        out, drawn = [], self.cache.get(("drawn materials", id(mesh)))
        for g in np.unique(mesh.face_groups):
            p = write_primitive(self.buf, mesh, mesh.faces[mesh.face_groups == g])
            mm = mesh.materials[g] if g < len(mesh.materials) else None
            if mm is None:
                p["material"] = self.default_material()
            else:
                key = ("mesh material", id(mm))
                if key not in self.cache:
                    self.cache[key] = drawn[g] if drawn is not None and drawn[g] is not None else _mesh_material(mm)
                p["material"] = self.material(self.cache[key])
            out.append(p)
        return out


def _mesh_material(mm) -> dict:
    """Material fields for a mesh file's (MTL-like) material when the description does not
    give the durer material it is drawn with (``_materials``, from a scene graph): Kd the base
    colour, Ns the shininess, Ke the emission, d the opacity, map_Kd the texture."""
    out = {
        "name": mm.name,
        "color": [max(float(c), 0.0) for c in mm.kd],
        "shininess": max(float(mm.ns), 1.0),
        "emissive": [max(float(c), 0.0) for c in mm.ke],
        "opacity": min(max(float(mm.opacity), 0.0), 1.0),
    }
    if mm.diffuse_image is not None:
        out["texture"] = mm.diffuse_image
    return out

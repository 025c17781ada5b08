"""durer's plain scene description -> a glTF 2.0 document (JSON and one binary buffer).

Transforms, groups, switches and LODs become nodes (TRS, or a matrix for shears); the shapes
among a node's children become one glTF mesh with a primitive per shape (the same shapes with
the same materials reuse the mesh: instancing survives); materials inherited from material and
texture nodes are resolved per shape, as durer draws them (glTF has no inheritance). A mesh's
own file materials (an OBJ with several) become one primitive per material group. Analytic
shapes are written tessellated. glTF has no switch or level of detail: only the child durer
draws by default is written (the active child, level 0), with a warning. Ambient lights, the
active camera and the render settings go into the scene's ``extras.durer``.
"""

from __future__ import annotations

import io
import math
import warnings

import numpy as np

from durer.errors import DurerWarning, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.io.gltf_anim import write_animations
from durer.io.gltf_data import BufferBuilder
from durer.io.gltf_material import write_material
from durer.io.gltf_mesh import write_primitive
from durer.io.scene_assets import image_uint8
from durer.io.scene_geometry import ANALYTIC, analytic_mesh, geometry_mesh, resolve_path, source_folder
from durer.math.quat import Quaternion

__all__ = ["build_document"]

_LIGHTS = "KHR_lights_punctual"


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


def _direction_rotation(d) -> list:
    """glTF rotation (x, y, z, w) turning the node's -Z onto the unit vector ``d``."""
    d = np.asarray(d, np.float64) / np.linalg.norm(d)
    minus_z = np.array([0.0, 0.0, -1.0])
    axis, c = np.cross(minus_z, d), float(minus_z @ d)
    if np.linalg.norm(axis) < 1e-12:
        q = Quaternion() if c > 0 else Quaternion.from_axis_angle((0.0, 1.0, 0.0), math.pi)
    else:
        q = Quaternion.from_axis_angle(axis, math.atan2(np.linalg.norm(axis), c))
    return q.array[[1, 2, 3, 0]].tolist()


class _Writer:
    def __init__(self, desc: dict):
        self.desc = desc
        self.doc = {"asset": {"version": "2.0", "generator": "durer"}, "nodes": []}
        self.buf = BufferBuilder(self.doc)
        self.folder = source_folder(desc)
        self.images, self.meshes, self.materials, self.cache = {}, {}, {}, {}
        self.node_of = {}  # id(description node) -> glTF node index
        self.ambient, self.used_ext = [], set()

    # --- resources ------------------------------------------------------------------------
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
        key = (kind, float(shape.get("extent", 100.0)) if kind == "plane" else 0.0) \
            if kind in ANALYTIC else id(geom)  # every sphere is one tessellation, one glTF mesh
        if key not in self.cache:
            self.cache[key] = analytic_mesh(*key) if kind in ANALYTIC else \
                geometry_mesh(geom, self.folder, cache=self.cache)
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
        if mat is not None or mesh.face_groups is None or not mesh.materials:
            p = write_primitive(self.buf, mesh)
            if mat is not None:
                p["material"] = mat
            return [p]
        out = []
        for g in np.unique(mesh.face_groups):
            p = write_primitive(self.buf, mesh, mesh.faces[mesh.face_groups == g])
            if g < len(mesh.materials) and mesh.materials[g] is not None:
                mm = mesh.materials[g]
                key = ("mesh material", id(mm))
                if key not in self.cache:
                    self.cache[key] = _mesh_material(mm)
                p["material"] = self.material(self.cache[key])
            out.append(p)
        return out


def _mesh_material(mm) -> dict:
    """Material fields for a mesh file's (MTL-like) material, as glTF can hold them: Kd the
    base colour, Ns the shininess, Ke the emission, d the opacity, map_Kd the texture."""
    out = {"name": mm.name, "color": [max(float(c), 0.0) for c in mm.kd],
           "shininess": max(float(mm.ns), 1.0), "emissive": [max(float(c), 0.0) for c in mm.ke],
           "opacity": min(max(float(mm.opacity), 0.0), 1.0)}
    if mm.diffuse_image is not None:
        out["texture"] = mm.diffuse_image
    return out


class _Tree(_Writer):
    """The node hierarchy: description nodes -> glTF nodes."""

    def child(self, g: dict, d=None) -> dict:
        """A new glTF node for description node ``d`` (or none), a child of ``g``."""
        sub = {}
        if d is not None and d.get("name"):
            sub["name"] = str(d["name"])
        index = len(self.doc["nodes"])
        self.doc["nodes"].append(sub)
        if d is not None:
            self.node_of[id(d)] = index
        g.setdefault("children", []).append(index)
        return sub

    def effective(self, shape, state):
        """The material a shape is drawn with (its own, else the inherited one, textured)."""
        own = shape.get("material")
        if own is not None:
            return self.material(own)
        material, texture = state
        if texture is None:
            return self.material(material)
        key = ("textured", id(material), id(texture))
        if key not in self.cache:
            base = self.desc.get("materials", {}).get(material, material) if isinstance(material, str) \
                else material
            fields = dict(base) if base is not None else {"color": [1.0, 1.0, 1.0], "name": "textured"}
            fields["texture"] = texture.get("texture")
            for k in ("filter", "wrap"):
                if texture.get(k):
                    fields[k] = texture[k]
            self.cache[key] = fields
        return self.material(self.cache[key])

    def children_of(self, d) -> list:
        kids = d.get("children", [])
        kind = d["type"]
        if kind in ("switch", "lod") and len(kids) > 1:
            warnings.warn(f"glTF has no {kind} node: only the child durer draws by default is "
                          f"written for {d.get('name') or kind!r}", DurerWarning, stacklevel=4)
        if kind == "switch":
            w = d.get("which", -1)
            return [kids[w]] if 0 <= w < len(kids) else []
        return kids[:1] if kind == "lod" else kids

    def contents(self, g: dict, kids: list, state) -> None:
        """Fill glTF node ``g`` with what the description nodes ``kids`` hold."""
        shapes = []
        for k in kids:
            kind = k["type"]
            if kind == "material":
                state = (k["material"], state[1])
            elif kind == "texture":
                state = (state[0], k)
            elif kind == "shape":
                shapes.append((self.geometry(k), self.effective(k, state)))
            elif kind == "camera":
                self.attach(g, "camera", *self.camera(k))
            elif kind == "light":
                self.light(g, k)
            else:
                sub = self.child(g, k)
                if kind == "transform":
                    sub.update(_placement(k))
                self.contents(sub, self.children_of(k), state)
        if shapes:
            g["mesh"] = self.mesh(shapes)

    def attach(self, g, key, value, placement):
        """Put a camera or light on ``g`` when it is free and needs no placement, else on a child."""
        taken = "camera" in g if key == "camera" else _LIGHTS in g.get("extensions", {})
        if taken or placement:
            g = self.child(g)  # unnamed: the camera or light itself carries the name
            g.update(placement)
        if key == "camera":
            g["camera"] = value
        else:
            g.setdefault("extensions", {})[_LIGHTS] = {"light": value}

    def camera(self, d) -> tuple[int, dict]:
        """(index of a new glTF camera, the placement it needs: an off-centre orthographic box
        is glTF's centred one moved sideways)."""
        kind = d.get("kind", "perspective")
        near, far = d.get("near"), d.get("far")
        fitted = {k: True for k, v in (("fit_near", near), ("fit_far", far)) if v is None}
        near, far = float(0.1 if near is None else near), float(100.0 if far is None else far)
        cam = {"type": "orthographic" if kind == "orthographic" else "perspective"}
        if fitted:  # glTF needs the planes; durer fits the unset ones to the scene
            cam["extras"] = {"durer": fitted}
        if d.get("name"):
            cam["name"] = str(d["name"])
        placement = {}
        if kind == "orthographic":
            cam["orthographic"] = {"xmag": 0.5 * (d["right"] - d["left"]),
                                   "ymag": 0.5 * (d["top"] - d["bottom"]), "znear": near, "zfar": far}
            shift = [0.5 * (d["right"] + d["left"]), 0.5 * (d["top"] + d["bottom"]), 0.0]
            if any(shift):
                placement["translation"] = shift
        else:
            if kind == "frustum":  # glTF has no off-axis frustum: the symmetric one around it
                warnings.warn(f"camera {d.get('name')!r}: glTF has no off-axis frustum; written "
                              "as a symmetric perspective", DurerWarning, stacklevel=4)
                half = max(abs(d["top"]), abs(d["bottom"]))
                fov = 2.0 * math.atan(half / near)
                aspect = max(abs(d["left"]), abs(d["right"])) / half
            else:
                fov, aspect = math.radians(d.get("fov_y_deg", 45.0)), d.get("aspect")
            cam["perspective"] = {"yfov": fov, "znear": near, "zfar": far}
            if aspect is not None:
                cam["perspective"]["aspectRatio"] = float(aspect)
        self.doc.setdefault("cameras", []).append(cam)
        return len(self.doc["cameras"]) - 1, placement

    def light(self, g, d) -> None:
        light = d["light"]
        kind = light["type"]
        if kind == "ambient":
            self.ambient.append({k: _plain(light[k]) for k in ("color", "intensity", "name") if light.get(k) is not None})
            return
        spec = {"type": kind, "color": [float(c) for c in light.get("color", (1.0, 1.0, 1.0))],
                "intensity": float(light.get("intensity", 1.0))}
        defaults = {"attenuation": [1.0, 0.0, 0.0], "exponent": 8.0, "cutoff_deg": 30.0}  # durer's
        extras = {k: _plain(light.get(k, defaults.get(k))) for k in ("attenuation", "exponent", "cutoff_deg")
                  if kind == "spot" or (kind == "point" and k == "attenuation")}
        if light.get("cast_shadows") is not None:
            extras["cast_shadows"] = bool(light["cast_shadows"])
        if kind == "spot":
            outer = math.radians(float(light.get("cutoff_deg", 30.0)))
            e = float(light.get("exponent", 8.0))
            mid = math.acos(0.5 ** (1.0 / e)) if e > 0 else outer
            spec["spot"] = {"innerConeAngle": min(max(2.0 * mid - outer, 0.0), 0.999 * outer),
                            "outerConeAngle": outer}
        if light.get("name"):
            spec["name"] = str(light["name"])
        spec["extras"] = {"durer": extras}
        lights = self.doc.setdefault("extensions", {}).setdefault(_LIGHTS, {}).setdefault("lights", [])
        lights.append(spec)
        self.used_ext.add(_LIGHTS)
        placement = {}
        position = np.asarray(light.get("position", (0.0, 0.0, 0.0)), np.float64)
        if kind != "directional" and np.any(position):
            placement["translation"] = position.tolist()
        direction = np.asarray(light.get("direction", (0.0, -1.0, 0.0)), np.float64)
        if kind != "point" and not np.allclose(direction / np.linalg.norm(direction), (0, 0, -1), atol=1e-12):
            placement["rotation"] = _direction_rotation(direction)
        self.attach(g, "light", len(lights) - 1, placement)


def _plain(v):
    if isinstance(v, (list, tuple, np.ndarray)):
        return [float(x) for x in v]
    return v if isinstance(v, (bool, str)) else float(v)


def _placement(d) -> dict:
    """glTF TRS (rotation x, y, z, w) or matrix (column-major) of a description transform."""
    if d.get("matrix") is not None:
        m = np.asarray(d["matrix"], np.float64)
        return {"matrix": m.T.reshape(-1).tolist()}
    out = {}
    t = np.asarray(d.get("translation", (0.0, 0.0, 0.0)), np.float64)
    if d.get("center") is not None and np.any(d["center"]):  # T C R S C^-1: move C's effect into T
        c = np.asarray(d["center"], np.float64)
        q = Quaternion(*d.get("rotation", (1.0, 0.0, 0.0, 0.0))).normalized()
        s = np.broadcast_to(np.asarray(d.get("scale", 1.0), np.float64), (3,))
        t = t + c - q.to_matrix() @ (s * c)
    if np.any(t):
        out["translation"] = t.tolist()
    if d.get("rotation") is not None:
        q = np.asarray(d["rotation"], np.float64)
        q = q / np.linalg.norm(q)
        if not np.allclose(q, (1.0, 0.0, 0.0, 0.0)):
            out["rotation"] = q[[1, 2, 3, 0]].tolist()
    if d.get("scale") is not None:
        s = np.broadcast_to(np.asarray(d["scale"], np.float64), (3,))
        if not np.allclose(s, 1.0):
            out["scale"] = s.tolist()
    return out


def build_document(desc: dict) -> tuple[dict, bytes]:
    """(glTF JSON object, binary buffer bytes) of a scene description."""
    w = _Tree(desc)
    root = desc["root"]
    holder = {}
    w.contents(holder, w.children_of(root) if root["type"] != "transform" else [root], (None, None))
    roots = holder.pop("children", [])
    if holder:  # a mesh, camera or light right at the root: glTF needs a node to hold it
        holder["name"] = str(root.get("name") or "root")
        w.doc["nodes"].append(holder)
        roots.append(len(w.doc["nodes"]) - 1)
    scene = {"nodes": roots}
    if desc.get("name"):
        scene["name"] = str(desc["name"])
    w.doc["scenes"], w.doc["scene"] = [scene], 0
    extras = {}
    if w.ambient:
        extras["ambient"] = w.ambient
    for key in ("active_camera", "render", "hmd", "headlight"):
        if desc.get(key):
            extras[key] = {k: _plain(v) if not isinstance(v, str) else v for k, v in desc[key].items()
                           if not k.startswith("_")} if isinstance(desc[key], dict) else desc[key]
    if extras:
        w.doc["extras"] = {"durer": extras}
    by_name = {}
    for d in _walk(root):
        if d.get("name") and d["type"] == "transform":
            by_name.setdefault(d["name"], id(d))
        if d.get("id") and d["type"] == "transform":
            by_name[d["id"]] = id(d)
    anims = write_animations(w.buf, desc.get("animations", []),
                             lambda target: w.node_of.get(by_name.get(target)))
    if anims:
        w.doc["animations"] = anims
    if w.used_ext:
        w.doc["extensionsUsed"] = sorted(w.used_ext)
    data = w.buf.data()
    if data:
        w.doc["buffers"] = [{"byteLength": len(data)}]
    return w.doc, data


def _walk(d):
    yield d
    for c in d.get("children", ()):
        yield from _walk(c)

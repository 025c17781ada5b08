"""durer's plain scene description -> a glTF 2.0 document (JSON and one binary buffer).

Transforms, groups, switches and LODs become nodes (TRS, or a matrix for shears); the shapes
among a node's children become one glTF mesh with a primitive per shape (the same shapes with
the same materials reuse the mesh: instancing survives); materials inherited from material and
texture nodes are resolved per shape, as durer draws them (glTF has no inheritance). A mesh's
own file materials (an OBJ with several) become one primitive per material group. Analytic
shapes are written tessellated. glTF has no switch or level of detail: the child durer draws by
default (the active child, level 0) is the node's child, what other readers draw, and the node's
``extras.durer`` lists every child, the others written as nodes outside the scene's hierarchy,
for durer to read the whole node back. Ambient lights, the
active camera and the render settings go into the scene's ``extras.durer``; what a camera, a
light or a material holds beyond glTF's fields goes into its own ``extras.durer``, so that
durer reads back what it wrote. A shape with no material is written with durer's default one
(marked so, see :mod:`durer.io.gltf.material`): glTF's default material is another one.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.io.gltf.anim import write_animations
from durer.io.gltf.resources import ResourceWriter
from durer.math.quat import Quaternion

__all__ = ["build_document"]

_LIGHTS = "KHR_lights_punctual"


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


class _Tree(ResourceWriter):
    """The node hierarchy: description nodes -> glTF nodes."""

    def __init__(self, desc: dict):
        super().__init__(desc)
        self.node_of = {}  # id(description node) -> glTF node index
        self.held_by = {}  # id(description light or camera) -> (the glTF node dict holding it, kind)
        self.ambient = []  # ambient lights, for the scene's extras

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
            base = self.desc.get("materials", {}).get(material, material) if isinstance(material, str) else material
            fields = dict(base) if base is not None else {"color": [1.0, 1.0, 1.0], "name": "textured"}
            fields["texture"] = texture.get("texture")
            for k in ("filter", "wrap"):
                if texture.get(k):
                    fields[k] = texture[k]
            self.cache[key] = fields
        return self.material(self.cache[key])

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
                self.attach(g, "camera", *self.camera(k), d=k)
            elif kind == "light":
                self.light(g, k)
            else:
                self.group(g, k, state)
        if shapes:
            g["mesh"] = self.mesh(shapes)

    def group(self, g: dict, d: dict, state) -> int:
        """Index of a new glTF node, a child of ``g``, for the group-like node ``d``."""
        sub = self.child(g, d)
        index = len(self.doc["nodes"]) - 1
        if d["type"] == "transform":
            sub.update(_placement(d))
        if d["type"] in ("switch", "lod"):
            self.choices(sub, d, state)
        else:
            self.contents(sub, d.get("children", []), state)
        return index

    def choices(self, g: dict, d: dict, state) -> None:
        """A switch or lod, which glTF has not: the child durer draws by default under ``g``
        (what other readers draw), every child listed in g's ``extras.durer``, the others as
        nodes outside the scene's hierarchy, so that durer reads the whole node back."""
        kids = d.get("children", [])
        if d["type"] == "switch":
            which = int(d.get("which", -1))
            drawn, own = which, {"type": "switch", "which": which}
        else:
            drawn, own = (
                0,
                {
                    "type": "lod",
                    **{k: _plain(d[k]) for k in ("ranges", "pixels", "center", "radius") if d.get(k) is not None},
                },
            )
        indices = []
        for i, k in enumerate(kids):
            parent = g if i == drawn else {}  # {}: a parent no node lists, so not in the scene
            if k["type"] in ("group", "transform", "switch", "lod"):
                indices.append(self.group(parent, k, state))
            else:  # a shape, light or camera: a node of its own, so the choices stay apart
                sub = self.child(parent)
                indices.append(len(self.doc["nodes"]) - 1)
                self.contents(sub, [k], state)
        own["choices"] = indices
        g["extras"] = {"durer": own}

    def attach(self, g, key, value, placement, d):
        """Put a camera or light (of description node ``d``) on ``g`` when it is free and needs
        no placement, else on a child."""
        taken = "camera" in g if key == "camera" else _LIGHTS in g.get("extensions", {})
        if taken or placement:
            g = self.child(g)  # unnamed: the camera or light itself carries the name
            g.update(placement)
        self.held_by[id(d)] = (g, key)
        if key == "camera":
            g["camera"] = value
        else:
            g.setdefault("extensions", {})[_LIGHTS] = {"light": value}

    def camera(self, d) -> tuple[int, dict]:
        """(index of a new glTF camera, the placement it needs: an off-centre orthographic box
        is glTF's centred one moved sideways)."""
        kind = d.get("kind", "perspective")
        near, far = d.get("near"), d.get("far")
        own = {k: True for k, v in (("fit_near", near), ("fit_far", far)) if v is None}
        near, far = float(0.1 if near is None else near), float(100.0 if far is None else far)
        cam = {"type": "orthographic" if kind == "orthographic" else "perspective"}
        if kind == "frustum":  # read back by durer as it was
            own.update(kind="frustum", **{k: float(d[k]) for k in ("left", "right", "bottom", "top")})
        elif kind != "orthographic":
            own["fov_y_deg"] = float(d.get("fov_y_deg", 45.0))  # exact: no radians round trip
        cam["extras"] = {"durer": own}  # fit_*: glTF needs the planes, durer fits unset ones
        if d.get("name"):
            cam["name"] = str(d["name"])
        placement = {}
        if kind == "orthographic":
            cam["orthographic"] = {
                "xmag": 0.5 * (d["right"] - d["left"]),
                "ymag": 0.5 * (d["top"] - d["bottom"]),
                "znear": near,
                "zfar": far,
            }
            shift = [0.5 * (d["right"] + d["left"]), 0.5 * (d["top"] + d["bottom"]), 0.0]
            if any(shift):
                placement["translation"] = shift
        else:
            if kind == "frustum":  # glTF has no off-axis frustum: the symmetric one around it
                warnings.warn(
                    f"camera {d.get('name')!r}: glTF has no off-axis frustum; written "
                    "as the symmetric perspective around it (durer reads the frustum "
                    "back from the camera's extras)",
                    DurerWarning,
                    stacklevel=4,
                )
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
            named = {"name": d["name"], **light} if d.get("name") else light
            self.ambient.append(
                {k: _plain(named[k]) for k in ("color", "intensity", "name") if named.get(k) is not None}
            )
            return
        spec = {
            "type": kind,
            "color": [float(c) for c in light.get("color", (1.0, 1.0, 1.0))],
            "intensity": float(light.get("intensity", 1.0)),
        }
        defaults = {"attenuation": [1.0, 0.0, 0.0], "exponent": 8.0, "cutoff_deg": 30.0}  # durer's
        extras = {
            k: _plain(light.get(k, defaults.get(k)))
            for k in ("attenuation", "exponent", "cutoff_deg")
            if kind == "spot" or (kind == "point" and k == "attenuation")
        }
        if light.get("cast_shadows") is not None:
            extras["cast_shadows"] = bool(light["cast_shadows"])
        if kind == "spot":
            outer = math.radians(float(light.get("cutoff_deg", 30.0)))
            e = float(light.get("exponent", 8.0))
            mid = math.acos(0.5 ** (1.0 / e)) if e > 0 else outer
            spec["spot"] = {"innerConeAngle": min(max(2.0 * mid - outer, 0.0), 0.999 * outer), "outerConeAngle": outer}
        if light.get("name") or d.get("name"):  # the node's name, where the light has none
            spec["name"] = str(light.get("name") or d["name"])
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
        self.attach(g, "light", len(lights) - 1, placement, d)


def _plain(v):
    """A JSON value: lists of numbers, integers kept (an image width stays 800, not 800.0)."""
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (bool, str)):
        return v
    return int(v) if isinstance(v, (int, np.integer)) else float(v)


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
        n = np.linalg.norm(q)
        q = q if abs(n - 1.0) < 1e-12 else q / n  # unit already: as it is, so rewrites are exact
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
    w.contents(holder, root.get("children", []) if root["type"] == "group" else [root], (None, None))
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
            extras[key] = (
                {k: _plain(v) if not isinstance(v, str) else v for k, v in desc[key].items() if not k.startswith("_")}
                if isinstance(desc[key], dict)
                else desc[key]
            )
    if extras:
        w.doc["extras"] = {"durer": extras}
    anims, params = _animations(w, desc, root)
    if anims:
        w.doc["animations"] = anims
    if params:  # tracks of light, camera and node parameters, which glTF cannot animate
        w.doc.setdefault("extras", {}).setdefault("durer", {})["animations"] = params
    if w.used_ext:
        w.doc["extensionsUsed"] = sorted(w.used_ext)
    data = w.buf.data()
    if data:
        w.doc["buffers"] = [{"byteLength": len(data)}]
    return w.doc, data


def _animations(w: _Tree, desc: dict, root: dict):
    """(glTF animations, durer's own tracks for extras.durer) of the description's animations."""
    index_of = {id(g): i for i, g in enumerate(w.doc["nodes"])}
    by_name, labels, holder = {}, {}, {}
    for d, path in _walk(root, root.get("name") or "root"):
        for k in (d.get("name"), d.get("id")):
            if k:
                labels.setdefault(k, repr(d.get("name") or path))
        if id(d) in w.node_of:
            where = (w.node_of[id(d)], "node")
        elif id(d) in w.held_by:
            g, kind = w.held_by[id(d)]
            where = (index_of[id(g)], kind)
        else:
            continue
        tables = (holder, by_name) if d["type"] == "transform" else (holder,)
        for table in tables:  # as durer finds a target: by id, else the first node of the name
            value = where if table is holder else where[0]
            if d.get("name"):
                table.setdefault(d["name"], value)
            if d.get("id"):
                table[d["id"]] = value
    return write_animations(
        w.buf, desc.get("animations", []), by_name.get, lambda target: labels.get(target, repr(target)), holder.get
    )


def _walk(d, path):
    """(node, its path: names, or #index where a node has none) of a description subtree."""
    yield d, path
    for i, c in enumerate(d.get("children", ())):
        yield from _walk(c, f"{path}/{c.get('name') or f'#{i}'}")

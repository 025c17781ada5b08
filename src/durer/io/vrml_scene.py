"""VRML 2.0 (VRML97) scene graphs -> durer's plain scene description (import only).

Built on the tree of :func:`durer.io.vrml_parse.parse_vrml`; IndexedFaceSets are decoded by
:mod:`durer.io.vrml` (normals, texture coordinates, colours, ccw, convex polygons
triangulated). Nodes keep their line numbers (``_line``), so errors name the line.

| VRML | durer |
|---|---|
| Transform | transform: translation, rotation (axis-angle), scale, center; a scaleOrientation becomes a matrix |
| Group, Anchor, Billboard, Collision | group |
| Switch (whichChoice) | switch |
| LOD (range, center) | lod with ranges (the same rule: level i from range[i-1] to range[i]) |
| Shape + IndexedFaceSet | shape with a mesh; DEF/USE of a geometry shares one mesh |
| Box, Sphere | the analytic box, sphere (scaled by size / 2, radius) |
| Cone, Cylinder | cone, cylinder meshes (radius, height) |
| Material | color = diffuseColor, ka = ambientIntensity, kd = 1, ks = 1 with specular_color = specularColor, shininess = 128 shininess (Blinn), emissive, opacity = 1 - transparency |
| no Material | unlit white, as VRML97 says |
| ImageTexture | texture (the first url found); repeatS / repeatT FALSE -> wrap clamp |
| solid FALSE | double_sided; creaseAngle 0 without normals -> flat shading |
| Viewpoint | a transform (position, orientation) holding a camera, fov_y_deg = fieldOfView; the first one is the active camera |
| DirectionalLight, PointLight, SpotLight | lights (on FALSE: not added); ambientIntensity > 0 adds an ambient light; spot beamWidth / cutOffAngle -> exponent / cutoff_deg |
| Background | render background = the first skyColor |

VRML lights lighting only their group's siblings, the headlight, Inline, Text, ElevationGrid,
Extrusion, point and line sets, interpolators and ROUTEs have no durer counterpart: they are
skipped with a warning.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np

from durer.errors import DurerWarning, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.io import vrml as _vrml
from durer.io._text import read_bytes
from durer.io.gltf_read import spot_exponent
from durer.io.vrml_parse import VrmlNode, parse_vrml
from durer.math.quat import Quaternion

__all__ = ["read_vrml_scene", "parse_vrml_scene"]

_GROUPS = ("Group", "Anchor", "Billboard", "Collision")


def _quat(r) -> list:
    """(w, x, y, z) of a VRML SFRotation (axis x y z, angle radians)."""
    if r[3] == 0.0 or not np.any(r[:3]):
        return [1.0, 0.0, 0.0, 0.0]
    return Quaternion.from_axis_angle(r[:3], float(r[3])).array.tolist()


class _Reader:
    def __init__(self, path):
        self.path = os.fspath(path) if path is not None else "<vrml>"
        self.ctx = _vrml._Context(self.path, False)
        self.meshes, self.materials = {}, {}
        self._mesh_keys, self._material_keys = {}, {}
        self.skipped = {}
        self.cameras, self.background = [], None

    def error(self, node: VrmlNode, message: str) -> SceneError:
        return SceneError(f"{self.path}:{node.line}: {node.type}: {message}")

    def vec(self, node, key, default, n):
        v = node.floats(key, default)
        if len(v) != n or not np.all(np.isfinite(v)):
            raise self.error(node, f"{key} needs {n} finite numbers, got {len(v)}")
        return v

    def skip(self, kind):
        self.skipped[kind] = self.skipped.get(kind, 0) + 1

    # --- nodes ------------------------------------------------------------------------------
    def nodes(self, items, depth) -> list:
        out = []
        for node in items:
            if isinstance(node, VrmlNode):
                out += self.node(node, depth)
        return out

    def node(self, node: VrmlNode, depth=0) -> list:
        """The description nodes standing for one VRML node (none, one, or a light pair)."""
        if depth > 200:
            raise self.error(node, "nodes nested more than 200 deep (a node inside itself?)")
        kind = node.type
        base = {"_line": node.line}
        if node.name:
            base["name"] = node.name.replace("/", "_")
        if kind == "Transform":
            return [{"type": "transform", **base, **self.placement(node),
                     "children": self.nodes(node.nodes("children"), depth + 1)}]
        if kind in _GROUPS:
            return [{"type": "group", **base, "children": self.nodes(node.nodes("children"), depth + 1)}]
        if kind == "Switch":
            which = int(self.vec(node, "whichChoice", (-1,), 1)[0])
            kids = [self.group_of(c, depth) for c in node.nodes("choice")]
            return [{"type": "switch", **base, "which": which if which < len(kids) else -1, "children": kids}]
        if kind == "LOD":
            return [self.lod(node, base, depth)]
        if kind == "Shape":
            return self.shape(node, base)
        if kind in ("DirectionalLight", "PointLight", "SpotLight"):
            return self.light(node, base)
        if kind == "Viewpoint":
            return [self.viewpoint(node, base)]
        if kind == "Background":
            sky = node.floats("skyColor", ())
            if self.background is None and len(sky) >= 3:
                self.background = [float(c) for c in sky[:3]]
            return []
        self.skip(kind)
        return []

    def group_of(self, node, depth):
        """One description node for a Switch choice or LOD level (a group if it makes several)."""
        made = self.node(node, depth + 1)
        return made[0] if len(made) == 1 else {"type": "group", "_line": node.line, "children": made}

    def placement(self, node) -> dict:
        t = self.vec(node, "translation", (0, 0, 0), 3)
        r = self.vec(node, "rotation", (0, 0, 1, 0), 4)
        s = self.vec(node, "scale", (1, 1, 1), 3)
        c = self.vec(node, "center", (0, 0, 0), 3)
        so = self.vec(node, "scaleOrientation", (0, 0, 1, 0), 4)
        if np.any(s == 0):
            raise self.error(node, f"scale must not be zero along any axis, got {s.tolist()}")
        if so[3] != 0.0 and np.any(so[:3]) and not np.allclose(s, s[0]):
            return {"matrix": _vrml.transform_matrix(node, self.ctx).tolist()}
        return {"translation": t.tolist(), "rotation": _quat(r), "scale": s.tolist(), "center": c.tolist()}

    def lod(self, node, base, depth):
        ranges = node.floats("range", ())
        out = {"type": "lod", **base, "children": [self.group_of(c, depth) for c in node.nodes("level")]}
        if len(ranges):
            if np.any(ranges < 0) or np.any(np.diff(ranges) <= 0):
                raise self.error(node, f"range must be increasing and non-negative, got {ranges.tolist()}")
            out["ranges"] = ranges.tolist()
        center = node.floats("center", None)
        if center is not None:
            out["center"] = self.vec(node, "center", (0, 0, 0), 3).tolist()
        return out

    # --- shapes -----------------------------------------------------------------------------
    def shape(self, node, base) -> list:
        geom = node.node("geometry")
        if geom is None:
            return []
        kind = geom.type
        out = {"type": "shape", **base}
        wrap = None
        if kind == "IndexedFaceSet":
            key = self.face_set(node, geom)
            if key is None:
                return []
            out["mesh"] = key
        elif kind in ("Box", "Sphere"):
            out["geometry"] = {"type": kind.lower(), "_line": geom.line}
            size = self.vec(geom, "size", (2, 2, 2), 3) / 2.0 if kind == "Box" else \
                np.full(3, self.vec(geom, "radius", (1,), 1)[0])
            if np.any(size <= 0):
                raise self.error(geom, f"size and radius must be > 0, got {(2 * size).tolist()}")
            if not np.allclose(size, 1.0):
                wrap = {"type": "transform", "_line": geom.line, "scale": size.tolist()}
        elif kind in ("Cone", "Cylinder"):
            r = float(self.vec(geom, "radius" if kind == "Cylinder" else "bottomRadius", (1,), 1)[0])
            h = float(self.vec(geom, "height", (2,), 1)[0])
            if r <= 0 or h <= 0:
                raise self.error(geom, f"radius and height must be > 0, got {r} and {h}")
            out["geometry"] = {"type": kind.lower(), "radius": r, "height": h, "segments": 48,
                               "_line": geom.line}
        else:
            self.skip(kind)
            return []
        smooth = kind != "IndexedFaceSet" or geom.node("normal") is not None or \
            float(self.vec(geom, "creaseAngle", (0,), 1)[0]) > 0
        colored = kind == "IndexedFaceSet" and geom.node("color") is not None
        out["material"] = self.material(node.node("appearance"), geom.flag("solid", True), smooth, colored)
        if wrap is not None:
            wrap["children"] = [out]
            return [wrap]
        return [out]

    def face_set(self, shape, geom):
        """Key in ``meshes`` of an IndexedFaceSet's mesh (decoded once per DEF), or None."""
        if id(geom) not in self._mesh_keys:
            before = len(self.ctx.parts)
            _vrml._shape_part(shape, np.eye(4), self.ctx)
            key = None
            if len(self.ctx.parts) > before:
                p = self.ctx.parts[-1]
                key = _unique(self.meshes, geom.name or shape.name or f"mesh{len(self.meshes)}")
                mesh = TriangleMesh(p.vertices, p.faces, normals=p.normals, uvs=p.uvs,
                                    colors=p.colors, name=key)
                self.meshes[key] = {"type": "mesh", "data": mesh, "_line": geom.line}
            self._mesh_keys[id(geom)] = key
        return self._mesh_keys[id(geom)]

    def material(self, appearance, solid, smooth, colored):
        """Key in ``materials`` for an Appearance as one kind of geometry uses it."""
        key = (id(appearance), solid, smooth, colored)
        if key not in self._material_keys:
            m = self.vrml_material(appearance)
            if not solid:
                m["double_sided"] = True
            if not smooth:
                m["shading"] = "flat"
            if colored:
                m["color"] = [1.0, 1.0, 1.0]  # the vertex colours replace the diffuse colour
            name = _unique(self.materials, (appearance.name if appearance is not None else None)
                           or m.get("name") or f"material{len(self.materials)}")
            m["name"] = name
            self.materials[name] = m
            self._material_keys[key] = name
        return self._material_keys[key]

    def vrml_material(self, appearance) -> dict:
        mat = appearance.node("material") if appearance is not None else None
        line = appearance.line if appearance is not None else None
        if mat is None:
            out = {"color": [1.0, 1.0, 1.0], "shading": "unlit", "_line": line}
        else:
            transparency = float(self.vec(mat, "transparency", (0,), 1)[0])
            spec = self.vec(mat, "specularColor", (0, 0, 0), 3)
            out = {"color": self.vec(mat, "diffuseColor", (0.8, 0.8, 0.8), 3).tolist(),
                   "ka": float(self.vec(mat, "ambientIntensity", (0.2,), 1)[0]), "kd": 1.0,
                   "ks": 1.0 if np.any(spec > 0) else 0.0, "specular": "blinn",
                   "specular_color": spec.tolist() if np.any(spec > 0) else [1.0, 1.0, 1.0],
                   "shininess": max(128.0 * float(self.vec(mat, "shininess", (0.2,), 1)[0]), 1.0),
                   "emissive": self.vec(mat, "emissiveColor", (0, 0, 0), 3).tolist(),
                   "opacity": min(max(1.0 - transparency, 0.0), 1.0), "_line": mat.line}
            if mat.name:
                out["name"] = mat.name
        tex = appearance.node("texture") if appearance is not None else None
        if tex is not None and tex.type == "ImageTexture":
            urls = tex.strings("url")
            found = [u for u in urls if os.path.isfile(os.path.join(self.ctx.folder, u))]
            if urls:
                out["texture"] = (found or urls)[0]
                if not (tex.flag("repeatS", True) and tex.flag("repeatT", True)):
                    out["wrap"] = "clamp"
        elif tex is not None:
            self.skip(tex.type)
        return out

    # --- lights and viewpoints --------------------------------------------------------------
    def light(self, node, base) -> list:
        if not node.flag("on", True):
            return []
        kind = {"DirectionalLight": "directional", "PointLight": "point", "SpotLight": "spot"}[node.type]
        color = self.vec(node, "color", (1, 1, 1), 3).tolist()
        intensity = float(self.vec(node, "intensity", (1,), 1)[0])
        light = {"type": kind, "color": color, "intensity": intensity}
        if kind != "point":
            light["direction"] = self.vec(node, "direction", (0, 0, -1), 3).tolist()
        if kind != "directional":
            light["position"] = self.vec(node, "location", (0, 0, 0), 3).tolist()
            att = self.vec(node, "attenuation", (1, 0, 0), 3)
            light["attenuation"] = att.tolist() if np.any(att > 0) else [1.0, 0.0, 0.0]
        if kind == "spot":
            cut = float(self.vec(node, "cutOffAngle", (math.pi / 4,), 1)[0])
            beam = float(self.vec(node, "beamWidth", (math.pi / 2,), 1)[0])
            cut = min(max(cut, 1e-6), math.pi / 2)
            light.update(cutoff_deg=math.degrees(cut), exponent=spot_exponent(min(beam, cut), cut))
        if "name" in base:
            light["name"] = base["name"]
        out = [{"type": "light", **base, "light": light}]
        ambient = float(self.vec(node, "ambientIntensity", (0,), 1)[0])
        if ambient > 0:
            amb = {"type": "ambient", "color": color, "intensity": ambient}
            out.append({"type": "light", "_line": node.line, "light": amb})
        return out

    def viewpoint(self, node, base) -> dict:
        fov = float(self.vec(node, "fieldOfView", (0.785398,), 1)[0])
        if not 0 < fov < math.pi:
            raise self.error(node, f"fieldOfView must be between 0 and pi, got {fov}")
        name = base.get("name") or _unique(dict.fromkeys(self.cameras), "viewpoint")
        self.cameras.append(name)
        camera = {"type": "camera", "_line": node.line, "name": name, "fov_y_deg": math.degrees(fov)}
        return {"type": "transform", "_line": node.line,
                "translation": self.vec(node, "position", (0, 0, 10), 3).tolist(),
                "rotation": _quat(self.vec(node, "orientation", (0, 0, 1, 0), 4)),
                "children": [camera]}


def _unique(table, base: str) -> str:
    base = str(base).replace("/", "_")
    key, k = base, 1
    while key in table:
        k += 1
        key = f"{base}_{k}"
    return key


def parse_vrml_scene(data: bytes | str, path=None) -> dict:
    """The plain scene description of VRML 2.0 text (``path`` for messages and file references)."""
    doc = parse_vrml(data, path)
    r = _Reader(path)
    children = r.nodes(doc.nodes, 0)
    ignored = {k: v for k, v in r.skipped.items() if k not in ("WorldInfo", "NavigationInfo")}
    if doc.routes:
        ignored["ROUTE"] = len(doc.routes)
    if ignored:
        what = ", ".join(f"{k} x{v}" for k, v in sorted(ignored.items()))
        warnings.warn(f"{r.path}: skipped what durer does not model: {what}", DurerWarning, stacklevel=3)
    desc = {"type": "scene", "_source": None if path is None else os.fspath(path), "_line": 1,
            "root": {"type": "group", "_line": 1, "children": children},
            "materials": r.materials, "meshes": r.meshes, "animations": []}
    if r.cameras:
        desc["active_camera"] = r.cameras[0]
    if r.background is not None:
        desc["render"] = {"background": r.background}
    return desc


def read_vrml_scene(path) -> dict:
    """The plain scene description of the VRML 2.0 file at ``path`` (see the module notes)."""
    return parse_vrml_scene(read_bytes(path), path)

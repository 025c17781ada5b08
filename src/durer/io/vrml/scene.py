"""VRML 2.0 (VRML97) scene graphs -> durer's plain scene description (import only).

The one walk over a VRML file's nodes (:mod:`durer.io.vrml.mesh` merges what it makes into a single
mesh). Built on :func:`durer.io.vrml.parse.load_vrml`, which has already expanded PROTOs,
EXTERNPROTOs and Inlines; IndexedFaceSets are decoded by :mod:`durer.io.vrml.faces`, the other
geometry nodes by :mod:`durer.io.vrml.shapes`, ROUTEd animation by
:mod:`durer.io.vrml.anim`. Nodes keep their line numbers (``_line``), so errors name the line
(and the file, for a node from an inlined one). docs/scene-format.md says what a user sees.

| VRML | durer |
|---|---|
| Transform | transform: translation, rotation (axis-angle), scale, center; a scaleOrientation becomes a matrix |
| Group, Anchor, Billboard, Collision | group |
| Switch (whichChoice) | switch |
| LOD (range, center) | lod with ranges (the same rule: level i from range[i-1] to range[i]) |
| Shape + IndexedFaceSet | shape with a mesh (creaseAngle normals where the file gives none); DEF/USE of a geometry shares one mesh |
| Box, Sphere | the analytic box, sphere (scaled by size / 2, radius) |
| Cone, Cylinder, Extrusion, ElevationGrid | meshes by VRML's rules (side / top / bottom, spine sweep, grid) |
| IndexedLineSet, PointSet | lines, points: unlit in their colours or the Material's emissiveColor |
| Material | color = diffuseColor, ka = ambientIntensity, kd = 1, ks = 1 with specular_color = specularColor, shininess = 128 shininess (Blinn), emissive, opacity = 1 - transparency |
| no Material | unlit white, as VRML97 says |
| colours | display (sRGB) values, decoded to linear light |
| ImageTexture | texture (the first url found); repeatS / repeatT FALSE -> wrap clamp |
| solid FALSE | double_sided; creaseAngle 0 without normals -> flat shading |
| Viewpoint | a transform (position, orientation) holding a camera, fov_y_deg = fieldOfView; the first one is the active camera |
| NavigationInfo | headlight (TRUE by default); avatarSize[0] / 2 and visibilityLimit as the cameras' near and far when given, else fitted when rendered |
| DirectionalLight, PointLight, SpotLight | lights (on FALSE: not added); ambientIntensity > 0 adds an ambient light; spot beamWidth / cutOffAngle -> exponent / cutoff_deg |
| Background | render background = the first skyColor |
| TimeSensor, interpolators, ROUTEs | keyframe tracks (see :mod:`durer.io.vrml.anim`) |

What durer does not model (lights scoped to their group light everything; Text, Scripts,
sensors, other textures) is warned once, by kind and count.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io.gltf.read import spot_exponent
from durer.io.vrml import shapes as vs
from durer.io.vrml.anim import vrml_tracks
from durer.io.vrml.faces import Context, linear_color, transform_matrix
from durer.io.vrml.parse import VrmlNode, load_vrml, parse_vrml
from durer.math.quat import Quaternion

__all__ = ["read_vrml_scene", "parse_vrml_scene"]

_GROUPS = ("Group", "Anchor", "Billboard", "Collision")
_GENERATED = ("Cone", "Cylinder", "Extrusion", "ElevationGrid")
_INTERPOLATORS = (
    "PositionInterpolator",
    "OrientationInterpolator",
    "ColorInterpolator",
    "ScalarInterpolator",
    "CoordinateInterpolator",
    "NormalInterpolator",
)


def _quat(r) -> list:
    """(w, x, y, z) of a VRML SFRotation (axis x y z, angle radians)."""
    if r[3] == 0.0 or not np.any(r[:3]):
        return [1.0, 0.0, 0.0, 0.0]
    return Quaternion.from_axis_angle(r[:3], float(r[3])).array.tolist()


class _Reader:
    def __init__(self, path):
        self.path = os.fspath(path) if path is not None else "<vrml>"
        self.ctx = Context(self.path)
        self.meshes, self.materials = {}, {}
        self._mesh_keys, self._material_keys = {}, {}
        self.skipped = {}
        self.cameras, self.background = [], None
        self.camera_dicts = []
        self.geometry_counts = {}  # VRML geometry node type -> Shapes using it
        self.scoped = []  # groups holding a DirectionalLight
        self.navigation = None  # the first NavigationInfo: the one a browser binds
        self.made, self.uses = {}, {}  # id(VRML node) -> description dicts made from it / shapes using it

    def error(self, node: VrmlNode, message: str) -> MeshFormatError:
        return self.ctx.error(node, message)

    def vec(self, node, key, default, n):
        v = node.floats(key, default)
        if len(v) != n or not np.all(np.isfinite(v)):
            raise self.error(node, f"{key} needs {n} finite numbers, got {len(v)}")
        return v

    def color(self, node, key, default):
        """A colour field, decoded from the display (sRGB) values VRML files hold to linear."""
        return linear_color(self.vec(node, key, default, 3))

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
        made = self._node(node, depth)
        if made:
            self.made.setdefault(id(node), []).append(made[0])
        return made

    def _node(self, node: VrmlNode, depth) -> list:
        if depth > 200:
            raise self.error(node, "nodes nested more than 200 deep (a node inside itself?)")
        kind = node.type
        base = {"_line": node.line}
        if node.name:
            base["name"] = node.name.replace("/", "_")
        if kind == "Transform" or kind in _GROUPS:
            kids = self.nodes(node.nodes("children"), depth + 1)
            out = (
                {"type": "transform", **base, **self.placement(node), "children": kids}
                if kind == "Transform"
                else {"type": "group", **base, "children": kids}
            )
            if any(k["type"] == "light" and k["light"]["type"] == "directional" for k in kids):
                self.scoped.append(out)  # VRML's DirectionalLight lights only its group
            return [out]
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
                self.background = linear_color(sky[:3]).tolist()
            return []
        if kind == "NavigationInfo":
            self.navigation = self.navigation or node
            return []
        if kind in ("WorldInfo", "TimeSensor") or kind in _INTERPOLATORS:
            return []  # information, and animation read from the ROUTEs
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
            return {"matrix": transform_matrix(node, self.ctx).tolist()}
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
        self.geometry_counts[kind] = self.geometry_counts.get(kind, 0) + 1
        out = {"type": "shape", **base}
        if not node.name and geom.name:
            out["_group"] = geom.name  # the mesh reader's face group name
        wrap = None
        if kind == "IndexedFaceSet":
            key = self.face_set(node, geom)
            if key is None:
                return []
            out["mesh"] = key
        elif kind in ("Box", "Sphere"):
            out["geometry"] = {"type": kind.lower(), "_line": geom.line}
            size = (
                self.vec(geom, "size", (2, 2, 2), 3) / 2.0
                if kind == "Box"
                else np.full(3, self.vec(geom, "radius", (1,), 1)[0])
            )
            if np.any(size <= 0):
                raise self.error(geom, f"size and radius must be > 0, got {(2 * size).tolist()}")
            if not np.allclose(size, 1.0):
                wrap = {"type": "transform", "_line": geom.line, "scale": size.tolist()}
        elif kind in ("IndexedLineSet", "PointSet"):
            key = self.line_or_point_set(geom)
            if key is None:
                return []
            out["mesh"] = key
            out["material"] = self.unlit(node.node("appearance"))
            return [out]
        elif kind in _GENERATED:
            key = self.generated(geom)
            if key is None:
                return []
            out["mesh"] = key
        else:
            self.skip(kind)
            return []
        smooth = (
            kind != "IndexedFaceSet"
            or geom.node("normal") is not None
            or float(self.vec(geom, "creaseAngle", (0,), 1)[0]) > 0
        )
        colored = kind in ("IndexedFaceSet", "ElevationGrid") and geom.node("color") is not None
        appearance = node.node("appearance")
        out["material"] = self.material(appearance, geom.flag("solid", True), smooth, colored)
        mat = appearance.node("material") if appearance is not None else None
        if mat is not None:
            self.uses.setdefault(id(mat), []).append(out)
        if wrap is not None:
            wrap["children"] = [out]
            return [wrap]
        return [out]

    def face_set(self, shape, geom):
        """Key in ``meshes`` of an IndexedFaceSet's mesh (decoded once per DEF), or None."""
        if id(geom) not in self._mesh_keys:
            arrays = vs.face_set_arrays(geom, self.ctx)
            self._mesh_keys[id(geom)] = None if arrays is None else self.add_mesh(geom, shape.name, *arrays)
        return self._mesh_keys[id(geom)]

    def generated(self, geom):
        """Key in ``meshes`` of a Cone, Cylinder, Extrusion or ElevationGrid (made once per DEF),
        or None when it has no faces."""
        if id(geom) not in self._mesh_keys:
            m = vs.generated_mesh(geom, self.ctx)
            col = None if m.colors is None else linear_color(m.colors)
            self._mesh_keys[id(geom)] = (
                None if not len(m.faces) else self.add_mesh(geom, None, m.positions, m.faces, m.normals, m.uvs, col)
            )
        return self._mesh_keys[id(geom)]

    def line_or_point_set(self, geom):
        """Key in ``meshes`` of an IndexedLineSet (a LineSet) or PointSet (a PointCloud)."""
        if id(geom) not in self._mesh_keys:
            data = vs.line_or_point_set(geom, self.ctx)
            self._mesh_keys[id(geom)] = (
                None if data is None else self.add_data(geom, "points" if geom.type == "PointSet" else "lines", data)
            )
        return self._mesh_keys[id(geom)]

    def add_mesh(self, geom, shape_name, v, f, n, uv, col) -> str:
        key = _unique(self.meshes, geom.name or shape_name or f"mesh{len(self.meshes)}")
        mesh = TriangleMesh(v, f, normals=n, uvs=uv, colors=col, name=key)
        self.meshes[key] = {"type": "mesh", "data": mesh, "_line": geom.line}
        return key

    def add_data(self, geom, kind, data) -> str:
        key = _unique(self.meshes, geom.name or f"{kind}{len(self.meshes)}")
        data.name = key
        self.meshes[key] = {"type": kind, "data": data, "_line": geom.line}
        return key

    def unlit(self, appearance):
        """Key in ``materials`` for lines and points: unlit, in the Material's emissiveColor
        (white without a Material), as VRML97 draws them."""
        key = ("unlit", id(appearance))
        if key not in self._material_keys:
            mat = appearance.node("material") if appearance is not None else None
            color = self.color(mat, "emissiveColor", (0, 0, 0)).tolist() if mat is not None else [1.0, 1.0, 1.0]
            name = _unique(self.materials, (mat.name if mat is not None else None) or "unlit")
            self.materials[name] = {
                "name": name,
                "color": color,
                "shading": "unlit",
                "_line": appearance.line if appearance is not None else None,
            }
            self._material_keys[key] = name
        return self._material_keys[key]

    def material(self, appearance, solid, smooth, colored):
        """Key in ``materials`` for an Appearance as one kind of geometry uses it."""
        key = (id(appearance), solid, smooth, colored)
        if key not in self._material_keys:
            m = self.vrml_material(appearance)
            if not solid:
                m["double_sided"] = True
            if not smooth and m.get("shading") != "unlit":
                m["shading"] = "flat"
            if colored:  # the vertex colours replace the diffuse colour (kept for the mesh reader)
                m["_file_color"], m["color"] = m["color"], [1.0, 1.0, 1.0]
            name = _unique(
                self.materials,
                (appearance.name if appearance is not None else None)
                or m.get("name")
                or f"material{len(self.materials)}",
            )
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
            spec = self.color(mat, "specularColor", (0, 0, 0))
            out = {
                "color": self.color(mat, "diffuseColor", (0.8, 0.8, 0.8)).tolist(),
                "ka": float(self.vec(mat, "ambientIntensity", (0.2,), 1)[0]),
                "kd": 1.0,
                "ks": 1.0 if np.any(spec > 0) else 0.0,
                "specular": "blinn",
                "specular_color": spec.tolist() if np.any(spec > 0) else [1.0, 1.0, 1.0],
                "shininess": max(128.0 * float(self.vec(mat, "shininess", (0.2,), 1)[0]), 1.0),
                "emissive": self.color(mat, "emissiveColor", (0, 0, 0)).tolist(),
                "opacity": min(max(1.0 - transparency, 0.0), 1.0),
                "_line": mat.line,
            }
            if mat.name:
                out["name"] = mat.name
        tex = appearance.node("texture") if appearance is not None else None
        if tex is not None and tex.type == "ImageTexture":
            here = self.ctx.folder_of(tex)  # an inlined file's textures lie beside it
            urls = [
                os.path.relpath(os.path.join(here, u), self.ctx.folder) if here != self.ctx.folder else u
                for u in tex.strings("url")
            ]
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
        color = self.color(node, "color", (1, 1, 1)).tolist()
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
        self.camera_dicts.append(camera)
        rotation = _quat(self.vec(node, "orientation", (0, 0, 1, 0), 4))
        if node.floats("direction", None) is not None:  # castle-engine's direction / up, instead
            rotation = self.look_rotation(node)
        return {
            "type": "transform",
            "_line": node.line,
            "translation": self.vec(node, "position", (0, 0, 10), 3).tolist(),
            "rotation": rotation,
            "children": [camera],
        }

    def look_rotation(self, node) -> list:
        """(w, x, y, z) turning -Z to ``direction`` and +Y towards ``up`` (castle-engine's
        Viewpoint fields, written by its exporters in place of orientation)."""
        d = self.vec(node, "direction", (0, 0, -1), 3)
        up = self.vec(node, "up", (0, 1, 0), 3)
        z = -d / (np.linalg.norm(d) or 1.0)
        x = np.cross(up, z)
        if np.linalg.norm(x) < 1e-12 * max(np.linalg.norm(up), 1e-300):
            raise self.error(node, f"direction {d.tolist()} and up {up.tolist()} are parallel")
        x /= np.linalg.norm(x)
        return Quaternion.from_matrix(np.stack([x, np.cross(z, x), z], axis=1)).array.tolist()


def _shapes(d: dict) -> int:
    """Shapes in a description subtree."""
    return (d.get("type") == "shape") + sum(_shapes(c) for c in d.get("children", ()))


def _unique(table, base: str) -> str:
    base = str(base).replace("/", "_")
    key, k = base, 1
    while key in table:
        k += 1
        key = f"{base}_{k}"
    return key


def _navigation(r: _Reader, desc: dict) -> None:
    """The bound NavigationInfo's headlight (TRUE by default) and clip planes for the cameras:
    near = avatarSize[0] / 2 and far = visibilityLimit when the file gives them, else fitted to
    the scene when it is rendered."""
    nav = r.navigation
    if nav is None or nav.flag("headlight", True):  # a white directional light along the view
        desc["headlight"] = {"color": [1.0, 1.0, 1.0], "intensity": 1.0}
    if nav is None:
        return
    avatar = nav.floats("avatarSize", None)
    limit = float(r.vec(nav, "visibilityLimit", (0,), 1)[0])
    for cam in r.camera_dicts:
        if avatar is not None and len(avatar) and avatar[0] > 0:
            cam["near"] = float(avatar[0]) / 2.0
        if limit > 0:
            cam["far"] = limit
        if "near" in cam and "far" in cam and cam["far"] <= cam["near"]:
            raise r.error(nav, f"visibilityLimit {limit} must exceed half the avatarSize ({cam['near']})")


def describe(doc, path=None) -> dict:
    """The plain scene description of a parsed VRML document (see the module notes)."""
    r = _Reader(path)
    children = r.nodes(doc.nodes, 0)
    ignored = {k: v for k, v in r.skipped.items()}
    tracks = vrml_tracks(doc.routes, r.made, r.uses, ignored)
    everything = _shapes({"children": children})
    wider = sum(_shapes(g) < everything for g in r.scoped)  # durer's lights light every shape
    if wider:
        ignored["DirectionalLight scoped to its group (lights every shape)"] = wider
    if ignored:
        what = ", ".join(f"{k} x{v}" for k, v in sorted(ignored.items()))
        warnings.warn(f"{r.path}: skipped what durer does not model: {what}", DurerWarning, stacklevel=3)
    desc = {
        "type": "scene",
        "_source": None if path is None else os.fspath(path),
        "_line": 1,
        "root": {"type": "group", "_line": 1, "children": children},
        "materials": r.materials,
        "meshes": r.meshes,
        "animations": [{"name": "ROUTEs", "tracks": tracks}] if tracks else [],
    }
    _navigation(r, desc)
    desc["_geometry_counts"] = r.geometry_counts
    if r.cameras:
        desc["active_camera"] = r.cameras[0]
    if r.background is not None:
        desc["render"] = {"background": r.background}
    return desc


def parse_vrml_scene(data: bytes | str, path=None) -> dict:
    """The plain scene description of VRML 2.0 text (``path`` for messages and file references)."""
    return describe(parse_vrml(data, path), path)


def read_vrml_scene(path) -> dict:
    """The plain scene description of the VRML 2.0 file at ``path`` (plain or gzip), its
    Inlines and EXTERNPROTOs read relative to it (see the module notes)."""
    return describe(load_vrml(path), path)

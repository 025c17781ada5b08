"""Scene graph -> plain scene description (the form durer.io.scene_file documents), for writing
YAML or glTF files (durer.scene.build.save_scene).

Meshes go into the description's ``meshes`` table and materials into ``materials``, once per
object, so that shapes sharing a mesh or a material still share it in the file. A mesh with its
file's own materials (an OBJ's MTL) also holds ``_materials``: the durer materials they are
drawn with, for writers that store materials apart from the mesh (glTF). Every node gets
an ``id`` (``n0``, ``n1``, ...) that animation tracks target. Materials and lights keep only the
fields that differ from their defaults (YAML files stay short), or all of them with
``defaults=True`` (glTF files carry every durer parameter, so that they mean the same to a
durer whose defaults differ).
"""

from __future__ import annotations

from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.scene.graph import Scene
from durer.scene.keyframes import ParameterTrack
from durer.scene.lod import LOD
from durer.scene.material import Material
from durer.scene.node import (
    CameraNode,
    Group,
    LightNode,
    MaterialNode,
    Shape,
    Switch,
    TextureNode,
    Transform,
)
from durer.scene.serialize import light_fields, material_fields, plain, same

__all__ = ["scene_description"]

_IDENTITY_TRS = {
    "translation": (0.0, 0.0, 0.0),
    "rotation": (1.0, 0.0, 0.0, 0.0),
    "scale": (1.0, 1.0, 1.0),
    "center": (0.0, 0.0, 0.0),
}
_CAMERA_DEFAULTS = CameraNode().params()


class _Exporter:
    def __init__(self, defaults: bool):
        self.defaults = defaults
        self.meshes, self.materials = {}, {}
        self._mesh_keys, self._material_keys, self.ids = {}, {}, {}

    def _key(self, table, base):
        key, k = str(base), 1
        while key in table:
            k += 1
            key = f"{base}_{k}"
        return key

    def material(self, m: Material) -> str:
        if id(m) not in self._material_keys:
            key = self._key(self.materials, m.name or f"material{len(self.materials)}")
            self.materials[key] = {**material_fields(m, self.defaults), "name": key}
            self._material_keys[id(m)] = key
        return self._material_keys[id(m)]

    def mesh(self, mesh: TriangleMesh) -> str:
        if id(mesh) not in self._mesh_keys:
            key = self._key(self.meshes, mesh.name or f"mesh{len(self.meshes)}")
            self.meshes[key] = {"type": "mesh", "data": mesh}
            if mesh.materials and mesh.face_groups is not None:  # as flatten draws them
                self.meshes[key]["_materials"] = [
                    None if mm is None else material_fields(Material.from_mesh_material(mm), self.defaults)
                    for mm in mesh.materials
                ]
            self._mesh_keys[id(mesh)] = key
        return self._mesh_keys[id(mesh)]

    def node(self, n) -> dict:
        d = {"type": n.type_name, "id": f"n{len(self.ids)}"}
        self.ids[id(n)] = d["id"]
        if n.name:
            d["name"] = n.name
        if isinstance(n, Transform):
            p = n.params()
            d.update(
                {
                    k: p[k]
                    for k in ("matrix", "translation", "rotation", "scale", "center")
                    if k in p and not (k in _IDENTITY_TRS and same(p[k], _IDENTITY_TRS[k]))
                }
            )
        elif isinstance(n, Switch):
            d["which"] = n.which
        elif isinstance(n, LOD):
            d.update({k: plain(v) for k, v in n.params().items() if k != "name" and v is not None})
        elif isinstance(n, Shape):
            g = n.geometry
            if isinstance(g, (PointCloud, LineSet)):
                raise SceneError(
                    f"shape {n.name or g.name or '(unnamed)'!r}: {type(g).__name__}s cannot be written to a "
                    "scene file yet (render them, or save the meshes alone)"
                )
            d.update({"mesh": self.mesh(g)} if isinstance(g, TriangleMesh) else {"geometry": {"type": g}})
            if g == "plane":
                d["extent"] = n.extent
            if n.material is not None:
                d["material"] = self.material(n.material)
        elif isinstance(n, MaterialNode):
            d["material"] = self.material(n.material)
        elif isinstance(n, TextureNode):
            d.update({k: v for k, v in n.params().items() if k != "name" and v is not None})
        elif isinstance(n, LightNode):
            d["light"] = light_fields(n.light, self.defaults)
        elif isinstance(n, CameraNode):
            d.update(
                {
                    k: v
                    for k, v in n.params().items()
                    if k != "name" and v is not None and not same(v, _CAMERA_DEFAULTS[k])
                }
            )
        elif type(n) is not Group:
            raise SceneError(f"{n!r}: a {type(n).__name__} cannot be written to a scene file")
        if isinstance(n, Group):
            d["children"] = [self.node(c) for c in n.children]
        return d

    def track(self, scene: Scene, tr) -> dict:
        node = scene.find(tr.target)
        keys = tr.keys
        if isinstance(tr, ParameterTrack):
            prop = ".".join(tr.path[1:])
        else:
            prop = tr.channel
        values = keys.values
        out = {
            "target": self.ids[id(node)],
            "property": prop,
            "times": keys.times.tolist(),
            "values": values.tolist(),
            "interpolation": keys.interpolation,
        }
        if keys.interpolation == "hermite":
            out["tangents"] = keys.tangents.tolist()
        for k in ("before", "after"):
            if getattr(keys, k) != "clamp":
                out[k] = getattr(keys, k)
        return out


def scene_description(scene: Scene, *, defaults: bool = False) -> dict:
    """The plain description of a Scene (meshes and images as data, see the module notes);
    ``defaults``: materials and lights with every field, also those at their defaults."""
    if not isinstance(scene, Scene):
        raise SceneError(f"save_scene needs a Scene, got {type(scene).__name__}")
    ex = _Exporter(defaults)
    root = ex.node(scene.root)
    if root["type"] != "group":
        root = {"type": "group", "children": [root]}
    desc = {
        "type": "scene",
        "root": root,
        "materials": ex.materials,
        "meshes": ex.meshes,
        "animations": [{"name": a.name, "tracks": [ex.track(scene, t) for t in a.tracks]} for a in scene.animations],
    }
    if scene.name:
        desc["name"] = scene.name
    cam = scene.active_camera
    if cam is not None and cam.name and scene.find(cam.name) is cam:
        desc["active_camera"] = cam.name
    settings = scene.render_settings
    if settings:
        desc["render"] = {k: plain(v) for k, v in settings.items()}
    hmd = scene.hmd
    if hmd is not None:
        desc["hmd"] = hmd.to_dict()
    headlight = scene.headlight
    if headlight is not None:
        desc["headlight"] = {"color": plain(headlight.color), "intensity": float(headlight.intensity)}
    return desc

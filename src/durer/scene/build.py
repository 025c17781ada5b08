"""Scene files -> scene graphs, and back: :func:`load_scene`, :func:`save_scene`.

``load_scene(path)`` picks the format by extension: durer's YAML (.yaml, .yml), glTF 2.0
(.gltf, .glb) or VRML 2.0 (.wrl, import only). Each reader (durer.io) gives the same plain
description; :func:`build_scene` turns it into nodes (durer.scene.node, lod) and a
:class:`~durer.scene.graph.Scene`, reading the mesh and image files it names relative to the
scene file (each file once: shapes naming one mesh share the TriangleMesh). Errors are
SceneErrors that name the file and the line (YAML, VRML) or the glTF object they come from.

``save_scene(scene, path)`` writes YAML or glTF (:mod:`durer.scene.export` gives the
description). This is the one scene module that reads files.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import DurerError, DurerWarning, SceneError
from durer.io.gltf import read_gltf, write_gltf
from durer.io.image import read_image
from durer.io.registry import SCENE_FORMATS
from durer.io.scene_file import read_scene_yaml, write_scene_yaml
from durer.io.scene_file.check import scene_error
from durer.io.scene_file.geometry import geometry_mesh, resolve_path, source_folder
from durer.io.vrml.scene import read_vrml_scene
from durer.scene.export import scene_description
from durer.scene.graph import Scene
from durer.scene.hmd import HMD
from durer.scene.keyframes import (
    Animation,
    ParameterTrack,
    RotationTrack,
    ScaleTrack,
    TranslationTrack,
)
from durer.scene.light import DirectionalLight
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
from durer.scene.serialize import light_from_dict

__all__ = ["build_scene", "convert_scene", "load_scene", "read_description", "save_scene"]


def _fields(d: dict) -> dict:
    return {k: v for k, v in d.items() if not k.startswith("_") and k not in ("type", "id", "children")}


class _Builder:
    def __init__(self, desc: dict):
        self.desc = desc
        self.source = desc.get("_source") or "<scene>"
        self.folder = source_folder(desc)
        self.files = {}  # path -> TriangleMesh or image, each file read once
        self.meshes, self.materials = {}, {}  # the description's named tables, built
        self.by_id = {}  # description id -> node (what glTF tracks target)
        self.by_name = None  # name -> first node of that name, depth first (made when needed)

    # --- errors -------------------------------------------------------------------------------
    def where(self, d) -> str:
        if d.get("_line") is not None:
            return f"{self.source}:{d['_line']}"
        return f"{self.source}: {d['_where']}" if d.get("_where") else self.source

    def fail(self, d, label, e) -> SceneError:
        text = str(e)
        return SceneError(text if text.startswith(self.source) else f"{self.where(d)}: {label}: {text}")

    # --- resources ----------------------------------------------------------------------------
    def image(self, ref, d, label):
        if not isinstance(ref, str):
            return ref
        path = resolve_path(ref, self.folder)
        if path not in self.files:
            try:
                self.files[path] = read_image(path)
            except DurerError as e:
                warnings.warn(f"{self.where(d)}: {label}: texture {ref!r} not loaded ({e})", DurerWarning, stacklevel=5)
                self.files[path] = None
        return self.files[path]

    def material(self, value, d, label) -> Material | None:
        if value is None or isinstance(value, Material):
            return value
        if isinstance(value, str):
            if value not in self.materials:
                if value not in self.desc.get("materials", {}):
                    raise self.fail(d, label, f"no material named {value!r}")
                m = self.desc["materials"][value]
                self.materials[value] = self.material(
                    m, m if ("_line" in m or "_where" in m) else d, f"material {value!r}"
                )
            return self.materials[value]
        args = _fields(value)
        for key in ("texture", "normal_map"):
            if args.get(key) is not None:
                args[key] = self.image(args[key], value, label)
        try:
            return Material(**args)
        except (TypeError, ValueError, DurerError) as e:  # ValueError: also a number that is not one
            raise self.fail(value, label, e) from None

    def geometry(self, d, label):
        """A shape's geometry: an analytic shape's name or a TriangleMesh (shared per name)."""
        if d.get("geometry") is not None:
            return self._geometry(d["geometry"], d, label)
        name = d.get("mesh")
        if name not in self.meshes:
            geom = self.desc.get("meshes", {}).get(name)
            if geom is None:
                raise self.fail(d, label, f"no mesh named {name!r} (a shape needs geometry or mesh)")
            self.meshes[name] = self._geometry(geom, d, label)
        return self.meshes[name]

    def _geometry(self, geom, d, label):
        if isinstance(geom, str) or geom.get("type") in SHAPE_KINDS:
            return geom if isinstance(geom, str) else geom["type"]
        try:
            return geometry_mesh(geom, self.folder, cache=self.files)
        except DurerError as e:
            raise self.fail(geom if "_line" in geom else d, label, e) from None

    # --- nodes --------------------------------------------------------------------------------
    def node(self, d: dict):
        kind = d.get("type")
        label = f"{kind} {d['name']!r}" if d.get("name") else str(kind)
        make = _MAKERS.get(kind)
        if make is None:
            raise self.fail(d, "node", f"unknown node type {kind!r}: choose from {', '.join(_MAKERS)}")
        kids = [self.node(c) for c in d.get("children", ())]
        try:
            node = make(self, d, _fields(d), kids, label)
        except (TypeError, ValueError, DurerError) as e:  # a parameter it does not take, a bad value
            raise self.fail(d, label, e) from None
        if d.get("id"):
            self.by_id[d["id"]] = node
        return node

    def target(self, ref, root):
        """The node a track names: by id, else the first node of that name (as Scene.find)."""
        if ref in self.by_id:
            return self.by_id[ref]
        if self.by_name is None:
            self.by_name = {}
            for n in root.traverse():
                if n.name:
                    self.by_name.setdefault(n.name, n)
        return self.by_name.get(ref)


def _group(b, d, f, kids, label):
    cls = {"group": Group, "transform": Transform, "switch": Switch, "lod": LOD}[d["type"]]
    return cls(kids, **f)


def _shape(b, d, f, kids, label):
    material = b.material(f.get("material"), d, label)
    args = {"extent": f["extent"]} if f.get("extent") is not None else {}
    return Shape(b.geometry(d, label), material, name=f.get("name"), **args)


def _material_node(b, d, f, kids, label):
    return MaterialNode(b.material(f.get("material"), d, label), name=f.get("name"))


def _texture_node(b, d, f, kids, label):
    image = b.image(f.get("texture"), d, label)
    return TextureNode(image, filter=f.get("filter"), wrap=f.get("wrap"), name=f.get("name"))


def _light_node(b, d, f, kids, label):
    light = {k: v for k, v in f["light"].items() if not k.startswith("_")}
    return LightNode(light_from_dict(light), name=f.get("name"))


def _camera_node(b, d, f, kids, label):
    return CameraNode(**f)


_MAKERS = {
    "group": _group,
    "transform": _group,
    "switch": _group,
    "lod": _group,
    "shape": _shape,
    "material": _material_node,
    "texture": _texture_node,
    "light": _light_node,
    "camera": _camera_node,
}


# --- animations -------------------------------------------------------------------------------
_CHANNELS = {"translation": TranslationTrack, "rotation": RotationTrack, "scale": ScaleTrack}


def _track(b: _Builder, t: dict, label: str, root):
    ref = t.get("target")
    node = b.target(ref, root) if isinstance(ref, str) else None
    if node is None:
        raise b.fail(t, label, f"target {ref!r}: no node has that name or id")
    prop = t.get("property")
    try:
        times = np.asarray(t.get("times", ()), dtype=np.float64)
        values = np.asarray(t.get("values", ()), dtype=np.float64)
    except (TypeError, ValueError):
        raise b.fail(t, label, "times and values must be numbers") from None
    interp = t.get("interpolation", "linear")
    kwargs = {k: t[k] for k in ("before", "after") if k in t}
    if interp == "hermite":
        kwargs["tangents"] = t.get("tangents")
    if prop == "rotation":
        interp = "step" if interp == "step" else "slerp"
        kwargs.pop("tangents", None)
    elif values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]  # one number per key
    try:
        if prop in _CHANNELS:
            return _CHANNELS[prop](node, times, values, interp, **kwargs)
        return ParameterTrack((_path_to(node, root), *str(prop).split(".")), times, values, interp, **kwargs)
    except (TypeError, ValueError, DurerError) as e:  # also tangents that are not numbers
        raise b.fail(t, label, e) from None


def _path_to(node, root) -> str:
    """A path naming ``node`` alone: its names, or child indices where a name is shared."""
    parts, n = [], node
    while n.parent is not None:
        siblings = [c for c in n.parent.children if c.name == n.name] if n.name else ()
        parts.append(n.name if len(siblings) == 1 else f"#{n.parent.children.index(n)}")
        n = n.parent
    return "/".join([root.name or "#0", *reversed(parts)])


def _animations(b: _Builder, desc: dict, root) -> list:
    out = []
    for i, a in enumerate(desc.get("animations", ())):
        name = a.get("name") or f"animation {i}"
        tracks = [_track(b, t, f"animation {name!r} track {j}", root) for j, t in enumerate(a.get("tracks", ()))]
        out.append(Animation(tracks, name=a.get("name")))
    return out


# --- entry points -----------------------------------------------------------------------------
def build_scene(description: dict) -> Scene:
    """The Scene a plain description (durer.io.scene_file) describes.

    Its root is a Group named "root" (unless the description names it); ``render`` settings of
    the file (width, height, background, ssaa) are ``scene.render_settings`` (a dict).
    """
    if not isinstance(description, dict) or not isinstance(description.get("root"), dict):
        raise SceneError("a scene description is a dict with a 'root' node")
    b = _Builder(description)
    root_desc = dict(description["root"])
    root_desc.setdefault("name", "root")
    root = b.node(root_desc)
    animations = _animations(b, description, root)
    cam = description.get("active_camera")
    try:
        scene = Scene(
            root,
            active_camera=cam,
            animations=animations,
            name=description.get("name"),
            render_settings=_fields(description.get("render", {})),
        )
    except SceneError as e:
        raise SceneError(f"{b.source}: camera {cam!r}: {e}") from None
    scene.hmd = _hmd(b, description.get("hmd"))
    scene.headlight = _headlight(b, description.get("headlight"))
    return scene


def _headlight(b: _Builder, desc):
    """The light that rides with the camera (``{color, intensity}``, along the view), or None."""
    if desc is None:
        return None
    args = {k: v for k, v in _fields(desc).items() if k in ("color", "intensity")}
    try:
        return DirectionalLight(direction=(0.0, 0.0, -1.0), name="headlight", cast_shadows=False, **args)
    except (SceneError, TypeError, ValueError) as e:
        raise scene_error(b.source, desc.get("_line"), f"headlight: {e}") from None


def _hmd(b: _Builder, desc):
    """The scene file's head-mounted display (an HMD), or None."""
    if desc is None:
        return None
    try:
        return HMD.from_dict(_fields(desc))
    except SceneError as e:
        raise scene_error(b.source, desc.get("_line"), str(e)) from None


def read_description(path) -> dict:
    """The plain description of a scene file, its format chosen by the extension."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    fmt = SCENE_FORMATS.get(ext)
    readers = {"yaml": read_scene_yaml, "gltf": read_gltf, "vrml": read_vrml_scene}
    if fmt in readers:
        return readers[fmt](path)
    raise SceneError(
        f"{path}: unknown scene format {ext or '(no extension)'!r}: scene files end in {', '.join(SCENE_FORMATS)}"
    )


def load_scene(path) -> Scene:
    """The Scene in a .yaml / .yml, .gltf / .glb or .wrl file, mesh and image files it names
    read relative to it."""
    return build_scene(read_description(path))


def _check_storable(scene: Scene, path) -> None:
    """Refuse meshes whose vertices glTF and the YAML writer's PLY files (float32) cannot hold,
    rather than write a file durer would then refuse to read."""
    limit = float(np.finfo(np.float32).max)
    for node in scene.root.traverse():
        g = getattr(node, "geometry", None)
        v = getattr(g, "vertices", None)
        if v is None or not len(v):
            continue
        ok = np.abs(v) <= limit  # False for NaN and infinity too
        if not ok.all():
            i = int(np.flatnonzero(~ok.all(axis=1))[0])
            raise SceneError(
                f"{path}: not written: mesh {g.name or node.name or '(unnamed)'!r} vertex {i} "
                f"{v[i].tolist()} is not finite or beyond the float32 range scene files store"
            )


def save_scene(scene: Scene, path, **options) -> None:
    """Write ``scene`` as YAML (.yaml, .yml; meshes and textures as files beside it) or glTF
    (.gltf, .glb), atomically; ``options`` go to the writer (``embed`` for .gltf, ``assets``
    for YAML). VRML is import only."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    fmt = SCENE_FORMATS.get(ext)
    if fmt == "vrml":
        raise SceneError(
            f"{path}: VRML scenes can be read but not written; save as .yaml, "
            ".gltf or .glb (durer.io.write_vrml writes a single mesh)"
        )
    if fmt is None:
        raise SceneError(f"{path}: unknown scene format {ext or '(no extension)'!r}: write .yaml, .yml, .gltf or .glb")
    _check_storable(scene, path)
    desc = scene_description(scene, defaults=fmt == "gltf")  # glTF: every durer parameter, in extras
    (write_scene_yaml if fmt == "yaml" else write_gltf)(desc, path, **options)


def convert_scene(source, target, **options) -> Scene:
    """Read a scene file and write it in another format (see :func:`save_scene`); returns it."""
    scene = load_scene(source)
    save_scene(scene, target, **options)
    return scene

"""glTF 2.0 -> durer's plain scene description (see durer.io.scene_file for its form).

Each glTF node becomes a transform (TRS, or its matrix) named like the node and with the id
``nodes[i]`` that animation tracks target; under it come one shape per triangle primitive of its
mesh (shapes of one glTF mesh share their TriangleMesh objects: instancing), its camera (id
``nodes[i].camera``), its KHR_lights_punctual light (``nodes[i].light``), then its child nodes.
A node durer wrote for a switch or lod (``extras.durer``, see :mod:`durer.io.gltf.write`)
becomes that node again. What is read and how it is mapped:

- cameras: perspective (yfov -> fov_y_deg, aspectRatio, znear, zfar; a missing zfar, meaning
  infinity, becomes 1000 znear) and orthographic (xmag, ymag -> the box +-xmag, +-ymag).
  ``extras.durer`` on a camera holds what durer wrote there: fov_y_deg to the last digit, an
  off-axis frustum, clip planes durer fits to the scene.
- lights (KHR_lights_punctual) shine down the node's -Z: directional; point with the
  inverse-square falloff glTF prescribes (attenuation (0, 0, 1)); spot with
  cutoff_deg = outerConeAngle and the exponent that halves the intensity halfway between
  innerConeAngle and outerConeAngle. Intensities (candela, lux) are used as durer's scale
  factors; ``range`` is ignored. ``extras.durer`` on a light overrides these fields.
- animations: translation, rotation and scale channels; LINEAR (slerp for rotations), STEP,
  and CUBICSPLINE as Hermite segments (durer keeps one tangent per key: the mean of glTF's in-
  and out-tangents, exact where they agree; rotations are slerped between the keys).
  Morph targets are drawn with their static weights (:mod:`durer.io.gltf.mesh`); channels
  animating the weights are skipped with a warning, as are skins (meshes stay in bind pose).
- materials and meshes: :mod:`durer.io.gltf.material`, :mod:`durer.io.gltf.mesh`.
"""

from __future__ import annotations

import math

import numpy as np

from durer.io.gltf.data import GltfFile
from durer.io.gltf.material import ImageCache, read_material
from durer.io.gltf.mesh import read_primitive

__all__ = ["SUPPORTED_EXTENSIONS", "node_label", "read_description", "spot_exponent"]

SUPPORTED_EXTENSIONS = ("KHR_lights_punctual", "KHR_materials_unlit", "KHR_materials_emissive_strength")
_LIGHTS = "KHR_lights_punctual"


def _name(value, fallback=None):
    """A glTF name as a durer node name (no '/'), or ``fallback``."""
    if not isinstance(value, str) or not value.strip():
        return fallback
    return value.replace("/", "_")


def _unique(table: dict, base: str) -> str:
    key, k = base, 1
    while key in table:
        k += 1
        key = f"{base}_{k}"
    return key


def spot_exponent(inner: float, outer: float) -> float:
    """durer's spot exponent e with cos(mid)^e = 1/2 at mid = (inner + outer) / 2 (radians);
    0 (a hard edge) when the cone has no soft band."""
    mid = 0.5 * (inner + outer)
    if outer - inner < 1e-6 or mid <= 0.0:
        return 0.0
    return math.log(0.5) / math.log(math.cos(mid))


class _Reader:
    def __init__(self, f: GltfFile):
        self.f = f
        self.images = ImageCache(f)
        self.materials, self.meshes = {}, {}  # description tables
        self._material_keys, self._mesh_parts = {}, {}
        self.seen = set()

    def material(self, index, where):
        """The key in materials of ``materials[index]`` (None: glTF's default material), or
        None for durer's own default (a shape without a material)."""
        if index is not None:
            self.f.item("materials", index, where, "material")
        if index not in self._material_keys:
            m = read_material(self.f, index, self.images, where)
            key = None
            if m is not None:
                fallback = "default" if index is None else f"material{index}"
                key = _unique(self.materials, m.get("name") or fallback)
                m["name"] = key
                self.materials[key] = m
            self._material_keys[index] = key
        return self._material_keys[index]

    def weights(self, m, index, node_weights, where) -> tuple:
        """The morph weights a node draws mesh ``index`` with: its own, the mesh's or zeros;
        () when they change nothing."""
        f = self.f
        prims = [p for p in f.list_of(m, "primitives", f"meshes[{index}]") if isinstance(p, dict)]
        n = max((len(f.list_of(p, "targets", f"meshes[{index}]")) for p in prims), default=0)
        if n == 0:
            return ()
        w = f.numbers(m, "weights", n, f"meshes[{index}]", [0.0] * n)
        if node_weights is not None:
            w = f.numbers({"weights": node_weights}, "weights", n, where, None)
        return tuple(w) if any(w) else ()

    def mesh(self, index, where, node_weights=None):
        """[(key in meshes, material key or None)] of a glTF mesh, read once per set of
        morph weights."""
        f = self.f
        m = f.item("meshes", index, where, "mesh")
        f.required(m, "primitives", f"meshes[{index}]")
        weights = self.weights(m, index, node_weights, where)
        if (index, weights) not in self._mesh_parts:
            prims = f.list_of(m, "primitives", f"meshes[{index}]")
            base = _name(m.get("name"), f"mesh{index}")
            parts = []
            for j, prim in enumerate(prims):
                here = f"meshes[{index}].primitives[{j}]"
                key = _unique(self.meshes, base if len(prims) == 1 else f"{base}.{j}")
                targets = f.list_of(prim, "targets", here) if isinstance(prim, dict) else []
                tm = read_primitive(f, prim, here, key, weights if targets else ())
                if tm is None:
                    continue
                self.meshes[key] = {"type": "mesh", "data": tm, "_where": here}
                parts.append((key, self.material(prim.get("material"), here)))
            self._mesh_parts[(index, weights)] = parts
        return self._mesh_parts[(index, weights)]

    def camera(self, index, where):
        f = self.f
        cam = f.item("cameras", index, where, "camera")
        here = f"cameras[{index}]"
        kind = f.required(cam, "type", here)
        out = {"type": "camera", "_where": here}
        if _name(cam.get("name")):
            out["name"] = _name(cam["name"])
        if kind == "perspective":
            p, at = f.required(cam, "perspective", here), f"{here}.perspective"
            near = f.number(p, "znear", at)
            out.update(
                kind="perspective",
                fov_y_deg=math.degrees(f.number(p, "yfov", at)),
                near=near,
                far=f.number(p, "zfar", at, 1000.0 * near),
            )
            if "aspectRatio" in p:
                out["aspect"] = f.number(p, "aspectRatio", at)
        elif kind == "orthographic":
            o, at = f.required(cam, "orthographic", here), f"{here}.orthographic"
            x, y = abs(f.number(o, "xmag", at)), abs(f.number(o, "ymag", at))
            out.update(
                kind="orthographic",
                left=-x,
                right=x,
                bottom=-y,
                top=y,
                near=f.number(o, "znear", at),
                far=f.number(o, "zfar", at),
            )
        else:
            raise f.error(here, f"camera type must be perspective or orthographic, got {kind!r}")
        own = f.dict_of(f.dict_of(cam, "extras", here), "durer", f"{here}.extras")
        _durer_camera(f, own, out, f"{here}.extras.durer")
        for key in ("near", "far"):  # planes durer wrote only because glTF needs them
            if own.get(f"fit_{key}") is True:
                out.pop(key, None)
        return out

    def light(self, index, where):
        f = self.f
        lights = f.list_of(
            f.dict_of(f.dict_of(f.json, "extensions", ""), _LIGHTS, "extensions"), "lights", f"extensions.{_LIGHTS}"
        )
        here = f"extensions.{_LIGHTS}.lights[{index}]"
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(lights):
            raise f.error(where, f"light {index!r} out of range ({len(lights)} lights)")
        spec = lights[index]
        kind = f.required(spec, "type", here)
        if not isinstance(kind, str):
            raise f.error(here, f"type must be a string, got {kind!r}")
        light = {
            "type": kind,
            "color": f.numbers(spec, "color", 3, here, [1.0, 1.0, 1.0]),
            "intensity": f.number(spec, "intensity", here, 1.0),
        }
        if kind in ("point", "spot"):
            light.update(position=[0.0, 0.0, 0.0], attenuation=[0.0, 0.0, 1.0])
        if kind in ("directional", "spot"):
            light["direction"] = [0.0, 0.0, -1.0]
        if kind == "spot":
            s = f.dict_of(spec, "spot", here)
            inner = f.number(s, "innerConeAngle", f"{here}.spot", 0.0)
            outer = f.number(s, "outerConeAngle", f"{here}.spot", math.pi / 4)
            if not 0.0 <= inner < outer <= math.pi / 2 + 1e-9:
                raise f.error(
                    f"{here}.spot", f"needs 0 <= innerConeAngle < outerConeAngle <= pi/2, got {inner} and {outer}"
                )
            light.update(cutoff_deg=min(math.degrees(outer), 90.0), exponent=spot_exponent(inner, outer))
        elif kind not in ("directional", "point"):
            raise f.error(here, f"light type must be directional, point or spot, got {kind!r}")
        extras = f.dict_of(f.dict_of(spec, "extras", here), "durer", f"{here}.extras")
        light.update(
            {k: v for k, v in extras.items() if k in ("attenuation", "exponent", "cutoff_deg", "cast_shadows")}
        )
        out = {"type": "light", "light": light, "_where": here}
        name = _name(spec.get("name"))
        if name:
            out["name"] = light["name"] = name
        return out

    def node(self, index, where, depth=0):
        f = self.f
        n = f.item("nodes", index, where, "node")
        here = f"nodes[{index}]"
        if index in self.seen:
            raise f.error(here, "is used twice in the hierarchy (a node has one parent)")
        if depth > 200:
            raise f.error(here, "nodes nested more than 200 deep")
        self.seen.add(index)
        out = {"type": "transform", "id": here, "_where": here}
        if _name(n.get("name")):
            out["name"] = _name(n["name"])
        choices = self.choices(n, here)
        if choices is not None:
            out.update(choices)
            out["children"] = [self.node(c, f"{here}.extras.durer.choices", depth + 1) for c in out.pop("choices")]
            return out
        out.update(self.placement(n, here))
        kids = []
        if "mesh" in n:
            if "skin" in n:
                f.note("skinning is not supported; the meshes are drawn in their bind pose", node_label(n, here))
            for key, mat in self.mesh(n["mesh"], here, n.get("weights")):
                shape = {"type": "shape", "mesh": key, "_where": here}
                if mat is not None:
                    shape["material"] = mat
                kids.append(shape)
        if "camera" in n:
            kids.append({**self.camera(n["camera"], here), "id": f"{here}.camera"})
        light = f.dict_of(f.dict_of(n, "extensions", here), _LIGHTS, f"{here}.extensions")
        if "light" in light:
            kids.append({**self.light(light["light"], f"{here}.extensions.{_LIGHTS}"), "id": f"{here}.light"})
        for c in f.list_of(n, "children", here):
            kids.append(self.node(c, here, depth + 1))
        out["children"] = kids
        return out

    def choices(self, n, here):
        """The switch or lod durer wrote as this node (its fields, ``choices`` the nodes of its
        children), or None for a plain node (also one another program changed since)."""
        f = self.f
        own = f.dict_of(f.dict_of(n, "extras", here), "durer", f"{here}.extras")
        kind = own.get("type")
        if kind not in ("switch", "lod") or any(k in n for k in _OWN_CONTENT):
            return None
        choices = f.list_of(own, "choices", f"{here}.extras.durer")
        if not set(map(str, f.list_of(n, "children", here))) <= set(map(str, choices)):
            return None
        keys = ("which",) if kind == "switch" else ("ranges", "pixels", "center", "radius")
        return {"type": kind, "choices": choices, **{k: own[k] for k in keys if k in own}}

    def placement(self, n, here):
        f = self.f
        if "matrix" in n:
            m = np.asarray(f.numbers(n, "matrix", 16, here, None)).reshape(4, 4).T  # column-major
            return {} if np.array_equal(m, np.eye(4)) else {"matrix": m.tolist()}
        out = {}
        for key, n_values in (("translation", 3), ("rotation", 4), ("scale", 3)):
            if key in n:
                v = np.asarray(f.numbers(n, key, n_values, here, None))
                out[key] = (v[[3, 0, 1, 2]] if key == "rotation" else v).tolist()
        if "rotation" in out and np.linalg.norm(out["rotation"]) < 1e-12:
            raise f.error(here, "rotation must be a nonzero quaternion")
        return out


#: What a node durer wrote for a switch or lod never holds besides its children.
_OWN_CONTENT = ("mesh", "camera", "extensions", "matrix", "translation", "rotation", "scale")


def node_label(n: dict, here: str) -> str:
    """``nodes[3] 'arm'``: a node's index and, where it has one, its name (for messages)."""
    name = n.get("name") if isinstance(n, dict) else None
    return f"{here} {name!r}" if isinstance(name, str) and name.strip() else here


def _durer_camera(f: GltfFile, own: dict, out: dict, where: str) -> None:
    """Take the fields durer keeps in a camera's extras: fov_y_deg exactly (glTF's yfov is in
    radians, and degrees -> radians -> degrees may change the last digit), an off-axis frustum."""

    def finite(key):
        v = own.get(key)
        return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)

    if (
        out["kind"] == "perspective"
        and finite("fov_y_deg")
        and abs(math.radians(own["fov_y_deg"]) - math.radians(out["fov_y_deg"])) < 1e-9
    ):
        out["fov_y_deg"] = float(own["fov_y_deg"])
    box = ("left", "right", "bottom", "top")
    if out["kind"] == "perspective" and own.get("kind") == "frustum" and all(map(finite, box)):
        if not (own["left"] < own["right"] and own["bottom"] < own["top"]):
            raise f.error(where, "a frustum needs left < right and bottom < top")
        for key in ("fov_y_deg", "aspect"):
            out.pop(key, None)
        out.update(kind="frustum", **{k: float(own[k]) for k in box})


def _render(f: GltfFile, render: dict) -> dict:
    """The render settings durer keeps in the scene's extras, sizes as integers."""
    out = {k: v for k, v in render.items() if k in ("width", "height", "background", "ssaa")}
    for key in ("width", "height", "ssaa"):
        v = out.get(key)
        if v is None:
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v != int(v) or v < 1:
            raise f.error("extras.durer.render", f"{key} must be a whole number >= 1, got {v!r}")
        out[key] = int(v)
    return out


def _roots(f: GltfFile) -> list:
    """Indices of the nodes of the default scene (all parentless nodes when there are no scenes)."""
    scenes = f.items("scenes")
    if scenes:
        index = f.json.get("scene", 0)
        scene = f.item("scenes", index, "scene", "scene")
        return f.list_of(scene, "nodes", f"scenes[{index}]")
    children = {c for n in f.items("nodes") for c in f.list_of(n, "children", "nodes") if isinstance(c, int)}
    children |= {
        c
        for n in f.items("nodes")
        if isinstance(n, dict) and isinstance(n.get("extras"), dict) and isinstance(n["extras"].get("durer"), dict)
        for c in f.list_of(n["extras"]["durer"], "choices", "nodes")
        if isinstance(c, int)
    }
    return [i for i in range(len(f.items("nodes"))) if i not in children]


def _ambient(f: GltfFile) -> list:
    """Ambient lights that durer wrote into the scene's extras (glTF has none of its own)."""
    extras = f.dict_of(f.dict_of(f.json, "extras", ""), "durer", "extras")
    out = []
    for i, a in enumerate(f.list_of(extras, "ambient", "extras.durer")):
        where = f"extras.durer.ambient[{i}]"
        light = {
            "type": "ambient",
            "color": f.numbers(a, "color", 3, where, [1.0, 1.0, 1.0]),
            "intensity": f.number(a, "intensity", where, 1.0),
        }
        node = {"type": "light", "light": light, "_where": f"extras.durer.ambient[{i}]"}
        if _name(a.get("name")):
            node["name"] = light["name"] = _name(a["name"])
        out.append(node)
    return out


def read_description(f: GltfFile) -> dict:
    """The plain scene description of a parsed glTF file."""
    from durer.io.gltf.anim import read_animations

    missing = [str(e) for e in f.list_of(f.json, "extensionsRequired", "") if e not in SUPPORTED_EXTENSIONS]
    if missing:
        raise f.error(
            "extensionsRequired", f"{', '.join(missing)} not supported (durer reads {', '.join(SUPPORTED_EXTENSIONS)})"
        )
    r = _Reader(f)
    children = _ambient(f) + [r.node(i, "scenes") for i in _roots(f)]
    desc = {
        "type": "scene",
        "_source": f.path,
        "root": {"type": "group", "children": children},
        "materials": r.materials,
        "meshes": r.meshes,
        "animations": read_animations(f, r.seen),
    }
    scene = f.item("scenes", f.json.get("scene", 0), "scene", "scene") if f.items("scenes") else {}
    if _name(scene.get("name")):
        desc["name"] = _name(scene["name"])
    extras = f.dict_of(f.dict_of(f.json, "extras", ""), "durer", "extras")
    cameras = {n["name"] for n in _flat(children) if n["type"] == "camera" and n.get("name")}
    if isinstance(extras.get("active_camera"), str) and extras["active_camera"] in cameras:
        desc["active_camera"] = extras["active_camera"]
    render = f.dict_of(extras, "render", "extras.durer")
    if render:
        desc["render"] = _render(f, render)
    hmd = f.dict_of(extras, "hmd", "extras.durer")
    if hmd:
        desc["hmd"] = dict(hmd)  # checked against the optics when the scene is built
    headlight = f.dict_of(extras, "headlight", "extras.durer")
    if headlight:
        desc["headlight"] = dict(headlight)  # checked when the scene is built
    f.warn_notes()
    return desc


def _flat(nodes):
    for n in nodes:
        yield n
        yield from _flat(n.get("children", ()))

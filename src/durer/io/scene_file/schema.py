"""The schema of durer's YAML scene files: what each mapping may hold, checked key by key.

:func:`scene_description` turns the parsed YAML (mappings that know their line numbers, see
:mod:`durer.io.scene_file`) into the plain scene description documented there. Unknown keys
are errors naming the key and listing the allowed ones; every value is checked here, so that a
mistake is reported at its own line (later errors, from the node classes, carry the line of the
node). Angles in files are degrees and say so in their names (``fov_y_deg``, ``cutoff_deg``,
``euler_deg``, ``axis_angle_deg``); the description keeps rotations as quaternions.
"""

from __future__ import annotations

import difflib
import itertools

import numpy as np

from durer.config import SHAPE_KINDS
from durer.io.scene_file import check as ck
from durer.io.scene_file.check import ANY, At, scene_error
from durer.io.scene_file.tracks import animation
from durer.math import MathError
from durer.math.quat import Quaternion

__all__ = ["GEOMETRY_TYPES", "LIGHT_KEYS", "MATERIAL_KEYS", "NODE_KEYS", "scene_description"]

_ANY = ANY
MATERIAL_KEYS = {
    "name": ck.text,
    "color": ck.color,
    "ka": ck.number(0),
    "kd": ck.number(0),
    "ks": ck.number(0),
    "shininess": ck.number(0),
    "emissive": ck.color,
    "opacity": ck.number(0, 1),
    "shading": ck.choice("flat", "gouraud", "phong", "unlit", "normals", "depth"),
    "specular": ck.choice("phong", "blinn"),
    "specular_color": ck.color,
    "texture": ck.text,
    "normal_map": ck.text,
    "normal_map_kind": ck.choice("normal", "bump"),
    "bump_scale": ck.number(0),
    "filter": ck.choice("nearest", "bilinear", "trilinear"),
    "wrap": ck.choice("repeat", "clamp"),
    "kr": ck.number(0),
    "kt": ck.number(0),
    "ior": ck.number(0, lo_open=True),
    "checker_scale": ck.number(0),
    "checker_color": ck.color,
    "double_sided": ck.boolean,
}

_POSITIVE = ck.number(0, lo_open=True)
#: Geometry a shape can draw: analytic shapes, mesh files, and meshes built from primitives.
GEOMETRY_TYPES = {
    "sphere": {},
    "plane": {},
    "box": {},
    "mesh": {"file": ck.text},
    "uv_sphere": {"radius": _POSITIVE, "segments": ck.integer(3), "rings": ck.integer(2), "uvs": ck.boolean},
    "icosphere": {"radius": _POSITIVE, "subdivisions": ck.integer(0)},
    "cylinder": {"radius": _POSITIVE, "height": _POSITIVE, "segments": ck.integer(3), "capped": ck.boolean},
    "cone": {"radius": _POSITIVE, "height": _POSITIVE, "segments": ck.integer(3), "capped": ck.boolean},
    "torus": {
        "major_radius": _POSITIVE,
        "minor_radius": _POSITIVE,
        "major_segments": ck.integer(3),
        "minor_segments": ck.integer(3),
    },
    "grid": {"width": _POSITIVE, "depth": _POSITIVE, "nx": ck.integer(1), "nz": ck.integer(1)},
    "cuboid": {"size": ck.scale3, "center": ck.vector(3)},
}
_MESH_EXTRA = {"uv_scale": _POSITIVE}  # any mesh geometry: texture coordinates multiplied

_LIGHT_COMMON = {"color": ck.color, "intensity": ck.number(0), "cast_shadows": ck.boolean}
_ATTENUATION = ck.vector(3)
LIGHT_KEYS = {
    "ambient": _LIGHT_COMMON,
    "directional": {**_LIGHT_COMMON, "direction": ck.vector(3, nonzero=True)},
    "point": {**_LIGHT_COMMON, "position": ck.vector(3), "attenuation": _ATTENUATION},
    "spot": {
        **_LIGHT_COMMON,
        "position": ck.vector(3),
        "attenuation": _ATTENUATION,
        "direction": ck.vector(3, nonzero=True),
        "cutoff_deg": ck.number(0, 90, lo_open=True, unit="degrees"),
        "exponent": ck.number(0),
    },
}
_CAMERA_KEYS = {
    "perspective": {"fov_y_deg": ck.number(0, 180, lo_open=True, hi_open=True, unit="degrees"), "aspect": _POSITIVE},
    "frustum": {"left": ck.number(), "right": ck.number(), "bottom": ck.number(), "top": ck.number()},
}
_CAMERA_KEYS["orthographic"] = _CAMERA_KEYS["frustum"]

_GROUP = {"children": _ANY}
NODE_KEYS = {
    "group": _GROUP,
    "transform": {
        **_GROUP,
        "translation": ck.vector(3),
        "rotation": ck.quaternion,
        "euler_deg": ck.vector(3),
        "order": ck.text,
        "axis_angle_deg": ck.vector(4),
        "look_at": ck.vector(3),
        "up": ck.vector(3, nonzero=True),
        "scale": ck.scale3,
        "center": ck.vector(3),
        "matrix": ck.matrix4,
    },
    "switch": {**_GROUP, "which": ck.integer(-1)},
    "lod": {**_GROUP, "ranges": _ANY, "pixels": _ANY, "center": ck.vector(3), "radius": _POSITIVE},
    "shape": {"geometry": _ANY, "mesh": ck.text, "file": ck.text, "material": _ANY, "extent": _POSITIVE},
    "material": {"material": _ANY},
    "texture": {"texture": ck.text, "filter": MATERIAL_KEYS["filter"], "wrap": MATERIAL_KEYS["wrap"]},
    "light": {"kind": ck.choice(*LIGHT_KEYS), **{k: _ANY for v in LIGHT_KEYS.values() for k in v}},
    "camera": {
        "kind": ck.choice("perspective", "frustum", "orthographic"),
        "near": ck.number(),
        "far": ck.number(),
        **{k: _ANY for v in _CAMERA_KEYS.values() for k in v},
    },
}
_TOP_KEYS = ("name", "camera", "render", "hmd", "headlight", "materials", "meshes", "nodes", "animations")
_RENDER_KEYS = {"width": ck.integer(1), "height": ck.integer(1), "background": ck.color, "ssaa": ck.integer(1)}
#: A head-mounted display (durer.scene.hmd.HMD's fields, millimetres); the optics' own rules
#: (d' < f, the lens within its half-screen, ...) are checked when the scene is built.
HMD_KEYS = {
    "preset": ck.text,
    "name": ck.text,
    "resolution": ck.vector(2),
    "chromatic": ck.vector(3),
    "k1": ck.number(),
    "k2": ck.number(),
    **{
        k: _POSITIVE
        for k in (
            "focal_length",
            "lens_diameter",
            "ipd",
            "lens_to_screen",
            "eye_relief",
            "screen_width",
            "screen_height",
            "meters_per_unit",
        )
    },
}


class _Reader:
    """Walks the parsed YAML, checking each mapping against its table."""

    def __init__(self, source):
        self.source = source
        self.refs = []  # (kind, name, line, who) references checked once everything is read

    def fail(self, line, who, message):
        return scene_error(self.source, line, f"{who}: {message}")

    def at(self, m, key, who) -> At:
        return At(self.source, m.lines.get(key, m.line), who, key)

    def mapping(self, value, line, who, what):
        if not isinstance(value, dict):
            raise self.fail(
                getattr(value, "line", line),
                who,
                f"{what} must be a mapping of keys to values, got {type(value).__name__}",
            )
        return value

    def keys(self, m, who, table, exclude=("type",)):
        """Check that ``m`` holds only keys of ``table``; the checked values, and ``_line``."""
        out = {"_line": m.line}
        for key, value in m.items():
            if key in exclude:
                continue
            check = table.get(key) if isinstance(key, str) else None
            if check is None:
                raise self.unknown(m, key, who, table)
            out[key] = value if check is _ANY else check(value, self.at(m, key, who))
        return out

    def unknown(self, m, key, who, table):
        allowed = sorted(table)
        near = difflib.get_close_matches(str(key), allowed, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        return self.fail(
            m.lines.get(key, m.line), who, f"unknown key {key!r}{hint}; allowed: {', '.join(allowed) or 'none'}"
        )

    def sequence(self, value, line, who, what):
        if not isinstance(value, list):
            raise self.fail(line, who, f"{what} must be a list, got {type(value).__name__}")
        return value


def _who(kind, m):
    name = m.get("name") if isinstance(m, dict) else None
    return f"{kind} {name!r}" if isinstance(name, str) else kind


def _material(r: _Reader, value, line, who, inline=True):
    """A material: a name (of the scene's ``materials``) or a mapping of Material fields."""
    if isinstance(value, str):
        r.refs.append(("materials", value, line, who))
        return value
    m = r.mapping(value, line, who, "material")
    if inline:
        who = _who("material", m) if "name" in m else who + " material"
    return r.keys(m, who, MATERIAL_KEYS, ())


def _geometry(r: _Reader, value, line, who):
    if isinstance(value, str):
        if value not in SHAPE_KINDS:
            raise r.fail(
                line,
                who,
                f"geometry {value!r} is not an analytic shape "
                f"({', '.join(SHAPE_KINDS)}); give a mapping with a type, or mesh: / file:",
            )
        return {"type": value, "_line": line}
    m = r.mapping(value, line, who, "geometry")
    kind = m.get("type")
    if not isinstance(kind, str) or kind not in GEOMETRY_TYPES:
        raise r.fail(
            m.lines.get("type", m.line), who, f"geometry type must be one of {', '.join(GEOMETRY_TYPES)}, got {kind!r}"
        )
    table = GEOMETRY_TYPES[kind] if kind in SHAPE_KINDS else {**GEOMETRY_TYPES[kind], **_MESH_EXTRA}
    out = r.keys(m, f"{who} {kind}", table)
    if kind == "mesh" and "file" not in out:
        raise r.fail(m.line, who, "a mesh geometry needs a file")
    return {"type": kind, **out}


def _shape(r, m, out, who):
    given = [k for k in ("geometry", "mesh", "file") if k in m]
    if len(given) != 1:
        raise r.fail(
            m.line,
            who,
            "a shape needs exactly one of geometry, mesh (a name from "
            f"meshes) or file; got {', '.join(given) or 'none'}",
        )
    if "geometry" in out:
        out["geometry"] = _geometry(r, m["geometry"], m.lines["geometry"], who)
    elif "file" in out:
        out["geometry"] = {"type": "mesh", "file": out.pop("file"), "_line": m.lines["file"]}
    else:
        r.refs.append(("meshes", out["mesh"], m.lines["mesh"], who))
    if "material" in out:
        out["material"] = _material(r, m["material"], m.lines["material"], who)


def _look_at(translation, target, up, at):
    f = np.asarray(target, float) - np.asarray(translation, float)
    s = np.cross(f, np.asarray(up, float))
    if np.linalg.norm(f) < 1e-12 or np.linalg.norm(s) < 1e-12 * np.linalg.norm(f):
        raise at.error("must differ from the translation, and up must not be along the view")
    f, s = f / np.linalg.norm(f), s / np.linalg.norm(s)
    return Quaternion.from_matrix(np.column_stack([s, np.cross(s, f), -f])).array.tolist()


def _transform(r, m, out, who):
    """Normalise the rotation to one quaternion; a matrix excludes every other placement."""
    forms = [k for k in ("rotation", "euler_deg", "axis_angle_deg", "look_at") if k in out]
    if len(forms) > 1:
        raise r.fail(m.line, who, f"give the rotation once: {' and '.join(forms)} were both given")
    if "matrix" in out and any(k in out for k in ("translation", "scale", "center", *forms)):
        raise r.fail(
            m.lines["matrix"], who, "matrix replaces translation, rotation, scale and center: give one or the other"
        )
    for lonely, needs in (("order", "euler_deg"), ("up", "look_at")):
        if lonely in out and needs not in out:
            raise r.fail(m.lines[lonely], who, f"{lonely} goes with {needs}")
    if "euler_deg" in out:
        try:
            q = Quaternion.from_euler(np.radians(out.pop("euler_deg")), out.pop("order", "XYZ"))
        except (MathError, ValueError) as e:
            raise r.fail(m.lines.get("order", m.line), who, f"euler_deg: {e}") from None
        out["rotation"] = q.array.tolist()
    elif "axis_angle_deg" in out:
        aa = out.pop("axis_angle_deg")
        if not any(aa[:3]):
            raise r.fail(m.lines["axis_angle_deg"], who, "axis_angle_deg needs a nonzero axis")
        out["rotation"] = Quaternion.from_axis_angle(aa[:3], np.radians(aa[3])).array.tolist()
    elif "look_at" in out:
        at = r.at(m, "look_at", who)
        out["rotation"] = _look_at(
            out.get("translation", (0, 0, 0)), out.pop("look_at"), out.pop("up", (0.0, 1.0, 0.0)), at
        )


def _light(r, m, out, who):
    kind = out.pop("kind", None)
    if kind is None:
        raise r.fail(m.line, who, f"a light needs a kind: {', '.join(LIGHT_KEYS)}")
    table = LIGHT_KEYS[kind]
    params = {"type": kind}
    for key in list(out):
        if key in ("_line", "name", "children"):
            continue
        if key not in table:
            raise r.fail(m.lines[key], who, f"a {kind} light has no key {key!r}; allowed: {', '.join(sorted(table))}")
        params[key] = table[key](out.pop(key), r.at(m, key, who))
    att = params.get("attenuation")
    if att is not None and (min(att) < 0 or sum(att) <= 0):
        raise r.at(m, "attenuation", who).error(f"must be 3 numbers >= 0 (kc, kl, kq), not all zero, got {att}")
    if "name" in out:
        params["name"] = out["name"]
    out["light"] = params


def _camera(r, m, out, who):
    kind = out.get("kind", "perspective")
    table = _CAMERA_KEYS[kind]
    for key in [k for k in out if k not in ("_line", "name", "kind", "near", "far")]:
        if key not in table:
            raise r.fail(
                m.lines[key],
                who,
                f"a {kind} camera has no key {key!r}; allowed: "
                f"{', '.join(sorted(table) + ['far', 'kind', 'name', 'near'])}",
            )
        out[key] = table[key](out[key], r.at(m, key, who))
    if kind != "perspective":
        missing = [k for k in ("left", "right", "bottom", "top") if k not in out]
        if missing:
            raise r.fail(m.line, who, f"a {kind} camera needs {', '.join(missing)}")
        if not (out["left"] < out["right"] and out["bottom"] < out["top"]):
            raise r.fail(m.line, who, "needs left < right and bottom < top")
    if kind != "orthographic" and out.get("near", 0.1) <= 0:
        raise r.at(m, "near", who).error(f"must be > 0, got {out['near']:g}")
    if out.get("near", 0.1) >= out.get("far", 100.0):
        raise r.fail(
            m.lines.get("far", m.line),
            who,
            f"far must be greater than near, got near {out.get('near', 0.1):g} and far {out.get('far', 100.0):g}",
        )


def _thresholds(r, m, out, who):
    given = [k for k in ("ranges", "pixels") if k in out]
    if len(given) > 1:
        raise r.fail(m.line, who, "give an lod ranges (distances) or pixels (screen sizes), not both")
    for key in given:
        v, at = out[key], r.at(m, key, who)
        increasing = key == "ranges"
        if not isinstance(v, list) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and x >= 0 for x in v
        ):
            raise at.error(f"must be a list of numbers >= 0, got {v!r}")
        if not all((a < b) if increasing else (a > b) for a, b in itertools.pairwise(v)):
            raise at.error(f"must be strictly {'increasing' if increasing else 'decreasing'}, got {v}")
        out[key] = [float(x) for x in v]


_SPECIAL = {"shape": _shape, "transform": _transform, "light": _light, "camera": _camera, "lod": _thresholds}


def _node(r: _Reader, value, line, depth=0):
    if depth > ck.MAX_DEPTH:
        raise r.fail(line, "node", f"nodes nested more than {ck.MAX_DEPTH} deep")
    m = r.mapping(value, line, "node", "a node")
    kind = m.get("type")
    if not isinstance(kind, str) or kind not in NODE_KEYS:
        raise r.fail(m.lines.get("type", m.line), "node", f"type must be one of {', '.join(NODE_KEYS)}, got {kind!r}")
    who = _who(kind, m)
    out = r.keys(m, who, {**NODE_KEYS[kind], "name": ck.node_name})
    if kind in _SPECIAL:
        _SPECIAL[kind](r, m, out, who)
    if kind == "material":
        if "material" not in out:
            raise r.fail(m.line, who, "a material node needs a material (a name or a mapping)")
        out["material"] = _material(r, m["material"], m.lines["material"], who)
    if "children" in NODE_KEYS[kind]:
        kids = r.sequence(m.get("children", []), m.lines.get("children", m.line), who, "children")
        out["children"] = [
            _node(r, c, getattr(kids, "lines", [line] * len(kids))[i], depth + 1) for i, c in enumerate(kids)
        ]
    if kind == "switch" and out.get("which", -1) >= len(out["children"]):
        n = len(out["children"])
        raise r.fail(
            m.lines["which"],
            who,
            f"which {out['which']} is out of range ({n} {'child' if n == 1 else 'children'}); -1 draws none",
        )
    return {"type": kind, **out}


def _named(r: _Reader, doc, key, convert):
    m = r.mapping(doc[key], doc.lines[key], "scene", key)
    out = {}
    for name, value in m.items():
        if not isinstance(name, str) or not name:
            raise r.fail(m.lines.get(name, m.line), key, f"names must be non-empty strings, got {name!r}")
        out[name] = convert(value, m.lines[name], f"{key[:-1]} {name!r}")
    return out


def scene_description(doc, source) -> dict:
    """The plain description of a parsed scene file (``doc``: the top-level mapping)."""
    r = _Reader(source)
    doc = r.mapping(doc, 1, "scene", "a scene file")
    unknown = [k for k in doc if k not in _TOP_KEYS]
    if unknown:
        raise r.unknown(doc, unknown[0], "scene", dict.fromkeys(_TOP_KEYS))
    out = {"type": "scene", "_source": None if source is None else str(source), "_line": doc.line}
    if "name" in doc:
        out["name"] = ck.text(doc["name"], r.at(doc, "name", "scene"))
    out["materials"] = (
        _named(
            r,
            doc,
            "materials",
            lambda v, line, who: _material(r, r.mapping(v, line, who, "a material"), line, who, inline=False),
        )
        if "materials" in doc
        else {}
    )
    out["meshes"] = _named(r, doc, "meshes", lambda v, line, who: _geometry(r, v, line, who)) if "meshes" in doc else {}
    for name, mat in out["materials"].items():
        mat.setdefault("name", name)
    nodes = r.sequence(doc.get("nodes", []), doc.lines.get("nodes", 1), "scene", "nodes")
    out["root"] = {
        "type": "group",
        "_line": doc.lines.get("nodes", 1),
        "children": [_node(r, n, nodes.lines[i]) for i, n in enumerate(nodes)],
    }
    anims = r.sequence(doc.get("animations", []), doc.lines.get("animations", 1), "scene", "animations")
    out["animations"] = [animation(r, a, anims.lines[i], i) for i, a in enumerate(anims)]
    if "render" in doc:
        out["render"] = r.keys(
            r.mapping(doc["render"], doc.lines["render"], "scene", "render"), "render", _RENDER_KEYS, ()
        )
    if "hmd" in doc:
        out["hmd"] = _hmd(r, doc)
    if "headlight" in doc:
        head = _headlight(r, doc)
        if head is not None:
            out["headlight"] = head
    if "camera" in doc:
        out["active_camera"] = ck.node_name(doc["camera"], r.at(doc, "camera", "scene"))
    _check_references(r, out, doc)
    return out


def _headlight(r: _Reader, doc):
    """``headlight: true`` (white, intensity 1), ``false``, or a mapping of color and intensity."""
    value, line = doc["headlight"], doc.lines["headlight"]
    if isinstance(value, bool):
        return {"color": [1.0, 1.0, 1.0], "intensity": 1.0, "_line": line} if value else None
    out = r.keys(
        r.mapping(value, line, "scene", "headlight"), "headlight", {"color": ck.color, "intensity": ck.number(0)}, ()
    )
    return out


def _hmd(r: _Reader, doc):
    """``hmd: NAME`` (a preset) or a mapping of HMD parameters."""
    value, line = doc["hmd"], doc.lines["hmd"]
    if isinstance(value, str):
        return {"preset": value, "_line": line}
    out = r.keys(r.mapping(value, line, "scene", "hmd"), "hmd", HMD_KEYS, ())
    if "resolution" in out:
        res = out["resolution"]
        if any(v != int(v) for v in res):
            raise r.fail(
                value.lines.get("resolution", line),
                "hmd",
                f"resolution must be two whole numbers of pixels, got {list(res)}",
            )
        out["resolution"] = tuple(int(v) for v in res)
    return out


def _check_references(r: _Reader, out, doc):
    for table, name, line, who in r.refs:
        if name not in out[table]:
            have = ", ".join(sorted(out[table])) or "none defined"
            what = {"materials": "material", "meshes": "mesh"}[table]
            raise r.fail(line, who, f"no {what} named {name!r} in the scene's {table} ({have})")
    names = {}
    for node in _walk(out["root"]):
        if "name" in node:
            names.setdefault(node["name"], []).append(node)
    cam = out.get("active_camera")
    if cam is not None and not any(n["type"] == "camera" for n in names.get(cam, [])):
        raise r.fail(doc.lines["camera"], "scene", f"camera {cam!r}: no camera node has that name")
    for a in out["animations"]:
        for t in a["tracks"]:
            found = names.get(t["target"], [])
            if len(found) != 1:
                why = "no node has that name" if not found else f"{len(found)} nodes have that name"
                raise r.fail(t["_line"], "track", f"target {t['target']!r}: {why}")
            if t["property"] in ("translation", "rotation", "scale") and found[0]["type"] != "transform":
                raise r.fail(
                    t["_line"],
                    "track",
                    f"a {t['property']} track needs a transform, but {t['target']!r} is a {found[0]['type']}",
                )


def _walk(node):
    yield node
    for c in node.get("children", ()):
        yield from _walk(c)

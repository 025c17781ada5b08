"""VRML 97 animation: TimeSensor -> interpolator -> field ROUTE chains as durer keyframe tracks.

A chain ``ROUTE Clock.fraction_changed TO Mover.set_fraction`` and ``ROUTE Mover.value_changed
TO Rig.set_translation`` becomes one track: the interpolator's keys (fractions of the cycle)
times the TimeSensor's ``cycleInterval`` are the key times, its ``keyValue`` the values, linear
(slerp for rotations); ``loop TRUE`` repeats the cycle, ``loop FALSE`` plays it once and holds
the last value. durer's clock starts when the world is loaded, as if every TimeSensor's
``startTime`` were then (a browser's sensors started by a user's touch are started at once).

| interpolator | drives | durer track |
|---|---|---|
| PositionInterpolator | Transform translation / scale, Viewpoint position | translation / scale |
| OrientationInterpolator | Transform rotation, Viewpoint orientation | rotation (quaternions, slerp) |
| ColorInterpolator | Material diffuseColor / emissiveColor, a light's color | color / emissive (sRGB decoded) |
| ScalarInterpolator | Material transparency, a light's intensity | opacity (1 - transparency) / intensity |

Other ROUTEs (Scripts, sensors other than TimeSensor, events no durer node has) are counted
by kind for the caller's one warning.
"""

from __future__ import annotations

import numpy as np

from durer.io.vrml.parse import VrmlNode
from durer.math.color import linear_from_srgb
from durer.math.quat import Quaternion

__all__ = ["vrml_tracks"]

_INTERPOLATORS = {
    "PositionInterpolator": 3,
    "OrientationInterpolator": 4,
    "ColorInterpolator": 3,
    "ScalarInterpolator": 1,
}


def _event(name: str) -> str:
    """The field an event names: ``set_x`` and ``x_changed`` are exposedField x's events."""
    return name.removeprefix("set_").removesuffix("_changed")


def _axis_angle_quats(values: np.ndarray) -> list:
    out = []
    for r in values:
        if r[3] == 0.0 or not np.any(r[:3]):
            out.append([1.0, 0.0, 0.0, 0.0])
        else:
            out.append(Quaternion.from_axis_angle(r[:3], float(r[3])).array.tolist())
    return out


def _target(node: VrmlNode, field: str):
    """(which description nodes, property, value map) for a routed field, or None."""
    kind = node.type
    if kind == "Transform" and field in ("translation", "rotation", "scale"):
        return "node", field
    if kind == "Viewpoint" and field in ("position", "orientation"):
        return "node", "translation" if field == "position" else "rotation"
    if kind == "Material" and field in ("diffuseColor", "emissiveColor", "transparency"):
        return "material", {"diffuseColor": "color", "emissiveColor": "emissive", "transparency": "opacity"}[field]
    if kind in ("DirectionalLight", "PointLight", "SpotLight") and field in ("color", "intensity"):
        return "light", field
    return None


def vrml_tracks(routes, made, uses, unmodelled: dict) -> list:
    """durer track descriptions for the TimeSensor -> interpolator -> field chains of ``routes``.

    routes : (from node, from field, to node, to field) with VrmlNode ends; made : id(VrmlNode)
    -> the description node dicts made from it; uses : id(Material VrmlNode) -> the shape dicts
    it colours. Each description node a track drives is given an ``id`` (kept if it has one).
    Routes outside such chains are counted in ``unmodelled`` by their kind.
    """
    feeds = {}  # id(interpolator) -> its TimeSensor
    outs = []  # (interpolator, target node, target field)
    for src, sfield, dst, dfield in routes:
        sfield, dfield = _event(sfield), _event(dfield)
        if src.type == "TimeSensor" and sfield == "fraction" and dst.type in _INTERPOLATORS and dfield == "fraction":
            feeds[id(dst)] = src
        elif src.type in _INTERPOLATORS and sfield == "value":
            outs.append((src, dst, dfield))
        else:
            key = f"ROUTE {src.type}.{sfield} -> {dst.type}.{dfield}"
            unmodelled[key] = unmodelled.get(key, 0) + 1
    tracks = []
    for interp, dst, dfield in outs:
        clock = feeds.get(id(interp))
        where = _target(dst, dfield)
        if clock is None or where is None or not clock.flag("enabled", True):
            why = "no TimeSensor" if clock is None else "disabled TimeSensor" if where else None
            key = f"ROUTE {interp.type} -> {dst.type}.{dfield}" + (f" ({why})" if why else "")
            unmodelled[key] = unmodelled.get(key, 0) + 1
            continue
        track = _keys(interp, clock, where[1], dst)
        if track is None:
            unmodelled[f"{interp.type} with no keys"] = unmodelled.get(f"{interp.type} with no keys", 0) + 1
            continue
        kind = where[0]
        holders = uses.get(id(dst), []) if kind == "material" else made.get(id(dst), [])
        for d in holders:  # a Viewpoint's dict is the transform that places its camera
            d.setdefault("id", f"vrml-{dst.name or dst.type}-{id(d)}")
            tracks.append({**track, "target": d["id"]})
    return tracks


def _display_blend(times: np.ndarray, values: np.ndarray, steps: int = 16):
    """Keys that follow, in linear light, a straight blend of sRGB values between the given
    keys: each segment sampled ``steps`` times (the chords stay within 0.002 of the curve)."""
    if len(times) < 2:
        return times.tolist(), linear_from_srgb(values).tolist()
    s = np.linspace(0.0, 1.0, steps, endpoint=False)
    t = (times[:-1, None] + s * np.diff(times)[:, None]).ravel()
    v = (values[:-1, None] + s[:, None] * np.diff(values, axis=0)[:, None]).reshape(-1, 3)
    t, v = np.append(t, times[-1]), np.vstack([v, values[-1:]])
    return t.tolist(), linear_from_srgb(v).tolist()


def _keys(interp: VrmlNode, clock: VrmlNode, prop: str, dst: VrmlNode):
    width = _INTERPOLATORS[interp.type]
    key = interp.floats("key", ())
    values = interp.floats("keyValue", ())
    if len(key) == 0 or len(values) < width * len(key):
        return None
    values = values[: width * len(key)].reshape(len(key), width)
    order = np.argsort(key, kind="stable")
    key, values = key[order], values[order]
    keep = np.concatenate([[True], np.diff(key) > 0])  # a repeated key is a jump: keep the first
    key, values = key[keep], values[keep]
    cycle = float(clock.floats("cycleInterval", (1.0,))[0]) or 1.0
    times = (key * cycle).tolist()
    if prop == "rotation":
        vals = _axis_angle_quats(values)
    elif interp.type == "ColorInterpolator":  # browsers blend the file's display values:
        times, vals = _display_blend(np.asarray(times), np.clip(values, 0.0, 1.0))
    elif prop == "opacity":
        vals = (1.0 - np.clip(values, 0.0, 1.0)).tolist()
    else:
        vals = values.tolist()
    if len(times) == 1:  # one key holds its value: two equal keys make a valid track
        times, vals = [0.0, cycle], vals * 2
    track = {
        "property": prop,
        "times": times,
        "values": vals,
        "_line": interp.line,
        "after": "loop" if clock.flag("loop", False) else "clamp",
    }
    if prop == "scale" and dst.type != "Transform":
        return None
    return track

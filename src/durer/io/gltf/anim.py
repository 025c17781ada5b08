"""glTF 2.0 animations <-> the tracks of a scene description.

A description track is ``{"target": node id or name, "property": "translation" | "rotation" |
"scale", "times": [...], "values": [[...], ...], "interpolation": ..., "tangents": ...}`` with
rotations as (w, x, y, z); glTF stores (x, y, z, w). Interpolations: glTF LINEAR <-> linear
(slerp for rotations), STEP <-> step, CUBICSPLINE <-> hermite (one tangent per key: the mean of
glTF's in- and out-tangents when reading, both equal when writing); durer's catmull-rom is
written as CUBICSPLINE with its tangents. durer's before / after modes (loop, pingpong), its
interpolation name and, where float32 accessors would round them, its keys go into the
sampler's ``extras.durer``, read back by durer (the keys only while they still round to the
accessors'). Tracks of other parameters of lights, cameras and nodes go into the scene's
``extras.durer.animations``.
"""

from __future__ import annotations

import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.io.gltf.data import BufferBuilder, GltfFile

__all__ = ["catmull_rom_tangents", "read_animations", "write_animations"]

_PATHS = {"translation": 3, "rotation": 4, "scale": 3}
_READ = {"LINEAR": "linear", "STEP": "step", "CUBICSPLINE": "hermite"}


def catmull_rom_tangents(times: np.ndarray, values: np.ndarray) -> np.ndarray:
    """(k, d) tangents m_i = (p_i+1 - p_i-1) / (t_i+1 - t_i-1), one-sided at the ends."""
    t, p = np.asarray(times, np.float64), np.asarray(values, np.float64)
    m = np.zeros_like(p)
    if len(t) < 2:
        return m
    m[1:-1] = (p[2:] - p[:-2]) / (t[2:] - t[:-2])[:, None]
    m[0] = (p[1] - p[0]) / (t[1] - t[0])
    m[-1] = (p[-1] - p[-2]) / (t[-1] - t[-2])
    return m


def _sampler_track(f: GltfFile, sampler: dict, path: str, here: str) -> dict:
    times = f.accessor(f.required(sampler, "input", here), f"{here}.input")
    if times.shape[1] != 1 or len(times) == 0:
        raise f.error(f"{here}.input", "must be a non-empty SCALAR accessor of key times")
    times = times[:, 0]
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise f.data_error(f"{here}.input", "key times must be finite and strictly increasing")
    values = f.accessor(f.required(sampler, "output", here), f"{here}.output")
    kind = sampler.get("interpolation", "LINEAR")
    if not isinstance(kind, str) or kind not in _READ:
        raise f.error(here, f"interpolation must be LINEAR, STEP or CUBICSPLINE, got {kind!r}")
    k, width = len(times), _PATHS[path]
    per_key = 3 if kind == "CUBICSPLINE" else 1
    if values.shape != (per_key * k, width):
        raise f.error(
            f"{here}.output",
            f"expected {per_key * k} {width}-component values for {k} {path} keys, got shape {values.shape}",
        )
    track = {"property": path, "times": times.tolist(), "interpolation": _READ[kind]}
    if kind == "CUBICSPLINE":
        tangents = 0.5 * (values[0::3] + values[2::3])  # in- and out-tangents, one per key
        values = values[1::3]
    if path == "rotation":
        values = values[:, [3, 0, 1, 2]]
        track["interpolation"] = "step" if kind == "STEP" else "slerp"
    elif kind == "CUBICSPLINE":
        track["tangents"] = tangents.tolist()
    track["values"] = values.tolist()
    extras = f.dict_of(f.dict_of(sampler, "extras", here), "durer", f"{here}.extras")
    for key in ("before", "after"):
        if extras.get(key) in ("clamp", "loop", "pingpong"):
            track[key] = extras[key]
    if extras.get("interpolation") == "catmull-rom" and track["interpolation"] == "hermite":
        track["interpolation"] = "catmull-rom"
        track.pop("tangents", None)
    for key in ("times", "values", "tangents"):
        if key in track and _same_in_float32(extras.get(key), track[key]):
            track[key] = np.asarray(extras[key], np.float64).tolist()  # durer's keys, unrounded
    return track


def _same_in_float32(exact, rounded) -> bool:
    """Whether ``exact`` (numbers durer kept in extras) rounds to the keys of the accessors:
    so they are durer's own, not stale ones beside keys another program changed."""
    try:
        e = np.asarray(exact, np.float64)
        r = np.asarray(rounded, np.float64)
        return (
            e.shape == r.shape
            and bool(np.all(np.isfinite(e)))
            and np.array_equal(e.astype(np.float32), r.astype(np.float32))
        )
    except (TypeError, ValueError):
        return False


def _channel(f, anim, samplers, ch, where, nodes_in_scene):
    target = f.required(ch, "target", where)
    node, path = f.dict_of(ch, "target", where).get("node"), f.required(target, "path", f"{where}.target")
    if not isinstance(node, int) or node not in nodes_in_scene:
        return None  # animates something outside the scene that is read
    if path == "weights":
        f.note(
            "animated morph-target weights are skipped: the meshes are drawn with their "
            "static weights (node or mesh weights)",
            where,
        )
        return None
    if not isinstance(path, str) or path not in _PATHS:
        raise f.error(f"{where}.target", f"path must be translation, rotation, scale or weights, got {path!r}")
    if "matrix" in f.item("nodes", node, f"{where}.target"):
        raise f.error(f"{where}.target", f"node {node} has a matrix, which cannot be animated")
    s = f.required(ch, "sampler", where)
    if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < len(samplers) or not isinstance(samplers[s], dict):
        raise f.error(where, f"sampler {s!r} out of range ({len(samplers)} samplers)")
    track = _sampler_track(f, samplers[s], path, f"{where.rsplit('.', 1)[0]}.samplers[{s}]")
    track["target"] = f"nodes[{node}]"
    return track


def read_animations(f: GltfFile, nodes_in_scene) -> list:
    """The animations of a parsed file as description animations (tracks on ``nodes[i]`` ids,
    ``nodes[i].light`` and ``nodes[i].camera`` for what a node holds), durer's own tracks from
    the scene's ``extras.durer.animations`` included."""
    out, by_index = [], {}
    for a, anim in enumerate(f.items("animations")):
        here = f"animations[{a}]"
        f.required(anim, "samplers", here)
        f.required(anim, "channels", here)
        samplers, channels = f.list_of(anim, "samplers", here), f.list_of(anim, "channels", here)
        tracks = [
            _channel(f, anim, samplers, ch, f"{here}.channels[{c}]", nodes_in_scene) for c, ch in enumerate(channels)
        ]
        tracks = [t for t in tracks if t is not None]
        if tracks:
            by_index[a] = {"name": str(anim.get("name") or f"animation{a}"), "tracks": tracks}
            out.append(by_index[a])
    extras = f.dict_of(f.dict_of(f.json, "extras", ""), "durer", "extras")
    for k, own in enumerate(f.list_of(extras, "animations", "extras.durer")):
        here = f"extras.durer.animations[{k}]"
        if not isinstance(own, dict):
            raise f.error(here, "must be a JSON object")
        tracks = [
            _durer_track_read(f, t, f"{here}.tracks[{j}]", nodes_in_scene)
            for j, t in enumerate(f.list_of(own, "tracks", here))
        ]
        gltf = own.get("gltf")
        anim = by_index.get(gltf) if isinstance(gltf, int) else None
        if anim is None:
            name = own.get("name")
            anim = {"name": str(name) if name else f"animation{len(out)}", "tracks": []}
            out.append(anim)
        anim["tracks"].extend(tracks)
    return out


def _durer_track_read(f: GltfFile, t, where, nodes_in_scene) -> dict:
    """A description track of one durer wrote into extras (see :func:`write_animations`)."""
    node, part = f.required(t, "node", where), t.get("part", "node")
    if (
        isinstance(node, bool)
        or not isinstance(node, int)
        or node not in nodes_in_scene
        or part not in ("node", "light", "camera")
    ):
        raise f.error(where, f"node {node!r} ({part!r}) is not a node of the scene")
    prop = f.required(t, "property", where)
    if not isinstance(prop, str) or not prop:
        raise f.error(where, f"property must be a name, got {prop!r}")
    try:
        times = np.asarray(f.required(t, "times", where), np.float64)
        values = np.asarray(f.required(t, "values", where), np.float64)
    except (TypeError, ValueError):
        raise f.error(where, "times and values must be numbers, one value per key time") from None
    if (
        times.ndim != 1
        or not len(times)
        or values.ndim == 0
        or len(values) != len(times)
        or not (np.all(np.isfinite(times)) and np.all(np.isfinite(values)))
    ):
        raise f.error(where, "times and values must be finite numbers, one value per key time")
    track = {
        "target": f"nodes[{node}]" + ("" if part == "node" else f".{part}"),
        "property": prop,
        "times": times.tolist(),
        "values": values.tolist(),
        "_where": where,
    }
    for key in ("interpolation", "before", "after", "tangents"):
        if key in t:
            track[key] = t[key]  # checked when the track is built
    return track


def _output(track, values, times):
    """(glTF interpolation, output rows) of a track's keys."""
    interp = track.get("interpolation", "linear")
    if interp in ("hermite", "catmull-rom"):
        tangents = (
            np.asarray(track["tangents"], np.float64) if interp == "hermite" else catmull_rom_tangents(times, values)
        )
        return "CUBICSPLINE", np.stack([tangents, values, tangents], axis=1).reshape(-1, values.shape[1])
    return ("STEP" if interp == "step" else "LINEAR"), values


def _unrounded(track, times, values, prop) -> dict:
    """The keys of a track as durer has them (rotations w first), where float32 accessors
    would round them."""
    out = {}
    keys = {"times": times, "values": values[:, [3, 0, 1, 2]] if prop == "rotation" else values}
    if track.get("interpolation") == "hermite" and prop != "rotation":
        keys["tangents"] = np.asarray(track["tangents"], np.float64).reshape(values.shape)
    for key, a in keys.items():
        if not np.array_equal(a.astype(np.float32), a):
            out[key] = a.tolist()
    return out


def _durer_track(track, target) -> dict:
    """A track glTF cannot hold, as durer keeps it in extras: its node (index, part) and keys."""
    out = {
        "node": target[0],
        "part": target[1],
        "property": str(track["property"]),
        "times": np.asarray(track["times"], np.float64).tolist(),
        "values": np.asarray(track["values"], np.float64).tolist(),
        "interpolation": track.get("interpolation", "linear"),
    }
    for key in ("before", "after"):
        if track.get(key, "clamp") != "clamp":
            out[key] = track[key]
    if track.get("tangents") is not None:
        out["tangents"] = np.asarray(track["tangents"], np.float64).tolist()
    return out


def write_animations(buf: BufferBuilder, animations: list, node_index, label=repr, holder=None):
    """(glTF animations, durer's own animations) of description animations.

    ``node_index(target) -> int or None`` finds the glTF node of a transform track;
    ``holder(target) -> (glTF node index, "node" | "light" | "camera") or None`` where a
    parameter track's node went (those tracks go into the scene's ``extras.durer.animations``,
    with the index of the glTF animation of the same animation); ``label(target)`` names a
    track's node in messages (its name or path). Tracks with neither are left out, warned once.
    """
    out, own, skipped = [], [], []
    for a, anim in enumerate(animations):
        samplers, channels, params = [], [], []
        for track in anim.get("tracks", []):
            prop, index = track["property"], node_index(track["target"])
            if prop not in _PATHS or index is None:
                where = holder(track["target"]) if holder is not None else None
                if where is not None and prop not in _PATHS:
                    params.append(_durer_track(track, where))
                else:
                    skipped.append(f"{prop} of {label(track['target'])} in animation {anim.get('name') or a!r}")
                continue
            times = np.asarray(track["times"], np.float64)
            values = np.asarray(track["values"], np.float64).reshape(len(times), -1)
            if prop == "scale" and values.shape[1] == 1:
                values = np.repeat(values, 3, axis=1)
            if prop == "rotation":
                values = values[:, [1, 2, 3, 0]]
            interp, rows = _output(track, values, times)
            extras = {k: track[k] for k in ("before", "after") if track.get(k, "clamp") != "clamp"}
            if track.get("interpolation") == "catmull-rom":
                extras["interpolation"] = "catmull-rom"
            extras.update(_unrounded(track, times, values, prop))
            sampler = {"input": buf.accessor(times, bounds=True), "output": buf.accessor(rows), "interpolation": interp}
            if extras:
                sampler["extras"] = {"durer": extras}
            samplers.append(sampler)
            channels.append({"sampler": len(samplers) - 1, "target": {"node": index, "path": prop}})
        if channels:
            entry = {"samplers": samplers, "channels": channels}
            if anim.get("name"):
                entry["name"] = str(anim["name"])
            out.append(entry)
        if params:
            own.append({"name": anim.get("name"), "gltf": len(out) - 1 if channels else None, "tracks": params})
    if skipped:
        warnings.warn(
            f"glTF animates only the translation, rotation and scale of nodes, and "
            f"durer keeps the tracks of lights, cameras and nodes in extras: "
            f"{len(skipped)} track{'s' if len(skipped) > 1 else ''} of other things not "
            f"written ({'; '.join(skipped)})",
            DurerWarning,
            stacklevel=3,
        )
    return out, own

"""glTF 2.0 animations <-> the tracks of a scene description.

A description track is ``{"target": node id or name, "property": "translation" | "rotation" |
"scale", "times": [...], "values": [[...], ...], "interpolation": ..., "tangents": ...}`` with
rotations as (w, x, y, z); glTF stores (x, y, z, w). Interpolations: glTF LINEAR <-> linear
(slerp for rotations), STEP <-> step, CUBICSPLINE <-> hermite (one tangent per key: the mean of
glTF's in- and out-tangents when reading, both equal when writing); durer's catmull-rom is
written as CUBICSPLINE with its tangents. durer's before / after modes (loop, pingpong) and its
interpolation name go into the sampler's ``extras.durer``, read back by durer.
"""

from __future__ import annotations

import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.io.gltf_data import BufferBuilder, GltfFile

__all__ = ["read_animations", "write_animations", "catmull_rom_tangents"]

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
        raise f.error(f"{here}.output", f"expected {per_key * k} {width}-component values for "
                      f"{k} {path} keys, got shape {values.shape}")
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
    return track


def _channel(f, anim, samplers, ch, where, nodes_in_scene):
    target = f.required(ch, "target", where)
    node, path = f.dict_of(ch, "target", where).get("node"), f.required(target, "path", f"{where}.target")
    if not isinstance(node, int) or node not in nodes_in_scene:
        return None  # animates something outside the scene that is read
    if path == "weights":
        warnings.warn(f"{f.path}: {where}: morph-target weights are not supported; skipped",
                      DurerWarning, stacklevel=4)
        return None
    if not isinstance(path, str) or path not in _PATHS:
        raise f.error(f"{where}.target", f"path must be translation, rotation, scale or weights, got {path!r}")
    if "matrix" in f.item("nodes", node, f"{where}.target"):
        raise f.error(f"{where}.target", f"node {node} has a matrix, which cannot be animated")
    s = f.required(ch, "sampler", where)
    if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < len(samplers) or \
            not isinstance(samplers[s], dict):
        raise f.error(where, f"sampler {s!r} out of range ({len(samplers)} samplers)")
    track = _sampler_track(f, samplers[s], path, f"{where.rsplit('.', 1)[0]}.samplers[{s}]")
    track["target"] = f"nodes[{node}]"
    return track


def read_animations(f: GltfFile, nodes_in_scene) -> list:
    """The animations of a parsed file as description animations (tracks on ``nodes[i]`` ids)."""
    out = []
    for a, anim in enumerate(f.items("animations")):
        here = f"animations[{a}]"
        f.required(anim, "samplers", here)
        f.required(anim, "channels", here)
        samplers, channels = f.list_of(anim, "samplers", here), f.list_of(anim, "channels", here)
        tracks = [_channel(f, anim, samplers, ch, f"{here}.channels[{c}]", nodes_in_scene)
                  for c, ch in enumerate(channels)]
        tracks = [t for t in tracks if t is not None]
        if tracks:
            out.append({"name": str(anim.get("name") or f"animation{a}"), "tracks": tracks})
    return out


def _output(track, values, times):
    """(glTF interpolation, output rows) of a track's keys."""
    interp = track.get("interpolation", "linear")
    if interp in ("hermite", "catmull-rom"):
        tangents = np.asarray(track["tangents"], np.float64) if interp == "hermite" \
            else catmull_rom_tangents(times, values)
        return "CUBICSPLINE", np.stack([tangents, values, tangents], axis=1).reshape(-1, values.shape[1])
    return ("STEP" if interp == "step" else "LINEAR"), values


def write_animations(buf: BufferBuilder, animations: list, node_index) -> list:
    """glTF animations of description animations; ``node_index(target) -> int or None``."""
    out = []
    for a, anim in enumerate(animations):
        samplers, channels = [], []
        for track in anim.get("tracks", []):
            prop, index = track["property"], node_index(track["target"])
            if prop not in _PATHS or index is None:
                warnings.warn(f"animation {anim.get('name') or a}: glTF animates only the "
                              f"translation, rotation and scale of nodes; the {prop} track of "
                              f"{track['target']!r} is not written", DurerWarning, stacklevel=3)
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
            sampler = {"input": buf.accessor(times, bounds=True), "output": buf.accessor(rows),
                       "interpolation": interp}
            if extras:
                sampler["extras"] = {"durer": extras}
            samplers.append(sampler)
            channels.append({"sampler": len(samplers) - 1, "target": {"node": index, "path": prop}})
        if channels:
            entry = {"samplers": samplers, "channels": channels}
            if anim.get("name"):
                entry["name"] = str(anim["name"])
            out.append(entry)
    return out

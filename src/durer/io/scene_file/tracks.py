"""Animation tracks in scene files: keys checked, Euler keys turned into quaternions.

A track names its target node, the property it drives, the key times and one value per key::

    {target: turntable, property: euler_deg, times: [0, 2], values: [[0, 0, 0], [0, 180, 0]]}
"""

from __future__ import annotations

import numpy as np

from durer.io.scene_file import check as ck
from durer.io.scene_file.check import ANY
from durer.math import MathError
from durer.math.quat import Quaternion

__all__ = ["TRACK_KEYS", "animation"]

#: The keys of a track and their checks.
TRACK_KEYS = {
    "target": ck.node_name,
    "property": ck.text,
    "times": ck.times,
    "values": ANY,
    "interpolation": ck.choice("step", "linear", "hermite", "catmull-rom", "slerp"),
    "tangents": ANY,
    "order": ck.text,
    "before": ck.choice("clamp", "loop", "pingpong"),
    "after": ck.choice("clamp", "loop", "pingpong"),
}
_WIDTHS = {"translation": (3,), "rotation": (4,), "euler_deg": (3,), "scale": (1, 3)}


def _track(r, m, who):
    out = r.keys(m, who, TRACK_KEYS, ())
    for key in ("target", "property", "times", "values"):
        if key not in out:
            raise r.fail(m.line, who, f"a track needs {key}")
    prop, k = out["property"], len(out["times"])
    at = r.at(m, "values", who)
    try:
        values = np.asarray(out["values"], dtype=np.float64)
    except (TypeError, ValueError):
        raise at.error("must be a list of numbers or of equal-length lists of numbers") from None
    values = values.reshape(k, -1) if values.ndim == 1 and values.size == k else values
    if values.ndim != 2 or len(values) != k or not np.all(np.isfinite(values)):
        raise at.error(f"must hold one finite value per key time ({k}), got shape {values.shape}")
    if prop in _WIDTHS and values.shape[1] not in _WIDTHS[prop]:
        raise at.error(f"of {prop} must each have {' or '.join(map(str, _WIDTHS[prop]))} numbers")
    if prop == "euler_deg":
        order = out.pop("order", "XYZ")
        try:
            values = np.array([Quaternion.from_euler(np.radians(v), order).array for v in values])
        except (MathError, ValueError) as e:
            raise r.fail(m.lines.get("order", m.line), who, f"euler_deg: {e}") from None
        out["property"] = "rotation"
    elif "order" in out:
        raise r.fail(m.lines["order"], who, "order goes with property euler_deg")
    out["values"] = values.tolist()
    if (out.get("interpolation") == "hermite") != ("tangents" in out):
        raise r.fail(m.line, who, "tangents go with, and only with, interpolation hermite")
    if "tangents" in out:
        t = (
            np.asarray(out["tangents"], dtype=np.float64).reshape(values.shape)
            if np.size(out["tangents"]) == values.size
            else None
        )
        if t is None or not np.all(np.isfinite(t)):
            raise r.at(m, "tangents", who).error(f"must match the values' shape {values.shape}")
        out["tangents"] = t.tolist()
    return out


def animation(r, value, line, i):
    """An animation of a scene file: ``{name, tracks}``, each track checked."""
    m = r.mapping(value, line, f"animation {i}", "an animation")
    who = f"animation {m['name']!r}" if isinstance(m.get("name"), str) else f"animation {i}"
    out = r.keys(m, who, {"name": ck.text, "tracks": ANY}, ())
    tracks = r.sequence(m.get("tracks", []), m.lines.get("tracks", m.line), who, "tracks")
    out["tracks"] = [
        _track(r, r.mapping(t, tracks.lines[j], who, "a track"), f"{who} track {j}") for j, t in enumerate(tracks)
    ]
    return out

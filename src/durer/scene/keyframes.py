"""Keyframe animation: values given at key times, interpolated in between, applied to nodes.

:class:`Keyframes` interpolates k keys (times t_0 < ... < t_k-1, values (k, d)):

- ``"step"``: the value of the last key at or before t;
- ``"linear"``: straight lines between keys;
- ``"hermite"``: cubic Hermite segments through the keys with the given ``tangents`` (k, d),
  dp/dt at each key: ``p(s) = h00 p_i + h10 dt m_i + h01 p_i+1 + h11 dt m_i+1``, s in [0, 1];
- ``"catmull-rom"``: the same with Catmull-Rom tangents for uneven key times,
  ``m_i = (p_i+1 - p_i-1) / (t_i+1 - t_i-1)`` (one-sided differences at the two ends).

Before the first and after the last key (``before``, ``after``) the value is held (``"clamp"``),
repeats the keys (``"loop"``) or runs them back and forth (``"pingpong"``).

Rotations (:class:`RotationKeyframes`) are unit quaternions (w, x, y, z) interpolated by slerp
along the shorter arc (q and -q are the same rotation: the one nearer the previous key is used).

Tracks apply keyframes to a scene: a Transform's translation, rotation or scale, or any numeric
parameter reached by an attribute path from a node, such as ``("key_light", "intensity")`` (a
name missing on the node is looked up on what it holds: a LightNode's light, a MaterialNode's or
Shape's material). An :class:`Animation` bundles tracks; ``Scene.animations`` are applied at
every ``Scene.advance``.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.math.quat import Quaternion

__all__ = [
    "Keyframes",
    "RotationKeyframes",
    "Track",
    "TranslationTrack",
    "RotationTrack",
    "ScaleTrack",
    "ParameterTrack",
    "Animation",
    "INTERPOLATIONS",
    "EXTRAPOLATIONS",
]

INTERPOLATIONS = ("step", "linear", "hermite", "catmull-rom")
EXTRAPOLATIONS = ("clamp", "loop", "pingpong")


def _times(times):
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or len(t) < 1 or not np.all(np.isfinite(t)):
        raise SceneError(f"key times must be a non-empty list of finite numbers, got {times!r}")
    if np.any(np.diff(t) <= 0):
        raise SceneError(f"key times must be strictly increasing, got {t.tolist()}")
    return t


def _values(values, k, width=None, what="key values"):
    v = np.asarray(values, dtype=np.float64)
    v = v.reshape(k, -1) if v.ndim == 1 and v.size == k else v
    if v.ndim != 2 or len(v) != k or not np.all(np.isfinite(v)) or (width and v.shape[1] != width):
        shape = f"({k}, {width})" if width else f"({k},) or ({k}, d)"
        raise SceneError(f"{what} must be finite with shape {shape}, got shape {np.shape(values)}")
    return v


class Keyframes:
    """Values at key times and how to interpolate them.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | times | (k,) floats, increasing | required | key times in seconds |
    | values | (k,) or (k, d) floats | required | the value at each key |
    | interpolation | str | "linear" | step, linear, hermite, catmull-rom |
    | tangents | (k, d) floats or None | None | dp/dt at the keys (hermite only) |
    | before, after | str | "clamp" | clamp, loop, pingpong outside the keys |
    """

    def __init__(self, times, values, interpolation="linear", *, tangents=None, before="clamp", after="clamp"):
        self.times = _times(times)
        self.values = _values(values, len(self.times))
        self.scalar = np.ndim(values) == 1
        if interpolation not in INTERPOLATIONS:
            raise SceneError(f"interpolation must be one of {', '.join(INTERPOLATIONS)}, got {interpolation!r}")
        for name, mode in (("before", before), ("after", after)):
            if mode not in EXTRAPOLATIONS:
                raise SceneError(f"{name} must be one of {', '.join(EXTRAPOLATIONS)}, got {mode!r}")
        if (interpolation == "hermite") != (tangents is not None):
            raise SceneError("tangents are given with, and only with, hermite interpolation")
        self.interpolation, self.before, self.after = interpolation, before, after
        self.tangents = (
            _values(tangents, len(self.times), self.values.shape[1], "tangents")
            if tangents is not None
            else self._catmull_rom()
        )

    def _catmull_rom(self):
        t, p = self.times, self.values
        if len(t) < 2:
            return np.zeros_like(p)
        m = np.empty_like(p)
        m[1:-1] = (p[2:] - p[:-2]) / (t[2:] - t[:-2])[:, None]
        m[0] = (p[1] - p[0]) / (t[1] - t[0])
        m[-1] = (p[-1] - p[-2]) / (t[-1] - t[-2])
        return m

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def local_time(self, t) -> np.ndarray:
        """Times (n,) mapped into [t_0, t_k-1] by the before / after rules."""
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        t0, t1 = self.start, self.end
        span = t1 - t0
        out = t.copy()
        for mask, mode in ((t < t0, self.before), (t > t1, self.after)):
            if not np.any(mask) or mode == "clamp" or span == 0:
                out[mask] = np.clip(t[mask], t0, t1)
            elif mode == "loop":
                out[mask] = t0 + np.mod(t[mask] - t0, span)
            else:  # pingpong: a triangle wave of period 2 span
                u = np.mod(t[mask] - t0, 2 * span)
                out[mask] = t0 + np.where(u > span, 2 * span - u, u)
        return out

    def _segments(self, t):
        """(segment index (n,), fraction s in [0, 1] (n,), segment length (n,))."""
        k = len(self.times)
        if k == 1:
            return np.zeros(len(t), int), np.zeros(len(t)), np.ones(len(t))
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, k - 2)
        h = self.times[i + 1] - self.times[i]
        return i, np.clip((t - self.times[i]) / h, 0.0, 1.0), h

    def __call__(self, t):
        """The value at ``t``: (d,) for a scalar t ((), a float, for scalar keys), (n, d) for
        (n,) times."""
        tt = self.local_time(t)
        i, s, h = self._segments(tt)
        p0, p1 = self.values[i], self.values[np.minimum(i + 1, len(self.times) - 1)]
        s_ = s[:, None]
        if self.interpolation == "step":
            out = np.where((s_ >= 1.0) & (tt[:, None] >= self.end), p1, p0)
        elif self.interpolation == "linear":
            out = p0 + s_ * (p1 - p0)
        else:
            m0, m1 = self.tangents[i], self.tangents[np.minimum(i + 1, len(self.times) - 1)]
            s2, s3 = s_ * s_, s_ * s_ * s_
            out = (
                (2 * s3 - 3 * s2 + 1) * p0
                + (s3 - 2 * s2 + s_) * h[:, None] * m0
                + (-2 * s3 + 3 * s2) * p1
                + (s3 - s2) * h[:, None] * m1
            )
        if np.ndim(t) == 0:
            return float(out[0, 0]) if self.scalar else out[0]
        return out[:, 0] if self.scalar else out


class RotationKeyframes(Keyframes):
    """Unit quaternions (w, x, y, z) at key times, by slerp (or ``"step"``) in between.

    rotations : (k, 4) floats or a list of Quaternion; ``before`` and ``after`` as in Keyframes.
    """

    def __init__(self, times, rotations, interpolation="slerp", *, before="clamp", after="clamp"):
        if interpolation not in ("slerp", "step"):
            raise SceneError(f"rotation interpolation must be slerp or step, got {interpolation!r}")
        q = _values(
            [r.array if isinstance(r, Quaternion) else r for r in rotations],
            len(np.atleast_1d(times)),
            4,
            "key rotations",
        )
        n = np.linalg.norm(q, axis=1, keepdims=True)
        if np.any(n < 1e-12):
            raise SceneError("key rotations must be nonzero quaternions")
        q = q / n
        for j in range(1, len(q)):  # each key on the side of the previous: the shorter arc
            if q[j] @ q[j - 1] < 0:
                q[j] = -q[j]
        super().__init__(times, q, "step" if interpolation == "step" else "linear", before=before, after=after)
        self.interpolation = interpolation

    def __call__(self, t):
        """(4,) unit quaternion for a scalar t, (n, 4) for (n,) times."""
        if self.interpolation == "step":
            return super().__call__(t)
        tt = self.local_time(t)
        i, s, _ = self._segments(tt)
        q0, q1 = self.values[i], self.values[np.minimum(i + 1, len(self.times) - 1)]
        cos = np.clip(np.sum(q0 * q1, axis=1), -1.0, 1.0)
        theta = np.arccos(cos)
        sin = np.sin(theta)
        near = sin < 1e-9  # (almost) the same rotation: the linear blend is exact enough
        safe = np.where(near, 1.0, sin)
        a = np.where(near, 1.0 - s, np.sin((1.0 - s) * theta) / safe)
        b = np.where(near, s, np.sin(s * theta) / safe)
        out = a[:, None] * q0 + b[:, None] * q1
        out /= np.linalg.norm(out, axis=1, keepdims=True)
        return out[0] if np.ndim(t) == 0 else out


class Track:
    """Keyframes applied to one value of one node.

    target : a node, or its name or path in the scene the track is applied to.
    """

    channel = None

    def __init__(self, target, keys: Keyframes):
        if not isinstance(keys, Keyframes):
            raise SceneError(f"a track needs Keyframes, got {type(keys).__name__}")
        self.target, self.keys = target, keys

    def value(self, t):
        return self.keys(t)

    def node(self, scene):
        return scene.find(self.target)

    def apply(self, scene, t: float):
        """Set the value at time ``t`` on the target in ``scene``."""
        node = self.node(scene)
        if not hasattr(node, "set_euler"):  # a Transform
            raise SceneError(f"a {self.channel} track needs a Transform, got {node!r}")
        setattr(node, self.channel, self.value(t))


class TranslationTrack(Track):
    """A Transform's translation: ``times``, ``values`` (k, 3), interpolation and before / after
    as in :class:`Keyframes` (keyword arguments passed on)."""

    channel = "translation"

    def __init__(self, target, times, values, interpolation="linear", **kwargs):
        keys = Keyframes(times, _values(values, len(np.atleast_1d(times)), 3), interpolation, **kwargs)
        super().__init__(target, keys)


class ScaleTrack(Track):
    """A Transform's scale: values (k,) uniform or (k, 3) per axis."""

    channel = "scale"

    def __init__(self, target, times, values, interpolation="linear", **kwargs):
        super().__init__(target, Keyframes(times, values, interpolation, **kwargs))


class RotationTrack(Track):
    """A Transform's rotation: quaternions (k, 4) (w, x, y, z), slerp or step."""

    channel = "rotation"

    def __init__(self, target, times, rotations, interpolation="slerp", **kwargs):
        super().__init__(target, RotationKeyframes(times, rotations, interpolation, **kwargs))


class ParameterTrack(Track):
    """Any numeric parameter: ``path`` = (node name or path, attribute, ...), e.g.
    ``("key_light", "intensity")`` or ``("paint", "color")`` (values (k, 3))."""

    channel = "parameter"

    def __init__(self, path, times, values, interpolation="linear", **kwargs):
        if isinstance(path, str) or len(path) < 2 or not all(isinstance(p, str) for p in path):
            raise SceneError(f"a parameter path is (node, attribute, ...), got {path!r}")
        super().__init__(path[0], Keyframes(times, values, interpolation, **kwargs))
        self.path = tuple(path)

    def apply(self, scene, t: float):
        obj = self.node(scene)
        *between, last = self.path[1:]
        for name in between:
            obj = _attr(obj, name, self.path)
        owner = obj._parameter_owner(last) if hasattr(obj, "_parameter_owner") else obj
        old = _attr(owner, last, self.path)
        v = self.value(t)
        if isinstance(old, np.ndarray):
            v = np.asarray(v, dtype=np.float64).reshape(old.shape)
        elif isinstance(old, tuple):
            v = tuple(float(x) for x in np.atleast_1d(v))
        elif isinstance(old, (int, float)) and not isinstance(old, bool):
            v = float(np.asarray(v).reshape(-1)[0])
        else:
            raise SceneError(f"{'.'.join(self.path)} is not a numeric parameter ({type(old).__name__})")
        setattr(owner, last, v)


def _attr(obj, name, path):
    owner = obj._parameter_owner(name) if hasattr(obj, "_parameter_owner") else obj
    if not hasattr(owner, name):
        raise SceneError(f"{'.'.join(path)}: {owner!r} has no parameter {name!r}")
    return getattr(owner, name)


class Animation:
    """Tracks applied together at one time.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | tracks | iterable of Track | () | |
    | name | str or None | None | |
    """

    def __init__(self, tracks=(), *, name=None):
        self.tracks = list(tracks)
        for tr in self.tracks:
            if not isinstance(tr, Track):
                raise SceneError(f"an animation holds tracks, got {type(tr).__name__}")
        self.name = name

    @property
    def duration(self) -> float:
        """Time from the earliest first key to the latest last key (0 without tracks)."""
        if not self.tracks:
            return 0.0
        return max(tr.keys.end for tr in self.tracks) - min(tr.keys.start for tr in self.tracks)

    def apply(self, scene, t: float):
        for tr in self.tracks:
            tr.apply(scene, t)

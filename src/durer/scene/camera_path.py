"""Camera paths, and driving a node with one.

A camera path gives, for every time t, an eye position and a point to look at (with an up
direction): :class:`OrbitPath` circles a target, :class:`KeyframePath` passes through keyed
positions. Ask it for a :class:`~durer.scene.camera.Camera` at t, for the camera's frame
(``world_from_camera``), or let it drive a Transform every frame (``path.drive(transform)``:
the Transform's ``on_update``), so a CameraNode under that Transform follows the path.
"""

from __future__ import annotations

import math

import numpy as np

from durer.errors import SceneError
from durer.math.camera import look_at
from durer.scene.camera import Camera
from durer.scene.keyframes import Keyframes

__all__ = ["CameraPath", "OrbitPath", "KeyframePath"]


def _point(name, value):
    a = np.array(value, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SceneError(f"camera path {name} must be 3 finite numbers, got {value!r}")
    return a


class CameraPath:
    """The interface: ``eye(t)`` and ``target(t)``, (3,) float64 world points, and ``up``."""

    up = np.array([0.0, 1.0, 0.0])

    def eye(self, t: float) -> np.ndarray:
        raise NotImplementedError

    def target(self, t: float) -> np.ndarray:
        raise NotImplementedError

    def world_from_camera(self, t: float) -> np.ndarray:
        """(4, 4) float64 frame of the camera at ``t``: it looks down its -Z at the target."""
        view = look_at(self.eye(t), self.target(t), self.up)
        m = np.eye(4)
        m[:3, :3] = view[:3, :3].T
        m[:3, 3] = self.eye(t)
        return m

    def camera(self, t: float, **kwargs) -> Camera:
        """A durer Camera at time ``t``; keyword arguments (fov_y_deg, near, far...) go to it."""
        return Camera.look_at(self.eye(t), self.target(t), self.up, **kwargs)

    def drive(self, transform):
        """Move ``transform`` (a Transform node) along the path every frame; returns it.

        The path is in world coordinates: the transforms above ``transform`` are undone."""

        def follow(node, t, dt):
            parent = np.eye(4) if node.parent is None else node.parent.world_matrix()
            node.matrix = np.linalg.solve(parent, self.world_from_camera(t))

        if not hasattr(transform, "set_euler"):
            raise SceneError(f"a camera path drives a Transform, got {transform!r}")
        transform.on_update = follow
        return transform


class OrbitPath(CameraPath):
    """A circle around ``target``: eye = target + (r sin a, height, r cos a), a = phase + 2 pi t /
    period (t = 0 on the target's +Z side; a positive period turns counter-clockwise seen from
    above).

    | parameter | type | default | meaning |
    |---|---|---|---|
    | target | 3 floats | (0, 0, 0) | the point looked at |
    | radius | float > 0 | 5 | horizontal distance from the target |
    | height | float | 0 | eye height above the target |
    | period | float, nonzero | 10 | seconds per turn (negative: clockwise) |
    | phase | float | 0 | starting angle, radians |
    """

    def __init__(self, target=(0.0, 0.0, 0.0), radius=5.0, height=0.0, period=10.0, phase=0.0):
        self.center = _point("target", target)
        self.radius, self.height, self.period, self.phase = (float(v) for v in (radius, height, period, phase))
        if not (math.isfinite(self.radius) and self.radius > 0):
            raise SceneError(f"orbit radius must be > 0, got {radius!r}")
        if not (math.isfinite(self.period) and self.period != 0):
            raise SceneError(f"orbit period must be a nonzero number of seconds, got {period!r}")
        if not (math.isfinite(self.height) and math.isfinite(self.phase)):
            raise SceneError("orbit height and phase must be finite")

    def angle(self, t: float) -> float:
        return self.phase + 2.0 * math.pi * float(t) / self.period

    def eye(self, t):
        a = self.angle(t)
        return self.center + np.array([self.radius * math.sin(a), self.height, self.radius * math.cos(a)])

    def target(self, t):
        return self.center.copy()


class KeyframePath(CameraPath):
    """A path through keyed eye positions, looking at keyed targets (or one fixed target).

    | parameter | type | default | meaning |
    |---|---|---|---|
    | times | (k,) increasing floats | required | key times, seconds |
    | eyes | (k, 3) floats | required | eye positions at the keys |
    | targets | (k, 3) or 3 floats | (0, 0, 0) | points looked at (one point: fixed) |
    | interpolation | str | "catmull-rom" | as in durer.scene.keyframes.Keyframes |
    | up | 3 floats | (0, 1, 0) | |
    | before, after | str | "clamp" | clamp, loop or pingpong outside the keys |
    """

    def __init__(
        self,
        times,
        eyes,
        targets=(0.0, 0.0, 0.0),
        interpolation="catmull-rom",
        *,
        up=(0.0, 1.0, 0.0),
        before="clamp",
        after="clamp",
    ):
        self.eyes = Keyframes(times, eyes, interpolation, before=before, after=after)
        tg = np.asarray(targets, dtype=np.float64)
        self.fixed = _point("target", tg) if tg.shape == (3,) else None
        self.targets = (
            None if self.fixed is not None else Keyframes(times, tg, interpolation, before=before, after=after)
        )
        if self.eyes.values.shape[1] != 3:
            raise SceneError(f"eyes must have shape (k, 3), got {np.shape(eyes)}")
        self.up = _point("up", up)

    def eye(self, t):
        return self.eyes(float(t))

    def target(self, t):
        return self.fixed.copy() if self.fixed is not None else self.targets(float(t))

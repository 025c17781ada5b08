"""Cameras: where the eye is (a view matrix) and how it projects (a projection).

The camera looks down its own -Z axis with +Y up (OpenGL). ``view_from_world`` maps world
points into camera space; ``clip_from_view(aspect)`` is the projection. A perspective camera's
aspect ratio comes from the image unless it is fixed at construction.

OpenCV intrinsics (fx, fy, cx, cy in pixels) describe a camera looking down +Z with +Y down;
:meth:`Camera.from_intrinsics` converts them into an asymmetric frustum of a durer camera, whose
frame is OpenCV's rotated by 180 degrees about X: ``view_from_world = diag(1, -1, -1) cv_from_world``.
"""

from __future__ import annotations

import math

import numpy as np

from durer.errors import SceneError
from durer.math import camera as cm

__all__ = ["Camera", "frame_bounds"]

_KINDS = ("perspective", "frustum", "orthographic")


def _finite(name, value, n=None):
    a = np.asarray(value, dtype=np.float64)
    if n is not None and a.shape != (n,):
        raise SceneError(f"camera {name} must have {n} components, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise SceneError(f"camera {name} must be finite, got {value!r}")
    return a


class Camera:
    """A camera: a placement (``view_from_world``) and a projection.

    kind : "perspective" (fov_y_deg, aspect or None for the image's), "frustum" (left, right,
        bottom, top on the near plane, in view units) or "orthographic" (the same box).
    near, far : distances to the clipping planes along the view direction, 0 < near < far.
    """

    def __init__(self, view_from_world=None, *, kind="perspective", fov_y_deg=45.0, aspect=None,
                 near=0.1, far=100.0, left=None, right=None, bottom=None, top=None, name=None):
        if kind not in _KINDS:
            raise SceneError(f"camera kind must be one of {', '.join(_KINDS)}, got {kind!r}")
        m = np.eye(4) if view_from_world is None else _finite("matrix", view_from_world)
        if m.shape != (4, 4):
            raise SceneError(f"camera view_from_world must be a 4x4 matrix, got shape {m.shape}")
        if abs(np.linalg.det(m[:3, :3])) < 1e-12:
            raise SceneError("camera view_from_world is singular")
        near, far = float(near), float(far)
        if not (math.isfinite(near) and near > 0) and kind != "orthographic":
            raise SceneError(f"camera near must be > 0, got {near}")
        if not (math.isfinite(far) and far > near):
            raise SceneError(f"camera far must be greater than near ({near}), got {far}")
        if kind == "perspective":
            fov = float(fov_y_deg)
            if not (0.0 < fov < 180.0):
                raise SceneError(f"camera fov_y_deg must be strictly between 0 and 180, got {fov}")
            if aspect is not None and not (float(aspect) > 0 and math.isfinite(float(aspect))):
                raise SceneError(f"camera aspect must be > 0, got {aspect}")
        else:
            box = (left, right, bottom, top)
            if any(v is None for v in box):
                raise SceneError(f"a {kind} camera needs left, right, bottom and top")
            left, right, bottom, top = (float(v) for v in box)
            if not (right > left and top > bottom):
                raise SceneError(
                    f"camera needs left < right and bottom < top, got {left}, {right}, {bottom}, {top}")
        self.view_from_world = m
        self.view_from_world.flags.writeable = False
        self.kind = kind
        self.fov_y_deg = float(fov_y_deg)
        self.aspect = None if aspect is None else float(aspect)
        self.near, self.far = near, far
        self.left, self.right, self.bottom, self.top = left, right, bottom, top
        self.name = name

    # --- construction ---------------------------------------------------------------------------
    @classmethod
    def look_at(cls, eye, target, up=(0.0, 1.0, 0.0), **kwargs) -> "Camera":
        """A camera at ``eye`` looking at ``target``, ``up`` giving the image's vertical."""
        eye, target, up = (_finite(n, v, 3) for n, v in (("eye", eye), ("target", target), ("up", up)))
        forward = target - eye
        if np.linalg.norm(forward) < 1e-12:
            raise SceneError("camera eye and target are the same point")
        if np.linalg.norm(np.cross(forward, up)) < 1e-9 * np.linalg.norm(forward) * max(np.linalg.norm(up), 1e-300):
            raise SceneError("camera up vector is parallel to the viewing direction (or zero)")
        return cls(cm.look_at(eye, target, up), **kwargs)

    @classmethod
    def from_world_matrix(cls, world_from_view, **kwargs) -> "Camera":
        """A camera placed by its own frame in the world (the inverse of the view matrix)."""
        m = _finite("matrix", world_from_view)
        if m.shape != (4, 4):
            raise SceneError(f"camera matrix must be 4x4, got shape {m.shape}")
        return cls(np.linalg.inv(m), **kwargs)

    @classmethod
    def from_intrinsics(cls, fx, fy, cx, cy, width, height, near=0.1, far=100.0,
                        cv_from_world=None, **kwargs) -> "Camera":
        """A camera from OpenCV pinhole intrinsics (pixels) and, optionally, extrinsics.

        cv_from_world : (4, 4) OpenCV extrinsics [R | t] (camera looking down +Z, +Y down);
            identity when omitted. Pixel (u, v) of OpenCV is column u, row v of durer's image.
        """
        for name, v in (("fx", fx), ("fy", fy), ("width", width), ("height", height)):
            if not float(v) > 0:
                raise SceneError(f"camera {name} must be > 0, got {v}")
        left, right, bottom, top = cm.intrinsics_to_frustum(fx, fy, cx, cy, width, height, near, far)
        cv = np.eye(4) if cv_from_world is None else _finite("extrinsics", cv_from_world)
        view = np.diag([1.0, -1.0, -1.0, 1.0]) @ cv
        return cls(view, kind="frustum", left=left, right=right, bottom=bottom, top=top,
                   near=near, far=far, **kwargs)

    # --- derived ------------------------------------------------------------------------------
    @property
    def world_from_view(self) -> np.ndarray:
        return np.linalg.inv(self.view_from_world)

    @property
    def eye(self) -> np.ndarray:
        """World position of the centre of projection, (3,) float64."""
        return self.world_from_view[:3, 3]

    @property
    def forward(self) -> np.ndarray:
        """Unit world direction the camera looks along (its -Z axis)."""
        d = -self.world_from_view[:3, 2]
        return d / np.linalg.norm(d)

    def clip_from_view(self, aspect: float) -> np.ndarray:
        """The (4, 4) projection for an image of the given width / height."""
        if self.kind == "perspective":
            a = self.aspect if self.aspect is not None else float(aspect)
            return cm.perspective(math.radians(self.fov_y_deg), a, self.near, self.far)
        if self.kind == "frustum":
            return cm.frustum(self.left, self.right, self.bottom, self.top, self.near, self.far)
        return cm.ortho(self.left, self.right, self.bottom, self.top, self.near, self.far)

    def clip_from_world(self, aspect: float) -> np.ndarray:
        return self.clip_from_view(aspect) @ self.view_from_world

    def view_depth(self, points) -> np.ndarray:
        """Metric depth along the view direction of world points (n, 3): positive in front."""
        p = np.asarray(points, dtype=np.float64)
        m = self.view_from_world
        return -(p @ m[2, :3] + m[2, 3])

    def __repr__(self) -> str:
        e = np.round(self.eye, 4).tolist()
        if self.kind == "perspective":
            return f"<Camera perspective fov_y={self.fov_y_deg:g} deg eye={e}>"
        return f"<Camera {self.kind} eye={e}>"


def fit_clip_planes(view_from_world, bounds, kind="perspective") -> tuple[float, float]:
    """(near, far) that hold a world box (2, 3) in view: its corners' depths along -Z, padded.

    Both planes lie a margin beyond the corners (2 % of the larger of the depth span and the
    box's diagonal, so a flat box seen face on keeps a gap); perspective near is never under
    far / 1000, which keeps the depth buffer's precision where the camera is inside the box. A
    box wholly behind the camera gives the defaults (0.1, 100).
    """
    b = np.asarray(bounds, dtype=np.float64)
    corners = np.stack(np.meshgrid(*b.T, indexing="ij"), -1).reshape(-1, 3)
    depth = -(corners @ np.asarray(view_from_world)[:3, :3].T + np.asarray(view_from_world)[:3, 3])[:, 2]
    lo, hi = float(depth.min()), float(depth.max())
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise SceneError("cannot fit clip planes to a non-finite bounding box")
    pad = 0.02 * max(hi - lo, float(np.linalg.norm(b[1] - b[0])), 1e-9 * max(abs(hi), 1.0))
    if kind == "orthographic":
        return lo - pad, hi + pad
    if hi <= 0:
        return 0.1, 100.0
    far = hi + pad
    return max(lo - pad, far * 1e-3), far


def frame_bounds(bounds, *, fov_y_deg=40.0, direction=(0.0, 0.2, 1.5), up=(0.0, 1.0, 0.0)) -> Camera:
    """A camera that frames a bounding box: c + d * direction looking at c (d: its diagonal).

    The default direction is the benchmark scenes' framing rule (slightly above, in front);
    near = 0.01 d and far = 10 d.
    """
    b = np.asarray(bounds, dtype=np.float64)
    if b.shape != (2, 3) or not np.all(np.isfinite(b)):
        raise SceneError("cannot frame an empty or non-finite bounding box")
    c = 0.5 * (b[0] + b[1])
    d = float(np.linalg.norm(b[1] - b[0]))
    if d <= 0:
        d = 1.0  # a single point: frame a unit neighbourhood
    eye = c + d * np.asarray(direction, dtype=np.float64)
    return Camera.look_at(eye, c, up, fov_y_deg=fov_y_deg, near=0.01 * d, far=10.0 * d)

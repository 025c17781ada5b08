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

__all__ = ["UP_AXES", "VIEWS", "Camera", "frame_bounds", "look_at_bounds", "view_direction"]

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

    def __init__(
        self,
        view_from_world=None,
        *,
        kind="perspective",
        fov_y_deg=45.0,
        aspect=None,
        near=0.1,
        far=100.0,
        left=None,
        right=None,
        bottom=None,
        top=None,
        name=None,
    ):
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
                raise SceneError(f"camera needs left < right and bottom < top, got {left}, {right}, {bottom}, {top}")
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
    def look_at(cls, eye, target, up=(0.0, 1.0, 0.0), **kwargs) -> Camera:
        """A camera at ``eye`` looking at ``target``, ``up`` giving the image's vertical."""
        eye, target, up = (_finite(n, v, 3) for n, v in (("eye", eye), ("target", target), ("up", up)))
        forward = target - eye
        if np.linalg.norm(forward) < 1e-12:
            raise SceneError("camera eye and target are the same point")
        if np.linalg.norm(np.cross(forward, up)) < 1e-9 * np.linalg.norm(forward) * max(np.linalg.norm(up), 1e-300):
            raise SceneError("camera up vector is parallel to the viewing direction (or zero)")
        return cls(cm.look_at(eye, target, up), **kwargs)

    @classmethod
    def from_world_matrix(cls, world_from_view, **kwargs) -> Camera:
        """A camera placed by its own frame in the world (the inverse of the view matrix)."""
        m = _finite("matrix", world_from_view)
        if m.shape != (4, 4):
            raise SceneError(f"camera matrix must be 4x4, got shape {m.shape}")
        return cls(np.linalg.inv(m), **kwargs)

    @classmethod
    def from_intrinsics(
        cls, fx, fy, cx, cy, width, height, near=0.1, far=100.0, cv_from_world=None, **kwargs
    ) -> Camera:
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
        return cls(view, kind="frustum", left=left, right=right, bottom=bottom, top=top, near=near, far=far, **kwargs)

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


#: Named views as (azimuth, elevation) in degrees; iso looks along -(1, 1, 1) (Y up).
VIEWS = {
    "front": (0.0, 0.0),
    "back": (180.0, 0.0),
    "right": (90.0, 0.0),
    "left": (-90.0, 0.0),
    "top": (0.0, 90.0),
    "bottom": (0.0, -90.0),
    "iso": (45.0, math.degrees(math.asin(1.0 / math.sqrt(3.0)))),
}
#: The framing without a view: slightly above, in front, along (0, 0.2, 1.5) (the benchmark scenes').
DEFAULT_VIEW = (0.0, math.degrees(math.atan2(0.2, 1.5)))
UP_AXES = ("y", "z")
# world_from_yup for Z-up models: Y-up's +Y becomes +Z and its front (+Z) becomes -Y, as CAD
# programs and Blender show a Z-up model's front (looking along +Y)
_Z_FROM_Y = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
_MARGIN = 0.05  # the framed box's corners stay inside 95 % of the half-image


def view_direction(view=None, azimuth_deg=None, elevation_deg=None, up_axis="y"):
    """(direction, up), both (3,) float64 unit: from the target towards the eye, and the
    image's vertical, for a named view and/or angles about the target.

    view : one of VIEWS or None (DEFAULT_VIEW); azimuth_deg, elevation_deg replace the view's
    angles when given. Azimuth turns the eye about the up axis, counter-clockwise seen from
    above: 0 in front (+Z for up_axis "y", -Y for "z"), 90 on the right (+X). Elevation lifts
    it towards the up axis (90: straight above). up = d direction / d elevation, so it stays
    defined looking straight down (top: the model's back at the image's top) or up.
    """
    if view is not None and view not in VIEWS:
        raise SceneError(f"unknown view {view!r}: choose from {', '.join(VIEWS)}")
    if up_axis not in UP_AXES:
        raise SceneError(f"up axis must be one of {', '.join(UP_AXES)}, got {up_axis!r}")
    az, el = DEFAULT_VIEW if view is None else VIEWS[view]
    az = az if azimuth_deg is None else float(azimuth_deg)
    el = el if elevation_deg is None else float(elevation_deg)
    if not (math.isfinite(az) and math.isfinite(el)):
        raise SceneError(f"view angles must be finite, got azimuth {az}, elevation {el}")
    a, e = math.radians(az), math.radians(el)
    d = np.array([math.sin(a) * math.cos(e), math.sin(e), math.cos(a) * math.cos(e)])
    u = np.array([-math.sin(a) * math.sin(e), math.cos(e), -math.cos(a) * math.sin(e)])
    if up_axis == "z":
        d, u = _Z_FROM_Y @ d, _Z_FROM_Y @ u
    return d, u


def _box(bounds):
    """(8, 3) corners of a finite box (2, 3); a single point grows to a unit cube about it."""
    b = np.asarray(bounds, dtype=np.float64)
    if b.shape != (2, 3) or not np.all(np.isfinite(b)) or np.any(b[1] < b[0]):
        raise SceneError("cannot frame an empty or non-finite bounding box")
    if np.abs(b).max() >= 1e30:  # durer.scene.assemble.MAX_COORDINATE: products would overflow
        raise SceneError(
            f"the scene reaches {np.abs(b).max():g}, beyond +-1e+30 (durer renders in float32; rescale the model)"
        )
    if not np.any(b[1] > b[0]):
        b = b + np.array([[-0.5], [0.5]])  # a single point: frame a unit neighbourhood
    return b, np.stack(np.meshgrid(*b.T, indexing="ij"), -1).reshape(-1, 3)


def _basis(direction, up):
    """Unit (direction, right, true up) of a camera looking along -direction."""
    d = _finite("direction", direction, 3)
    n = np.linalg.norm(d)
    if n == 0.0:
        raise SceneError("the framing direction must be nonzero")
    d = d / n
    r = np.cross(-d, _finite("up", up, 3))
    if np.linalg.norm(r) < 1e-9 * max(np.linalg.norm(up), 1e-300):
        raise SceneError("camera up vector is parallel to the viewing direction (or zero)")
    r /= np.linalg.norm(r)
    return d, r, np.cross(r, -d)


def _ortho_camera(view, half_x, half_y, aspect, box, name=None):
    """An orthographic camera at ``view`` whose box holds half-extents (half_x, half_y) at the
    image's aspect, near and far fitted to ``box``."""
    top = max(half_y, half_x / aspect, 1e-12)
    near, far = fit_clip_planes(view, box, "orthographic")
    return Camera(
        view,
        kind="orthographic",
        left=-top * aspect,
        right=top * aspect,
        bottom=-top,
        top=top,
        near=near,
        far=far,
        name=name,
    )


def frame_bounds(
    bounds, fov_y_deg=40.0, aspect=1.0, direction=(0.0, 0.2, 1.5), up=(0.0, 1.0, 0.0), ortho=False, margin=_MARGIN
) -> Camera:
    """A camera looking along -``direction`` (``direction`` points from the box towards the
    eye) with the whole box in view: each of its 8 corners projects inside (1 - margin) of the
    half-image, vertically (fov_y_deg) and horizontally (the image's aspect, width / height).

    Perspective, with x, y, s each corner's offset from the box's centre c across, up and
    towards the eye, and t = tan(fov / 2) (1 - margin) for each axis: the eye sits at
    c + e_x right + e_y up + D direction, where a corner is in view when
    |x - e_x| <= t_x (D - s) (and likewise in y). With A = max(x + t s), B = min(x - t s) that
    holds for D >= (A - B) / (2 t), at e_x = (A + B) / 2: D is the least distance that fits
    both axes, and the shift centres the box's projection, so it touches the margin on both
    sides of the axis that binds. ortho: an orthographic camera whose box holds the corners'
    extent about c, the same way. Near and far are fitted to the box (:func:`fit_clip_planes`).
    bounds : (2, 3) float64 [min, max].
    """
    b, corners = _box(bounds)
    aspect = _aspect(aspect)
    d, r, u = _basis(direction, up)
    c = 0.5 * (b[0] + b[1])
    q = corners - c
    s = q @ d
    keep = 1.0 - float(margin)
    if ortho:
        dist = float(s.max()) + float(np.linalg.norm(b[1] - b[0]))  # anywhere outside the box
        view = cm.look_at(c + dist * d, c, u)
        return _ortho_camera(view, np.abs(q @ r).max() / keep, np.abs(q @ u).max() / keep, aspect, b)
    ty = math.tan(math.radians(_fov(fov_y_deg)) / 2.0) * keep
    dist, shift = 0.0, np.zeros(3)
    for across, axis, t in ((q @ r, r, ty * aspect), (q @ u, u, ty)):
        hi, lo = float(np.max(across + t * s)), float(np.min(across - t * s))
        dist = max(dist, (hi - lo) / (2.0 * t))
        shift += 0.5 * (hi + lo) * axis
    # a very wide view could put the eye on the nearest corner: keep it a little in front
    dist = max(dist, float(s.max()) + 0.05 * float(np.linalg.norm(b[1] - b[0])))
    target = c + shift
    view = cm.look_at(target + dist * d, target, u)
    near, far = fit_clip_planes(view, b)
    return Camera(view, fov_y_deg=fov_y_deg, near=near, far=far)


def look_at_bounds(eye, target, up, bounds, fov_y_deg=40.0, aspect=1.0, ortho=False, margin=_MARGIN) -> Camera:
    """A camera at ``eye`` looking at ``target`` (None: the box's centre), near and far fitted
    to the box (2, 3); ortho: an orthographic camera whose box holds the box's corners, seen
    from there, inside (1 - margin) of the half-image."""
    b, corners = _box(bounds)
    eye = _finite("eye", eye, 3)
    target = 0.5 * (b[0] + b[1]) if target is None else _finite("target", target, 3)
    if np.linalg.norm(eye - target) < 1e-12:
        raise SceneError("camera eye and target are the same point")
    _, r, u = _basis(eye - target, up)
    view = cm.look_at(eye, target, u)
    if ortho:
        q = corners - target
        keep = 1.0 - float(margin)
        return _ortho_camera(view, np.abs(q @ r).max() / keep, np.abs(q @ u).max() / keep, _aspect(aspect), b)
    near, far = fit_clip_planes(view, b)
    return Camera(view, fov_y_deg=_fov(fov_y_deg), near=near, far=far)


def _aspect(aspect):
    a = float(aspect)
    if not (math.isfinite(a) and a > 0):
        raise SceneError(f"aspect must be > 0, got {aspect}")
    return a


def _fov(fov_y_deg):
    f = float(fov_y_deg)
    if not (0.0 < f < 180.0):
        raise SceneError(f"camera fov_y_deg must be strictly between 0 and 180, got {f}")
    return f

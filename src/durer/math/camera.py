"""Camera matrices, OpenGL conventions, (4, 4) float64.

- View space: right-handed, the camera at the origin looking down -Z, +Y up.
- ``perspective``, ``frustum`` and ``ortho`` map view space to clip space; after the divide by
  w, the visible volume is NDC [-1, 1]^3 with z = -1 at the near plane (glFrustum / glOrtho /
  gluPerspective, the same as glm's right-handed ``_NO`` functions).
- ``viewport`` maps NDC to window coordinates: x to the right in [x0, x0 + width], y DOWN in
  [y0, y0 + height] (the framebuffer's row 0 is the top of the image, so NDC y = +1 lands at
  y0), depth in [0, 1]. Pixel (col, row) covers [col, col + 1) x [row, row + 1): its centre is
  at (col + 0.5, row + 0.5).
- OpenCV cameras look down +Z with y down and x right; a point's coordinates in the two camera
  frames differ by ``cv_from_gl() = diag(1, -1, -1, 1)`` (its own inverse). OpenCV puts pixel
  centres at integers, so OpenCV's (u, v) is durer's window (u + 0.5, v + 0.5).

Invalid camera parameters raise :class:`durer.errors.SceneError`.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.math._validate import as_scalar, as_vectors

__all__ = [
    "look_at",
    "perspective",
    "frustum",
    "ortho",
    "viewport",
    "intrinsics_to_frustum",
    "perspective_from_intrinsics",
    "cv_from_gl",
    "gl_from_cv",
]

_PARALLEL_TOL = 1e-9  # sine of the angle under which up counts as parallel to the view


def _point(value, name: str) -> np.ndarray:
    v = as_vectors(value, 3, name)
    if v.shape != (3,):
        raise SceneError(f"{name} must have shape (3,), got {v.shape}")
    return v


def look_at(eye, center, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """view_from_world of a camera at ``eye`` looking at ``center`` with ``up`` roughly up.

    eye, center, up : (3,) float64. The result maps eye to the origin, the view direction to
    -Z and the part of ``up`` across it to +Y (gluLookAt). Raises :class:`SceneError` when
    eye == center or up is parallel to the view direction (or zero).
    """
    e, c, u = _point(eye, "eye"), _point(center, "center"), _point(up, "up")
    f = c - e
    fn = np.linalg.norm(f)
    if fn == 0.0 or fn <= 1e-12 * max(np.linalg.norm(e), 1.0):
        raise SceneError(f"look_at: eye and center coincide ({e.tolist()})")
    un = np.linalg.norm(u)
    if un == 0.0:
        raise SceneError("look_at: up must be nonzero")
    f = f / fn
    s = np.cross(f, u / un)  # camera +X: right
    sn = np.linalg.norm(s)
    if sn <= _PARALLEL_TOL:
        raise SceneError("look_at: up is parallel to the view direction; choose another up")
    s = s / sn
    v = np.cross(s, f)  # camera +Y: the true up, orthogonal to the view
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, v, -f
    m[:3, 3] = -(m[:3, :3] @ e)
    return m


def _depth_range(near, far, *, perspective: bool) -> tuple[float, float]:
    n = as_scalar(near, "near")
    try:
        f = float(far)  # may be inf for perspective projections
    except (TypeError, ValueError) as exc:
        raise SceneError(f"far must be a number, got {far!r}") from exc
    if np.isnan(f) or (np.isinf(f) and not (perspective and f > 0)):
        raise SceneError(f"far must be finite{' or +inf' if perspective else ''}, got {far!r}")
    if perspective and n <= 0.0:
        raise SceneError(f"near must be > 0 for a perspective projection, got {n!r}")
    if f <= n:
        raise SceneError(f"far must be greater than near, got near={n!r}, far={f!r}")
    return n, f


def _extent(lo, hi, lo_name: str, hi_name: str) -> tuple[float, float]:
    a, b = as_scalar(lo, lo_name), as_scalar(hi, hi_name)
    if not b > a:
        raise SceneError(f"{lo_name} < {hi_name} is required, got {a!r} and {b!r}")
    return a, b


def _perspective_depth(m: np.ndarray, n: float, f: float) -> np.ndarray:
    """Rows 2 and 3 shared by every perspective matrix: z_ndc = -1 at -n, +1 at -f."""
    if np.isinf(f):
        m[2, 2], m[2, 3] = -1.0, -2.0 * n  # the limit far -> inf
    else:
        m[2, 2], m[2, 3] = (f + n) / (n - f), 2.0 * f * n / (n - f)
    m[3, 2] = -1.0  # w_clip = -z_view, the distance in front of the camera
    return m


def perspective(fovy, aspect, near, far) -> np.ndarray:
    """clip_from_view of a symmetric perspective (gluPerspective).

    fovy : vertical field of view in radians, in (0, pi). aspect : width / height, > 0.
    near, far : distances to the clipping planes, 0 < near < far (far may be ``inf``).
    """
    fy = as_scalar(fovy, "fovy")
    if not 0.0 < fy < np.pi:
        raise SceneError(f"fovy must be in (0, pi) radians, got {fy!r}")
    a = as_scalar(aspect, "aspect")
    if not a > 0.0:
        raise SceneError(f"aspect must be > 0, got {a!r}")
    n, f = _depth_range(near, far, perspective=True)
    cot = 1.0 / np.tan(0.5 * fy)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = cot / a, cot
    return _perspective_depth(m, n, f)


def frustum(left, right, bottom, top, near, far) -> np.ndarray:
    """clip_from_view of a general (off-axis) perspective (glFrustum).

    left < right, bottom < top : the window's edges on the near plane, in view units.
    near, far : distances to the clipping planes, 0 < near < far (far may be ``inf``).
    """
    x0, x1 = _extent(left, right, "left", "right")
    y0, y1 = _extent(bottom, top, "bottom", "top")
    n, f = _depth_range(near, far, perspective=True)
    m = np.zeros((4, 4))
    m[0, 0], m[0, 2] = 2.0 * n / (x1 - x0), (x1 + x0) / (x1 - x0)
    m[1, 1], m[1, 2] = 2.0 * n / (y1 - y0), (y1 + y0) / (y1 - y0)
    return _perspective_depth(m, n, f)


def ortho(left, right, bottom, top, near, far) -> np.ndarray:
    """clip_from_view of an orthographic projection (glOrtho): the box [left, right] x
    [bottom, top] x [-far, -near] of view space onto NDC [-1, 1]^3. Requires left < right,
    bottom < top, near < far (near may be zero or negative: the box may reach behind the eye).
    """
    x0, x1 = _extent(left, right, "left", "right")
    y0, y1 = _extent(bottom, top, "bottom", "top")
    n, f = _depth_range(near, far, perspective=False)
    m = np.eye(4)
    m[0, 0], m[0, 3] = 2.0 / (x1 - x0), -(x1 + x0) / (x1 - x0)
    m[1, 1], m[1, 3] = 2.0 / (y1 - y0), -(y1 + y0) / (y1 - y0)
    m[2, 2], m[2, 3] = -2.0 / (f - n), -(f + n) / (f - n)
    return m


def viewport(x, y, width, height) -> np.ndarray:
    """window_from_ndc: NDC x in [-1, 1] to [x, x + width] (left to right), NDC y in [-1, 1]
    to [y + height, y] (flipped: +1 is the top row), NDC z in [-1, 1] to depth [0, 1].

    x, y : the window's top-left corner in pixels; width, height : its size, > 0.
    """
    x0, y0 = as_scalar(x, "x"), as_scalar(y, "y")
    w, h = as_scalar(width, "width"), as_scalar(height, "height")
    if not (w > 0.0 and h > 0.0):
        raise SceneError(f"viewport width and height must be > 0, got {w!r} x {h!r}")
    m = np.eye(4)
    m[0, 0], m[0, 3] = 0.5 * w, x0 + 0.5 * w
    m[1, 1], m[1, 3] = -0.5 * h, y0 + 0.5 * h
    m[2, 2], m[2, 3] = 0.5, 0.5
    return m


def intrinsics_to_frustum(fx, fy, cx, cy, width, height, near, far=None):
    """The glFrustum window (left, right, bottom, top) on the near plane of an OpenCV pinhole
    camera, so that ``viewport(0, 0, width, height) @ frustum(...)`` puts every point on the
    pixel where OpenCV's ``u = fx X / Z + cx``, ``v = fy Y / Z + cy`` puts it.

    fx, fy : focal lengths in pixels, > 0. cx, cy : principal point in OpenCV pixels (pixel
    centres at integers, hence the half-pixel shift below). width, height : image size in
    pixels, > 0. near : > 0. far : only checked (> near) when given. Skew is not supported.
    Returns four floats.
    """
    f_x, f_y = as_scalar(fx, "fx"), as_scalar(fy, "fy")
    if not (f_x > 0.0 and f_y > 0.0):
        raise SceneError(f"focal lengths must be > 0, got fx={f_x!r}, fy={f_y!r}")
    w, h = as_scalar(width, "width"), as_scalar(height, "height")
    if not (w > 0.0 and h > 0.0):
        raise SceneError(f"image width and height must be > 0, got {w!r} x {h!r}")
    n, _ = _depth_range(near, np.inf if far is None else far, perspective=True)
    # durer's window x = u + 0.5 and y = v + 0.5; solving the frustum's x_window(X/Z) for
    # the edges gives these (y flips twice: camera y up, then window y down)
    px, py = as_scalar(cx, "cx") + 0.5, as_scalar(cy, "cy") + 0.5
    left, right = -n * px / f_x, n * (w - px) / f_x
    bottom, top = -n * (h - py) / f_y, n * py / f_y
    return left, right, bottom, top


def perspective_from_intrinsics(fx, fy, cx, cy, width, height, near, far) -> np.ndarray:
    """clip_from_view of an OpenCV pinhole camera (see :func:`intrinsics_to_frustum`)."""
    return frustum(*intrinsics_to_frustum(fx, fy, cx, cy, width, height, near, far), near, far)


def cv_from_gl() -> np.ndarray:
    """(4, 4) ``diag(1, -1, -1, 1)``: durer (OpenGL) camera coordinates to OpenCV ones."""
    return np.diag([1.0, -1.0, -1.0, 1.0])


def gl_from_cv() -> np.ndarray:
    """(4, 4) ``diag(1, -1, -1, 1)``: OpenCV camera coordinates to durer's (the same matrix)."""
    return cv_from_gl()

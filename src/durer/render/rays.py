"""Camera rays: the rays through pixel centres (or sub-pixel points) of an image.

They agree with the rasterizer to the pixel: window pixel (row i, column j) covers
[j, j + 1) x [i, i + 1) with row 0 at the top, so its centre is (j + 0.5, i + 0.5); a window
point (x, y) is NDC (2 x / w - 1, 1 - 2 y / h), and the ray runs from that NDC point's
near-plane image (z = -1) to its far-plane image (z = +1) through the camera's
``clip_from_view`` inverse. That one rule covers perspective, asymmetric frustum and
orthographic cameras; what the rasterizer clips away before the near plane the ray tracer
does not see either.
"""

from __future__ import annotations

import numpy as np

from durer.errors import RenderError
from durer.scene.camera import Camera

__all__ = ["camera_table", "primary_rays", "window_points", "world_from_clip"]


def world_from_clip(camera: Camera, width: int, height: int) -> np.ndarray:
    """(4, 4) float64 inverse of ``clip_from_view(width / height) @ view_from_world``."""
    if not isinstance(camera, Camera):
        raise RenderError(f"expected a Camera, got {type(camera).__name__}")
    return np.linalg.inv(camera.clip_from_world(width / height))


def camera_table(camera: Camera, width: int, height: int) -> np.ndarray:
    """(6, 3) float64: the near-plane point and the near-to-far vector of window point (x, y),
    both affine in (x, y): rows (o0, ox, oy, d0, dx, dy) with origin = o0 + x ox + y oy and
    far point - origin = d0 + x dx + y dy. That holds for every durer camera: the inverse
    projection's w does not depend on NDC x and y, so each plane z = const maps affinely."""
    m = world_from_clip(camera, width, height)
    if abs(m[3, 0]) + abs(m[3, 1]) > 1e-12 * np.abs(m[3]).max():
        raise RenderError("this projection does not map window points affinely to rays")
    corners = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    ends = []
    for z in (-1.0, 1.0):
        ndc = np.c_[2.0 * corners[:, 0] / width - 1.0, 1.0 - 2.0 * corners[:, 1] / height, np.full(3, z), np.ones(3)]
        h = ndc @ m.T
        ends.append(h[:, :3] / h[:, 3:4])
    near, vec = ends[0], ends[1] - ends[0]
    return np.array([near[0], near[1] - near[0], near[2] - near[0], vec[0], vec[1] - vec[0], vec[2] - vec[0]])


def window_points(width: int, height: int, offsets=None) -> np.ndarray:
    """(h w, 2) float64 window points (x, y), row-major: pixel (i, j) + its offset.

    offsets : None (the centres, 0.5), (2,) one offset for every pixel, or (h, w, 2) /
    (h w, 2) one per pixel, each in [0, 1] as (x, y) within the pixel.
    """
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise RenderError(f"{name} must be a positive integer, got {v!r}")
    j, i = np.meshgrid(np.arange(width, dtype=np.float64), np.arange(height, dtype=np.float64))
    base = np.stack([j.ravel(), i.ravel()], axis=1)
    if offsets is None:
        return base + 0.5
    off = np.asarray(offsets, dtype=np.float64)
    if off.shape == (height, width, 2):
        off = off.reshape(-1, 2)
    if off.shape not in ((2,), (width * height, 2)):
        raise RenderError(f"offsets must be (2,), ({height}, {width}, 2) or ({width * height}, 2), got {off.shape}")
    if not (np.isfinite(off).all() and (off >= 0).all() and (off <= 1).all()):
        raise RenderError("offsets must lie in [0, 1]")
    return base + off


def primary_rays(camera: Camera, width: int, height: int, offsets=None, return_far=False):
    """The camera's rays through the pixels of a width x height image, row-major.

    Returns origins (h w, 3) float64 on the near plane and unit directions (h w, 3) float64;
    with ``return_far`` also far (h w,) float64, the distance from each origin to the far
    plane along its ray. See :func:`window_points` for ``offsets``.
    """
    m = world_from_clip(camera, width, height)
    xy = window_points(width, height, offsets)
    ndc = np.empty((len(xy), 4))
    ndc[:, 0] = 2.0 * xy[:, 0] / width - 1.0
    ndc[:, 1] = 1.0 - 2.0 * xy[:, 1] / height
    ndc[:, 3] = 1.0
    ends = []
    for z in (-1.0, 1.0):
        ndc[:, 2] = z
        h = ndc @ m.T
        ends.append(h[:, :3] / h[:, 3:4])
    origins, d = ends[0], ends[1] - ends[0]
    far = np.linalg.norm(d, axis=1)
    directions = d / far[:, None]
    return (origins, directions, far) if return_far else (origins, directions)

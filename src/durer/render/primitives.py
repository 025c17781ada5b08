"""What both renderers draw the same way: line segments and points over the surfaces, and the
frame of a scene with nothing in view.

Lines and points are not shaded and not traced: they are drawn with the rasterizer's line and
point kernels (:mod:`durer.kernels.lines`), depth tested against the z-buffer of the surfaces
(the rasterizer's own, or the window depth of the ray tracer's centre rays), so both renderers
give them the same pixels.
"""

from __future__ import annotations

import warnings

import numpy as np

from durer.errors import DurerWarning, RenderError
from durer.kernels import merge
from durer.render import pipeline
from durer.render.framebuffer import BACKGROUND_DEPTH, Framebuffer
from durer.scene.camera import Camera
from durer.scene.render_scene import RenderScene

__all__ = ["draw_primitives", "empty_frame", "nothing_in_view", "window_depth_from_view"]


def nothing_in_view(scene, settings) -> Framebuffer:
    """The background alone, with a warning, when every shape lies outside the view; an error
    when the scene has nothing to draw at all."""
    if not scene.outside_view:
        raise RenderError("nothing to render: the scene has no faces, lines or points")
    n = scene.outside_view
    warnings.warn(
        f"nothing in view: the scene's {n} shape{'s' * (n > 1)} lie{'s' * (n == 1)} outside "
        "the camera's view (its position, direction, or near and far planes); the image "
        "is the background",
        DurerWarning,
        stacklevel=4,
    )
    return empty_frame(
        settings.width,
        settings.height,
        settings.background,
        getattr(settings, "aovs", ("depth", "normal", "object_id")),
        getattr(settings, "transparent_background", False),
    )


def empty_frame(
    width, height, background, aovs=("depth", "normal", "object_id"), transparent_background=False
) -> Framebuffer:
    """The framebuffer of a scene with nothing in it: background (3,) linear RGB everywhere,
    alpha 0, and the AOVs named (depth inf, normal 0, object_id -1)."""
    h, w = height, width
    color = np.empty((h, w, 3), np.float32)
    color[:] = np.asarray(background, np.float32)
    makers = {
        "depth": lambda: np.full((h, w), BACKGROUND_DEPTH, np.float32),
        "normal": lambda: np.zeros((h, w, 3), np.float32),
        "object_id": lambda: np.full((h, w), -1, np.int32),
    }
    return Framebuffer(
        color,
        np.zeros((h, w), np.float32),
        size=(h, w),
        lazy={k: f for k, f in makers.items() if k in aovs},
        transparent_background=transparent_background,
    )


def window_depth_from_view(depth, camera: Camera) -> np.ndarray:
    """Window depth in [0, 1] (the z-buffer's) of metric view depths (h, w) float32; inf -> 1.

    The inverse of ``kernels.merge.view_depth_from_window``: perspective z_ndc = ((f + n) -
    2 n f / d) / (f - n), orthographic z_ndc = (2 d - f - n) / (f - n); window z = (z_ndc + 1) / 2.
    """
    d = np.asarray(depth, np.float64)
    n, f = camera.near, camera.far
    with np.errstate(divide="ignore"):
        zn = ((f + n) - 2.0 * n * f / d) / (f - n) if camera.kind != "orthographic" else (2.0 * d - f - n) / (f - n)
    return np.where(np.isfinite(d), 0.5 * zn + 0.5, 1.0).astype(np.float32)


def draw_primitives(
    fb: Framebuffer, scene: RenderScene, camera: Camera, window_depth, point_size: int = 1
) -> Framebuffer:
    """``fb`` with the scene's line segments, then its points, drawn over it, unlit.

    window_depth : (h, w) float32 z-buffer of fb's surfaces (1 where none): a segment or point
    pixel is drawn when not behind it (by more than pipeline.LINE_DEPTH_BIAS), and lines and
    points hide each other the same way. Drawn pixels get the colour, alpha 1, their depth and
    object id, and normal 0; the AOVs fb computes lazily stay lazy.
    """
    h, w = fb.height, fb.width
    clip_from_world = camera.clip_from_world(w / h)
    depth = np.array(window_depth, np.float32, order="C")  # a copy: lines and points write it
    image = np.zeros((h, w, 4), np.float32)  # r, g, b and the object id (exact in float32 < 2**24)
    cover = np.zeros((h, w), np.float32)
    if scene.n_lines:
        ids = np.broadcast_to(scene.line_object[:, None, None].astype(np.float32), (scene.n_lines, 2, 1))
        pipeline.draw_lines(
            scene.line_positions,
            np.concatenate([scene.line_colors, ids], axis=2),
            clip_from_world,
            w,
            h,
            image,
            depth_buffer=depth,
            coverage=cover,
            write_depth=True,
        )
    if scene.n_points:
        pipeline.draw_points(
            scene.point_positions,
            np.c_[scene.point_colors, scene.point_object],
            clip_from_world,
            w,
            h,
            image,
            depth,
            cover,
            size=point_size,
        )
    drawn = np.flatnonzero(cover.reshape(-1))
    flat = image.reshape(-1, 4)[drawn]
    color = np.ascontiguousarray(fb.color, np.float32)
    color.reshape(-1, 3)[drawn] = flat[:, :3]
    alpha = np.ascontiguousarray(fb.alpha, np.float32)
    alpha.reshape(-1)[drawn] = 1.0

    def over(name, values):  # the surfaces' buffer (computed when first read) with the drawn pixels
        def make():
            a = np.array(getattr(fb, name))
            a.reshape(h * w, *a.shape[2:])[drawn] = values()
            return a

        return make

    def view_depth():
        d = np.empty(h * w, np.float32)
        merge.view_depth_from_window(
            drawn, depth.reshape(-1)[drawn], camera.near, camera.far, camera.kind != "orthographic", d
        )
        return d[drawn]

    makers = {"depth": view_depth, "normal": lambda: 0.0, "object_id": lambda: flat[:, 3].astype(np.int32)}
    lazy = {k: over(k, f) for k, f in makers.items() if fb.has(k)}
    out = Framebuffer(color, alpha, size=(h, w), lazy=lazy, transparent_background=fb.transparent_background)
    out.stats = fb.stats
    return out

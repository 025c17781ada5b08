"""Stereo rendering: two ordinary renders, one per eye, composed for a display.

For a head-mounted display (:class:`durer.scene.hmd.HMD`) each eye gets its own view matrix
(the head's, shifted by half the IPD) and its own off-axis frustum, derived from the optics;
the two images are composed side by side at the display's resolution, pre-distorted for the
lenses (:mod:`durer.render.distortion`) unless asked otherwise. Nothing here is special to a
backend: the rasterizer and the ray tracer each render an eye as they render any camera.

Toe-in (``mode="toe-in"``) instead turns both eyes' symmetric frusta to converge on a point
straight ahead. It is kept to show why it is wrong: the two image planes are no longer
parallel, so a point off the centre lands at different heights in the two eyes (vertical
parallax, :func:`vertical_parallax`), which the eyes cannot fuse comfortably.

For ordinary screens: :func:`anaglyph` (red / cyan, Dubois's least-squares matrices) and
:func:`free_viewing` (parallel or cross-eyed pairs).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from durer.errors import RenderError
from durer.math.camera import look_at
from durer.render import distortion as dist
from durer.render.framebuffer import Framebuffer
from durer.render.pipeline import work_buffer
from durer.render.raster import render_raster
from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.hmd import EYES, HMD
from durer.scene.render_scene import RenderScene

__all__ = [
    "StereoFrame",
    "stereo_cameras",
    "render_stereo",
    "vertical_parallax",
    "project_pixels",
    "anaglyph",
    "free_viewing",
    "STEREO_MODES",
    "DUBOIS_LEFT",
    "DUBOIS_RIGHT",
]

STEREO_MODES = ("off-axis", "toe-in", "screen")
_METHODS = ("fragment", "vertex")


class StereoFrame(Framebuffer):
    """The composed screen image (``color``, ``alpha``: the whole display) and each eye's own.

    left, right : the eyes' Framebuffers (colour, depth, mask, ... of the eye images, which may
        be larger than their half of the screen, see ``regions``); cameras : {eye: Camera};
    regions : {eye: (x0, y0, x1, y1)} screen pixels each eye image covers; hmd; distorted.
    """

    def __init__(self, color, alpha, eyes, cameras, regions, hmd, distorted, transparent_background=False):
        lazy = {"alpha": alpha} if callable(alpha) else None
        super().__init__(color, None if lazy else alpha, transparent_background=transparent_background, lazy=lazy)
        self.left, self.right = eyes["left"], eyes["right"]
        self.cameras = cameras
        self.regions = regions
        self.hmd = hmd
        self.distorted = distorted

    def eye(self, name: str) -> Framebuffer:
        if name not in EYES:
            raise RenderError(f"eye must be 'left' or 'right', got {name!r}")
        return self.left if name == "left" else self.right

    def __repr__(self) -> str:
        kind = "pre-distorted" if self.distorted else "undistorted"
        return f"<StereoFrame {self.width}x{self.height} side by side, {kind}>"


def _head_matrix(head):
    if head is None:
        return np.eye(4), None
    if isinstance(head, Camera):
        return head.view_from_world, head
    m = np.asarray(head, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise RenderError(f"head must be a Camera or a finite (4, 4) head_from_world matrix, got {m.shape}")
    return m, None


def stereo_cameras(
    hmd: HMD, head=None, *, mode="off-axis", near=None, far=None, regions=None, convergence=None
) -> dict:
    """{eye: Camera} for both eyes of ``hmd`` with the head at ``head``.

    head : a Camera (its placement is the head's; its near and far are the default) or a (4, 4)
        head_from_world view matrix; None: the head at the origin looking down -Z.
    mode : "off-axis" (parallel axes, the frusta of HMD.frustum_bounds); "toe-in" (each eye's
        symmetric frustum of the same size turned to look at a point ``convergence`` scene
        units straight ahead, by default the virtual image's distance); or "screen", for
        ordinary screens (anaglyphs, free viewing): parallel axes and frusta of the same size
        through one shared window at the convergence distance, so points there have no parallax.
    regions : {eye: screen-pixel rectangle each image covers} (default: the viewports).
    """
    if mode not in STEREO_MODES:
        raise RenderError(f"stereo mode must be one of {', '.join(STEREO_MODES)}, got {mode!r}")
    head_from_world, cam = _head_matrix(head)
    near = float(near if near is not None else (cam.near if cam is not None else 0.01))
    far = float(far if far is not None else (cam.far if cam is not None else 100.0))
    out = {}
    for eye in EYES:
        region = None if regions is None else regions[eye]
        if mode == "off-axis":
            out[eye] = hmd.eye_camera(eye, head_from_world, near, far, region)
            continue
        left, right, bottom, top = hmd.frustum_bounds(eye, near, region)
        half_w, half_h = 0.5 * (right - left), 0.5 * (top - bottom)
        d = (hmd.eye_to_image * 1e-3 / hmd.meters_per_unit) if convergence is None else float(convergence)
        if not d > 0:
            raise RenderError(f"convergence distance must be > 0, got {convergence!r}")
        if mode == "screen":  # the window [-half_w, half_w] (at the near plane) seen from the eye
            shift = hmd.eye_offset(eye) * near / d
            out[eye] = Camera(
                hmd.view_from_head(eye) @ head_from_world,
                kind="frustum",
                left=-half_w - shift,
                right=half_w - shift,
                bottom=-half_h,
                top=half_h,
                near=near,
                far=far,
                name=f"{eye} eye (screen)",
            )
            continue
        eye_pos = np.array([hmd.eye_offset(eye), 0.0, 0.0])
        view_from_head = look_at(eye_pos, np.array([0.0, 0.0, -d]), np.array([0.0, 1.0, 0.0]))
        out[eye] = Camera(
            view_from_head @ head_from_world,
            kind="frustum",
            left=-half_w,
            right=half_w,
            bottom=-half_h,
            top=half_h,
            near=near,
            far=far,
            name=f"{eye} eye (toe-in)",
        )
    return out


def project_pixels(points, camera: Camera, width: int, height: int) -> np.ndarray:
    """(n, 2) pixel coordinates (x right, y down, pixel centres at k + 0.5) of world points."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = np.c_[p, np.ones(len(p))] @ camera.clip_from_world(width / height).T
    ndc = clip[:, :2] / clip[:, 3:4]
    return np.stack([(ndc[:, 0] + 1.0) * 0.5 * width, (1.0 - ndc[:, 1]) * 0.5 * height], axis=1)


def vertical_parallax(points, left: Camera, right: Camera, width: int, height: int) -> np.ndarray:
    """(n,) vertical parallax in pixels, y_left - y_right, of world points in two eye images
    of ``width`` x ``height``: zero everywhere for off-axis stereo, not for toe-in."""
    return project_pixels(points, left, width, height)[:, 1] - project_pixels(points, right, width, height)[:, 1]


def render_stereo(
    scene,
    hmd: HMD,
    renderer: str = "raster",
    head=None,
    *,
    mode: str = "off-axis",
    distortion: bool = True,
    chromatic=None,
    method=None,
    mesh_size=None,
    eye_buffer_scale=None,
    near=None,
    far=None,
    border=None,
    settings=None,
    lights=None,
    **options,
) -> StereoFrame:
    """Render both eyes and compose the display's side-by-side image.

    scene : a RenderScene, or a scene graph (flattened for each eye's camera). lights : None
        keeps the scene's, a list replaces them (the same for both eyes).
    renderer : "raster" or "raytrace"; ``settings``/``options`` are its settings (width and
        height come from the HMD and are refused here).
    distortion : pre-distort for the lenses (with ``chromatic`` aberration correction, default
        True), by ``method`` "fragment" (a per-pixel warp, the default) or "vertex" (a
        mesh_size x mesh_size distortion mesh drawn by the rasterizer, default 40), with
        ``border`` (linear RGB, default black) outside the lenses; False composes the eye images
        as they are (and refuses those four options, which would have no effect).
    eye_buffer_scale : None renders each eye image just large enough for the warp (see
        :func:`durer.render.distortion.eye_buffer_region`), or the viewport scaled by this.
    """
    if not isinstance(hmd, HMD):
        raise RenderError(f"render_stereo needs an HMD, got {type(hmd).__name__}")
    if renderer not in ("raster", "raytrace"):
        raise RenderError(f"renderer must be 'raster' or 'raytrace', got {renderer!r}")
    lens_options = {"chromatic": chromatic, "method": method, "mesh_size": mesh_size, "border": border}
    if not distortion:
        given = [k for k, v in lens_options.items() if v is not None]
        if given:
            raise RenderError(
                f"{', '.join(given)} {'has' if len(given) == 1 else 'have'} no effect without "
                f"lens distortion correction (distortion=False)"
            )
    chromatic = True if chromatic is None else bool(chromatic)
    method = "fragment" if method is None else method
    border = (0.0, 0.0, 0.0) if border is None else border
    if method not in _METHODS:
        raise RenderError(f"distortion method must be one of {', '.join(_METHODS)}, got {method!r}")
    if mesh_size is not None and method != "vertex":
        raise RenderError("mesh_size is the per-vertex correction's: give method='vertex' with it")
    mesh_size = 40 if mesh_size is None else mesh_size
    for key in ("width", "height"):
        if key in options:
            raise RenderError(
                f"{key} of a stereo frame comes from the HMD's resolution "
                f"({hmd.resolution[0]}x{hmd.resolution[1]}); change hmd.resolution"
            )
    if not isinstance(scene, (RenderScene, Scene)):
        raise RenderError(f"render_stereo needs a RenderScene or a Scene, got {type(scene).__name__}")
    regions = {e: dist.eye_buffer_region(hmd, e, distortion, eye_buffer_scale) for e in EYES}
    cameras = stereo_cameras(hmd, head, mode=mode, near=near, far=far, regions=regions)
    eyes = {}
    for e in EYES:
        x0, y0, x1, y1 = regions[e]
        eyes[e] = _render_eye(scene, cameras[e], renderer, x1 - x0, y1 - y0, settings, options, lights)
    transparent = bool(getattr(eyes["left"], "transparent_background", False))
    W, H = hmd.resolution
    if distortion:
        sources = {e: (eyes[e].color, eyes[e].alpha, regions[e]) for e in EYES}
        if method == "fragment":
            background = options.get("background", getattr(settings, "background", (0.0, 0.0, 0.0)))
            content = {e: dist.content_blocks(eyes[e], background) for e in EYES}
            out = (work_buffer("stereo_color", (H, W, 3), np.float32), None)
            rgb, _ = dist.predistort(sources, hmd, border, chromatic, out=out, alpha=False, content=content)
            alpha = lambda: dist.predistort_alpha(sources, hmd, content)  # noqa: E731  (when read)
        else:
            rgb, alpha = dist.predistort_mesh(
                sources, hmd, mesh_size, border, chromatic, threads=options.get("threads")
            )
    else:
        rgb = work_buffer("stereo_color", (H, W, 3), np.float32)
        alpha = work_buffer("stereo_alpha", (H, W), np.float32)
        for e in EYES:
            x, y, w, h = hmd.viewport(e)
            x0, y0, _, _ = regions[e]
            ox, oy = x - x0, y - y0  # the viewport within the eye image (scale >= 1)
            rgb[y : y + h, x : x + w] = eyes[e].color[oy : oy + h, ox : ox + w]
            alpha[y : y + h, x : x + w] = eyes[e].alpha[oy : oy + h, ox : ox + w]
    return StereoFrame(rgb, alpha, eyes, cameras, regions, hmd, bool(distortion), transparent)


def _render_eye(scene, camera, renderer, width, height, settings, options, lights=None):
    flat = flatten(scene, camera, width, height) if isinstance(scene, Scene) else scene
    if lights is not None:
        flat = dataclasses.replace(flat, lights=tuple(lights), _cache={})
    if renderer == "raytrace":
        from durer.render.raytrace import render_raytrace

        return render_raytrace(flat, camera, settings, width=width, height=height, **options)
    return render_raster(flat, camera, settings, width=width, height=height, **options)


#: Dubois's least-squares red / cyan anaglyph matrices (applied to linear RGB, left and right
#: eye; each output colour = DUBOIS_LEFT @ left + DUBOIS_RIGHT @ right, clipped to [0, 1]).
DUBOIS_LEFT = np.array([[0.456, 0.500, 0.176], [-0.040, -0.038, -0.016], [-0.015, -0.021, -0.005]])
DUBOIS_RIGHT = np.array([[-0.043, -0.088, -0.002], [0.378, 0.734, -0.018], [-0.072, -0.113, 1.226]])


def _pair(frame_or_left, right=None):
    if right is None:
        if not isinstance(frame_or_left, StereoFrame):
            raise RenderError("give a StereoFrame, or the left and right images")
        if frame_or_left.distorted:
            raise RenderError(
                "anaglyphs and free-viewing pairs are for ordinary screens: render "
                "the stereo frame with distortion=False"
            )
        l_, r_ = (np.asarray(f.color) for f in (frame_or_left.left, frame_or_left.right))
    else:
        l_, r_ = np.asarray(frame_or_left, np.float32), np.asarray(right, np.float32)
    if l_.shape != r_.shape or l_.ndim != 3 or l_.shape[2] != 3:
        raise RenderError(f"the two eye images must be (h, w, 3) of one size, got {l_.shape} and {r_.shape}")
    return l_, r_


def anaglyph(frame_or_left, right=None) -> np.ndarray:
    """Red / cyan anaglyph (h, w, 3) float32 linear RGB of two eye images, by Dubois's
    least-squares projection: left eye in red, right eye in cyan."""
    left, right = _pair(frame_or_left, right)
    out = left @ DUBOIS_LEFT.T.astype(np.float32) + right @ DUBOIS_RIGHT.T.astype(np.float32)
    return np.clip(out, 0.0, 1.0).astype(np.float32)


def free_viewing(frame_or_left, right=None, cross: bool = False, gap: int = 0) -> np.ndarray:
    """A free-viewing pair (h, 2 w + gap, 3): parallel (the left eye's image on the left) or,
    with ``cross``, cross-eyed (the images swapped)."""
    left, right = _pair(frame_or_left, right)
    if not (isinstance(gap, (int, np.integer)) and gap >= 0):
        raise RenderError(f"gap must be a non-negative number of pixels, got {gap!r}")
    a, b = (right, left) if cross else (left, right)
    h = a.shape[0]
    return np.concatenate([a, np.zeros((h, int(gap), 3), np.float32), b], axis=1)

"""Lens-distortion correction for head-mounted displays: pre-distortion and its preview.

A magnifier lens shows a screen point at tan-angle t (distance from the lens centre on the
screen over the lens-to-screen distance d') at ``distort(t) = t (1 + k1 |t|^2 + k2 |t|^4)``,
times a per-channel scale s_c for chromatic aberration (see :mod:`durer.scene.hmd`). With
k1, k2 > 0 that is a pincushion: straight lines bow outwards. The correction draws each eye's
image pre-distorted by the inverse, barrel mapping, so that the lens puts every pixel back
where the eye image had it. Two implementations, as the lectures give them:

- per fragment (:func:`predistort`): every screen pixel p looks its colour up in the eye image
  at ``distort(t_p) s_c`` (bilinear, a numba kernel, :func:`durer.kernels.warp.radial_warp`);
- per vertex (:func:`predistort_mesh`): a distortion mesh of n x n vertices over the lens disc,
  each vertex carrying the same mapping as its texture coordinate, drawn by durer's own
  rasterizer with the eye image as an unlit, bilinearly filtered texture; the mapping is exact
  at the vertices and linear in between.

Screen pixels outside the lens circle (:attr:`HMD.lens_radius_screen`) get the border colour.
:func:`preview_lens` applies the lens itself, what the eye sees: the pre-distorted screen
comes out undistorted again. The eye image is rendered larger than its half of the screen
(:func:`eye_buffer_region`), because the warp reads beyond the half-screen's edges.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from durer.errors import RenderError
from durer.geometry.mesh import TriangleMesh
from durer.kernels import get_num_threads
from durer.kernels import warp as kw
from durer.math.color import srgb_from_linear
from durer.math.transform import translate
from durer.render.framebuffer import Framebuffer
from durer.render.raster import render_raster
from durer.scene.camera import Camera
from durer.scene.hmd import EYES, HMD
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

__all__ = [
    "distort",
    "undistort",
    "eye_buffer_region",
    "predistort",
    "predistort_mesh",
    "distortion_mesh",
    "preview_lens",
    "content_blocks",
    "predistort_alpha",
    "BLOCK",
]


def _points(t):
    a = np.asarray(t, dtype=np.float64)
    if a.ndim == 0 or a.shape[-1] != 2:
        raise RenderError(f"points must have shape (..., 2), got {a.shape}")
    return a


def distort(t, k1, k2):
    """Where the lens shows points: t (1 + k1 |t|^2 + k2 |t|^4), t (..., 2) in tan-angle units."""
    t = _points(t)
    r2 = np.sum(t * t, axis=-1, keepdims=True)
    return t * (1.0 + r2 * (k1 + k2 * r2))


def undistort(t, k1, k2):
    """The inverse of :func:`distort` (Newton's method per point, to double precision).

    The mapping must increase over the radii involved (HMD checks that over its lens).
    """
    t = _points(t)
    rho = np.sqrt(np.sum(t * t, axis=-1)).reshape(-1)
    r = np.empty_like(rho)
    kw.inverse_radii(np.ascontiguousarray(rho), float(k1), float(k2), r)
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(rho > 0, r / rho, 1.0)
    return t * f.reshape(t.shape[:-1] + (1,))


def _lens_pixels(hmd: HMD, eye: str):
    """Lens centre (px), tan units per pixel (x, y), lens radius in px (x, y)."""
    cx, cy = hmd.lens_center(eye)
    px, py = hmd.pixels_per_mm
    dp = hmd.lens_to_screen
    r = hmd.lens_radius_screen
    return (cx, cy), (1.0 / (px * dp), 1.0 / (py * dp)), (r * px, r * py)


@functools.lru_cache(maxsize=64)
def eye_buffer_region(hmd: HMD, eye: str, distortion: bool = True, scale=None) -> tuple:
    """(x0, y0, x1, y1), whole screen pixels, of the area an eye image must cover.

    Without distortion, the eye's viewport. With it, by default the smallest pixel rectangle
    that holds every point the pre-distortion reads (the distorted lens disc within the
    viewport, for every colour channel's scale) plus a pixel of margin; for the viewmaster that
    is 1109 x 1110 pixels for a 960 x 1080 half-screen. ``scale`` instead enlarges the viewport
    about the lens centre by that factor (the classic "eye buffer scale"). Kept per HMD (they
    are immutable).
    """
    vx, vy, vw, vh = hmd.viewport(eye)
    if not distortion and scale is None:
        return (vx, vy, vx + vw, vy + vh)
    (cx, cy), (ax, ay), (rx, ry) = _lens_pixels(hmd, eye)
    if scale is not None:
        s = float(scale)
        if not (math.isfinite(s) and 1.0 <= s <= 4.0):
            raise RenderError(f"eye buffer scale must be between 1 and 4, got {scale!r}")
        return (
            math.floor(cx + s * (vx - cx)),
            math.floor(cy + s * (vy - cy)),
            math.ceil(cx + s * (vx + vw - cx)),
            math.ceil(cy + s * (vy + vh - cy)),
        )
    # the disc's boundary held inside the viewport: the boundary of disc and viewport together
    a = np.linspace(0.0, 2.0 * np.pi, 4096, endpoint=False)
    x = np.clip(cx + rx * np.cos(a), vx, vx + vw)
    y = np.clip(cy + ry * np.sin(a), vy, vy + vh)
    t = np.stack([(x - cx) * ax, (y - cy) * ay], axis=1)
    d = distort(t, hmd.k1, hmd.k2) * max(hmd.chromatic)
    sx, sy = cx + d[:, 0] / ax, cy + d[:, 1] / ay
    return (
        min(vx, math.floor(sx.min()) - 1),
        min(vy, math.floor(sy.min()) - 1),
        max(vx + vw, math.ceil(sx.max()) + 1),
        max(vy + vh, math.ceil(sy.max()) + 1),
    )


def _params(hmd, eye, origin, chromatic=True):
    (cx, cy), (ax, ay), _ = _lens_pixels(hmd, eye)
    p = np.zeros(kw.W_SIZE, np.float64)
    p[kw.W_CX], p[kw.W_CY], p[kw.W_AX], p[kw.W_AY] = cx, cy, ax, ay
    p[kw.W_K1], p[kw.W_K2] = hmd.k1, hmd.k2
    p[kw.W_SR : kw.W_SB + 1] = hmd.chromatic if chromatic else (1.0, 1.0, 1.0)
    p[kw.W_R2] = hmd.lens_radius_tan**2
    p[kw.W_BX], p[kw.W_BY] = origin
    return p


def _border(border):
    b = np.asarray(border, dtype=np.float64)
    if b.shape != (3,) or not np.all(np.isfinite(b)):
        raise RenderError(f"border must be 3 numbers (linear RGB), got {border!r}")
    return b


def _eye_source(hmd, eye, image):
    """(rgb (h, w, 3) float32, alpha (h, w) float32, (x0, y0)) of an eye image given as
    (rgb, alpha, region) or (rgb, region)."""
    if not isinstance(image, (tuple, list)) or len(image) not in (2, 3):
        raise RenderError(f"the {eye} eye image must be (rgb, alpha, region) or (rgb, region)")
    rgb, region = np.asarray(image[0]), image[-1]
    alpha = np.asarray(image[1]) if len(image) == 3 else np.ones(rgb.shape[:2], np.float32)
    x0, y0, x1, y1 = (int(v) for v in region)
    if rgb.shape != (y1 - y0, x1 - x0, 3) or alpha.shape != rgb.shape[:2]:
        raise RenderError(
            f"the {eye} eye image has shape {rgb.shape}, but its region {tuple(region)} is {x1 - x0} x {y1 - y0} pixels"
        )
    return (
        np.ascontiguousarray(rgb, dtype=np.float32),
        np.ascontiguousarray(alpha, dtype=np.float32),
        (float(x0), float(y0)),
    )


_NO_BLOCKS = np.ones((1, 1), np.uint8)
BLOCK = 8  # source pixels a side of the squares empty-space skipping tests (6 % faster than 16 on STEREO)


def content_blocks(image, fill=None, block: int = BLOCK):
    """(blocks (nby, nbx) uint8, block, fill (3,) float32, exact): which block x block squares
    of an eye image hold anything but the plain colour ``fill``, for the warp's empty-space
    skipping; ``exact`` when they are known from the covered pixels (so the unmarked squares
    have alpha 0 too).

    image : a Framebuffer (a rasterized one knows its covered pixels: nothing is read) or an
    (h, w, 3) float32 array, with ``fill`` its background colour (each pixel is compared).
    """
    if isinstance(image, Framebuffer):
        h, w = image.height, image.width
        shape = ((h + block - 1) // block, (w + block - 1) // block)
        known = image.covered_pixels()
        if known is not None:
            blocks = np.zeros(shape, np.uint8)
            kw.mark_blocks(known[0], w, block, blocks)
            return blocks, block, np.asarray(known[1], np.float32)[:3], True
        image = image.color
    rgb = np.ascontiguousarray(image, dtype=np.float32)
    if fill is None:
        raise RenderError("content_blocks of an array needs its background colour (fill)")
    h, w = rgb.shape[:2]
    blocks = np.empty(((h + block - 1) // block, (w + block - 1) // block), np.uint8)
    fill = np.asarray(fill, np.float32)
    kw.differing_blocks(rgb.reshape(-1), w, h, 3, fill, block, blocks)
    return blocks, block, fill, False


def _warp(
    src, alpha, ws, hs, out_rgb, out_alpha, hmd, eye, origin, border, chromatic, inverse, content=None, prefilled=0
):
    """The radial_warp jobs (argument tuples, less the tile range) that fill one eye's
    viewport of the output, colour and (when asked) coverage."""
    x, y, w, h = hmd.viewport(eye)
    W = hmd.resolution[0]
    p = _params(hmd, eye, origin, chromatic)
    scales = p[kw.W_SR : kw.W_SB + 1].copy()
    blocks, block, fill = content[:3] if content is not None else (_NO_BLOCKS, 1, np.zeros(3, np.float32))
    border = np.asarray(border, np.float64)
    jobs = []
    if out_rgb is not None:
        jobs.append(
            (
                src.reshape(-1),
                ws,
                hs,
                out_rgb.reshape(-1),
                W,
                3,
                x,
                y,
                w,
                h,
                p,
                scales,
                border,
                inverse,
                blocks,
                block,
                fill,
                prefilled,
            )
        )
    if out_alpha is not None:  # coverage follows the green channel; 0 outside, prefilled
        known = content is not None and content[3]  # uncovered pixels have alpha 0 exactly
        jobs.append(
            (
                alpha.reshape(-1),
                ws,
                hs,
                out_alpha.reshape(-1),
                W,
                1,
                x,
                y,
                w,
                h,
                p,
                scales[1:2].copy(),
                np.zeros(1),
                inverse,
                blocks if known else _NO_BLOCKS,
                block if known else 1,
                np.zeros(1, np.float32),
                1,
            )
        )
    return jobs


def _run(jobs):
    """Run radial_warp jobs on durer's threads, each job's tiles dealt out like cards (every
    n-th tile to one thread) so that the threads are even however the scene's content lies."""
    n = max(1, get_num_threads())
    for args in jobs:
        if n == 1:
            kw.radial_warp(*args, 0, kw.tile_count(args[8], args[9]), 1)
        else:
            kw.radial_warp_parallel(*args, n)


def _prefill(rgb, alpha, border) -> int:
    """Alpha 0 everywhere, and the border colour where numpy can write it as a memset (one
    value in every channel), which is much faster than a kernel's stores; 1 if it did."""
    if alpha is not None:
        alpha.fill(0.0)
    if rgb is not None and border[0] == border[1] == border[2]:
        rgb.reshape(-1).fill(border[0])
        return 1
    return 0


def _outputs(H, W, out, alpha):
    if out is None:
        return np.empty((H, W, 3), np.float32), (np.empty((H, W), np.float32) if alpha else None)
    rgb_out, alpha_out = out
    good = [o for o in (rgb_out, alpha_out) if o is not None]
    if (
        rgb_out.shape != (H, W, 3)
        or (alpha_out is not None and alpha_out.shape != (H, W))
        or not all(o.dtype == np.float32 and o.flags.c_contiguous for o in good)
    ):
        raise RenderError(f"the output must be contiguous float32 ({H}, {W}, 3) and ({H}, {W}) arrays")
    return rgb_out, alpha_out


def predistort(
    eyes: dict, hmd: HMD, border=(0.0, 0.0, 0.0), chromatic: bool = True, out=None, alpha: bool = True, content=None
):
    """Per-fragment correction: the whole screen image from both eyes' images.

    eyes : {"left": (rgb, alpha, region), "right": ...}, region the (x0, y0, x1, y1) screen
        pixels the eye image covers (see :func:`eye_buffer_region`), rgb linear float.
    chromatic : also correct the lens's chromatic aberration (per-channel scales).
    out : optional (rgb (H, W, 3), alpha (H, W) or None) float32 arrays to fill.
    alpha : also warp the coverage (False: the alpha returned is None).
    content : optional {eye: content_blocks(...)}: squares of the eye images known to be one
        plain colour, which the warp fills without sampling (the same image, faster).
    Returns (rgb, alpha) of the screen, (H, W) = the HMD's resolution, alpha 0 outside the lens.
    """
    W, H = hmd.resolution
    rgb_out, alpha_out = _outputs(H, W, out, alpha)
    if not alpha:
        alpha_out = None
    b = _border(border)
    prefilled = _prefill(rgb_out, alpha_out, b)
    jobs = []
    for eye in EYES:
        src, a, origin = _eye_source(hmd, eye, eyes[eye])
        jobs += _warp(
            src,
            a,
            src.shape[1],
            src.shape[0],
            rgb_out,
            alpha_out,
            hmd,
            eye,
            origin,
            b,
            chromatic,
            0,
            None if content is None else content[eye],
            prefilled,
        )
    _run(jobs)
    return rgb_out, alpha_out


def predistort_alpha(eyes: dict, hmd: HMD, content=None) -> np.ndarray:
    """The coverage (H, W) float32 that :func:`predistort` gives with its colour: each eye's
    alpha through the green channel's mapping, 0 outside the lens."""
    W, H = hmd.resolution
    out = np.empty((H, W), np.float32)
    _prefill(None, out, None)
    zero = np.zeros(3)
    jobs = []
    for eye in EYES:
        src, a, origin = _eye_source(hmd, eye, eyes[eye])
        jobs += _warp(
            src,
            a,
            src.shape[1],
            src.shape[0],
            None,
            out,
            hmd,
            eye,
            origin,
            zero,
            True,
            0,
            None if content is None else content[eye],
        )
    _run(jobs)
    return out


def preview_lens(rgb, alpha, hmd: HMD, border=(0.0, 0.0, 0.0), chromatic: bool = True):
    """What each eye sees of a screen image through the lens (the lens's own forward
    distortion and per-channel scale), as an image of the screen's size: the eye's view of its
    viewport. A pre-distorted image comes out undistorted."""
    W, H = hmd.resolution
    src = np.ascontiguousarray(rgb, dtype=np.float32)
    a = np.ascontiguousarray(alpha, dtype=np.float32)
    if src.shape != (H, W, 3) or a.shape != (H, W):
        raise RenderError(f"the screen image must be ({H}, {W}, 3) with ({H}, {W}) alpha, got {src.shape}")
    b = _border(border)
    out_rgb, out_alpha = _outputs(H, W, None, True)
    prefilled = _prefill(out_rgb, out_alpha, b)
    jobs = []
    for eye in EYES:
        jobs += _warp(src, a, W, H, out_rgb, out_alpha, hmd, eye, (0.0, 0.0), b, chromatic, 1, None, prefilled)
    _run(jobs)
    return out_rgb, out_alpha


def distortion_mesh(hmd: HMD, eye: str, n: int = 40, region=None, channel_scale: float = 1.0):
    """The per-vertex distortion mesh of one eye: n x n vertices over the lens disc.

    A square grid is mapped onto the disc (x sqrt(1 - y^2 / 2), y sqrt(1 - x^2 / 2)), so its
    boundary vertices lie on the lens circle. Returns (screen (n*n, 2) pixel positions, uv
    (n*n, 2) texture coordinates in the eye image covering ``region`` (u right, v up, 0..1 over
    the region), faces (2 (n-1)^2, 3) int32, counter-clockwise as seen on the screen, y up).
    """
    if not (isinstance(n, (int, np.integer)) and 2 <= n <= 1024):
        raise RenderError(f"the distortion mesh needs 2 to 1024 vertices a side, got {n!r}")
    (cx, cy), (ax, ay), (rx, ry) = _lens_pixels(hmd, eye)
    x0, y0, x1, y1 = region if region is not None else eye_buffer_region(hmd, eye)
    g = np.linspace(-1.0, 1.0, n)
    u, v = np.meshgrid(g, g)  # v down the screen
    du = u * np.sqrt(1.0 - 0.5 * v * v)
    dv = v * np.sqrt(1.0 - 0.5 * u * u)
    screen = np.stack([cx + rx * du, cy + ry * dv], axis=-1).reshape(-1, 2)
    t = np.stack([(screen[:, 0] - cx) * ax, (screen[:, 1] - cy) * ay], axis=1)
    d = distort(t, hmd.k1, hmd.k2) * channel_scale
    sx, sy = cx + d[:, 0] / ax, cy + d[:, 1] / ay
    uv = np.stack([(sx - x0) / (x1 - x0), 1.0 - (sy - y0) / (y1 - y0)], axis=1)
    i = np.arange(n - 1)
    a = (i[:, None] * n + i[None, :]).reshape(-1)  # top-left corner of each cell
    b, c, d4 = a + 1, a + n, a + n + 1
    # on the screen y runs down, so (a, c, b) is counter-clockwise once y is flipped up
    faces = np.concatenate([np.stack([a, c, b], 1), np.stack([b, c, d4], 1)]).astype(np.int32)
    return screen, uv, faces


def predistort_mesh(eyes: dict, hmd: HMD, n: int = 40, border=(0.0, 0.0, 0.0), chromatic: bool = True, threads=None):
    """Per-vertex correction: each eye's distortion mesh drawn by the rasterizer with the eye
    image as its texture (one draw per colour channel when the channel scales differ: the
    channels' meshes sit side by side in one scene, each seen by a camera of its own).
    Returns (rgb, alpha) of the screen, as :func:`predistort`."""
    W, H = hmd.resolution
    b = _border(border)
    rgb_out = np.empty((H, W, 3), np.float32)
    alpha_out = np.empty((H, W), np.float32)
    scales = hmd.chromatic if chromatic else (1.0, 1.0, 1.0)
    passes = [(scales[1], (0, 1, 2))] if len(set(scales)) == 1 else [(s, (c,)) for c, s in enumerate(scales)]
    for eye in EYES:
        src, _, (ox, oy) = _eye_source(hmd, eye, eyes[eye])
        region = (ox, oy, ox + src.shape[1], oy + src.shape[0])
        # the rasterizer decodes colour textures from sRGB: hand it the encoded image
        material = Material(
            color=(1.0, 1.0, 1.0), shading="unlit", texture=srgb_from_linear(src), filter="bilinear", wrap="clamp"
        )
        vx, vy, vw, vh = hmd.viewport(eye)
        shift = 2.0 * W  # each channel's mesh this far right of the last, out of the others' view
        instances = []
        for k, (s, _) in enumerate(passes):
            screen, uv, faces = distortion_mesh(hmd, eye, n, region, s)
            pos = np.column_stack([screen[:, 0] + k * shift, -screen[:, 1], np.zeros(len(screen))])
            instances.append(Instance(TriangleMesh(pos, faces, uvs=uv), material))
        scene = RenderScene.from_instances(instances, lights=[])
        for k, (_, channels) in enumerate(passes):
            camera = Camera(
                translate((0.0, 0.0, -1.0)),
                kind="orthographic",
                left=vx + k * shift,
                right=vx + vw + k * shift,
                bottom=-(vy + vh),
                top=-vy,
                near=0.5,
                far=1.5,
            )
            fb = render_raster(
                scene, camera, width=vw, height=vh, background=tuple(b), cull="none", aovs=(), threads=threads
            )
            for c in channels:
                rgb_out[vy : vy + vh, vx : vx + vw, c] = fb.color[:, :, c]
            if 1 in channels:
                alpha_out[vy : vy + vh, vx : vx + vw] = fb.alpha
    return rgb_out, alpha_out

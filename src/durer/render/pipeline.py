"""The rasterization pipeline, stage by stage: thin public wrappers over durer.kernels.

Each stage validates its input, converts dtypes once, allocates its outputs and calls a kernel:

1. ``vertex_processing``: world positions to clip coordinates (OpenGL's: NDC in [-1, 1]^3);
2. ``clip_triangles``: Sutherland-Hodgman in homogeneous clip space;
3. ``window_transform``: perspective division and viewport: x in [0, W) rightward, y in
   [0, H) downward (row 0 is the top), z in [0, 1], and 1/w for perspective correction;
4. ``signed_area`` / ``cull_mask``: back-face culling from the signed area in window space;
5. ``rasterize_visibility``: edge functions, top-left rule, depth test -> item id and depth
   per pixel (:mod:`durer.kernels.raster` states the fill rule exactly);
6. ``resolve``: the visibility buffer to :class:`Fragments` for the shading kernels.

``rasterize`` runs 1-6 (the kernels fuse 1-4 so each array is read once) and
``rasterize_fragments`` keeps every fragment that passes the depth test, for blending.
Front faces are counter-clockwise in NDC (OpenGL's GL_CCW); window y points down, so a front
face has negative signed area in window coordinates.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from durer.config import MAX_PIXELS, MAX_SIDE
from durer.errors import RenderError
from durer.kernels import get_num_threads
from durer.kernels import lines as klines
from durer.kernels import raster as kraster
from durer.kernels import raster_bin as kbin
from durer.kernels import raster_setup as ksetup
from durer.kernels import resolve as kresolve
from durer.kernels import vertex as kvertex
from durer.render.settings import CULL_MODES

__all__ = [
    "Fragments",
    "ClippedTriangles",
    "VisibilityBuffer",
    "vertex_processing",
    "clip_triangles",
    "window_transform",
    "signed_area",
    "cull_mask",
    "rasterize_visibility",
    "resolve",
    "rasterize",
    "rasterize_fragments",
    "painter_order",
    "mesh_edges",
    "draw_edges",
    "draw_mesh_edges",
    "draw_lines",
    "draw_points",
    "work_buffer",
    "CULL_MODES",
    "DEPTH_COMPARES",
    "LINE_DEPTH_BIAS",
]

DEPTH_COMPARES = kraster.COMPARES
STRIP_ROWS = 32  # rows per screen strip: small enough to balance threads, large enough to bin cheaply


@dataclass
class Fragments:
    """Resolved fragments, the rasterizer's output to fragment processing.

    pixel : (F,) int64 flat pixel index row * W + column.
    face : (F,) int32 index of the face (row of the input ``faces``) the fragment belongs to.
    bary : (F, 3) float32 perspective-correct barycentrics w.r.t. that face's three corners.
    depth : (F,) float32 window depth in [0, 1].
    dbdx, dbdy : (F, 3) float32 derivatives of bary per one-pixel step in +x (column) and +y
        (row, downward), or None when not asked for.
    """

    pixel: np.ndarray
    face: np.ndarray
    bary: np.ndarray
    depth: np.ndarray
    dbdx: np.ndarray | None = None
    dbdy: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.pixel)


@dataclass
class ClippedTriangles:
    """The result of clipping: which faces pass as they are, and the pieces of the others.

    status : (M,) int8 per face: OUTSIDE (0, rejected), INSIDE (1, drawn unchanged, not
        copied) or CLIPPED (2, replaced by its pieces).
    clip : (P, 3, 4) float64 clip coordinates of the pieces' corners (source winding kept).
    bary : (P, 3, 3) float64 barycentrics of each corner w.r.t. the piece's source face.
    face : (P,) int32 source face of each piece.
    """

    OUTSIDE = 0
    INSIDE = 1
    CLIPPED = 2
    status: np.ndarray
    clip: np.ndarray
    bary: np.ndarray
    face: np.ndarray


@dataclass
class VisibilityBuffer:
    """What rasterization leaves per pixel, before the resolve.

    ids : (H, W) int32 drawn item: a face index (< n_faces), or n_faces + p for piece p of a
        clipped face; -1 where nothing was drawn. depth : (H, W) float32 window depth.
    binned : the window coordinates, faces and pieces the items refer to.
    rows : (H, 3) int64 per row: pixels holding an item, first and last such column.
    The barycentrics are not stored per pixel: ``resolve`` reconstructs them, exactly, for the
    one fragment each pixel keeps (rather than for every fragment that passes on its way).
    """

    ids: np.ndarray
    depth: np.ndarray
    binned: ksetup.Binned
    rows: np.ndarray

    def face_ids(self) -> np.ndarray:
        """(H, W) int32 source face of each pixel, -1 where nothing."""
        n = len(self.binned.faces)
        lut = np.concatenate([np.arange(n), self.binned.pieces.face, [-1]]).astype(np.int32)
        return lut[self.ids]


# --- validation --------------------------------------------------------------------------------


def _points(a, k, name):
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != k:
        raise RenderError(f"{name} must have shape (n, {k}), got {a.shape}")
    return a


def _matrix(m, name="clip_from_world"):
    m = np.ascontiguousarray(m, dtype=np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise RenderError(f"{name} must be a finite (4, 4) matrix, got shape {m.shape}")
    return m


def _faces(faces, n_vertices=None):
    f = np.asarray(faces)
    if f.size == 0:
        return np.zeros((0, 3), np.int32)
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
        raise RenderError(f"faces must be an (m, 3) integer array, got {f.shape} {f.dtype}")
    _fits_int32(f, "face vertex index")
    if n_vertices is not None and (f.min() < 0 or f.max() >= n_vertices):
        raise RenderError(f"face vertex index out of range [0, {n_vertices})")
    return np.ascontiguousarray(f, dtype=np.int32)


def _fits_int32(a, what):
    """Kernels index with int32: wider input is converted, once, after checking that it fits."""
    if a.dtype != np.int32 and a.size and (a.min() < -(2**31) or a.max() >= 2**31):
        raise RenderError(f"{what} out of range of int32")


def _viewport(width, height):
    if int(width) != width or int(height) != height or width < 1 or height < 1:
        raise RenderError(f"image size must be positive integers, got {width} x {height}")
    width, height = int(width), int(height)
    if max(width, height) > MAX_SIDE or width * height > MAX_PIXELS:
        raise RenderError(f"image size {width} x {height} exceeds the limits ({MAX_SIDE} a side, {MAX_PIXELS} pixels)")
    return width, height


def _choice(value, options, name):
    if value not in options:
        raise RenderError(f"{name} must be one of {', '.join(options)}; got {value!r}")
    return options.index(value)


def _order(order):
    if order is None:
        return None
    o = np.asarray(order)
    if o.ndim != 1 or (o.size and not np.issubdtype(o.dtype, np.integer)):
        raise RenderError(f"order must be a 1-D integer array of face indices, got {o.shape} {o.dtype}")
    _fits_int32(o, "order index")
    return np.ascontiguousarray(o, dtype=np.int32)


# --- stages 1-4 ----------------------------------------------------------------------------------


def vertex_processing(positions, clip_from_world) -> np.ndarray:
    """Clip coordinates of world positions.

    positions : (N, 3) float64; clip_from_world : (4, 4) float64. Returns (N, 4) float64.
    """
    clip, bad = ksetup.clip_points(_points(positions, 3, "positions"), _matrix(clip_from_world))
    if bad:
        raise RenderError(f"{bad} positions have non-finite clip coordinates")
    return clip


def window_transform(clip, width, height) -> np.ndarray:
    """Perspective division and viewport transform.

    clip : (N, 4) float64 clip coordinates. Returns (N, 4) float64 rows (x, y, z, 1/w): x, y
    window pixels (y downward) snapped to 1/256 pixel, z in [0, 1] for points between the near
    and far planes. Meaningless for w <= 0 (such points are clipped first).
    """
    width, height = _viewport(width, height)
    win, _, bad = ksetup.window_points(_points(clip, 4, "clip"), np.eye(4), width, height, 1.0, 1.0)
    if bad:
        raise RenderError(f"{bad} clip coordinates are not finite")
    return win


def clip_triangles(clip, faces, *, guard=(1.0, 1.0)) -> ClippedTriangles:
    """Clip triangles against the view volume in homogeneous clip space.

    clip : (N, 4) float64 clip coordinates; faces : (M, 3) int32. guard : (gx, gy) >= 1: the
    x and y planes are |x| <= gx w, |y| <= gy w (1: the viewport's sides; the rasterizer uses
    the guard band of ``kernels.clip.guard_band``); near and far are always exact.
    """
    c = _points(clip, 4, "clip")
    f = _faces(faces, len(c))
    gx, gy = float(guard[0]), float(guard[1])
    if not (gx >= 1.0 and gy >= 1.0):
        raise RenderError(f"guard band must be >= 1 in NDC units, got {guard}")
    _, oc, bad = ksetup.window_points(c, np.eye(4), 2, 2, gx, gy)
    if bad:
        raise RenderError(f"{bad} clip coordinates are not finite")
    o = oc[f]
    union = o[:, 0] | o[:, 1] | o[:, 2]
    status = np.full(len(f), ClippedTriangles.INSIDE, np.int8)
    status[(union & kvertex.CLIP_MASK) != 0] = ClippedTriangles.CLIPPED
    status[(o[:, 0] & o[:, 1] & o[:, 2] & kvertex.REJECT_MASK) != 0] = ClippedTriangles.OUTSIDE
    idx = np.flatnonzero(status == ClippedTriangles.CLIPPED)
    pc, pb, count = ksetup.clip_faces(c[f[idx]], union[idx], gx, gy)
    return ClippedTriangles(status, pc, pb, np.repeat(idx.astype(np.int32), count))


def signed_area(window, faces) -> np.ndarray:
    """Doubled signed area of each face in window space (pixels^2, window y downward).

    window : (N, 4) float64 from window_transform; faces : (M, 3) int32. Returns (M,) float64:
    negative for faces counter-clockwise in NDC (front faces), positive for back faces.
    """
    w = _points(window, 4, "window")
    f = _faces(faces, len(w))
    a, b, c = w[f[:, 0], :2], w[f[:, 1], :2], w[f[:, 2], :2]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])


def cull_mask(window, faces, cull="back") -> np.ndarray:
    """(M,) bool: the faces that survive culling ("back", "front" or "none"); zero area never does."""
    mode = _choice(cull, CULL_MODES, "cull")
    area = signed_area(window, faces)
    keep = area != 0.0
    if mode == kbin.CULL_BACK:
        keep &= area < 0.0
    elif mode == kbin.CULL_FRONT:
        keep &= area > 0.0
    return keep


# --- stages 5-6 ----------------------------------------------------------------------------------


def _bin(positions, faces, clip_from_world, width, height, cull, order, scratch=None) -> ksetup.Binned:
    p = _points(positions, 3, "positions")
    binned, bad_points, bad_faces = ksetup.bin_items(
        p,
        _faces(faces),
        _matrix(clip_from_world),
        _order(order),
        width,
        height,
        _choice(cull, CULL_MODES, "cull"),
        STRIP_ROWS,
        scratch,
    )
    if bad_points:
        raise RenderError(f"{bad_points} positions have non-finite clip coordinates")
    if bad_faces:
        raise RenderError(f"{bad_faces} drawn faces are out of range or refer to a vertex out of range [0, {len(p)})")
    return binned


def _raster(b, cmp_id, mode, depth, ids, rows=None, frag_start=None, frag_count=None, frags=None, clear=1.0):
    z64 = np.zeros(1, np.int64)
    rows = np.zeros((1, 3), np.int64) if rows is None else rows
    pixel, item, fdepth = frags or (z64, np.zeros(1, np.int32), np.zeros(1, np.float32))
    kraster.raster_kernel(
        b.win,
        b.faces,
        b.pieces.win,
        len(b.faces),
        b.bins,
        b.bin_start,
        b.strip_h,
        cmp_id,
        mode,
        get_num_threads(),
        np.float32(clear),
        depth,
        ids,
        rows,
        z64 if frag_start is None else frag_start,
        z64 if frag_count is None else frag_count,
        pixel,
        item,
        fdepth,
    )


def rasterize_visibility(
    positions, faces, clip_from_world, width, height, *, cull="back", depth_compare="less", order=None
) -> VisibilityBuffer:
    """Stages 1-5: the item id and depth of the fragment each pixel keeps.

    positions : (N, 3) float64 world positions; faces : (M, 3) int32; clip_from_world (4, 4).
    cull : "back" (default), "front" or "none". depth_compare : one of DEPTH_COMPARES; the
    depth buffer starts at 0.0 for "greater"/"greater_equal", 1.0 otherwise, and is written
    where the test passes. order : (n,) int face indices to draw, in that order (None: every
    face in index order); with "always" it gives the painter's algorithm (last drawn wins).
    """
    width, height = _viewport(width, height)
    return _visibility(positions, faces, clip_from_world, width, height, cull, depth_compare, order, _scratch())


def _visibility(positions, faces, clip_from_world, width, height, cull, depth_compare, order, scratch):
    cmp_id = _choice(depth_compare, DEPTH_COMPARES, "depth_compare")
    b = _bin(positions, faces, clip_from_world, width, height, cull, order, scratch)
    ids = np.empty((height, width), np.int32) if scratch is None else scratch.take("ids", (height, width), np.int32)
    clear = 0.0 if depth_compare in ("greater", "greater_equal") else 1.0
    # depth and ids are cleared by the kernel; fresh buffers would cost their page faults (2-3 ms
    # at 1920 x 1080), and a work buffer is not reused while the result is alive
    depth = (
        np.empty((height, width), np.float32) if scratch is None else scratch.take("depth", (height, width), np.float32)
    )
    rows = np.empty((height, 3), np.int64)
    _raster(b, cmp_id, kraster.MODE_ZBUFFER, depth, ids, rows, clear=clear)
    return VisibilityBuffer(ids, depth, b, rows)


_local = threading.local()


def _scratch() -> ksetup.Scratch:
    """This thread's work buffers for the rasterization stages.

    Window coordinates, draw lists, item and depth buffers are reused from frame to frame
    (fresh memory would be faulted in anew each time, about 1 ms per frame and buffer at
    1920 x 1080); one still referred to by a result is not reused (see Scratch).
    """
    if not hasattr(_local, "scratch"):
        _local.scratch = ksetup.Scratch()
    return _local.scratch


def work_buffer(name: str, shape, dtype) -> np.ndarray:
    """An uninitialised array from this thread's work buffers (see ``_scratch``): memory that
    earlier frames have faulted in, never one that a kept result still refers to."""
    return _scratch().take(name, shape, dtype)


def resolve(vis: VisibilityBuffer, *, derivatives=False) -> Fragments:
    """Stage 6: the covered pixels of a visibility buffer as Fragments, in row-major pixel order.

    With derivatives, dbdx and dbdy are the analytic screen-space derivatives of bary.
    """
    b = vis.binned
    count = vis.rows[:, 0]
    start = np.cumsum(count) - count
    pixel, depth, face, bary, dbdx, dbdy = ksetup.fragment_arrays(int(count.sum()), derivatives)
    kresolve.resolve_kernel(
        vis.ids,
        vis.depth,
        vis.rows,
        start,
        b.win,
        b.faces,
        b.pieces.win,
        b.pieces.bary,
        b.pieces.face,
        len(b.faces),
        bool(derivatives),
        get_num_threads(),
        pixel,
        depth,
        face,
        bary,
        dbdx,
        dbdy,
    )
    return Fragments(pixel, face, bary, depth, dbdx if derivatives else None, dbdy if derivatives else None)


def rasterize(
    positions,
    faces,
    clip_from_world,
    width,
    height,
    *,
    cull="back",
    depth_compare="less",
    order=None,
    derivatives=False,
):
    """The whole rasterization: (Fragments of the visible surface, depth buffer (H, W) float32).

    Arguments as in rasterize_visibility; with derivatives, the fragments carry dbdx, dbdy.
    """
    width, height = _viewport(width, height)
    vis = _visibility(positions, faces, clip_from_world, width, height, cull, depth_compare, order, _scratch())
    return resolve(vis, derivatives=derivatives), vis.depth


def rasterize_fragments(
    positions,
    faces,
    clip_from_world,
    width,
    height,
    *,
    cull="back",
    depth_buffer,
    depth_compare="less",
    order=None,
    derivatives=False,
) -> Fragments:
    """Every fragment that passes the depth test against depth_buffer (which is not written).

    depth_buffer : (H, W) float32. Fragments of one pixel appear in draw order (back to front
    for blending, with order from painter_order); different pixels' fragments are interleaved.
    """
    width, height = _viewport(width, height)
    cmp_id = _choice(depth_compare, DEPTH_COMPARES, "depth_compare")
    db = np.ascontiguousarray(depth_buffer, dtype=np.float32)
    if db.shape != (height, width):
        raise RenderError(f"depth_buffer must have shape ({height}, {width}), got {db.shape}")
    b = _bin(positions, faces, clip_from_world, width, height, cull, order, _scratch())
    count = np.zeros(len(b.bin_start) - 1, np.int64)
    no_ids = np.zeros((1, 1), np.int32)
    _raster(b, cmp_id, kraster.MODE_COUNT, db, no_ids, frag_count=count)
    n = int(count.sum())
    pixel, depth, face, bary, dbdx, dbdy = ksetup.fragment_arrays(n, derivatives)
    item = np.empty(n, np.int32)
    _raster(b, cmp_id, kraster.MODE_EMIT, db, no_ids, None, np.cumsum(count) - count, count, (pixel, item, depth))
    kresolve.attributes_kernel(
        pixel,
        item,
        width,
        b.win,
        b.faces,
        b.pieces.win,
        b.pieces.bary,
        b.pieces.face,
        len(b.faces),
        bool(derivatives),
        face,
        bary,
        dbdx,
        dbdy,
    )
    return Fragments(pixel, face, bary, depth, dbdx if derivatives else None, dbdy if derivatives else None)


def painter_order(positions, faces, view_from_world) -> np.ndarray:
    """Face indices sorted back to front by the view-space depth of each face's centroid.

    positions : (N, 3) float64; faces : (M, 3) int32; view_from_world : (4, 4) float64 (the
    camera looks down -z: farther is more negative). Ties keep index order. Returns (M,) int32.
    The centroid is the classic painter's key; like any one key per face, it fails on cyclic
    overlaps (three faces each lying over the next somewhere).
    """
    p = _points(positions, 3, "positions")
    f = _faces(faces, len(p))
    m = _matrix(view_from_world, "view_from_world")
    z = p @ m[2, :3] + m[2, 3]  # view z of every vertex
    return np.argsort(z[f[:, 0]] + z[f[:, 1]] + z[f[:, 2]], kind="stable").astype(np.int32)


# --- lines ---------------------------------------------------------------------------------------

#: Default depth bias of depth-tested lines, in window depth units (see kernels.lines).
LINE_DEPTH_BIAS = 1e-4


def mesh_edges(faces) -> np.ndarray:
    """(E, 2) int32 unique undirected edges (i < j, sorted) of triangles faces (M, 3) int32."""
    f = _faces(faces)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    return np.unique(np.sort(e, axis=1), axis=0).astype(np.int32).reshape(-1, 2)


def draw_edges(
    positions,
    edges,
    clip_from_world,
    width,
    height,
    color,
    image=None,
    *,
    depth_buffer=None,
    coverage=None,
    depth_bias=LINE_DEPTH_BIAS,
) -> np.ndarray:
    """Draw segments between vertices with the midpoint line algorithm; returns the image.

    positions : (N, 3) float64; edges : (E, 2) int vertex index pairs, drawn in order.
    color : (C,) RGB or RGBA in [0, 1]; image : (H, W, C) float32 written in place (a new black
    RGB image when None; an RGB colour on an RGBA image gets alpha 1). depth_buffer : (H, W)
    float32 window depths: segment pixels behind it by more than depth_bias are hidden.
    coverage : (H, W) float32 set to 1 where a segment pixel is drawn.
    """
    width, height = _viewport(width, height)
    p = _points(positions, 3, "positions")
    m = _matrix(clip_from_world)
    e = np.asarray(edges)
    if e.size == 0:
        e = np.zeros((0, 2), np.int64)
    if e.ndim != 2 or e.shape[1] != 2 or not np.issubdtype(e.dtype, np.integer):
        raise RenderError(f"edges must be an (E, 2) integer array, got {e.shape} {e.dtype}")
    if e.size and (e.min() < 0 or e.max() >= len(p)):
        raise RenderError(f"edge vertex index out of range [0, {len(p)})")
    image = np.zeros((height, width, 3), np.float32) if image is None else image
    if not (
        isinstance(image, np.ndarray)
        and image.dtype == np.float32
        and image.ndim == 3
        and image.shape[:2] == (height, width)
        and image.flags.c_contiguous
    ):
        raise RenderError(f"image must be a C-contiguous ({height}, {width}, C) float32 array")
    col = np.asarray(color, np.float32).ravel()
    if len(col) == 3 and image.shape[2] == 4:
        col = np.append(col, np.float32(1.0))
    if len(col) != image.shape[2]:
        raise RenderError(f"color has {len(col)} channels, the image {image.shape[2]}")
    cov = _plane_buffer(coverage, height, width, "coverage")
    db = _plane_buffer(depth_buffer, height, width, "depth_buffer")
    clip, bad = ksetup.clip_points(p, m)
    if bad:
        raise RenderError(f"{bad} positions have non-finite clip coordinates")
    klines.draw_segments(clip[e[:, 0]], clip[e[:, 1]], col, image, db, float(depth_bias), cov)
    return image


def _plane_buffer(a, height, width, name):
    if a is None:
        return None
    if not (isinstance(a, np.ndarray) and a.dtype == np.float32 and a.shape == (height, width)):
        raise RenderError(f"{name} must be a ({height}, {width}) float32 array")
    return a


def draw_mesh_edges(positions, faces, clip_from_world, width, height, color, image=None, **kwargs) -> np.ndarray:
    """Wireframe: draw_edges over the unique edges of faces (M, 3) int32 (same keywords)."""
    return draw_edges(positions, mesh_edges(faces), clip_from_world, width, height, color, image, **kwargs)


def _primitive_buffers(image, depth_buffer, coverage, width, height, channels):
    if not (
        isinstance(image, np.ndarray)
        and image.dtype == np.float32
        and image.ndim == 3
        and image.shape == (height, width, channels)
        and image.flags.c_contiguous
    ):
        raise RenderError(f"image must be a C-contiguous ({height}, {width}, {channels}) float32 array")
    return (
        _plane_buffer(depth_buffer, height, width, "depth_buffer"),
        _plane_buffer(coverage, height, width, "coverage"),
    )


def draw_lines(
    segments,
    colors,
    clip_from_world,
    width,
    height,
    image,
    *,
    depth_buffer=None,
    coverage=None,
    depth_bias=LINE_DEPTH_BIAS,
    write_depth=False,
) -> np.ndarray:
    """Draw world-space segments, one pixel wide, with colours interpolated from their ends.

    segments : (L, 2, 3) float64 end points; colors : (L, 2, C) float32 values at the ends
    (any channels: RGB, plus an object id, say); image : (H, W, C) float32 written in place.
    depth_buffer : (H, W) float32 window depths: pixels behind it by more than depth_bias are
    hidden, and with write_depth it takes the drawn pixels' depths. coverage : (H, W) float32
    set to 1 on drawn pixels. The pixels are draw_edges' (kernels.lines states the rule).
    """
    width, height = _viewport(width, height)
    seg = np.ascontiguousarray(segments, dtype=np.float64)
    col = np.ascontiguousarray(colors, dtype=np.float32)
    if seg.ndim != 3 or seg.shape[1:] != (2, 3) or col.shape[:2] != seg.shape[:2] or col.ndim != 3:
        raise RenderError(f"segments must be (L, 2, 3) and colors (L, 2, C), got {seg.shape} and {col.shape}")
    db, cov = _primitive_buffers(image, depth_buffer, coverage, width, height, col.shape[2])
    clip, bad = ksetup.clip_points(seg.reshape(-1, 3), _matrix(clip_from_world))
    if bad:
        raise RenderError(f"{bad} segment end points have non-finite clip coordinates")
    clip = clip.reshape(-1, 2, 4)
    klines.draw_segments(
        clip[:, 0], clip[:, 1], col, image, db, float(depth_bias), cov, write_depth=write_depth and db is not None
    )
    return image


def draw_points(
    points, colors, clip_from_world, width, height, image, depth_buffer, coverage, *, size=1, depth_bias=LINE_DEPTH_BIAS
) -> np.ndarray:
    """Draw world-space points as squares ``size`` pixels wide (kernels.lines states the rule).

    points : (P, 3) float64; colors : (P, C) float32; image : (H, W, C) float32 written in
    place; depth_buffer : (H, W) float32 window depths, tested with depth_bias and written;
    coverage : (H, W) float32 set to 1 on drawn pixels.
    """
    width, height = _viewport(width, height)
    p = _points(points, 3, "points")
    col = np.ascontiguousarray(colors, dtype=np.float32)
    if col.ndim != 2 or len(col) != len(p):
        raise RenderError(f"colors must have shape ({len(p)}, C), got {col.shape}")
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise RenderError(f"point size must be a positive integer, got {size!r}")
    db, cov = _primitive_buffers(image, depth_buffer, coverage, width, height, col.shape[1])
    if db is None or cov is None:
        raise RenderError("draw_points needs a depth_buffer and a coverage buffer")
    clip, bad = ksetup.clip_points(p, _matrix(clip_from_world))
    if bad:
        raise RenderError(f"{bad} points have non-finite clip coordinates")
    klines.draw_points(clip, col, int(size), image, db, float(depth_bias), cov)
    return image

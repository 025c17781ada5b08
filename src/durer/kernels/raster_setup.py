"""Driving stages 1-4 for the rasterizer: plain arrays in, binned items out.

This is the glue between the kernels (no validation here: the public wrappers in
:mod:`durer.render.pipeline` check their input and raise). Every face goes through the vertex
kernel (clip coordinates, window coordinates, outcodes in one pass over the positions) and the
setup kernel (reject, cull, pixel bounds, strip counts in one pass over the faces); only the
faces marked for clipping are gathered, clipped, and their pieces set up the same way.

Also here: how the outputs are allocated (``fragment_arrays``: one block for all the fragment
arrays; ``Scratch``: work buffers reused from frame to frame), since page faults on fresh
memory cost as much as some of the stages.
"""

from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np

from durer.kernels import clip as kclip
from durer.kernels import raster_bin as kbin
from durer.kernels import vertex as kvertex

__all__ = ["NO_PIECES", "Binned", "Pieces", "Scratch", "bin_items", "clip_faces", "clip_points", "fragment_arrays",
           "window_points"]

_NONE2 = np.zeros((0, 4), np.float64)
_NO_OC = np.zeros(0, np.int8)


class Pieces(NamedTuple):
    """Pieces of clipped faces, ready to rasterize."""

    win: np.ndarray  # (P, 3, 4) float64 window corners (x, y, z, 1/w)
    bary: np.ndarray  # (P, 3, 3) float64 corner barycentrics w.r.t. the source face
    face: np.ndarray  # (P,) int32 source face
    code: np.ndarray  # (P,) int32 draw code (kernels.raster_bin)


NO_PIECES = Pieces(np.zeros((0, 3, 4)), np.zeros((0, 3, 3)), np.zeros(0, np.int32), np.zeros(0, np.int32))


class Binned(NamedTuple):
    """Everything the rasterizer reads: vertices, faces, pieces, per-strip item lists."""

    win: np.ndarray  # (N, 4) float64 window coordinates of the vertices
    faces: np.ndarray  # (M, 3) int32
    pieces: Pieces
    bins: np.ndarray  # (B,) int32 item ids, strip after strip, each strip in draw order
    bin_start: np.ndarray  # (nstrips + 1,) int64
    strip_h: int


class Scratch:
    """Work buffers kept from one frame to the next, so that fresh memory is not faulted in anew.

    A buffer that something still refers to (an array taken from it and kept, say by a
    framebuffer's lazily computed depth) is never handed out again while it is: the next take
    of that name gets another of the name's buffers, or a new one. Up to KEEP buffers are kept
    per name, so that a loop that keeps each frame until the next one is made (``fb =
    render(...)``) still reuses memory. One Scratch per thread.
    """

    LIMIT = 1 << 28  # larger buffers are not kept
    KEEP = 2  # buffers kept per name

    def __init__(self):
        self._buffers = {}

    def take(self, name, shape, dtype):
        size = int(np.prod(shape)) * np.dtype(dtype).itemsize
        kept = self._buffers.setdefault(name, [])
        for buf in kept:
            # three references when free: the list's, buf's and getrefcount's argument; every
            # array taken from buf and still alive holds one more (its base)
            if buf.nbytes >= size and sys.getrefcount(buf) <= 3:
                break
        else:
            buf = np.empty(max(size, 8), np.uint8)
            if size <= self.LIMIT:
                kept.insert(0, buf)
                del kept[self.KEEP:]  # the oldest is dropped (and freed once nothing holds it)
        return buf[:size].view(dtype).reshape(shape)


def _fresh(name, shape, dtype):
    return np.empty(shape, dtype)


def window_points(src, m, width, height, gx, gy, alloc=_fresh):
    """(window (N, 4) float64, outcodes (N,) int8, number of non-finite points) of src through m."""
    win = alloc("win", (len(src), 4), np.float64)
    oc = alloc("oc", len(src), np.int8)
    bad = kvertex.vertex_kernel(src, m, width, height, gx, gy, False, True, _NONE2, win, oc)
    return win, oc, bad


def clip_points(points, m):
    """(clip coordinates (N, 4) float64, number of non-finite) of points (N, 3) by the vertex kernel.

    The same arithmetic as window_points, so a clipped face's untouched corners are bit-identical
    to its neighbours' and no crack opens between them.
    """
    out = np.empty((len(points), 4), np.float64)
    bad = kvertex.vertex_kernel(points, m, 1, 1, 1.0, 1.0, True, False, out, _NONE2, _NO_OC)
    return out, bad


def clip_faces(tri, codes, gx, gy):
    """Pieces of triangles tri (K, 3, 4): clip (P, 3, 4), bary (P, 3, 3), pieces per triangle (K,) int32."""
    k = len(tri)
    out_c = np.empty((k * kclip.MAX_PIECES, 3, 4))
    out_b = np.empty((k * kclip.MAX_PIECES, 3, 3))
    count = np.zeros(k, np.int32)
    kclip.clip_kernel(np.ascontiguousarray(tri), np.ascontiguousarray(codes, np.int32), gx, gy, out_c, out_b, count)
    keep = (np.arange(kclip.MAX_PIECES)[None, :] < count[:, None]).ravel()
    return out_c[keep], out_b[keep], count


def bin_items(p, f, m, order, width, height, cull, strip_h, scratch=None, max_chunks=64):
    """Stages 1-4 and binning. Returns (Binned, non-finite points, out-of-range faces).

    p : (N, 3) float64 positions; f : (M, 3) int32 faces; m : (4, 4) float64 clip_from_world;
    order : (n,) int32 faces to draw in that order, or None for all in index order; cull : a
    kernels.raster_bin.CULL_* id. When either count is nonzero, Binned is None. With a
    Scratch, the large arrays of the result are its buffers, valid until its next use.
    """
    alloc = _fresh if scratch is None else scratch.take
    use_order = order is not None
    o = order if use_order else np.zeros(0, np.int32)
    gx, gy = kclip.guard_band(width, height)
    win, oc, bad_points = window_points(p, m, width, height, gx, gy, alloc)
    if bad_points:
        return None, bad_points, 0
    n = len(o) if use_order else len(f)
    nchunks = int(min(max_chunks, max(1, n // 1024)))
    nstrips = -(-height // strip_h)
    code = alloc("code", n, np.int32)
    counts = np.empty((nchunks, nstrips), np.int64)
    nclip = np.empty(nchunks, np.int64)
    bad_faces = kbin.setup_kernel(win, oc, f, o, use_order, width, height, cull, strip_h, code, counts, nclip)
    if bad_faces:
        return None, 0, bad_faces
    pieces, piece_first = _clip_marked(p, m, f, order, oc, code, nclip, counts, width, height, cull, strip_h)
    bin_start = np.zeros(nstrips + 1, np.int64)
    np.cumsum(counts.sum(axis=0), out=bin_start[1:])
    offsets = np.ascontiguousarray(np.cumsum(counts, axis=0) - counts + bin_start[None, :-1])
    clip_first = np.cumsum(nclip) - nclip
    bins = alloc("bins", int(bin_start[-1]), np.int32)
    kbin.scatter_kernel(code, o, use_order, offsets, clip_first, piece_first, pieces.code, len(f), bins)
    return Binned(win, f, pieces, bins, bin_start, strip_h), 0, 0


def _clip_marked(p, m, f, order, oc, code, nclip, counts, width, height, cull, strip_h):
    """Clip the positions marked CLIPPED and count their pieces: (Pieces, first piece per position)."""
    if not nclip.any():
        return NO_PIECES, np.zeros(1, np.int64)
    size = -(-len(code) // len(nclip))
    pos = np.concatenate([ch * size + np.flatnonzero(code[ch * size:(ch + 1) * size] == kbin.CLIPPED)
                          for ch in np.flatnonzero(nclip)])
    fid = pos if order is None else order[pos]
    corners = f[fid]
    tri = clip_points(p[corners.ravel()], m)[0].reshape(-1, 3, 4)
    union = oc[corners[:, 0]] | oc[corners[:, 1]] | oc[corners[:, 2]]
    gx, gy = kclip.guard_band(width, height)
    pc, pb, count = clip_faces(tri, union, gx, gy)
    win = window_points(pc.reshape(-1, 4), np.eye(4), width, height, gx, gy)[0]
    n_pieces = len(pc)
    pcode = np.empty(n_pieces, np.int32)
    tris = np.arange(3 * n_pieces, dtype=np.int32).reshape(-1, 3)
    kbin.setup_kernel(win, np.zeros(len(win), np.int8), tris, np.zeros(0, np.int32), False, width, height, cull,
                      strip_h, pcode, np.empty((1, counts.shape[1]), np.int64), np.empty(1, np.int64))
    pcode[~np.all(pc[:, :, 3] > 0.0, axis=1)] = kbin.DROPPED  # a corner at w <= 0: degenerate
    kbin.add_piece_counts(pcode, np.repeat(pos // size, count), counts)
    piece_first = np.zeros(len(pos) + 1, np.int64)
    np.cumsum(count, out=piece_first[1:])
    return Pieces(win.reshape(-1, 3, 4), pb, np.repeat(fid.astype(np.int32), count), pcode), piece_first


def fragment_arrays(n, derivatives):
    """Fragment arrays for n fragments, carved from one block: (pixel, depth, face, bary, dbdx, dbdy).

    One large allocation gets huge pages (numpy advises them from 4 MiB), where separate
    arrays of a few MiB each would take thousands of page faults on first touch.
    """
    k = 3 if derivatives else 0
    layout = ((np.int64, (n,)), (np.float32, (n,)), (np.int32, (n,)), (np.float32, (n, 3)),
              (np.float32, (n * k // 3, 3)), (np.float32, (n * k // 3, 3)))
    sizes = [int(np.prod(shape)) * np.dtype(dt).itemsize for dt, shape in layout]
    block = np.empty(sum(-(-s // 64) * 64 for s in sizes), np.uint8)
    out, at = [], 0
    for (dt, shape), size in zip(layout, sizes, strict=True):
        out.append(block[at:at + size].view(dt).reshape(shape))
        at += -(-size // 64) * 64
    return out

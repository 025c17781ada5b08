"""Triangle setup and binning: which triangles are drawn, and into which screen strips.

The screen is cut into horizontal strips of ``strip_h`` rows; each strip is later rasterized by
one thread, walking its own list of triangles in draw order. The lists are built without
atomics: the draw list is cut into chunks, each chunk counts its triangles per strip, a prefix
sum over (strip, chunk) gives every chunk its slice of every strip's list, and a second pass
scatters. Chunks are consecutive runs of the draw order, so each list stays in draw order.

A drawn item is a face index f < n_faces (a face wholly inside the guard band, read straight
from the vertex arrays, nothing copied) or ``n_faces + p`` for piece p of a clipped face.

Per draw position the setup pass writes a code: ``lo << 16 | hi`` (first and last strip of
the item's pixel bounds), ``DROPPED`` (rejected, culled, no area or no pixel centre inside its
bounds) or ``CLIPPED`` (crosses the near/far plane or the guard band: clip it first).
"""

from __future__ import annotations

import numpy as np

from durer.kernels._jit import inline, njit, pjit, prange
from durer.kernels.vertex import CLIP_MASK, REJECT_MASK

__all__ = ["DROPPED", "CLIPPED", "CULL_NONE", "CULL_BACK", "CULL_FRONT", "signed_area", "pixel_bounds",
           "setup_kernel", "add_piece_counts", "scatter_kernel"]

DROPPED = -1
CLIPPED = -2

CULL_NONE = 0
CULL_BACK = 1
CULL_FRONT = 2


@inline
def signed_area(x0, y0, x1, y1, x2, y2):
    """Doubled signed area of a window triangle: negative when counter-clockwise in NDC.

    Exact for snapped corners (multiples of 1/256 within the guard band): every product is a
    multiple of 2**-16 below 2**34, well inside float64's 53 bits.
    """
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)


@inline
def pixel_bounds(x0, y0, x1, y1, x2, y2, width, height):
    """Columns c0..c1 and rows r0..r1 of the pixels whose centres lie in the triangle's bounding
    box, clamped to the viewport (empty when c0 > c1 or r0 > r1): centre j + 1/2 >= xmin."""
    c0 = max(0, int(np.ceil(min(x0, x1, x2) - 0.5)))
    c1 = min(width - 1, int(np.floor(max(x0, x1, x2) - 0.5)))
    r0 = max(0, int(np.ceil(min(y0, y1, y2) - 0.5)))
    r1 = min(height - 1, int(np.floor(max(y0, y1, y2) - 0.5)))
    return c0, c1, r0, r1


@inline
def _code(x0, y0, x1, y1, x2, y2, width, height, cull, strip_h):
    """Draw code of one unclipped window triangle (see the module docstring)."""
    area = signed_area(x0, y0, x1, y1, x2, y2)
    if area == 0.0 or (cull == CULL_BACK and area > 0.0) or (cull == CULL_FRONT and area < 0.0):
        return DROPPED  # front faces are counter-clockwise in NDC: negative area with y downward
    c0, c1, r0, r1 = pixel_bounds(x0, y0, x1, y1, x2, y2, width, height)
    if c0 > c1 or r0 > r1:
        return DROPPED  # no pixel centre inside the bounding box
    return (r0 // strip_h) << 16 | (r1 // strip_h)


@pjit
def setup_kernel(win, oc, faces, order, use_order, width, height, cull, strip_h, code, counts, nclip):
    """Classify, cull and bound every draw position; count items per (chunk, strip).

    win : (N, 4) float64 window coordinates; oc : (N,) int8 outcodes; faces : (M, 3) int32.
    order : (n,) int32 face drawn at each position when use_order, else position k draws face k.
    code : (n,) int32 out, per position; counts : (nchunks, nstrips) int64 out (zeroed here);
    nclip : (nchunks,) int64 out, positions per chunk marked CLIPPED.
    Returns the number of positions whose face or vertex index is out of range (dropped).
    """
    n = code.shape[0]
    nchunks = counts.shape[0]
    size = (n + nchunks - 1) // nchunks
    n_faces = faces.shape[0]
    n_vertices = oc.shape[0]
    bad = 0
    for ch in prange(nchunks):
        for s in range(counts.shape[1]):
            counts[ch, s] = 0
        clipped = 0
        for k in range(ch * size, min(n, (ch + 1) * size)):
            f = order[k] if use_order else k
            if f < 0 or f >= n_faces:
                code[k] = DROPPED
                bad += 1
                continue
            i0 = faces[f, 0]
            i1 = faces[f, 1]
            i2 = faces[f, 2]
            if min(i0, i1, i2) < 0 or max(i0, i1, i2) >= n_vertices:
                code[k] = DROPPED
                bad += 1
                continue
            o0 = oc[i0]
            o1 = oc[i1]
            o2 = oc[i2]
            if o0 & o1 & o2 & REJECT_MASK:
                code[k] = DROPPED  # wholly outside one plane
                continue
            if (o0 | o1 | o2) & CLIP_MASK:
                code[k] = CLIPPED
                clipped += 1
                continue
            c = _code(win[i0, 0], win[i0, 1], win[i1, 0], win[i1, 1], win[i2, 0], win[i2, 1],
                      width, height, cull, strip_h)
            code[k] = c
            if c >= 0:
                for s in range(c >> 16, (c & 0xFFFF) + 1):
                    counts[ch, s] += 1
        nclip[ch] = clipped
    return bad


@njit
def add_piece_counts(piece_code, piece_chunk, counts):
    """Add the pieces of clipped faces to their chunk's strip counts (serial: pieces are few)."""
    for p in range(piece_code.shape[0]):
        c = piece_code[p]
        if c >= 0:
            for s in range(c >> 16, (c & 0xFFFF) + 1):
                counts[piece_chunk[p], s] += 1


@pjit
def scatter_kernel(code, order, use_order, offsets, clip_first, piece_first, piece_code, n_faces, bins):
    """Write every drawn item into the lists of the strips it overlaps, in draw order.

    code : (n,) int32 from setup_kernel (CLIPPED positions resolved through the pieces).
    offsets : (nchunks, nstrips) int64 where chunk ch starts writing in strip s's list (in bins).
    clip_first : (nchunks,) int64 index, among all CLIPPED positions in draw order, of the
        first one in chunk ch; piece_first : (n_clipped + 1,) int64 that position's first piece.
    piece_code : (P,) int32 code of each piece; bins : (total,) int32 out, item ids.
    """
    n = code.shape[0]
    nchunks = offsets.shape[0]
    size = (n + nchunks - 1) // nchunks
    for ch in prange(nchunks):
        cursor = offsets[ch].copy()
        q = clip_first[ch]
        for k in range(ch * size, min(n, (ch + 1) * size)):
            c = code[k]
            if c == DROPPED:
                continue
            if c == CLIPPED:
                for p in range(piece_first[q], piece_first[q + 1]):
                    pc = piece_code[p]
                    if pc >= 0:
                        for s in range(pc >> 16, (pc & 0xFFFF) + 1):
                            bins[cursor[s]] = n_faces + p
                            cursor[s] += 1
                q += 1
                continue
            f = order[k] if use_order else k
            for s in range(c >> 16, (c & 0xFFFF) + 1):
                bins[cursor[s]] = f
                cursor[s] += 1

"""Radial lens warps: each output pixel looks up its source through the lens mapping.

The mapping is radial about a lens centre in tan-angle units, t = (pixel - centre) * (ax, ay):
the lens shows a point at t as ``t (1 + k1 |t|^2 + k2 |t|^4)``, and channel c scaled by s_c.

- forward (pre-distortion, ``inverse=0``): output pixel p reads the source at
  ``c + (p - c) (1 + k1 |t|^2 + k2 |t|^4) s_c``: the image a magnifier's pincushion will
  stretch is drawn barrel-shaped, so it is seen straight.
- inverse (what the eye sees through the lens, ``inverse=1``): output pixel q reads the source
  at the screen point the lens shows at q, ``undistort(t_q / s_c)``, found by Newton's method.

Either way a pixel whose screen point lies farther than the lens radius from the centre, or
whose sample falls outside the source, gets the border colour (alpha 0). Samples are bilinear
with texel centres at k + 0.5 (the rasterizer's texture convention), edge texels held to the
source's edge. Parameters travel in one float64 array, laid out by the W_* indices below.

``radial_warp`` fills a set of tiles on one thread; ``radial_warp_parallel`` deals the tiles
out to numba's threads (the ones the rasterizer uses: a pool of Python threads here waited on
their spinning workers and took 11.2 ms where this takes 6.2).
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import njit, pjit, prange

__all__ = ["radial_warp", "radial_warp_parallel", "tile_count", "inverse_radius", "inverse_radii",
           "mark_blocks", "differing_blocks", "W_SIZE", "TILE_H", "TILE_W"]

W_CX, W_CY = 0, 1          # lens centre, output pixels (of the whole output image)
W_AX, W_AY = 2, 3          # tan-angle units per pixel, x and y
W_K1, W_K2 = 4, 5          # radial coefficients
W_SR, W_SG, W_SB = 6, 7, 8  # per-channel radial scales
W_R2 = 9                   # squared lens radius, tan units
W_BX, W_BY = 10, 11        # where the source's pixel (0, 0) corner lies, output pixels
W_SIZE = 12


@njit
def inverse_radius(rho, k1, k2):
    """The r >= 0 with r (1 + k1 r^2 + k2 r^4) = rho (the mapping increasing on [0, r]), by
    Newton's method from r = rho, to double precision."""
    r = rho
    for _ in range(40):
        r2 = r * r
        g = r * (1.0 + r2 * (k1 + k2 * r2)) - rho
        dg = 1.0 + r2 * (3.0 * k1 + 5.0 * k2 * r2)
        step = g / dg
        r -= step
        if abs(step) <= 1e-16 * (1.0 + rho):
            break
    return r


@njit
def inverse_radii(rho, k1, k2, out):
    """inverse_radius over an array: rho (n,) float64 -> out (n,) float64."""
    for i in range(rho.shape[0]):
        out[i] = inverse_radius(rho[i], k1, k2)


TILE_H, TILE_W = 32, 32  # output pixels a side of radial_warp's tiles


@njit
def tile_count(w, h):
    """The number of radial_warp tiles over a w x h rectangle."""
    return ((w + TILE_W - 1) // TILE_W) * ((h + TILE_H - 1) // TILE_H)


@njit
def mark_blocks(pixel, ws, block, out):
    """out[by, bx] = 1 for each block of block x block source pixels that holds one of the
    flat pixel indices ``pixel`` (row-major, ws wide, ascending: a rasterizer's fragments)."""
    y = 0
    row_end = ws  # the first index past row y
    for i in range(pixel.shape[0]):
        q = pixel[i]
        while q >= row_end:  # ascending: the row only moves forward
            y += 1
            row_end += ws
        out[y // block, (q - (row_end - ws)) // block] = 1


@njit
def differing_blocks(src, ws, hs, nc, fill, block, out):
    """out[by, bx] = 1 where a block of the flat (hs * ws * nc) image holds a pixel that is
    not exactly ``fill`` (nc,)."""
    nby, nbx = out.shape
    for by in range(nby):
        for bx in range(nbx):
            differ = False
            for y in range(by * block, min((by + 1) * block, hs)):
                for x in range(bx * block, min((bx + 1) * block, ws)):
                    q = (y * ws + x) * nc
                    for c in range(nc):
                        differ |= src[q + c] != fill[c]
            out[by, bx] = 1 if differ else 0


@njit
def _chord(row, y0, c0, c1, x0, cx, cy, ax, ay, r2max):
    """The columns [a, b) of one row of a tile that lie within the lens, (x + 0.5 - cx)^2 ax^2
    + (y + 0.5 - cy)^2 ay^2 <= r2max: the row's chord of the disc, an interval, found roughly
    and then by that test per pixel at its ends."""
    dy = y0 + row + 0.5 - cy
    ty2 = (dy * ay) * (dy * ay)
    a, b = c1, c1
    if r2max - ty2 >= 0.0:
        reach = math.sqrt(r2max - ty2) / ax + 1.0
        a = min(max(c0, int(math.floor(cx - reach)) - x0), c1)
        b = max(min(c1, int(math.ceil(cx + reach)) - x0), a)
        while a < b and ((x0 + a + 0.5 - cx) * ax) ** 2 + ty2 > r2max:
            a += 1
        while b > a and ((x0 + b - 1 + 0.5 - cx) * ax) ** 2 + ty2 > r2max:
            b -= 1
    return a, b


@njit
def _footprint_empty(blocks, block, ws, hs, dx0, dx1, dy0, dy1, ax, ay, k1, k2, r2max, s_lo, s_hi, ocx, ocy):
    """Whether every source pixel that a tile's in-lens pixels read (forward mapping) lies in
    a block of ``blocks`` marked 0, inside the source; (True when none of them is in the lens).

    The tile's pixel centres lie at offsets [dx0, dx1] x [dy0, dy1] from the lens centre (output
    pixels). A sample is at offset d g(|t|^2) s with t the offset in tan units, g(u) = 1 + k1 u
    + k2 u^2 and s a channel's scale: bounding u over the box (within the lens), then g and s,
    bounds each coordinate by interval arithmetic, widened by two pixels for the bilinear taps
    and rounding."""
    nx = 0.0 if dx0 <= 0.0 <= dx1 else min(abs(dx0), abs(dx1))
    ny = 0.0 if dy0 <= 0.0 <= dy1 else min(abs(dy0), abs(dy1))
    u_lo = (nx * ax) ** 2 + (ny * ay) ** 2
    if u_lo > r2max:
        return True  # no pixel of the tile is within the lens
    u_hi = min((max(abs(dx0), abs(dx1)) * ax) ** 2 + (max(abs(dy0), abs(dy1)) * ay) ** 2, r2max)
    g_lo = min(1.0 + u_lo * (k1 + k2 * u_lo), 1.0 + u_hi * (k1 + k2 * u_hi))
    g_hi = max(1.0 + u_lo * (k1 + k2 * u_lo), 1.0 + u_hi * (k1 + k2 * u_hi))
    if k2 != 0.0:
        v = -k1 / (2.0 * k2)  # the vertex of g
        if u_lo < v < u_hi:
            g_v = 1.0 + v * (k1 + k2 * v)
            g_lo = min(g_lo, g_v)
            g_hi = max(g_hi, g_v)
    f_lo, f_hi = g_lo * s_lo, g_hi * s_hi  # > 0: the mapping increases over the lens
    lo_x = ocx + min(dx0 * f_lo, dx0 * f_hi) - 2.0
    hi_x = ocx + max(dx1 * f_lo, dx1 * f_hi) + 2.0
    lo_y = ocy + min(dy0 * f_lo, dy0 * f_hi) - 2.0
    hi_y = ocy + max(dy1 * f_lo, dy1 * f_hi) + 2.0
    if lo_x < 0.0 or lo_y < 0.0 or hi_x > ws or hi_y > hs:
        return False  # some samples may fall outside the source (the border) or on its edge
    for by in range(int(lo_y) // block, min(int(hi_y) // block + 1, blocks.shape[0])):
        for bx in range(int(lo_x) // block, min(int(hi_x) // block + 1, blocks.shape[1])):
            if blocks[by, bx]:
                return False
    return True


@njit
def radial_warp(src, ws, hs, out, W, nc, x0, y0, w, h, p, scales, border, inverse, blocks, block, fill,
                prefilled, t0, t1, step):
    """Fill rows y0..y0+h, columns x0..x0+w of the output from the source through the radial
    mapping (see the module notes).

    src (hs * ws * nc,) float32: the source image, flat, nc channels; out (H * W * nc,)
    float32: the output image, flat, W wide; p: the W_* parameters (its scales are not read);
    scales (nc,) the radial scale of each channel, border (nc,) the value of each
    outside; inverse: 0 forward, 1 inverse.
    blocks (nby, nbx) uint8, block: which block x block squares of the source hold anything
    but the value ``fill`` (nc,) (see mark_blocks, differing_blocks); a tile whose samples all
    read unmarked squares is ``fill`` inside the lens without sampling (bilinear samples of
    equal texels are that value exactly). A (1, 1) array of 1 turns this off.
    prefilled: 1 when the output already holds the border colour (written by a memset, which
    is much faster than the stores here): pixels outside the lens are left alone, and so are
    those of unmarked squares when ``fill`` is the border.

    Tiles t0, t0 + step, ... below t1 of TILE_H x TILE_W output pixels, numbered row by row
    (``tile_count``): the caller shares the tiles out between threads (the kernel releases the
    GIL), every step-th tile to one call, so that each gets its share of the busy ones. The source rows
    a tile reads, a curved band, stay in cache (whole output rows at a time: 1.8x slower).

    For each row of a tile, the columns within the lens circle are found first (the others
    get the border); then, channel by channel, the radial factor of each such column (a
    vectorized loop forward, Newton's method inverse), then the samples, in a loop without
    branches that LLVM vectorizes with gathers. Sampling runs in float32 (a source coordinate
    of 2000 pixels is exact to 1e-4 pixels).
    """
    cx, cy, ax, ay = p[W_CX], p[W_CY], p[W_AX], p[W_AY]
    k1, k2, r2max = p[W_K1], p[W_K2], p[W_R2]
    fw, fh = np.float32(ws), np.float32(hs)
    ocx, ocy = np.float32(cx - p[W_BX]), np.float32(cy - p[W_BY])  # lens centre in source pixels
    half = np.float32(0.5)
    zero = np.float32(0.0)
    one = np.float32(1.0)
    s_lo, s_hi = scales.min(), scales.max()
    ocx64, ocy64 = cx - p[W_BX], cy - p[W_BY]
    # the output pixels that can see the lens: within it (forward), or within the lens circle's
    # image, t = r (1 + k1 r^2 + k2 r^4) s for the largest scale (inverse)
    r2chord = r2max
    if inverse != 0:
        r2chord = r2max * ((1.0 + r2max * (k1 + k2 * r2max)) * s_hi) ** 2
    skipping = inverse == 0 and blocks.shape[0] * blocks.shape[1] > 1
    fill_is_border = True
    for c in range(nc):
        fill_is_border &= np.float32(fill[c]) == np.float32(border[c])
    ntx = (w + TILE_W - 1) // TILE_W
    spans = np.empty((TILE_H, 2), np.int64)  # each row's columns within the lens
    f = np.empty(TILE_W, np.float32)  # the radial factor of each column of a row
    pat_border = np.empty(TILE_W * nc, np.float32)  # the border and fill values, repeated
    pat_fill = np.empty(TILE_W * nc, np.float32)
    for j in range(TILE_W):
        for c in range(nc):
            pat_border[j * nc + c] = border[c]
            pat_fill[j * nc + c] = fill[c]
    for tile in range(t0, t1, step):
        r0 = (tile // ntx) * TILE_H
        r1 = min(r0 + TILE_H, h)
        c0 = (tile % ntx) * TILE_W
        c1 = min(c0 + TILE_W, w)
        empty = skipping and _footprint_empty(blocks, block, ws, hs, x0 + c0 + 0.5 - cx, x0 + c1 - 0.5 - cx,
                                              y0 + r0 + 0.5 - cy, y0 + r1 - 0.5 - cy, ax, ay, k1, k2, r2max,
                                              s_lo, s_hi, ocx64, ocy64)
        if empty and prefilled and fill_is_border:
            continue  # every pixel of the tile is already right
        for row in range(r0, r1):
            spans[row - r0, 0], spans[row - r0, 1] = _chord(row, y0, c0, c1, x0, cx, cy, ax, ay, r2chord)
        for row in range(r0, r1):
            y = y0 + row
            dy = y + 0.5 - cy
            ty2 = (dy * ay) * (dy * ay)
            a, b = spans[row - r0, 0], spans[row - r0, 1]
            base = (y * W + x0) * nc
            if not prefilled:
                for k in range(c0 * nc, a * nc):
                    out[base + k] = pat_border[k - c0 * nc]
                for k in range(b * nc, c1 * nc):
                    out[base + k] = pat_border[k - c0 * nc]
            # the row's own footprint, when the tile's is not empty: rows away from the content
            # need no samples either
            if empty or (skipping and a < b and _footprint_empty(
                    blocks, block, ws, hs, x0 + a + 0.5 - cx, x0 + b - 0.5 - cx, dy, dy, ax, ay, k1, k2,
                    r2max, s_lo, s_hi, ocx64, ocy64)):
                if not (prefilled and fill_is_border):
                    for k in range(a * nc, b * nc):
                        out[base + k] = pat_fill[k - c0 * nc]
                continue
            dyf = np.float32(dy)
            dx0 = np.float32(x0 + 0.5 - cx)
            for c in range(nc):
                bc = np.float32(border[c])
                s = scales[c]
                if inverse == 0:
                    for j in range(a, b):
                        tx = (x0 + j + 0.5 - cx) * ax
                        t2 = tx * tx + ty2
                        g = (1.0 + t2 * (k1 + k2 * t2)) * s
                        f[j - c0] = g if t2 <= r2max else -1.0
                else:
                    for j in range(a, b):
                        tx = (x0 + j + 0.5 - cx) * ax
                        rho = math.sqrt(tx * tx + ty2)
                        r = inverse_radius(rho / s, k1, k2)
                        g = r / rho if rho > 0.0 else 1.0 / s
                        f[j - c0] = g if r * r <= r2max else -1.0
                for j in range(a, b):
                    fj = f[j - c0]
                    dx = dx0 + np.float32(j)
                    sx = ocx + dx * fj  # source pixel units, edges at 0 and ws
                    sy = ocy + dyf * fj
                    ok = (fj >= zero) & (sx >= zero) & (sx <= fw) & (sy >= zero) & (sy <= fh)
                    fx = min(max(sx - half, zero), fw - one)  # texel centres at k + 0.5
                    fy = min(max(sy - half, zero), fh - one)
                    i0 = np.int32(fx)
                    j0 = np.int32(fy)
                    wx = fx - np.float32(i0)
                    wy = fy - np.float32(j0)
                    i1 = min(i0 + 1, ws - 1)
                    q0 = j0 * ws
                    q1 = min(j0 + 1, hs - 1) * ws
                    t00 = src[(q0 + i0) * nc + c]
                    t10 = src[(q0 + i1) * nc + c]
                    t01 = src[(q1 + i0) * nc + c]
                    t11 = src[(q1 + i1) * nc + c]
                    top = t00 + wx * (t10 - t00)
                    bottom = t01 + wx * (t11 - t01)
                    v = top + wy * (bottom - top)
                    out[base + j * nc + c] = v if ok else bc


@pjit
def radial_warp_parallel(src, ws, hs, out, W, nc, x0, y0, w, h, p, scales, border, inverse, blocks, block,
                         fill, prefilled, n):
    """radial_warp over all the tiles, on n of numba's threads, every n-th tile to one: the
    threads the rasterizer uses, so that none waits on the other's spinning workers."""
    tiles = tile_count(w, h)
    for i in prange(n):
        radial_warp(src, ws, hs, out, W, nc, x0, y0, w, h, p, scales, border, inverse, blocks, block, fill,
                    prefilled, np.int64(i), tiles, n)

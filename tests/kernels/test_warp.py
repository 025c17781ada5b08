"""The radial warp kernel against a plain numpy statement of the same mapping and sampling."""

import numpy as np
import pytest

from durer.kernels import warp as kw


def params(cx, cy, ax, ay, k1, k2, r_max, origin):
    p = np.zeros(kw.W_SIZE)
    p[kw.W_CX], p[kw.W_CY], p[kw.W_AX], p[kw.W_AY] = cx, cy, ax, ay
    p[kw.W_K1], p[kw.W_K2], p[kw.W_R2] = k1, k2, r_max**2
    p[kw.W_BX], p[kw.W_BY] = origin
    return p


def bilinear(img, sx, sy):
    """img (h, w) at source pixel coordinates (texel centres at k + 0.5, edges held)."""
    h, w = img.shape
    fx = np.clip(sx - 0.5, 0, w - 1)
    fy = np.clip(sy - 0.5, 0, h - 1)
    i0, j0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    i1, j1 = np.minimum(i0 + 1, w - 1), np.minimum(j0 + 1, h - 1)
    wx, wy = fx - i0, fy - j0
    return (
        (1 - wx) * (1 - wy) * img[j0, i0]
        + wx * (1 - wy) * img[j0, i1]
        + (1 - wx) * wy * img[j1, i0]
        + wx * wy * img[j1, i1]
    )


def oracle(src, W, H, rect, cx, cy, ax, ay, k1, k2, r_max, origin, scales, border, inverse):
    out = np.full((H, W, src.shape[2]), np.nan)
    x0, y0, w, h = rect
    y, x = np.mgrid[y0 : y0 + h, x0 : x0 + w] + 0.5
    dx, dy = x - cx, y - cy
    t = np.hypot(dx * ax, dy * ay)
    for c in range(src.shape[2]):
        s = scales[c]
        if inverse:
            r = np.array(
                [
                    min(v.real for v in np.roots([k2, 0, k1, 0, 1, -q]) if abs(v.imag) < 1e-9 and v.real >= 0)
                    for q in (t / s).ravel()
                ]
            ).reshape(t.shape)
            f = np.where(t > 0, r / np.where(t > 0, t, 1), 1 / s)
            inside = r <= r_max
        else:
            f = (1 + k1 * t**2 + k2 * t**4) * s
            inside = t <= r_max
        sx, sy = cx + dx * f - origin[0], cy + dy * f - origin[1]
        ok = inside & (sx >= 0) & (sx <= src.shape[1]) & (sy >= 0) & (sy <= src.shape[0])
        out[y0 : y0 + h, x0 : x0 + w, c] = np.where(ok, bilinear(src[:, :, c], sx, sy), border[c])
    return out


@pytest.mark.parametrize("inverse", [0, 1])
@pytest.mark.parametrize("scales", [(1.0, 1.0, 1.0), (0.98, 1.0, 1.03)])
def test_radial_warp_matches_the_oracle(inverse, scales):
    rng = np.random.default_rng(5 + inverse)
    src = rng.random((37, 45, 3)).astype(np.float32)
    W, H, rect = 70, 50, (5, 3, 60, 44)
    cx, cy, ax, ay, k1, k2, r_max, origin = 33.3, 27.1, 0.021, 0.023, 0.3, 0.1, 0.55, (12.0, 6.0)
    border = np.array([0.1, 0.2, 0.3])
    out = np.full(H * W * 3, -1.0, np.float32)
    n = kw.tile_count(*rect[2:])
    assert n == -(-60 // kw.TILE_W) * -(-44 // kw.TILE_H) and n >= 3
    for a, b, step in ((0, 1, 1), (1, n - 1, 2), (2, n - 1, 2), (n - 1, n, 1)):  # in pieces, as threads take them
        kw.radial_warp(
            src.reshape(-1),
            45,
            37,
            out,
            W,
            3,
            *rect,
            params(cx, cy, ax, ay, k1, k2, r_max, origin),
            np.array(scales),
            border,
            inverse,
            np.ones((1, 1), np.uint8),
            1,
            np.zeros(3, np.float32),
            0,
            a,
            b,
            step,
        )
    want = oracle(src.astype(np.float64), W, H, rect, cx, cy, ax, ay, k1, k2, r_max, origin, scales, border, inverse)
    got = out.reshape(H, W, 3)
    touched = ~np.isnan(want)
    assert (got[~touched] == -1.0).all()  # nothing outside the rectangle is written
    np.testing.assert_allclose(got[touched], want[touched], atol=2e-4)
    assert (got[touched] == border.astype(np.float32)[np.nonzero(touched)[2]]).mean() > 0.05  # the border shows


def test_skipping_plain_squares_and_prefilled_output_change_nothing():
    rng = np.random.default_rng(9)
    src = np.full((64, 80, 3), 0.5, np.float32)
    src[20:30, 40:52] = rng.random((10, 12, 3))
    blocks = np.empty((4, 5), np.uint8)
    kw.differing_blocks(src.reshape(-1), 80, 64, 3, np.full(3, 0.5, np.float32), 16, blocks)
    assert blocks.sum() == 2 and blocks[1, 2:4].all()  # the patch: rows 20-29, columns 40-51
    marked = np.zeros_like(blocks)
    ys, xs = np.nonzero((src != 0.5).any(-1))
    kw.mark_blocks((ys * 80 + xs).astype(np.int64), 80, 16, marked)
    np.testing.assert_array_equal(marked, blocks)
    p = params(40.0, 32.0, 0.02, 0.02, 0.2, 0.05, 0.6, (0.0, 0.0))
    for border in (np.zeros(3), np.full(3, 0.5)):
        a = np.full(64 * 80 * 3, border[0], np.float32)
        b = a.copy()
        c = np.full_like(a, 7.0)
        args = (80, 0, 0, 80, 64, p, np.array([0.99, 1.0, 1.01]), border, 0)
        n = kw.tile_count(80, 64)
        kw.radial_warp(
            src.reshape(-1),
            80,
            64,
            a,
            *args[:1],
            3,
            *args[1:],
            np.ones((1, 1), np.uint8),
            1,
            np.full(3, 0.5, np.float32),
            0,
            0,
            n,
            1,
        )
        kw.radial_warp(
            src.reshape(-1), 80, 64, b, *args[:1], 3, *args[1:], blocks, 16, np.full(3, 0.5, np.float32), 1, 0, n, 1
        )
        kw.radial_warp(
            src.reshape(-1), 80, 64, c, *args[:1], 3, *args[1:], blocks, 16, np.full(3, 0.5, np.float32), 0, 0, n, 1
        )
        np.testing.assert_array_equal(a, b)
        np.testing.assert_array_equal(a, c)
        for threads in (2, 3):  # the parallel driver deals the same tiles out to threads
            d = np.full_like(a, 7.0)
            kw.radial_warp_parallel(
                src.reshape(-1), 80, 64, d, *args[:1], 3, *args[1:], blocks, 16, np.full(3, 0.5, np.float32), 0, threads
            )
            np.testing.assert_array_equal(a, d)


def test_inverse_radius_solves_the_polynomial():
    rho = np.linspace(0.0, 1.3, 50)
    out = np.empty_like(rho)
    kw.inverse_radii(rho, 0.441, 0.156, out)
    np.testing.assert_allclose(out * (1 + 0.441 * out**2 + 0.156 * out**4), rho, atol=1e-14)

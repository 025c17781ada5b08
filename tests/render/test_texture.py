"""Image decoding, mipmap pyramids and the texture pack.

Truths: the sRGB standard's published values, Pillow's box resize for even sizes, an exact
area-average oracle (upsample by replication, then block means) for odd sizes.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from durer.errors import RenderError
from durer.kernels import layout as L
from durer.render.texture import build_mipmaps, pack_textures, sample_texture, to_linear_rgba


def test_srgb_decoding_matches_the_standard():
    c = np.array([[[0.0, 0.04045, 0.5]], [[1.0, 1.0, 1.0]]])
    got = to_linear_rgba(c, srgb=True)[..., :3].reshape(-1)
    np.testing.assert_allclose(got, [0.0, 0.04045 / 12.92, 0.21404114, 1, 1, 1], rtol=1e-6)


@pytest.mark.parametrize(
    "image, want",
    [
        (np.array([[255]], np.uint8), [1, 1, 1, 1]),
        (np.array([[[0, 128]]], np.uint8), [0, 0, 0, 128 / 255]),  # grey + alpha
        (np.array([[[65535, 0, 65535]]], np.uint16), [1, 0, 1, 1]),
        (np.array([[[0.25, 0.5, 1.0, 0.5]]], np.float32), [0.25, 0.5, 1.0, 0.5]),
        (np.array([[[0.3]]]), [0.3, 0.3, 0.3, 1.0]),
    ],
)
def test_images_become_linear_rgba(image, want):
    got = to_linear_rgba(image, srgb=False)
    assert got.shape == (1, 1, 4) and got.dtype == np.float32
    np.testing.assert_allclose(got[0, 0], want, rtol=1e-6)


def test_colour_textures_decode_rgb_but_not_alpha():
    got = to_linear_rgba(np.array([[[128, 128, 128, 128]]], np.uint8), srgb=True)[0, 0]
    np.testing.assert_allclose(got[:3], ((128 / 255 + 0.055) / 1.055) ** 2.4, rtol=1e-6)
    assert got[3] == pytest.approx(128 / 255)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros((2, 2, 5)), "shape"),
        (np.zeros((0, 3)), "shape"),
        (np.zeros((2, 2), np.int32), "uint8, uint16 or float"),
        (np.full((2, 2), np.nan), "NaN"),
    ],
)
def test_bad_images_raise(bad, match):
    with pytest.raises(RenderError, match=match):
        build_mipmaps(bad)


def test_pyramid_sizes_halve_down_to_one_texel():
    sizes = [lv.shape[:2] for lv in build_mipmaps(np.zeros((13, 40)), srgb=False)]
    assert sizes == [(13, 40), (6, 20), (3, 10), (1, 5), (1, 2), (1, 1)]


def test_even_levels_equal_pillows_box_filter():
    rng = np.random.default_rng(0)
    img = rng.random((32, 16)).astype(np.float32)
    levels = build_mipmaps(img, srgb=False)
    for k in range(1, 3):
        ref = Image.fromarray(levels[k - 1][..., 0]).resize((16 >> k, 32 >> k), Image.BOX)
        np.testing.assert_allclose(levels[k][..., 0], np.asarray(ref), atol=1e-6)


def _area_average(img, h, w):
    """Exact box reduction: replicate each texel h x w times, then average H x W blocks."""
    H, W = img.shape[:2]
    big = np.repeat(np.repeat(img, h, axis=0), w, axis=1)
    return big.reshape(h, H, w, W, -1).mean(axis=(1, 3))


def test_odd_levels_are_exact_area_averages_and_keep_the_mean():
    rng = np.random.default_rng(1)
    img = rng.random((7, 11, 3))
    levels = build_mipmaps(img, srgb=False)
    for prev, lv in zip(levels, levels[1:]):
        want = _area_average(prev.astype(np.float64), *lv.shape[:2])
        np.testing.assert_allclose(lv, want, atol=1e-6)
    means = [lv[..., :3].astype(np.float64).mean(axis=(0, 1)) for lv in levels]
    np.testing.assert_allclose(means, np.repeat([img.mean(axis=(0, 1))], len(levels), 0), atol=1e-6)


def _checker(n, square, dtype=np.float64, hi=1.0):
    i = np.arange(n) // square
    return (((i[:, None] + i[None, :]) % 2) * hi).astype(dtype)


def test_checkerboard_mipmaps_average_to_mid_grey():
    levels = build_mipmaps(_checker(64, 4), srgb=False)
    for lv in levels[1:3]:  # a level-2 texel covers one 4 x 4 square: still black or white
        assert np.ptp(lv[..., 0]) == 1.0
    for lv in levels[3:]:  # from level 3 on every texel covers black and white equally
        np.testing.assert_allclose(lv[..., :3], 0.5, atol=1e-6)
    # averaged in linear space: an sRGB 0 / 255 checker is linear 0.5, not sRGB 0.5
    srgb = build_mipmaps(_checker(8, 1, np.uint8, 255), srgb=True)
    np.testing.assert_allclose(srgb[1][..., :3], 0.5, atol=1e-6)


def test_a_distant_checker_floor_does_not_shimmer():
    rng = np.random.default_rng(2)
    pack = pack_textures([_checker(256, 1)], srgb=[False])
    uv = rng.random((2000, 2))
    far = np.full(len(uv), 7.0)  # one pixel covers 128 texels
    near = sample_texture(*pack, 0, uv, filter=L.FILTER_NEAREST)[:, 0]
    tri = sample_texture(*pack, 0, uv, filter=L.FILTER_TRILINEAR, lod=far)[:, 0]
    assert near.var() > 0.2  # point sampling flickers between black and white
    assert tri.var() < 1e-6 and abs(tri.mean() - 0.5) < 1e-4


def test_pack_lays_levels_out_one_after_the_other():
    rng = np.random.default_rng(3)
    imgs = [
        rng.random((4, 8, 3)),
        (rng.random((3, 5)) * 255).astype(np.uint8),
        rng.random((1, 1, 4)).astype(np.float32),
    ]
    texels, levels, textures = pack_textures(imgs)
    assert texels.dtype == np.float32 and levels.dtype == np.int64 and textures.dtype == np.int64
    np.testing.assert_array_equal(textures, [[0, 4], [4, 3], [7, 1]])
    assert levels[0].tolist() == [0, 8, 4] and levels[-1].tolist() == [len(texels) - 1, 1, 1]
    np.testing.assert_array_equal(levels[1:, 0], np.cumsum(levels[:-1, 1] * levels[:-1, 2]))
    # default srgb: integer images are decoded, float ones kept linear
    expect_uint8 = to_linear_rgba(imgs[1], srgb=True).reshape(-1, 4)
    np.testing.assert_allclose(texels[levels[4, 0] : levels[4, 0] + 15], expect_uint8)
    np.testing.assert_allclose(texels[:32, :3], imgs[0].reshape(-1, 3), rtol=1e-6)
    single = pack_textures(imgs[:1], mipmaps=False)
    assert single[1].tolist() == [[0, 8, 4]] and single[2].tolist() == [[0, 1]]


def test_pack_of_nothing_and_bad_flags():
    texels, levels, textures = pack_textures([])
    assert texels.shape == (0, 4) and levels.shape == (0, 3) and textures.shape == (0, 2)
    with pytest.raises(RenderError, match="srgb"):
        pack_textures([np.zeros((2, 2))], srgb=[True, False])

"""Texture sampling kernels against hand-made textures and a tent-filter oracle.

Tolerance: texels are float32; sampling weights are float64, so results agree with the
float64 oracle to 1e-6.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.kernels import layout as L
from durer.render.texture import pack_textures, sample_texture, texture_lod
from tests.kernels import oracles_shade as O

# A 2 x 3 texture, row 0 the top: the red channel numbers the texels 0..5.
#   top:    0 1 2
#   bottom: 3 4 5
HAND = np.zeros((2, 3, 4), np.float32)
HAND[..., 0] = np.arange(6).reshape(2, 3)
HAND[..., 3] = 1.0
PACK = pack_textures([HAND], srgb=[False], mipmaps=False)


def _red(uv, filt, wrap, pack=PACK, lod=None):
    return sample_texture(*pack, 0, np.atleast_2d(uv), filter=filt, wrap=wrap, lod=lod)[:, 0]


def test_nearest_reads_the_texel_under_the_point_with_v_up():
    # texel (i, j) centre: u = (i + 0.5) / 3, v = 1 - (j + 0.5) / 2
    centres = [((i + 0.5) / 3, 1 - (j + 0.5) / 2) for j in range(2) for i in range(3)]
    for wrap in (L.WRAP_REPEAT, L.WRAP_CLAMP):
        np.testing.assert_array_equal(_red(centres, L.FILTER_NEAREST, wrap), np.arange(6))
    assert _red([0.01, 0.01], L.FILTER_NEAREST, L.WRAP_REPEAT)[0] == 3  # v = 0: bottom row


def test_wrap_modes_outside_the_unit_square():
    pts = [(1.1, 0.9), (-0.1, 0.9), (0.5, 1.3), (2.5, -3.4)]
    np.testing.assert_array_equal(_red(pts, L.FILTER_NEAREST, L.WRAP_REPEAT), [0, 2, 4, 1])
    np.testing.assert_array_equal(_red(pts, L.FILTER_NEAREST, L.WRAP_CLAMP), [2, 0, 1, 5])


def test_bilinear_is_exact_between_texel_centres():
    # halfway between texels 0 and 1 (top row), and the middle of 0, 1, 3, 4
    assert _red([1 / 3, 0.75], L.FILTER_BILINEAR, L.WRAP_CLAMP)[0] == pytest.approx(0.5)
    assert _red([1 / 3, 0.5], L.FILTER_BILINEAR, L.WRAP_CLAMP)[0] == pytest.approx(2.0)
    # a quarter of the way from texel 4 to 5 horizontally
    assert _red([(1.5 + 0.25) / 3, 0.25], L.FILTER_BILINEAR, L.WRAP_CLAMP)[0] == pytest.approx(4.25)
    # at the left edge: clamp holds texel 0, repeat blends 0 and 2 equally
    assert _red([0.0, 0.75], L.FILTER_BILINEAR, L.WRAP_CLAMP)[0] == pytest.approx(0.0)
    assert _red([0.0, 0.75], L.FILTER_BILINEAR, L.WRAP_REPEAT)[0] == pytest.approx(1.0)
    # at the top edge (v = 1) repeat blends the top and bottom rows
    assert _red([0.5 / 3, 1.0], L.FILTER_BILINEAR, L.WRAP_REPEAT)[0] == pytest.approx(1.5)


_coord = st.floats(-2.5, 3.5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(_coord, _coord), min_size=1, max_size=8),
    st.sampled_from([L.WRAP_REPEAT, L.WRAP_CLAMP]),
    st.sampled_from([L.FILTER_NEAREST, L.FILTER_BILINEAR]),
)
def test_sampling_matches_the_oracle(uv, wrap, filt):
    img = np.random.default_rng(1).random((5, 7, 4)).astype(np.float32)
    pack = pack_textures([img], srgb=[False])
    uv = np.array(uv)
    got = sample_texture(*pack, 0, uv, filter=filt, wrap=wrap)
    pyr = O.unpack(*pack, 0)
    want = [O.sample(pyr, u, v, 0.0, filt, wrap) for u, v in uv]
    if filt == L.FILTER_NEAREST:  # a point on a cell border may fall either way
        on_edge = [min(abs(u * 7 - round(u * 7)), abs(v * 5 - round(v * 5))) < 1e-9 for u, v in uv]
        keep = ~np.array(on_edge)
        got, want = got[keep], np.array(want).reshape(-1, 4)[keep]
    np.testing.assert_allclose(got, np.array(want).reshape(-1, 4), atol=1e-6)


def _two_level_pack(a, b):
    """A 4 x 4 level of constant a above a 2 x 2 level of constant b (handmade pyramid)."""
    texels = np.concatenate([np.full((16, 4), a), np.full((4, 4), b)]).astype(np.float32)
    return texels, np.array([[0, 4, 4], [16, 2, 2]]), np.array([[0, 2]])


def test_trilinear_blends_the_two_levels_by_the_fractional_lod():
    pack = _two_level_pack(0.2, 1.0)
    lam = np.array([-3.0, 0.0, 0.25, 0.5, 0.9, 1.0, 7.0])
    got = _red(np.full((7, 2), 0.3), L.FILTER_TRILINEAR, L.WRAP_REPEAT, pack, lam)
    t = np.clip(lam, 0, 1)
    np.testing.assert_allclose(got, (1 - t) * 0.2 + t * 1.0, atol=1e-6)
    # nearest and bilinear read level 0 whatever the lod
    for filt in (L.FILTER_NEAREST, L.FILTER_BILINEAR):
        assert np.all(_red(np.full((7, 2), 0.3), filt, L.WRAP_REPEAT, pack, lam) == np.float32(0.2))


def test_trilinear_matches_the_oracle_on_a_real_pyramid():
    rng = np.random.default_rng(2)
    img = rng.random((16, 8, 4)).astype(np.float32)
    pack = pack_textures([img], srgb=[False])
    uv = rng.uniform(-1, 2, (50, 2))
    lam = rng.uniform(-1, 5, 50)
    got = sample_texture(*pack, 0, uv, filter=L.FILTER_TRILINEAR, wrap=L.WRAP_REPEAT, lod=lam)
    pyr = O.unpack(*pack, 0)
    want = [O.sample(pyr, u, v, la, L.FILTER_TRILINEAR, L.WRAP_REPEAT) for (u, v), la in zip(uv, lam)]
    np.testing.assert_allclose(got, want, atol=1e-6)


def test_lod_is_log2_of_the_longer_derivative_in_texels():
    pack = pack_textures([np.zeros((32, 64))], srgb=[False])
    dx = np.array([[1 / 64, 0.0], [0.0, 0.0], [4 / 64, 3 / 32], [0.0, 0.0]])
    dy = np.array([[0.0, 1 / 32], [2 / 64, 0.0], [0.0, 0.0], [0.0, 0.0]])
    got = texture_lod(0, dx, dy, pack[1], pack[2])
    np.testing.assert_allclose(got[:3], [0.0, 1.0, np.log2(5.0)], atol=1e-12)
    assert got[3] < -1e20  # no derivative: level 0 after clamping


def test_non_finite_coordinates_do_not_read_out_of_bounds():
    uv = np.array([[np.nan, 0.5], [np.inf, -np.inf], [1e300, -1e300]])
    for filt in (L.FILTER_NEAREST, L.FILTER_BILINEAR, L.FILTER_TRILINEAR):
        for wrap in (L.WRAP_REPEAT, L.WRAP_CLAMP):
            out = sample_texture(*PACK, 0, uv, filter=filt, wrap=wrap, lod=np.array([np.nan, 1, 2]))
            assert np.all(np.isfinite(out)) and np.all((out[:, 0] >= 0) & (out[:, 0] <= 5))


def test_sample_texture_rejects_bad_arguments():
    with pytest.raises(RenderError, match="texture id"):
        sample_texture(*PACK, 1, np.zeros((1, 2)))
    with pytest.raises(RenderError, match="uv must have shape"):
        sample_texture(*PACK, 0, np.zeros((1, 3)))
    with pytest.raises(RenderError, match="unknown filter"):
        sample_texture(*PACK, 0, np.zeros((1, 2)), filter=5)
    with pytest.raises(RenderError, match="lod must have shape"):
        sample_texture(*PACK, 0, np.zeros((2, 2)), lod=np.zeros(3))

"""durer.math.color against published sRGB values, the standard's own consistency and round
trips over every 8- and 16-bit code."""

import numpy as np
import pytest

from durer.math import (
    MathError,
    from_uint8,
    from_uint16,
    linear_from_srgb,
    srgb_from_linear,
    to_uint8,
    to_uint16,
)


def test_known_values():
    assert srgb_from_linear(0.5) == pytest.approx(0.7353569830524495, abs=1e-15)
    assert linear_from_srgb(0.5) == pytest.approx(0.21404114048223255, abs=1e-15)
    assert srgb_from_linear(0.0) == 0.0 and srgb_from_linear(1.0) == pytest.approx(1.0, 1e-15)
    assert linear_from_srgb(1.0) == pytest.approx(1.0, abs=1e-15)
    # 18% grey, the photographers' middle grey, encodes to about 46%
    assert srgb_from_linear(0.18) == pytest.approx(0.4613561295004, abs=1e-12)
    # on the linear segment the slope is exactly 12.92
    assert srgb_from_linear(0.001) == pytest.approx(0.01292, abs=1e-16)
    assert linear_from_srgb(0.02) == pytest.approx(0.02 / 12.92, abs=1e-16)


def test_the_two_segments_meet_at_the_knee():
    # the standard's constants make the curve continuous to about 1e-8 at L = 0.0031308
    below = 12.92 * 0.0031308
    above = 1.055 * 0.0031308 ** (1 / 2.4) - 0.055
    assert abs(below - above) < 1e-7
    assert srgb_from_linear(0.0031308) == pytest.approx(below, abs=1e-7)
    x = np.array([0.0031308 - 1e-12, 0.0031308 + 1e-12])
    assert abs(np.diff(srgb_from_linear(x))[0]) < 1e-7


def test_round_trips_and_monotonicity():
    x = np.linspace(0.0, 1.0, 10001)
    e = srgb_from_linear(x)
    assert np.all(np.diff(e) > 0)
    np.testing.assert_allclose(linear_from_srgb(e), x, atol=1e-14)
    np.testing.assert_allclose(srgb_from_linear(linear_from_srgb(x)), x, atol=1e-14)
    assert np.all(e[1:-1] > x[1:-1])  # encoding brightens every value in (0, 1)


def test_dtypes_and_out_of_range_values():
    x32 = np.array([0.0, 0.25, 1.0], dtype=np.float32)
    assert srgb_from_linear(x32).dtype == np.float32
    assert linear_from_srgb(x32).dtype == np.float32
    assert srgb_from_linear([0, 1]).dtype == np.float64
    np.testing.assert_allclose(srgb_from_linear(x32), srgb_from_linear(x32.astype(float)), rtol=1e-7)
    assert srgb_from_linear(-0.1) == pytest.approx(-1.292)  # the linear segment continues
    assert srgb_from_linear(2.0) == pytest.approx(1.055 * 2 ** (1 / 2.4) - 0.055)
    assert np.isnan(srgb_from_linear(np.nan))
    with pytest.raises(MathError):
        srgb_from_linear("bright")


def test_to_uint8_rounds_to_nearest_and_clamps():
    assert to_uint8(0.5).item() == 188  # 0.73536 * 255 = 187.52
    assert to_uint8(0.5, gamma=False).item() == 128  # 127.5 rounds up
    codes = np.arange(256)
    np.testing.assert_array_equal(to_uint8((codes + 0.49) / 255, gamma=False), np.minimum(codes, 255))
    np.testing.assert_array_equal(to_uint8((codes[:-1] + 0.51) / 255, gamma=False), codes[:-1] + 1)
    img = np.array([-1.0, 0.0, 1.0, 7.0, np.nan, np.inf, -np.inf])
    np.testing.assert_array_equal(to_uint8(img), [0, 0, 255, 255, 0, 255, 0])
    assert to_uint8(np.zeros((3, 4, 3))).dtype == np.uint8
    assert to_uint16(0.5, gamma=False).item() == 32768
    assert to_uint16(0.5).item() == round(0.7353569830524495 * 65535)
    assert to_uint16(np.ones((2, 2))).dtype == np.uint16


def test_every_code_survives_the_round_trip():
    c8 = np.arange(256, dtype=np.uint8)
    for gamma in (True, False):
        np.testing.assert_array_equal(to_uint8(from_uint8(c8, gamma), gamma), c8)
    c16 = np.arange(65536, dtype=np.uint16)
    for gamma in (True, False):
        np.testing.assert_array_equal(to_uint16(from_uint16(c16, gamma, dtype=np.float64), gamma), c16)
    f = from_uint8(c8)
    assert f.dtype == np.float32 and f[0] == 0.0 and f[-1] == 1.0
    np.testing.assert_allclose(from_uint8(np.array([128])), [linear_from_srgb(128 / 255)], rtol=1e-7)


def test_alpha_stays_linear():
    rgba = np.full((1, 1, 4), 0.5)
    np.testing.assert_array_equal(to_uint8(rgba)[0, 0], [188, 188, 188, 128])
    np.testing.assert_array_equal(to_uint8(rgba, alpha=False)[0, 0], [188, 188, 188, 188])
    grey_alpha = np.full((2, 2, 2), 0.5)
    np.testing.assert_array_equal(to_uint8(grey_alpha)[0, 0], [188, 128])
    rgb = np.full((1, 1, 3), 0.5)
    np.testing.assert_array_equal(to_uint8(rgb)[0, 0], [188, 188, 188])
    back = from_uint8(np.array([[[188, 188, 188, 128]]], dtype=np.uint8))
    assert back[0, 0, 3] == pytest.approx(128 / 255)
    assert back[0, 0, 0] == pytest.approx(linear_from_srgb(188 / 255), rel=1e-6)
    with pytest.raises(MathError):
        to_uint8(np.array([0.5]), alpha=True)


def test_from_integers_validates():
    with pytest.raises(MathError, match="integers"):
        from_uint8(np.array([0.5]))
    with pytest.raises(MathError, match="0, 255"):
        from_uint8(np.array([300]))
    with pytest.raises(MathError, match="0, 65535"):
        from_uint16(np.array([-1]))

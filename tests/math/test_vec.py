"""durer.math.vec against analytic facts: unit length, Snell's law, mirror symmetry."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.math import MathError, cross, dot, norm, normalize, reflect, refract

RNG_SEED = 1234


def _unit_rows(n, rng):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def test_normalize_gives_unit_rows_along_the_same_direction():
    rng = np.random.default_rng(RNG_SEED)
    v = rng.normal(size=(200, 3)) * rng.uniform(1e-3, 1e3, size=(200, 1))
    u = normalize(v)
    assert u.shape == v.shape and u.dtype == np.float64
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.cross(u, v), 0.0, atol=1e-9 * np.abs(v).max())
    assert np.all(np.sum(u * v, axis=1) > 0)


def test_normalize_single_vector_and_higher_dimensions():
    np.testing.assert_allclose(normalize([3.0, 4.0]), [0.6, 0.8], atol=1e-15)
    np.testing.assert_allclose(normalize([0.0, 0.0, -2.0]), [0.0, 0.0, -1.0])
    batch = normalize(np.ones((2, 5, 4)))
    np.testing.assert_allclose(batch, 0.5)


def test_normalize_zero_raises_naming_the_row_or_keeps_zeros():
    v = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 2.0, 0.0]])
    with pytest.raises(MathError, match="row 1"):
        normalize(v)
    with pytest.raises(ValueError):  # MathError is also a ValueError
        normalize([0.0, 0.0, 0.0])
    kept = normalize(v, zero="keep")
    np.testing.assert_array_equal(kept, [[1, 0, 0], [0, 0, 0], [0, 1, 0]])
    with pytest.raises(MathError):
        normalize(v, zero="nan")


def test_norm_dot_cross_against_explicit_formulas():
    rng = np.random.default_rng(RNG_SEED)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    np.testing.assert_allclose(norm(a), np.sqrt(a[:, 0] ** 2 + a[:, 1] ** 2 + a[:, 2] ** 2))
    np.testing.assert_allclose(dot(a, b), [x @ y for x, y in zip(a, b)], rtol=1e-13)
    expected = np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )
    np.testing.assert_allclose(cross(a, b), expected, rtol=1e-13, atol=1e-15)
    # right-handed: x cross y = z
    np.testing.assert_array_equal(cross([1, 0, 0], [0, 1, 0]), [0, 0, 1])
    # broadcasting one vector against a batch
    np.testing.assert_allclose(dot(a, [1.0, 0.0, 0.0]), a[:, 0])


def test_bad_shapes_raise_math_error():
    with pytest.raises(MathError):
        dot([1.0, 2.0], [1.0, 2.0, 3.0])
    with pytest.raises(MathError):
        cross([1.0, 2.0], [3.0, 4.0])
    with pytest.raises(MathError):
        norm(3.0)
    with pytest.raises(MathError):
        normalize([np.nan, 1.0, 0.0])
    with pytest.raises(MathError):
        reflect([[1.0, 0.0]], [[0.0, 1.0]])


def test_reflect_mirrors_the_normal_component_only():
    rng = np.random.default_rng(RNG_SEED)
    d = rng.normal(size=(100, 3))
    n = _unit_rows(100, rng)
    r = reflect(d, n)
    dn = np.sum(d * n, axis=1)
    np.testing.assert_allclose(np.sum(r * n, axis=1), -dn, atol=1e-12)  # angle out = angle in
    np.testing.assert_allclose(r - np.sum(r * n, 1)[:, None] * n, d - dn[:, None] * n, atol=1e-12)  # tangent part kept
    np.testing.assert_allclose(reflect(r, n), d, atol=1e-12)  # an involution
    np.testing.assert_allclose(reflect(r, -n), d, atol=1e-12)  # either side of the surface
    np.testing.assert_allclose(reflect([1.0, -1.0, 0.0], [0.0, 1.0, 0.0]), [1.0, 1.0, 0.0])


def _sin_between(a, b):
    return np.linalg.norm(np.cross(a, b), axis=-1)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(theta=st.floats(0.0, 1.5), phi=st.floats(-np.pi, np.pi), eta=st.floats(0.3, 2.5))
def test_refract_obeys_snells_law(theta, phi, eta):
    n = np.array([0.0, 0.0, 1.0])
    # incoming from above, at angle theta to the normal, in the plane at azimuth phi
    d = np.array([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), -np.cos(theta)])
    t, tir = refract(d, n, eta)
    critical = eta * np.sin(theta) > 1.0
    if abs(eta * np.sin(theta) - 1.0) < 1e-9:
        return  # grazing transmission: either answer is right to rounding
    assert bool(tir) == critical
    np.testing.assert_allclose(np.linalg.norm(t), 1.0, atol=1e-12)
    # t lies in the plane of incidence
    assert abs(np.dot(np.cross(d, n), t)) < 1e-12  # triple product
    if critical:
        np.testing.assert_allclose(t, reflect(d, n), atol=1e-12)
    else:
        assert t[2] <= 0.0  # it went through the surface
        np.testing.assert_allclose(_sin_between(t, -n), eta * np.sin(theta), atol=1e-12)
        if theta > 1e-6:  # and on the far side of the normal from where it came
            assert np.dot(t[:2], d[:2]) > 0.0


def test_refract_special_cases_and_batches():
    rng = np.random.default_rng(RNG_SEED)
    d = _unit_rows(30, rng)
    n = np.tile([0.0, 1.0, 0.0], (30, 1))
    d[:, 1] = -np.abs(d[:, 1])  # all incoming from above the y = 0 plane
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    t, tir = refract(d, n, 1.0)  # equal indices: no bending
    np.testing.assert_allclose(t, d, atol=1e-12)
    assert not tir.any() and tir.shape == (30,)
    t, tir = refract([0.0, -1.0, 0.0], [0.0, 1.0, 0.0], 1.7)  # normal incidence goes straight
    np.testing.assert_allclose(t, [0.0, -1.0, 0.0], atol=1e-15)
    # glass to air (1.5 -> 1.0): critical angle asin(1 / 1.5) = 41.8 degrees
    angles = np.radians([30.0, 41.0, 42.5, 80.0])
    d = np.stack([np.sin(angles), -np.cos(angles), np.zeros(4)], axis=1)
    t, tir = refract(d, np.array([0.0, 1.0, 0.0]), 1.5)
    np.testing.assert_array_equal(tir, [False, False, True, True])
    # per-row eta
    t2, tir2 = refract(d, np.array([0.0, 1.0, 0.0]), np.array([1.5, 1.5, 1.0, 1.0]))
    np.testing.assert_array_equal(tir2, [False, False, False, False])
    np.testing.assert_allclose(t2[2:], d[2:], atol=1e-12)
    with pytest.raises(MathError):
        refract(d, [0.0, 1.0, 0.0], 0.0)

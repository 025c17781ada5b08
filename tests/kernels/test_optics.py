"""Reflection, Snell's law with total internal reflection, and Schlick's Fresnel term against
the exact Fresnel equations."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.kernels.optics import reflect, refract, schlick


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def fresnel_exact(cos_i, cos_t, n1, n2):
    """Unpolarised reflectance (R_s + R_p) / 2 of the Fresnel equations."""
    rs = ((n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t)) ** 2
    rp = ((n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i)) ** 2
    return 0.5 * (rs + rp)


@settings(max_examples=60, deadline=None)
@given(theta=st.floats(0.0, 1.5), phi=st.floats(0.0, 6.28), n1=st.floats(1.0, 2.5), n2=st.floats(1.0, 2.5))
def test_refraction_obeys_snell_or_reflects_totally(theta, phi, n1, n2):
    n = np.array([0.0, 0.0, 1.0])  # the surface faces the incoming ray
    d = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), -math.cos(theta)])
    tx, ty, tz, cos_t, ok = refract(*d, *n, n1 / n2)
    sin_t = n1 / n2 * math.sin(theta)
    assert ok == (sin_t <= 1.0) or abs(sin_t - 1.0) < 1e-12
    if ok:
        t = np.array([tx, ty, tz])
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-12)
        assert n1 * math.sin(theta) == pytest.approx(n2 * np.linalg.norm(t[:2]), abs=1e-12)
        assert tz < 0 and cos_t == pytest.approx(-tz, abs=1e-12)  # it goes on through
        assert abs(np.cross(d, n) @ t) < 1e-12  # in the plane of incidence


def test_refraction_on_a_tilted_surface_is_snell_in_its_frame():
    """A random surface orientation: the angles to the normal obey Snell's law."""
    rng = np.random.default_rng(1)
    for _ in range(50):
        n = unit(rng.normal(size=3))
        d = unit(rng.normal(size=3))
        if d @ n > 0:
            d = -d
        eta = rng.uniform(0.6, 1.6)
        tx, ty, tz, cos_t, ok = refract(*d, *n, eta)
        sin_i = np.linalg.norm(np.cross(d, n))
        if eta * sin_i > 1.0:
            assert not ok
            continue
        t = np.array([tx, ty, tz])
        assert ok and np.linalg.norm(t) == pytest.approx(1.0, abs=1e-12)
        assert np.linalg.norm(np.cross(t, n)) == pytest.approx(eta * sin_i, abs=1e-12)
        assert -(t @ n) == pytest.approx(cos_t, abs=1e-12) and cos_t > 0


def test_the_critical_angle_separates_refraction_from_total_internal_reflection():
    n1, n2 = 1.5, 1.0
    crit = math.asin(n2 / n1)
    for theta, expected in ((crit - 1e-9, True), (crit + 1e-9, False)):
        d = (math.sin(theta), 0.0, -math.cos(theta))
        assert refract(*d, 0.0, 0.0, 1.0, n1 / n2)[4] is expected
    # just below the critical angle the ray leaves grazing the surface
    tx, _, tz, _, _ = refract(math.sin(crit - 1e-9), 0.0, -math.cos(crit - 1e-9), 0, 0, 1, 1.5)
    assert tx == pytest.approx(1.0, abs=1e-4) and abs(tz) < 1e-3


def test_reflection_mirrors_about_the_normal():
    rng = np.random.default_rng(0)
    for _ in range(20):
        d, n = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        r = np.array(reflect(*d, *n))
        assert np.linalg.norm(r) == pytest.approx(1.0)
        assert r @ n == pytest.approx(-(d @ n))  # normal component flipped
        np.testing.assert_allclose(r - (r @ n) * n, d - (d @ n) * n, atol=1e-12)  # tangent kept
        # the angle of reflection is the angle of incidence, in the plane of d and n
        assert math.acos(np.clip(r @ n, -1, 1)) == pytest.approx(math.acos(np.clip(-(d @ n), -1, 1)))
        assert abs(np.cross(d, n) @ r) < 1e-12


def test_schlick_at_normal_and_grazing_incidence():
    r0 = ((1.0 - 1.5) / 2.5) ** 2
    assert schlick(1.0, 1.0, 1.0, 1.5) == pytest.approx(r0)  # normal incidence: 4 %
    assert r0 == pytest.approx(fresnel_exact(1.0, 1.0, 1.0, 1.5))  # which is exact there
    assert schlick(0.0, 0.5, 1.0, 1.5) == pytest.approx(1.0)  # grazing: a mirror
    # leaving glass, the cosine on the air side counts: the same reflectance both ways
    assert schlick(0.9, 0.3, 1.5, 1.0) == pytest.approx(schlick(0.3, 0.9, 1.0, 1.5))


@pytest.mark.parametrize(("n", "bound"), [(1.33, 0.065), (1.5, 0.04), (1.8, 0.04)])
def test_schlick_is_within_its_known_error_of_the_exact_fresnel_equations(n, bound):
    """Schlick's approximation against (R_s + R_p) / 2 over all angles of incidence, entering
    and leaving (below the critical angle); its largest error for glass is about 0.036,
    near grazing incidence, and a few hundredths around it."""
    worst = 0.0
    for theta in np.linspace(0.0, 0.5 * math.pi - 1e-6, 400):
        d = (math.sin(theta), 0.0, -math.cos(theta))
        _, _, _, cos_t, ok = refract(*d, 0.0, 0.0, 1.0, 1.0 / n)  # entering
        assert ok
        ci = math.cos(theta)
        worst = max(worst, abs(schlick(ci, cos_t, 1.0, n) - fresnel_exact(ci, cos_t, 1.0, n)))
        # the reverse path, leaving: the ray inside at cos_t, the air side at ci
        back = schlick(cos_t, ci, n, 1.0)
        assert back == pytest.approx(schlick(ci, cos_t, 1.0, n), abs=1e-12)
        assert abs(back - fresnel_exact(cos_t, ci, n, 1.0)) <= bound
    assert worst <= bound
    assert worst > 0.2 * bound  # an approximation, not the exact formula

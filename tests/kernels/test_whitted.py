"""The tracer's building blocks: Snell's law, reflection, Fresnel, the sample hash, camera rays,
and the adaptive anti-aliasing edge test."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.kernels import whitted as kw
from durer.render.rays import camera_table, primary_rays
from durer.scene.camera import Camera


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


@settings(max_examples=60, deadline=None)
@given(theta=st.floats(0.0, 1.5), phi=st.floats(0.0, 6.28), n1=st.floats(1.0, 2.5),
       n2=st.floats(1.0, 2.5))
def test_refraction_obeys_snell_or_reflects_totally(theta, phi, n1, n2):
    n = np.array([0.0, 0.0, 1.0])  # the surface faces the incoming ray
    d = np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), -math.cos(theta)])
    tx, ty, tz, cos_t, ok = kw.refract(*d, *n, n1 / n2)
    sin_t = n1 / n2 * math.sin(theta)
    assert ok == (sin_t <= 1.0) or abs(sin_t - 1.0) < 1e-12
    if ok:
        t = np.array([tx, ty, tz])
        assert np.linalg.norm(t) == pytest.approx(1.0, abs=1e-12)
        assert n1 * math.sin(theta) == pytest.approx(n2 * np.linalg.norm(t[:2]), abs=1e-12)
        assert tz < 0 and cos_t == pytest.approx(-tz, abs=1e-12)  # it goes on through
        assert abs(np.cross(d, n) @ t) < 1e-12  # in the plane of incidence


def test_the_critical_angle_separates_refraction_from_total_internal_reflection():
    n1, n2 = 1.5, 1.0
    crit = math.asin(n2 / n1)
    for theta, expected in ((crit - 1e-9, True), (crit + 1e-9, False)):
        d = (math.sin(theta), 0.0, -math.cos(theta))
        assert kw.refract(*d, 0.0, 0.0, 1.0, n1 / n2)[4] is expected
    # just below the critical angle the ray leaves grazing the surface
    tx, _, tz, _, _ = kw.refract(math.sin(crit - 1e-9), 0.0, -math.cos(crit - 1e-9), 0, 0, 1, 1.5)
    assert tx == pytest.approx(1.0, abs=1e-4) and abs(tz) < 1e-3


def test_reflection_mirrors_about_the_normal():
    rng = np.random.default_rng(0)
    for _ in range(20):
        d, n = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        r = np.array(kw.reflect(*d, *n))
        assert np.linalg.norm(r) == pytest.approx(1.0)
        assert r @ n == pytest.approx(-(d @ n))  # normal component flipped
        np.testing.assert_allclose(r - (r @ n) * n, d - (d @ n) * n, atol=1e-12)  # tangent kept


def test_schlick():
    r0 = ((1.0 - 1.5) / 2.5) ** 2
    assert kw.schlick(1.0, 1.0, 1.0, 1.5) == pytest.approx(r0)  # normal incidence: 4 %
    assert kw.schlick(0.0, 0.5, 1.0, 1.5) == pytest.approx(1.0)  # grazing: a mirror
    # leaving glass, the cosine on the air side counts: the same reflectance both ways
    assert kw.schlick(0.9, 0.3, 1.5, 1.0) == pytest.approx(kw.schlick(0.3, 0.9, 1.0, 1.5))


def test_the_sample_hash_is_deterministic_and_uniform():
    n = 20000
    u = np.array([kw.hash_uniform(7, p, k) for p in range(n // 4) for k in range(4)])
    again = np.array([kw.hash_uniform(7, p, k) for p in range(n // 4) for k in range(4)])
    np.testing.assert_array_equal(u, again)
    assert u.min() >= 0.0 and u.max() < 1.0
    counts = np.histogram(u, bins=20, range=(0, 1))[0]
    chi2 = ((counts - n / 20) ** 2 / (n / 20)).sum()
    assert chi2 < 45  # 19 degrees of freedom: p < 0.001 above 43.8
    other = np.array([kw.hash_uniform(8, p, k) for p in range(n // 4) for k in range(4)])
    assert abs(np.corrcoef(u, other)[0, 1]) < 0.05  # seeds give unrelated streams
    assert kw.hash_uniform(1, 2**40 + 5, 0) != kw.hash_uniform(1, 5, 0)  # high bits count


@pytest.mark.parametrize("camera", [
    Camera.look_at((1, 2, 5), (0, 0, 0), fov_y_deg=50, near=0.1, far=50),
    Camera.look_at((0, 0, 3), (0, 0, 0), kind="frustum", left=-0.1, right=0.05, bottom=-0.04,
                   top=0.06, near=0.1, far=10),
    Camera.look_at((0, 0, 3), (1, 0, 0), kind="orthographic", left=-2, right=2, bottom=-1, top=1,
                   near=-1, far=10),
])
def test_kernel_camera_rays_are_the_public_primary_rays(camera):
    w, h = 7, 5
    o, d, far = primary_rays(camera, w, h, return_far=True)
    m = camera_table(camera, w, h)
    for pix in range(w * h):
        i, j = divmod(pix, w)
        r = kw.camera_ray(m, j + 0.5, i + 0.5)
        np.testing.assert_allclose(r[:3], o[pix], atol=1e-12)
        np.testing.assert_allclose(r[3:6], d[pix], atol=1e-12)
        assert r[6] == pytest.approx(far[pix])


def test_edge_pixels_follow_povray_method_1():
    rng = np.random.default_rng(3)
    w, h = 9, 7
    img = rng.choice([0.0, 0.12, 0.4, 1.4], size=(h, w, 3)).astype(np.float32)
    ids = kw.edge_pixels(img.reshape(-1, 3), w, h, 0.3)
    c = np.clip(img, 0, 1)
    left = np.zeros((h, w), bool)
    up = np.zeros((h, w), bool)
    left[:, 1:] = np.abs(c[:, 1:] - c[:, :-1]).sum(axis=2) > 0.3
    up[1:] = np.abs(c[1:] - c[:-1]).sum(axis=2) > 0.3
    np.testing.assert_array_equal(ids, np.flatnonzero((left | up).ravel()))
    flat = np.full((h * w, 3), 0.5, np.float32)
    assert len(kw.edge_pixels(flat, w, h, 0.3)) == 0


def test_local_lighting_is_the_rasterizers_equation():
    """light_term, one light at a time, sums to durer.kernels.shade.lighting: the two
    renderers light a point alike."""
    from durer.kernels import layout as L
    from durer.kernels.shade import lighting, material_flags
    from tests.kernels.oracles_shade import light, material

    rng = np.random.default_rng(5)
    mats = np.array([material(ks=0.6, shininess=17.0), material(ks=0.4, shininess=2.5),
                     material(ks=0.5, shininess=40.0, specular_model=L.SPEC_BLINN),
                     material(ks=0.0, kd=0.9)])
    flags = np.empty(len(mats), np.int64)
    material_flags(mats, flags)
    lights = np.array([
        light(L.LIGHT_DIRECTIONAL, (0.9, 0.8, 0.7), direction=(-1, -2, -0.5)),
        light(L.LIGHT_POINT, (1.0, 0.5, 0.2), position=(1, 2, 3), kc=0.5, kl=0.2, kq=0.1),
        light(L.LIGHT_SPOT, (0.3, 0.9, 0.4), position=(0, 3, 0), direction=(0, -1, 0.2),
              cos_cutoff=0.8, spot_exponent=6.0),
        light(L.LIGHT_POINT, (0.6, 0.6, 0.6), position=(-2, 1, 1))])
    for _ in range(200):
        p = rng.normal(size=3)
        n, v = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        m = int(rng.integers(len(mats)))
        ref = lighting(*p, *n, *v, mats, m, flags[m], lights, np.zeros(3))
        got = np.zeros(6)
        for li in range(len(lights)):
            got += np.array(kw.light_term(mats, m, lights, li, tuple(p), tuple(n), *v)[:6])
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("kind", [0, 2])  # SHAPE_SPHERE, SHAPE_BOX
def test_the_uv_gradients_of_shapes_are_the_derivatives_of_their_uv(kind):
    """The texture footprint of an analytic shape: its uv gradients against central
    differences of shape_normal_uv's uv along the surface, on shapes placed by random affine
    maps."""
    from durer.kernels.shapes import shape_normal_uv
    from durer.kernels.surface import _shape_uv_gradients

    rng = np.random.default_rng(kind)
    checked = 0
    for _ in range(30):
        m = np.eye(4)
        m[:3, :3] = rng.normal(size=(3, 3)) + 2 * np.eye(3)
        m[:3, 3] = rng.normal(size=3)
        inv = np.linalg.inv(m)[None]
        q = rng.normal(size=3)
        q /= np.linalg.norm(q) if kind == 0 else np.abs(q).max()  # onto the surface

        def on_surface(p, m=m, inv=inv):
            qq = inv[0, :3, :3] @ p + inv[0, :3, 3]
            qq = qq / np.linalg.norm(qq) if kind == 0 else qq
            return m[:3, :3] @ qq + m[:3, 3]

        p = on_surface(m[:3, :3] @ q + m[:3, 3])
        n = np.array(shape_normal_uv(kind, inv, 0, *p)[:3])
        tu, tv = _shape_uv_gradients(kind, inv, 0, *p)
        t = unit(np.cross(n, rng.normal(size=3)))  # a direction along the surface
        h = 1e-6
        ahead = np.array(shape_normal_uv(kind, inv, 0, *on_surface(p + h * t))[3:])
        behind = np.array(shape_normal_uv(kind, inv, 0, *on_surface(p - h * t))[3:])
        near_edge = np.sort(np.abs(q))[-2] > 0.999 if kind == 2 else abs(q[1]) > 0.99
        if np.abs(ahead - behind).max() > 0.5 or near_edge:
            continue  # across the sphere's seam, near a pole or a box edge
        np.testing.assert_allclose([np.dot(tu, t), np.dot(tv, t)], (ahead - behind) / (2 * h),
                                   rtol=1e-4, atol=1e-6)
        checked += 1
    assert checked > 20

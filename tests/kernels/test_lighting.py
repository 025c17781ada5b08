"""One light's term of the lighting equation (durer.kernels.scalar.light_term, which both
renderers call) against a numpy Phong / Blinn-Phong formula with attenuation and spot cone;
the rasterizer's sum over lights; the ray tracer's shadow-terminator origin
(durer.kernels.lighting)."""

import math

import numpy as np
import pytest

from durer.kernels import layout as L
from durer.kernels.lighting import _terminator
from durer.kernels.scalar import light_term, power, whole_exponent
from durer.kernels.shade import lighting, material_flags
from tests.kernels.oracles_shade import light, material


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def term(lrow, p, n, v, kd, ks, shininess, blinn):
    """(diffuse (3), specular (3)) of one light at p from the textbook formulas, in numpy."""
    color = lrow[L.L_COLOR : L.L_COLOR + 3]
    axis = lrow[L.L_DIRECTION : L.L_DIRECTION + 3]
    if lrow[L.L_TYPE] == L.LIGHT_DIRECTIONAL:
        to_light, att = -axis, 1.0
    else:
        offset = lrow[L.L_POSITION : L.L_POSITION + 3] - p
        d = np.linalg.norm(offset)
        to_light = offset / d
        att = 1.0 / (lrow[L.L_KC] + lrow[L.L_KL] * d + lrow[L.L_KQ] * d * d)
        if lrow[L.L_TYPE] == L.LIGHT_SPOT:
            cos_a = -(to_light @ axis)  # the angle between the spot's axis and the point
            att *= cos_a ** lrow[L.L_SPOT_EXPONENT] if cos_a >= lrow[L.L_COS_CUTOFF] else 0.0
    ndl = n @ to_light
    if ndl <= 0.0:
        return np.zeros(3), np.zeros(3)
    if blinn:
        spec = max(n @ unit(to_light + v), 0.0)
    else:
        r = 2.0 * ndl * n - to_light  # the mirror direction of L
        spec = max(r @ v, 0.0)
    return kd * ndl * att * color, ks * spec**shininess * att * color


LIGHTS = np.array(
    [
        light(L.LIGHT_DIRECTIONAL, (0.9, 0.8, 0.7), direction=(-1, -2, -0.5)),
        light(L.LIGHT_POINT, (1.0, 0.5, 0.2), position=(1, 2, 3), kc=0.5, kl=0.2, kq=0.1),
        light(
            L.LIGHT_SPOT, (0.3, 0.9, 0.4), position=(0, 3, 0), direction=(0, -1, 0.2), cos_cutoff=0.8, spot_exponent=6.0
        ),
        light(
            L.LIGHT_SPOT, (0.5, 0.5, 0.9), position=(0, 0, 3), direction=(0, 0, -1), cos_cutoff=0.95, spot_exponent=2.5
        ),
        light(L.LIGHT_POINT, (0.6, 0.6, 0.6), position=(-2, 1, 1)),
    ]
)


@pytest.mark.parametrize("blinn", [False, True])
@pytest.mark.parametrize("shininess", [17.0, 2.5, 0.0])
def test_one_lights_term_is_the_phong_formula_with_attenuation_and_cone(blinn, shininess):
    rng = np.random.default_rng(int(shininess * 10) + blinn)
    kd, ks = 0.7, 0.45
    inside_cone = lit = 0
    for _ in range(300):
        p = rng.normal(size=3)
        n, v = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        for li, row in enumerate(LIGHTS):
            got = light_term(LIGHTS, li, *p, *n, *v, kd, ks, blinn, whole_exponent(shininess), shininess)
            diffuse, specular = term(row, p, n, v, kd, ks, shininess, blinn)
            np.testing.assert_allclose(got[0:3], diffuse, rtol=1e-11, atol=1e-15)
            np.testing.assert_allclose(got[3:6], specular, rtol=1e-11, atol=1e-15)
            if row[L.L_TYPE] == L.LIGHT_DIRECTIONAL:
                np.testing.assert_allclose(got[6:9], -row[L.L_DIRECTION : L.L_DIRECTION + 3])
            else:
                offset = row[L.L_POSITION : L.L_POSITION + 3] - p
                np.testing.assert_allclose(got[6:9], unit(offset), atol=1e-14)
                assert got[9] == pytest.approx(np.linalg.norm(offset), rel=1e-14)
            lit += diffuse.any()
            inside_cone += row[L.L_TYPE] == L.LIGHT_SPOT and diffuse.any()
    assert lit > 300 and inside_cone > 10  # the draws reach both sides and inside the cones


def test_a_spot_light_ends_at_its_cone_with_a_step():
    """Just inside the cutoff the factor is cos^exponent; just outside, nothing."""
    row = light(
        L.LIGHT_SPOT,
        (1, 1, 1),
        position=(0, 0, 0),
        direction=(0, -1, 0),
        cos_cutoff=math.cos(math.radians(30.0)),
        spot_exponent=4.0,
    )
    lights = row[None]
    n = (0.0, 1.0, 0.0)
    for angle, expect_lit in ((29.9, True), (30.1, False)):
        a = math.radians(angle)
        p = (math.sin(a), -math.cos(a), 0.0)  # one unit from the light
        d = light_term(lights, 0, *p, *n, 0.0, 1.0, 0.0, 1.0, 0.0, False, 1, 1.0)
        expected = math.cos(a) * math.cos(a) ** 4 if expect_lit else 0.0  # N.L x cos^4
        assert d[0] == pytest.approx(expected, rel=1e-12)


def test_the_rasterizers_lighting_sums_the_light_terms():
    """durer.kernels.shade.lighting is ka Ia plus the sum of light_term over the lights, the
    specular colour applied to the sum: the two renderers light a point alike."""
    rng = np.random.default_rng(5)
    mats = np.array(
        [
            material(ks=0.6, shininess=17.0),
            material(ks=0.4, shininess=2.5),
            material(ks=0.5, shininess=40.0, specular_model=L.SPEC_BLINN, specular_color=(0.9, 0.5, 0.2)),
            material(ks=0.0, kd=0.9),
        ]
    )
    flags = np.empty(len(mats), np.int64)
    material_flags(mats, flags)
    ambient = np.array([0.1, 0.2, 0.3])
    for _ in range(200):
        p = rng.normal(size=3)
        n, v = unit(rng.normal(size=3)), unit(rng.normal(size=3))
        m = int(rng.integers(len(mats)))
        row = mats[m]
        ref = lighting(*p, *n, *v, mats, m, flags[m], LIGHTS, ambient)
        diffuse = row[L.M_KA] * ambient
        specular = np.zeros(3)
        for lrow in LIGHTS:
            dd, ss = term(
                lrow, p, n, v, row[L.M_KD], row[L.M_KS], row[L.M_SHININESS], row[L.M_SPECULAR_MODEL] == L.SPEC_BLINN
            )
            diffuse, specular = diffuse + dd, specular + ss
        specular *= row[L.M_SPECULAR_COLOR : L.M_SPECULAR_COLOR + 3]
        np.testing.assert_allclose(ref[:3], diffuse, rtol=1e-11, atol=1e-15)
        np.testing.assert_allclose(ref[3:], specular, rtol=1e-11, atol=1e-15)


@pytest.mark.parametrize(
    ("x", "e"), [(0.3, 0.0), (0.0, 0.0), (0.7, 1.0), (0.9, 17.0), (0.5, 1024.0), (0.8, 2.5), (0.6, 1025.0), (0.0, 3.0)]
)
def test_power_is_float_pow_and_exact_for_whole_exponents(x, e):
    assert power(x, e) == pytest.approx(x**e, rel=1e-12, abs=1e-300)
    assert whole_exponent(e) == (int(e) if e == int(e) and e <= 1024 else -1)


def test_the_terminator_point_is_raised_to_the_corners_tangent_planes():
    """Hanika's shadow-terminator origin, on a triangle cut from the unit sphere with its
    radial vertex normals: a point below the sphere rises towards it, by the blend of its
    lifts onto the corners' tangent planes, stays where it is on a flat-shaded triangle, and stays put when the
    normals point to the other side (sign -1: the point is above the back's planes)."""
    rng = np.random.default_rng(7)
    corners = np.array([unit(c) for c in ((1, 0.2, 0.1), (0.3, 1, 0.2), (0.2, 0.1, 1))])
    faces = np.array([[0, 1, 2]], np.int32)
    face_n = unit(np.cross(corners[1] - corners[0], corners[2] - corners[0]))
    flat = np.tile(face_n, (3, 1))
    for _ in range(30):
        bu, bv = rng.dirichlet((1, 1, 1))[1:]
        p = (1 - bu - bv) * corners[0] + bu * corners[1] + bv * corners[2]
        q = np.array(_terminator(corners, corners, faces, 0, bu, bv, tuple(p), 1.0))
        assert np.linalg.norm(q) > np.linalg.norm(p)  # raised towards the sphere
        assert all((q - p) @ c >= 0.0 for c in corners)  # higher over every tangent plane
        # q - p is the barycentric blend of each corner's lift along its normal
        lift = sum(w * (c @ (c - p)) * c for w, c in zip((1 - bu - bv, bu, bv), corners))
        np.testing.assert_allclose(q - p, lift, atol=1e-12)
        flat_q = _terminator(corners, flat, faces, 0, bu, bv, tuple(p), 1.0)
        np.testing.assert_allclose(flat_q, p, atol=1e-12)
        back = _terminator(corners, corners, faces, 0, bu, bv, tuple(p), -1.0)
        np.testing.assert_allclose(back, p, atol=0)

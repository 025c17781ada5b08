"""What a ray hits and the surface there (durer.kernels.surface): the shape intersections of
the closest-hit loop against the analytic roots, back-face culling of shapes, the hit point
and its offset, a triangle's interpolated attributes, the checkerboard, and the uv gradients
of the texture footprint."""

import math

import numpy as np
import pytest

from durer.kernels import layout as L
from durer.kernels.intersect import CULL_BACK, CULL_FRONT
from durer.kernels.records import Accel, Geometry, Shapes, Tables
from durer.kernels.shapes import MISS, shape_normal_uv
from durer.kernels.surface import (
    FAST_AXES,
    FAST_COLUMNS,
    FAST_CULLABLE,
    FAST_EXTENT,
    FAST_GENERAL,
    FAST_PLANE,
    FAST_SPHERE,
    NO_FOOT,
    REL_OFFSET,
    _shape_culled,
    _shape_t,
    _shape_uv_gradients,
    base_color,
    hit_point,
    lift,
    surface_at,
)
from tests.kernels.oracles_shade import empty_pack, material


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def shapes(kinds, world_from_object, fast_rows, cullable=0.0):
    """A Shapes bundle: one row per shape, no bounding balls (radius -1)."""
    n = len(kinds)
    fast = np.zeros((n, FAST_COLUMNS))
    fast[:, :6] = fast_rows
    fast[:, FAST_EXTENT : FAST_EXTENT + 4] = (-np.inf, np.inf, -np.inf, np.inf)
    fast[:, FAST_CULLABLE] = cullable
    inv = np.linalg.inv(np.asarray(world_from_object, float))
    fast[:, FAST_AXES : FAST_AXES + 8] = inv[:, [0, 2], :].reshape(-1, 8)
    bound = np.tile([0.0, 0.0, 0.0, -1.0], (n, 1))
    return Shapes(np.asarray(kinds, np.int32), inv, np.zeros(n, np.int32), np.arange(n, dtype=np.int32), bound, fast)


def placed(scale, offset):
    m = np.diag([*scale, 1.0])
    m[:3, 3] = offset
    return m


def first_root(a, b, c, t_min=0.0):
    """Smallest root of a t^2 + b t + c above t_min, or MISS."""
    disc = b * b - 4 * a * c
    if disc < 0:
        return MISS
    roots = sorted(((-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)))
    return next((t for t in roots if t > t_min), MISS)


def random_rays(rng, n, spread=3.0):
    for _ in range(n):
        o = rng.normal(size=3) * spread
        yield o, unit(rng.normal(size=3) * 0.5 - o / np.linalg.norm(o))  # roughly inwards


def test_a_round_sphere_is_hit_at_the_root_of_its_quadratic():
    """The world-space form (FAST_SPHERE) and the object-space path (FAST_GENERAL) of one
    sphere: |o + t d - c|^2 = r^2."""
    c, r = np.array([0.3, -0.2, 0.5]), 1.3
    m = placed((r, r, r), c)
    fast = shapes([L.SHAPE_SPHERE], [m], [(FAST_SPHERE, *c, r * r, 1.0 / r)])
    general = shapes([L.SHAPE_SPHERE], [m], [(FAST_GENERAL, 0, 0, 0, 0, 0)])
    rng = np.random.default_rng(0)
    hits = 0
    for o, d in random_rays(rng, 200):
        oc = o - c
        want = first_root(1.0, 2 * d @ oc, oc @ oc - r * r)
        for shp in (fast, general):
            t = _shape_t(shp, 0, *o, *d, 0.0, MISS)
            assert t == pytest.approx(want, rel=1e-9) if want < MISS else t == MISS
        hits += want < MISS
        assert _shape_t(fast, 0, *o, *d, 0.0, 0.5 * want) == MISS or want == MISS  # t_max
    assert 40 < hits < 200


def test_an_ellipsoid_and_a_box_are_hit_at_their_analytic_distances():
    """A stretched sphere: the quadratic in object space; a box: the slab intervals."""
    scale, off = np.array([2.0, 0.5, 1.0]), np.array([0.1, 0.2, -0.3])
    shp = shapes([L.SHAPE_SPHERE, L.SHAPE_BOX], [placed(scale, off)] * 2, [(FAST_GENERAL, 0, 0, 0, 0, 0)] * 2)
    rng = np.random.default_rng(1)
    hits = [0, 0]
    for o, d in random_rays(rng, 200):
        qo, qd = (o - off) / scale, d / scale  # the ray in object space: the same t
        want = first_root(qd @ qd, 2 * qd @ qo, qo @ qo - 1.0)
        t = _shape_t(shp, 0, *o, *d, 0.0, MISS)
        assert t == pytest.approx(want, rel=1e-9) if want < MISS else t == MISS
        with np.errstate(divide="ignore"):
            lo, hi = (-1.0 - qo) / qd, (1.0 - qo) / qd
        near, far = np.minimum(lo, hi).max(), np.maximum(lo, hi).min()
        box = MISS if near > far or far <= 0 else (near if near > 0 else far)
        t = _shape_t(shp, 1, *o, *d, 0.0, MISS)
        assert t == pytest.approx(box, rel=1e-9) if box < MISS else t == MISS
        hits[0] += want < MISS
        hits[1] += box < MISS
    assert min(hits) > 30


def test_a_plane_is_hit_where_the_ray_crosses_it_within_its_square():
    n, height = unit((0.2, 1.0, -0.1)), -0.4
    m = np.eye(4)
    m[:3, 1] = n  # object y is the normal
    m[:3, 0] = unit(np.cross(n, (0, 0, 1)))
    m[:3, 2] = np.cross(m[:3, 0], n)
    m[:3, 3] = height * n
    shp = shapes([L.SHAPE_PLANE], [m], [(FAST_PLANE, *n, height, 0.0)])
    shp.fast[0, FAST_EXTENT : FAST_EXTENT + 4] = (-1.0, 2.0, -0.5, 0.5)
    rng = np.random.default_rng(2)
    inside = outside = 0
    for o, d in random_rays(rng, 300):
        den = n @ d
        t = (height - n @ o) / den
        q = np.linalg.inv(m) @ np.append(o + t * d, 1.0)  # object x, z of the crossing
        on = t > 0 and -1.0 <= q[0] <= 2.0 and -0.5 <= q[2] <= 0.5
        got = _shape_t(shp, 0, *o, *d, 0.0, MISS)
        if on:
            assert got == pytest.approx(t, rel=1e-10)
            inside += 1
        else:
            assert got == MISS
            outside += t > 0
    assert inside > 10 and outside > 10


def test_shape_culling_drops_the_faces_seen_from_the_wrong_side():
    """CULL_BACK drops a sphere's hit from inside (its outward normal along the ray), keeps
    it from outside; CULL_FRONT the other way round; never without the cullable flag."""
    shp = shapes([L.SHAPE_SPHERE], [np.eye(4)], [(FAST_SPHERE, 0, 0, 0, 1.0, 1.0)], 1.0)
    o, d = np.array([0.0, 0.0, 3.0]), np.array([0.0, 0.0, -1.0])
    t_front = _shape_t(shp, 0, *o, *d, 0.0, MISS)
    t_back = _shape_t(shp, 0, *o, *d, t_front, MISS)
    assert (t_front, t_back) == pytest.approx((2.0, 4.0))
    assert not _shape_culled(shp, 0, *o, *d, t_front, CULL_BACK)
    assert _shape_culled(shp, 0, *o, *d, t_back, CULL_BACK)
    assert _shape_culled(shp, 0, *o, *d, t_front, CULL_FRONT)
    shp.fast[0, FAST_CULLABLE] = 0.0
    assert not _shape_culled(shp, 0, *o, *d, t_back, CULL_BACK)


def test_the_hit_point_and_its_offset_off_the_surface():
    """A triangle's hit recomputed from its barycentrics is the ray's point; lift moves it
    by REL_OFFSET x magnitude along the normal, to the side asked for."""
    v0, e1, e2 = np.array([1.0, 2.0, -3.0]), np.array([0.5, 0.0, 0.1]), np.array([0.0, 0.7, 0.2])
    tri = np.array([[*v0, *e1, *e2]])
    none = np.zeros(0, np.int32)
    acc = Accel(np.zeros(0), none, tri, np.zeros(4), none, np.zeros(0, np.uint8), none, np.zeros((0, 3), np.int32))
    bu, bv = 0.25, 0.4
    p = v0 + bu * e1 + bv * e2
    o = np.array([0.0, 0.0, 0.0])
    t = np.linalg.norm(p - o)
    d = (p - o) / t
    px, py, pz, mag = hit_point(acc, 0, 0, bu, bv, *o, *d, t)
    np.testing.assert_allclose((px, py, pz), p, atol=1e-14)
    assert mag == pytest.approx(max(np.abs(v0) + np.abs(e1) + np.abs(e2)))
    g = unit(np.cross(e1, e2))
    for side in (1.0, -1.0):
        q = np.array(lift((px, py, pz), tuple(g), side, mag))
        step = side * REL_OFFSET * mag  # a few hundred ulps of p: p's rounding is 1e-3 of it
        assert (q - p) @ g == pytest.approx(step, rel=1e-2)
        assert np.linalg.norm(np.cross(q - p, g)) < 1e-2 * abs(step)
    # a shape's hit is o + t d, magnitude |o| + t
    sx, sy, sz, smag = hit_point(acc, 1, -1, 0, 0, *o, *d, t)
    np.testing.assert_allclose((sx, sy, sz), o + t * d)
    assert smag == pytest.approx(t)


def _one_triangle(normals, colors, mat):
    positions = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    uvs = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    faces = np.array([[0, 1, 2]], np.int32)
    geo = Geometry(
        positions,
        np.asarray(normals, float),
        uvs,
        np.asarray(colors, float),
        faces,
        np.zeros(1, np.uint32),
        np.array([7], np.int32),
        np.zeros((0, 3)),
        np.zeros((0, 3)),
    )
    texels, levels, textures = empty_pack()
    tab = Tables(np.array([mat]), np.zeros((0, L.LIGHT_FIELDS)), np.zeros(3), texels, levels, textures)
    empty = shapes([], np.zeros((0, 4, 4)), np.zeros((0, 6)))
    return geo, tab, empty


def test_a_triangles_surface_interpolates_its_vertex_attributes():
    normals = np.array([unit((0.2, 0.1, 1.0)), unit((-0.3, 0.0, 1.0)), unit((0.0, 0.4, 1.0))])
    colors = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    geo, tab, shp = _one_triangle(normals, colors, material())
    bu, bv = 0.3, 0.5
    w = np.array([1 - bu - bv, bu, bv])
    p = w @ geo.positions
    s = surface_at(geo, shp, tab, 0, 0, bu, bv, *p, NO_FOOT)
    np.testing.assert_allclose(s.n, unit(w @ normals), atol=1e-14)
    np.testing.assert_allclose(s.g, (0, 0, 1), atol=1e-15)  # counter-clockwise: +z
    assert (s.u, s.v) == pytest.approx((bu, bv))
    np.testing.assert_allclose(s.color, w @ colors, atol=1e-15)
    assert (s.material, s.object, s.duv) == (0, 7, (0.0, 0.0, 0.0, 0.0))
    zero = np.zeros((3, 3))  # normals that cancel: the geometric one stands in
    geo, tab, shp = _one_triangle(zero, colors, material())
    np.testing.assert_allclose(surface_at(geo, shp, tab, 0, 0, bu, bv, *p, NO_FOOT).n, (0, 0, 1))


def test_the_checkerboard_colours_the_squares_by_the_parity_of_floor_u_plus_floor_v():
    mat = material(color=(0.9, 0.8, 0.7), checker_scale=3.0, checker_color=(0.1, 0.2, 0.3), opacity=0.6)
    texels, levels, textures = empty_pack()
    tab = Tables(np.array([mat]), np.zeros((0, L.LIGHT_FIELDS)), np.zeros(3), texels, levels, textures)
    rng = np.random.default_rng(4)
    for u, v in rng.uniform(-2, 2, size=(200, 2)):
        odd = (math.floor(3 * u) + math.floor(3 * v)) % 2 == 1
        want = (0.1, 0.2, 0.3) if odd else (0.9, 0.8, 0.7)
        assert base_color(tab, 0, u, v, (0.0, 0.0, 0.0, 0.0)) == pytest.approx((*want, 0.6))


@pytest.mark.parametrize("kind", [0, 2])  # SHAPE_SPHERE, SHAPE_BOX
def test_the_uv_gradients_of_shapes_are_the_derivatives_of_their_uv(kind):
    """The texture footprint of an analytic shape: its uv gradients against central
    differences of shape_normal_uv's uv along the surface, on shapes placed by random affine
    maps."""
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
        np.testing.assert_allclose([np.dot(tu, t), np.dot(tv, t)], (ahead - behind) / (2 * h), rtol=1e-4, atol=1e-6)
        checked += 1
    assert checked > 20

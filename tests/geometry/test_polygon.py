import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.errors import DurerError
from durer.geometry.polygon import (
    barycentric_2d,
    barycentric_3d,
    point_in_triangle,
    polygon_area_2d,
    polygon_area_3d,
    polygon_normal,
    polygon_vector_area,
    triangulate_polygon,
)

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
L_SHAPE = np.array([[0, 0], [2, 0], [2, 1], [1, 1], [1, 2], [0, 2]], float)


def star_polygon(rng, n, wobble=0.8):
    """A random polygon star-shaped about the origin, counter-clockwise: increasing angles less
    than half a turn apart, random radii."""
    t = 2 * np.pi * (np.arange(n) + rng.uniform(0, 0.9, n)) / n
    r = rng.uniform(1 - wobble, 1, n)
    return np.stack([r * np.cos(t), r * np.sin(t)], axis=1)


def comb(teeth=5):
    """A comb of unit-wide teeth 5 high on a base 1 high, counter-clockwise: not star-shaped."""
    pts = [(0.0, 0.0), (2.0 * teeth - 1, 0.0)]
    for k in reversed(range(teeth)):
        pts += [(2.0 * k + 1, 5.0), (2.0 * k, 5.0)]  # top of tooth k, right to left
        if k > 0:
            pts += [(2.0 * k, 1.0), (2.0 * k - 1, 1.0)]  # bottom of the notch to its left
    return np.array(pts)


def even_odd_inside(p, poly):
    """Oracle: ray casting to +x, counting crossings."""
    inside = False
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        if (a[1] > p[1]) != (b[1] > p[1]):
            x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1])
            inside ^= x > p[0]
    return inside


def check_triangulation(poly, tris, allow_zero=False):
    n = len(poly)
    assert tris.shape == (n - 2, 3) and tris.dtype == np.int32
    areas = np.array([polygon_area_2d(poly[t]) for t in tris])
    scale = np.ptp(poly, axis=0).max() ** 2
    assert np.all(areas > (-1e-12 if allow_zero else 1e-12) * scale)  # counter-clockwise
    assert areas.sum() == pytest.approx(polygon_area_2d(poly), rel=1e-9)
    for t in tris:
        assert even_odd_inside(poly[t].mean(axis=0), poly)
    # A triangulation uses each polygon edge once, in its direction, and each diagonal twice,
    # once each way.
    directed = [(t[k], t[(k + 1) % 3]) for t in tris for k in range(3)]
    assert len(set(directed)) == len(directed)
    boundary = {(i, (i + 1) % n) for i in range(n)}
    for a, b in directed:
        assert (a, b) in boundary or (b, a) in set(directed)
    assert boundary <= set(directed)


def test_shoelace_areas_of_known_shapes():
    assert polygon_area_2d(SQUARE) == 1.0
    assert polygon_area_2d(SQUARE[::-1]) == -1.0
    assert polygon_area_2d(L_SHAPE) == 3.0
    k, r = 7, 2.0
    t = 2 * np.pi * np.arange(k) / k
    ngon = r * np.stack([np.cos(t), np.sin(t)], 1)
    assert polygon_area_2d(ngon) == pytest.approx(k / 2 * r**2 * np.sin(2 * np.pi / k))


def test_vector_area_of_a_rotated_polygon():
    rot = Rotation.from_rotvec([0.4, -1.1, 0.7])
    p3 = rot.apply(np.c_[L_SHAPE, np.zeros(6)]) + [100.0, -50.0, 20.0]
    assert polygon_area_3d(p3) == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(polygon_vector_area(p3), 3.0 * rot.apply([0, 0, 1]), atol=1e-11)
    np.testing.assert_allclose(polygon_normal(p3[::-1]), -rot.apply([0, 0, 1]), atol=1e-12)
    with pytest.raises(DurerError):
        polygon_normal([[0, 0, 0], [1, 1, 1], [2, 2, 2]])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_barycentric_coordinates_reconstruct_points(seed):
    rng = np.random.default_rng(seed)
    tri = rng.normal(size=(50, 3, 3))
    w = rng.uniform(-0.5, 1.5, size=(50, 3))
    w[:, 2] = 1 - w[:, 0] - w[:, 1]
    p = np.einsum("nk,nkd->nd", w, tri)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    off_plane = p + rng.normal(size=(50, 1)) * normal  # projection drops this offset
    np.testing.assert_allclose(barycentric_3d(off_plane, tri[:, 0], tri[:, 1], tri[:, 2]), w, atol=1e-7)
    p2, t2 = p[:, :2], tri[:, :, :2]
    w2 = barycentric_2d(p2, t2[:, 0], t2[:, 1], t2[:, 2])
    np.testing.assert_allclose(w2.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("nk,nkd->nd", w2, t2), p2, atol=1e-8)


def test_barycentric_of_degenerate_triangles_is_nan():
    a, b = np.zeros(2), np.ones(2)
    assert np.all(np.isnan(barycentric_2d([0.5, 0.5], a, b, 2 * b)))
    assert np.all(np.isnan(barycentric_3d([0.5, 0.5, 0], [0, 0, 0], [1, 1, 1], [2, 2, 2])))
    assert not point_in_triangle([0.5, 0.5], a, b, 2 * b)


def test_point_in_triangle_against_edge_signs(rng):
    a, b, c = np.array([0.0, 0.0]), np.array([3.0, 0.5]), np.array([1.0, 2.0])
    p = rng.uniform(-1, 4, size=(2000, 2))

    def side(o, u, q):
        return (u[0] - o[0]) * (q[:, 1] - o[1]) - (u[1] - o[1]) * (q[:, 0] - o[0])

    truth = (side(a, b, p) >= 0) & (side(b, c, p) >= 0) & (side(c, a, p) >= 0)
    np.testing.assert_array_equal(point_in_triangle(p, a, b, c), truth)
    np.testing.assert_array_equal(point_in_triangle(p, a, c, b), truth)  # either winding
    edge_point = 0.5 * (a + b)
    outside = edge_point - [0, 1e-6]
    assert point_in_triangle(edge_point, a, b, c)
    assert not point_in_triangle(outside, a, b, c)
    assert point_in_triangle(outside, a, b, c, tol=1e-3)


def test_point_in_triangle_3d_needs_the_plane():
    a, b, c = np.eye(3)
    centre = np.full(3, 1 / 3)
    normal = np.ones(3) / np.sqrt(3)
    assert point_in_triangle(centre, a, b, c)
    assert not point_in_triangle(centre + 1e-3 * normal, a, b, c)
    assert point_in_triangle(centre + 1e-3 * normal, a, b, c, tol=1e-2)
    with pytest.raises(DurerError):
        point_in_triangle(centre, a[:2], b[:2], c[:2])


@settings(max_examples=40, deadline=None)
@given(st.integers(4, 40), st.integers(0, 2**32 - 1))
def test_ear_clipping_of_random_star_polygons(n, seed):
    poly = star_polygon(np.random.default_rng(seed), n)
    check_triangulation(poly, triangulate_polygon(poly))


@pytest.mark.parametrize("poly", [SQUARE, L_SHAPE, comb(4), comb(1)], ids=["sq", "L", "comb", "u"])
def test_ear_clipping_of_non_convex_shapes(poly):
    check_triangulation(poly, triangulate_polygon(poly))


def test_comb_area():
    assert polygon_area_2d(comb(3)) == 5 * 5 - 2 * 4


def test_spiral_polygon():
    t = np.linspace(0, 4 * np.pi, 60)
    outer = np.stack([(1 + t) * np.cos(t), (1 + t) * np.sin(t)], 1)
    inner = np.stack([(0.6 + t) * np.cos(t), (0.6 + t) * np.sin(t)], 1)[::-1]
    poly = np.concatenate([outer, inner])
    poly = poly if polygon_area_2d(poly) > 0 else poly[::-1]
    check_triangulation(poly, triangulate_polygon(poly))


def test_collinear_points_give_no_zero_area_triangle():
    mid = np.array([[0, 0], [1, 0], [2, 0], [2, 1], [2, 2], [1, 2], [0, 2], [0, 1]], float)
    check_triangulation(mid, triangulate_polygon(mid))
    triangle = np.array([[0, 0], [1, 0], [2, 0], [1.5, 1], [1, 2], [0.5, 1]])
    check_triangulation(triangle, triangulate_polygon(triangle))
    line = triangulate_polygon([[0, 0], [1, 0], [2, 0], [3, 0]])
    assert line.shape == (2, 3)


def test_clockwise_polygons_give_clockwise_triangles():
    cw = L_SHAPE[::-1]
    tris = triangulate_polygon(cw)
    assert all(polygon_area_2d(cw[t]) < 0 for t in tris)
    check_triangulation(L_SHAPE, (len(cw) - 1 - tris)[:, ::-1].astype(np.int32))


def test_3d_polygons_keep_their_orientation():
    rot = Rotation.from_rotvec([1.2, 0.3, -0.4])
    for poly in (L_SHAPE, comb(3)):
        p3 = rot.apply(np.c_[poly, np.zeros(len(poly))])
        tris = triangulate_polygon(p3)
        normal = rot.apply([0, 0, 1])
        for t in tris:
            assert np.cross(p3[t[1]] - p3[t[0]], p3[t[2]] - p3[t[0]]) @ normal > 1e-12
        check_triangulation(poly, tris)


def test_bad_polygons_raise():
    with pytest.raises(DurerError, match="at least 3"):
        triangulate_polygon([[0, 0], [1, 0]])
    with pytest.raises(DurerError, match="self-intersecting"):
        triangulate_polygon([[0, 0], [1, 1], [1, 0], [0, 1]])  # bow tie, zero area
    with pytest.raises(DurerError, match="self-intersecting"):
        triangulate_polygon([[0, 0], [3, 3], [3, 0], [0, 1]])  # bow tie with area
    t = np.arange(5) * 4 * np.pi / 5
    with pytest.raises(DurerError, match="self-intersecting"):
        triangulate_polygon(np.stack([np.cos(t), np.sin(t)], 1))  # pentagram
    with pytest.raises(DurerError, match="non-finite"):
        triangulate_polygon([[0, 0], [1, np.nan], [0, 1]])
    with pytest.raises(DurerError, match="shape"):
        triangulate_polygon(np.zeros((4, 4)))


def segments_touch(p, q, r, s):
    """Oracle on integer points: do closed segments pq and rs share a point?"""

    def orient(a, b, c):
        return int(np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])))

    def on(a, b, c):  # c on segment ab, given collinear
        return min(a[0], b[0]) <= c[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= c[1] <= max(a[1], b[1])

    o1, o2, o3, o4 = orient(p, q, r), orient(p, q, s), orient(r, s, p), orient(r, s, q)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return any(o == 0 and on(a, b, c) for o, a, b, c in ((o1, p, q, r), (o2, p, q, s), (o3, r, s, p), (o4, r, s, q)))


def is_simple(poly):
    """Oracle: no two edges meet except neighbours at their shared corner, no repeated point."""
    n = len(poly)
    if len({tuple(x) for x in poly}) < n:
        return False
    edges = [(poly[i], poly[(i + 1) % n]) for i in range(n)]
    for i in range(n):
        for j in range(i + 1, n):
            if j == i + 1 or (i == 0 and j == n - 1):  # neighbours: only the corner is shared
                a, b = edges[i] if j == i + 1 else edges[j]
                c = edges[j][1] if j == i + 1 else edges[i][1]
                ab, ac = b - a, c - b
                if ab[0] * ac[1] - ab[1] * ac[0] == 0 and ab @ ac < 0:
                    return False  # the polygon doubles back on itself
            elif segments_touch(*edges[i], *edges[j]):
                return False
    return True


def crosses_properly(poly):
    """Oracle: do two non-adjacent edges cross, each one's ends strictly either side of the other?"""
    n = len(poly)

    def o(a, b, c):
        return np.sign((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))

    for i in range(n):
        for j in range(i + 2, n - (i == 0)):
            p, q, r, s = poly[i], poly[(i + 1) % n], poly[j], poly[(j + 1) % n]
            if o(p, q, r) * o(p, q, s) < 0 and o(r, s, p) * o(r, s, q) < 0:
                return True
    return False


LATTICE_CASES = {"simple": 0, "crossing": 0}


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 4)), min_size=4, max_size=10))
def test_ear_clipping_of_random_lattice_polygons(points):
    # Small integer coordinates make collinear and nearly touching vertices common.  The points
    # in the order drawn mostly cross; sorted by angle round their mean they mostly do not.
    raw = np.array(points, dtype=np.float64)
    if crosses_properly(raw):
        LATTICE_CASES["crossing"] += 1
        with pytest.raises(DurerError):
            triangulate_polygon(raw)
    pts = np.unique(raw, axis=0)
    d = pts - pts.mean(axis=0)
    poly = pts[np.lexsort((np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0])))]
    if len(poly) >= 3 and is_simple(poly) and polygon_area_2d(poly) > 0:
        LATTICE_CASES["simple"] += 1
        check_triangulation(poly, triangulate_polygon(poly))


def test_the_lattice_search_saw_both_kinds():
    # Guards the test above against a generator that never produces one of the two cases.
    if min(LATTICE_CASES.values()) == 0:
        pytest.skip("run together with test_ear_clipping_of_random_lattice_polygons")
    assert LATTICE_CASES["simple"] >= 5 and LATTICE_CASES["crossing"] >= 5


def test_convex_polygons_in_a_batch():
    from durer.geometry.polygon import convex_polygons

    t = 2 * np.pi * np.arange(6) / 6
    hexagon = np.stack([np.cos(t), np.sin(t)], 1)
    star = hexagon[[0, 2, 4, 1, 3, 5]]  # a path that crosses itself
    dent = hexagon.copy()
    dent[2] *= 0.2  # a reflex corner
    flat = hexagon.copy()
    flat[1] = 0.5 * (hexagon[0] + hexagon[2])  # a straight corner
    batch = np.stack([hexagon, hexagon[::-1], star, dent, flat, L_SHAPE])
    np.testing.assert_array_equal(convex_polygons(batch), [1, 1, 0, 0, 0, 0])
    t5 = np.arange(5) * 4 * np.pi / 5
    pentagram = np.stack([np.cos(t5), np.sin(t5)], 1)  # every corner turns left, twice round
    assert not convex_polygons(pentagram[None])[0]
    rot = Rotation.from_rotvec([0.7, 2.0, -0.3])
    quads = rot.apply(np.c_[SQUARE, np.zeros(4)])
    np.testing.assert_array_equal(convex_polygons(np.stack([quads, quads[::-1]])), [1, 1])
    with pytest.raises(DurerError):
        convex_polygons(np.zeros((2, 2, 3)))

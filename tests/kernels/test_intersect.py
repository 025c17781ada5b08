"""Ray intersection: BVH queries against brute force, watertightness, the exact analytic shapes."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.errors import RenderError
from durer.geometry.primitives import icosphere
from durer.kernels import intersect as ki
from durer.kernels.layout import SHAPE_BOX, SHAPE_PLANE, SHAPE_SPHERE
from durer.render.bvh import build_bvh, intersect_any, intersect_first
from tests.kernels.oracles_rt import brute_any, brute_first, ellipsoid_hit

BUNNY = Path(__file__).resolve().parents[1] / "data" / "stanford-bunny.obj"


@pytest.fixture(scope="module")
def bunny():
    if not BUNNY.exists():
        pytest.skip(f"{BUNNY} is not there")
    import durer

    mesh = durer.load(BUNNY)
    return np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int32)


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def soup(rng, n):
    c = rng.uniform(-1, 1, (n, 1, 3)) + rng.normal(0, 0.15, (n, 3, 3))
    return c.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def random_rays(rng, n, spread=2.0):
    o = rng.uniform(-spread, spread, (n, 3))
    target = rng.uniform(-1, 1, (n, 3))
    return o, unit(target - o)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), leaf=st.sampled_from([1, 2, 4, 8]))
def test_closest_hits_match_brute_force(seed, leaf):
    rng = np.random.default_rng(seed)
    positions, faces = soup(rng, 150)
    o, d = random_rays(rng, 120)
    bvh = build_bvh(positions, faces, max_leaf=leaf)
    hits = intersect_first(bvh, o, d)
    t, face, ties = brute_first(positions, faces, o, d)
    np.testing.assert_allclose(hits.t, t, rtol=1e-12, atol=1e-12)
    for k in range(len(o)):
        assert (hits.face[k] == -1) == (face[k] == -1)
        if face[k] >= 0:
            assert hits.face[k] in ties[k]
            a, b, c = positions[faces[hits.face[k]]]
            u, v = hits.uv[k]
            np.testing.assert_allclose((1 - u - v) * a + u * b + v * c, o[k] + hits.t[k] * d[k], atol=1e-9)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_any_hit_matches_brute_force_within_the_interval(seed):
    rng = np.random.default_rng(seed)
    positions, faces = soup(rng, 150)
    o, d = random_rays(rng, 120)
    t_max = rng.uniform(0.1, 4.0, len(o))
    bvh = build_bvh(positions, faces)
    expected = np.array(
        [brute_any(positions, faces, o[k : k + 1], d[k : k + 1], 0.0, t_max[k])[0] for k in range(len(o))]
    )
    np.testing.assert_array_equal(intersect_any(bvh, o, d, t_max=t_max), expected)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 70))
def test_rays_of_one_direction_match_brute_force(seed, n):
    """Rays sharing a direction are traced in packets (ki.bvh_any_packet): the same answers as
    brute force and as the one-ray traversal, whatever the batch length, per-ray intervals,
    rays that miss the bounding sphere and non-finite origins."""
    rng = np.random.default_rng(seed)
    positions, faces = soup(rng, 150)
    bvh = build_bvh(positions, faces, max_leaf=int(rng.choice([1, 4])))
    o = rng.uniform(-1.5, 1.5, (n, 3))
    o[rng.random(n) < 0.1] += 20.0  # far away: outside the bounding sphere
    o[rng.random(n) < 0.05, 1] = np.nan
    d = np.repeat(unit(rng.normal(size=(1, 3))), n, axis=0)
    t_max = rng.uniform(0.1, 4.0, n)
    expected = np.array([brute_any(positions, faces, o[k : k + 1], d[k : k + 1], 0.0, t_max[k])[0] for k in range(n)])
    got = intersect_any(bvh, o, d, t_max=t_max)
    np.testing.assert_array_equal(got, expected)
    one_by_one = np.array(
        [
            ki.bvh_any(
                bvh.boxes.reshape(-1),
                bvh.links.reshape(-1),
                bvh.triangles,
                bvh.sphere,
                np.empty(bvh.depth + 1, np.int32),
                *o[k],
                *d[k],
                0.0,
                t_max[k],
            )
            for k in range(n)
        ]
    )
    np.testing.assert_array_equal(got, one_by_one)


def test_t_min_and_t_max_bound_the_closest_hit():
    positions = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    bvh = build_bvh(np.vstack([positions, positions + [0, 0, -2]]), [[0, 1, 2], [3, 4, 5]])
    o, d = np.array([[0.0, 0.0, 5.0]]), np.array([[0.0, 0.0, -1.0]])
    assert intersect_first(bvh, o, d).t[0] == pytest.approx(5.0)
    assert intersect_first(bvh, o, d, t_min=5.5).t[0] == pytest.approx(7.0)
    assert intersect_first(bvh, o, d, t_max=4.9).face[0] == -1
    assert not intersect_any(bvh, o, d, t_max=4.9)[0] and intersect_any(bvh, o, d, t_max=5.1)[0]


def test_results_can_fill_the_callers_arrays():
    mesh = icosphere(1.0, 2)
    bvh = build_bvh(mesh.vertices, mesh.faces)
    rng = np.random.default_rng(2)
    o, d = random_rays(rng, 50)
    first = intersect_first(bvh, o, d)
    again = intersect_first(bvh, o, d, out=first)
    assert again is first
    np.testing.assert_array_equal(again.t, intersect_first(bvh, o, d).t)
    mask = np.zeros(50, bool)
    assert intersect_any(bvh, o, d, out=mask) is mask and mask.any()
    with pytest.raises(RenderError, match="out does not fit"):
        intersect_any(bvh, o, d, out=np.zeros(49, bool))


def test_rays_that_miss_everything():
    mesh = icosphere(1.0, 2)
    bvh = build_bvh(mesh.vertices, mesh.faces)
    o = np.array([[0, 0, 5.0], [0, 3, 5.0], [0, 0, 5.0]])
    d = unit([[0, 0, 1.0], [0, 0, -1.0], [1, 1e-30, 0]])  # away, beside, a zero-ish component
    hits = intersect_first(bvh, o, d)
    assert np.all(hits.face == -1) and np.all(np.isinf(hits.t))
    assert not intersect_any(bvh, o, d).any()
    bad = np.array([[0, 0, 5.0], [np.nan, 0, 5.0], [0, 0, np.inf]])
    towards = np.array([[0, 0, np.nan], [0, 0, -1.0], [0, 0, -1.0]])
    assert np.all(intersect_first(bvh, bad, towards).face == -1)  # non-finite rays hit nothing
    assert not intersect_any(bvh, bad, towards).any()


def test_a_closed_mesh_has_no_cracks():
    """Rays through the interior of a closed icosphere always hit it, also where they pass
    exactly through its vertices and along its edges."""
    mesh = icosphere(1.0, 3)
    bvh = build_bvh(mesh.vertices, mesh.faces)
    rng = np.random.default_rng(7)
    v, f = mesh.vertices, mesh.faces
    edges = 0.5 * (v[f[:, 0]] + v[f[:, 1]])
    inside = rng.normal(0, 0.3, (500, 3))
    inside *= np.minimum(1.0, 0.9 / np.linalg.norm(inside, axis=1, keepdims=True))
    targets = np.vstack([v, edges, inside])
    origins = targets + 4.0 * unit(rng.normal(size=targets.shape))  # from outside, through
    dirs = unit(targets - origins)
    inner = np.vstack([v, edges]) * 0.999  # just inside: every direction leaves through a face
    assert intersect_first(bvh, origins, dirs).hit.all()
    assert intersect_any(bvh, origins, dirs).all()
    from_centre = intersect_first(bvh, np.zeros_like(inner), unit(inner))
    assert from_centre.hit.all()
    np.testing.assert_allclose(from_centre.t, 1.0, atol=0.02)  # the mesh is near the unit sphere
    back = intersect_first(bvh, inner, unit(rng.normal(size=inner.shape)))
    assert back.hit.all()


def test_bunny_hits_match_brute_force(bunny):
    positions, faces = bunny
    rng = np.random.default_rng(11)
    c, r = positions.mean(axis=0), np.ptp(positions, axis=0).max()
    o = c + r * unit(rng.normal(size=(60, 3))) * 2
    d = unit(c + rng.normal(0, 0.2 * r, (60, 3)) - o)
    hits = intersect_first(build_bvh(positions, faces), o, d)
    t, face, ties = brute_first(positions, faces, o, d)
    np.testing.assert_allclose(hits.t, t, rtol=1e-12)
    assert all(hits.face[k] in ties[k] or face[k] == -1 == hits.face[k] for k in range(len(o)))


# --- analytic shapes ------------------------------------------------------------------------------


def affine(rng, scale):
    m = np.eye(4)
    m[:3, :3] = Rotation.random(random_state=rng).as_matrix() @ np.diag(scale)
    m[:3, 3] = rng.uniform(-2, 2, 3)
    return m


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_a_scaled_sphere_is_an_exact_ellipsoid(seed):
    rng = np.random.default_rng(seed)
    m = affine(rng, rng.uniform(0.2, 3.0, 3))
    inv = np.linalg.inv(m)[None]
    o = m[:3, 3] + unit(rng.normal(size=3)) * 8.0
    d = unit(m[:3, 3] + rng.normal(0, 1.0, 3) - o)
    t = ki.ray_shape(SHAPE_SPHERE, inv, 0, *o, *d, 0.0, ki.MISS)
    t_ref, n_ref = ellipsoid_hit(m, o, d)
    if not np.isfinite(t_ref):
        assert t == ki.MISS
        return
    assert t == pytest.approx(t_ref, rel=1e-10)
    x = o + t * d
    q = np.linalg.solve(m[:3, :3], x - m[:3, 3])
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-10)  # on the quadric
    nx, ny, nz, _, _ = ki.shape_normal_uv(SHAPE_SPHERE, inv, 0, *x)
    np.testing.assert_allclose([nx, ny, nz], n_ref, atol=1e-9)  # normal = gradient of the quadric


def test_shapes_from_inside_and_behind():
    inv = np.eye(4)[None]
    # inside the unit sphere and the unit box: the exit point
    assert ki.ray_shape(SHAPE_SPHERE, inv, 0, 0, 0, 0, 1, 0, 0, 0.0, ki.MISS) == pytest.approx(1)
    assert ki.ray_shape(SHAPE_BOX, inv, 0, 0.5, 0, 0, -1, 0, 0, 0.0, ki.MISS) == pytest.approx(1.5)
    # behind the origin, and outside of (t_min, t_max)
    assert ki.ray_shape(SHAPE_SPHERE, inv, 0, 0, 0, 5, 0, 0, 1, 0.0, ki.MISS) == ki.MISS
    assert ki.ray_shape(SHAPE_SPHERE, inv, 0, 0, 0, 5, 0, 0, -1, 0.0, 3.9) == ki.MISS
    assert ki.ray_shape(SHAPE_PLANE, inv, 0, 0, 2, 0, 0, -1, 0, 0.0, ki.MISS) == pytest.approx(2)
    assert ki.ray_shape(SHAPE_PLANE, inv, 0, 0, 2, 0, 1, 0, 0, 0.0, ki.MISS) == ki.MISS  # parallel


@pytest.mark.parametrize(
    "point, normal, uv",
    [
        ((1.0, 0.2, -0.4), (1, 0, 0), (0.7, 0.6)),  # +x side: u along -z, v along +y
        ((0.3, 1.0, 0.5), (0, 1, 0), (0.65, 0.25)),  # top: u along +x, v along -z
        ((0.3, -0.5, -1.0), (0, 0, -1), (0.35, 0.25)),  # back: u along -x
    ],
)
def test_box_normals_and_uvs_follow_the_box_primitive(point, normal, uv):
    nx, ny, nz, u, v = ki.shape_normal_uv(SHAPE_BOX, np.eye(4)[None], 0, *point)
    np.testing.assert_allclose([nx, ny, nz], normal)
    np.testing.assert_allclose([u, v], uv)


def test_plane_and_sphere_uvs():
    m = np.eye(4)
    m[:3, 3] = (0, -1, 0)
    nx, ny, nz, u, v = ki.shape_normal_uv(SHAPE_PLANE, np.linalg.inv(m)[None], 0, 2.5, -1, -3.25)
    assert (nx, ny, nz) == (0, 1, 0) and (u, v) == (2.5, 3.25)  # uv = (x, -z) in object space
    # the tessellated uv sphere's layout: u = azimuth from +x towards -z, v = 1 at the north pole
    _, _, _, u, v = ki.shape_normal_uv(SHAPE_SPHERE, np.eye(4)[None], 0, 0.0, 0.0, -1.0)
    assert (u, v) == pytest.approx((0.25, 0.5))
    _, _, _, u, v = ki.shape_normal_uv(SHAPE_SPHERE, np.eye(4)[None], 0, 0.0, 1.0, 0.0)
    assert v == pytest.approx(1.0)


def test_traversals_do_no_reference_counting():
    """The per-ray loops index their arrays themselves: no atomic reference-count update (which
    made two threads slower than one) may be left in the compiled traversal."""
    import numba

    boxes = np.zeros(12)
    links = np.array([0, 1, 0, 1], np.int32)
    args = (boxes, links, np.zeros((1, 9)), np.array([0, 0, 0, 1.0]), np.zeros(4, np.int32))
    for fn, extra in ((ki.bvh_first, (np.zeros(4),)), (ki.bvh_any, ())):
        fresh = numba.njit(fn.py_func)
        fresh(*args[:4], args[4], *extra, 0.0, 0.0, 2.0, 0.0, 0.0, -1.0, 0.0, 10.0)
        ir = next(iter(fresh.inspect_llvm().values())).split("define")[1]
        assert "NRT_incref" not in ir and "NRT_decref" not in ir
    fresh = numba.njit(ki.bvh_any_packet.py_func)
    lanes = np.zeros((8, ki.LANES))
    lanes[4] = 10.0
    fresh(boxes, links, np.zeros((1, 9)), np.zeros(4, np.int32), np.zeros(4, np.int64), lanes, 1, 0.0, 0.0, -1.0)
    ir = next(iter(fresh.inspect_llvm().values())).split("define")[1]
    assert "NRT_incref" not in ir and "NRT_decref" not in ir

"""The readers' shared pieces: polygon triangulation and per-corner vertex splitting."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from durer.io._corners import split_corners
from durer.io._polygon import triangulate_polygons


def _star(rng, n, convex):
    """A simple polygon star-shaped about the origin, counter-clockwise in its plane: angles
    increasing by less than pi, radii constant (convex) or random (usually not convex)."""
    ang = (np.arange(n) + rng.uniform(-0.2, 0.2, n)) * (2 * np.pi / n)
    r = np.ones(n) if convex else rng.uniform(0.2, 1.0, n)
    return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)


def _shoelace(p):
    return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.lists(st.tuples(st.integers(3, 12), st.booleans()), min_size=1, max_size=6))
def test_triangulation_covers_each_polygon_once(seed, specs):
    rng = np.random.default_rng(seed)
    polys = [_star(rng, n, convex) for n, convex in specs]
    rot = Rotation.random(random_state=seed).as_matrix()
    pts = np.concatenate([np.hstack((p, np.zeros((len(p), 1)))) @ rot.T for p in polys])
    sizes = np.array([len(p) for p in polys])
    tris, poly = triangulate_polygons(sizes, pts)
    assert len(tris) == int(np.sum(sizes - 2))
    np.testing.assert_array_equal(poly, np.repeat(np.arange(len(polys)), sizes - 2))
    normal = rot[:, 2]  # the plane's +z, about which every polygon winds counter-clockwise
    t = pts[tris]
    cross = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]) @ normal
    assert np.all(cross > -1e-12)  # no triangle folded over
    # unsigned areas adding up to the polygon's area: no overlap and nothing outside
    got = np.bincount(poly, weights=0.5 * np.abs(cross), minlength=len(polys))
    np.testing.assert_allclose(got, [_shoelace(p) for p in polys], rtol=1e-9, atol=1e-12)
    starts = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    assert np.all((tris >= starts[poly, None]) & (tris < (starts + sizes)[poly, None]))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6), st.lists(st.tuples(st.integers(0, 5), st.integers(-1, 3), st.integers(-1, 2)), max_size=30))
def test_split_corners_one_vertex_per_combination(n_pos, corners):
    corners = [(p % n_pos, t, k) for p, t, k in corners]
    pos = np.array([c[0] for c in corners], np.int64)
    ti = np.array([c[1] for c in corners], np.int64)
    ni = np.array([c[2] for c in corners], np.int64)
    of_corner, vpos, (vt, vn) = split_corners(n_pos, pos, [ti, ni])
    np.testing.assert_array_equal(vpos[of_corner], pos)
    np.testing.assert_array_equal(vt[of_corner], ti)
    np.testing.assert_array_equal(vn[of_corner], ni)
    unused = n_pos - len(set(pos.tolist()))
    assert len(vpos) == len(set(corners)) + unused
    assert np.all(np.diff(vpos) >= 0)  # ordered by position, every position present
    assert set(vpos.tolist()) == set(range(n_pos))

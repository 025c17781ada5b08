"""The binned-SAH BVH: its structure against the definition of a bounding volume hierarchy."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.geometry.primitives import icosphere
from durer.render.bvh import build_bvh


def soup(rng, n, spread=1.0, size=0.1):
    """n random triangles: corners near random centres."""
    centres = rng.uniform(-spread, spread, (n, 1, 3))
    corners = centres + rng.normal(0.0, size, (n, 3, 3))
    return corners.reshape(-1, 3), np.arange(3 * n, dtype=np.int32).reshape(n, 3)


def walk(bvh):
    """Every leaf reached from the root: a list of (first, count, [boxes on the way down])."""
    leaves = []
    boxes, links = bvh.boxes, bvh.links
    stack = [(0, [])]
    while stack:
        k, path = stack.pop()
        for c in range(2):
            box = boxes[k, 6 * c : 6 * c + 6]
            index, count = links[k, 2 * c], links[k, 2 * c + 1]
            if count > 0:
                leaves.append((index, count, path + [box]))
            elif box[0] <= box[3]:  # an interior child (the root-leaf record's empty box is not)
                stack.append((index, path + [box]))
    return leaves


def tri_bounds(positions, faces):
    p = positions[faces]
    return p.min(axis=1), p.max(axis=1)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 300), leaf=st.integers(1, 8))
def test_every_triangle_sits_in_exactly_one_leaf_inside_every_box_above_it(seed, n, leaf):
    rng = np.random.default_rng(seed)
    positions, faces = soup(rng, n)
    bvh = build_bvh(positions, faces, max_leaf=leaf)
    lo, hi = tri_bounds(positions, faces)
    seen = np.zeros(n, int)
    for first, count, path in walk(bvh):
        for k in range(first, first + count):
            f = bvh.prim[k]
            seen[f] += 1
            for box in path:  # boxes rounded outwards contain the float64 triangle
                assert np.all(box[:3] <= lo[f]) and np.all(box[3:] >= hi[f])
            v0 = bvh.triangles[k, :3]
            np.testing.assert_array_equal(v0, positions[faces[f, 0]])
            np.testing.assert_allclose(bvh.triangles[k, 3:6] + v0, positions[faces[f, 1]], atol=1e-15)
        assert len(path) <= bvh.depth
    assert np.all(seen == 1)


def test_leaves_respect_the_leaf_size_when_centroids_can_be_separated():
    rng = np.random.default_rng(1)
    positions, faces = soup(rng, 2000)
    bvh = build_bvh(positions, faces, max_leaf=4)
    counts = [c for _, c, _ in walk(bvh)]
    assert max(counts) <= 4 and sum(counts) == 2000
    # a balanced-enough tree: far below the 2000 levels of a degenerate one
    assert bvh.depth <= 40


def test_identical_triangles_are_split_in_the_middle():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    faces = np.zeros((100, 3), np.int32) + np.arange(3, dtype=np.int32)
    bvh = build_bvh(positions, faces, max_leaf=4)
    counts = [c for _, c, _ in walk(bvh)]
    assert sum(counts) == 100 and max(counts) <= 4
    assert bvh.depth <= 10  # halving: about log2(100 / 4) + 1 levels


def test_degenerate_triangles_are_left_out():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], float)
    faces = np.array([[0, 1, 2], [0, 1, 3], [1, 1, 2], [0, 0, 0]], np.int32)  # 3 of zero area
    bvh = build_bvh(positions, faces)
    assert bvh.n_triangles == 1 and bvh.prim.tolist() == [0] and bvh.n_faces == 4


def test_empty_and_single_triangle_trees():
    empty = build_bvh(np.zeros((0, 3)), np.zeros((0, 3), np.int32))
    assert empty.n_triangles == 0 and walk(empty) == []
    one = build_bvh(np.eye(3), [[0, 1, 2]])
    ((first, count, path),) = walk(one)
    assert (first, count) == (0, 1)
    np.testing.assert_allclose(path[0], [0, 0, 0, 1, 1, 1], atol=1e-6)


def test_ids_are_reported_instead_of_rows():
    mesh = icosphere(1.0, 1)
    ids = np.arange(len(mesh.faces), dtype=np.int32) * 10 + 7
    bvh = build_bvh(mesh.vertices, mesh.faces, ids=ids)
    assert sorted(bvh.prim.tolist()) == sorted(ids.tolist())


def test_the_bounding_sphere_holds_every_vertex():
    rng = np.random.default_rng(3)
    positions, faces = soup(rng, 500, spread=5.0)
    bvh = build_bvh(positions, faces)
    c, r = bvh.sphere[:3], bvh.sphere[3]
    assert np.linalg.norm(positions - c, axis=1).max() <= r


def test_the_build_is_deterministic_and_leaves_the_input_alone():
    rng = np.random.default_rng(4)
    positions, faces = soup(rng, 400)
    before = (positions.copy(), faces.copy())
    a, b = build_bvh(positions, faces), build_bvh(positions, faces)
    np.testing.assert_array_equal(a.links, b.links)
    np.testing.assert_array_equal(a.prim, b.prim)
    np.testing.assert_array_equal(positions, before[0])
    np.testing.assert_array_equal(faces, before[1])
    assert not a.triangles.flags.writeable


@pytest.mark.parametrize(
    "positions, faces, match",
    [
        (np.zeros((3, 2)), [[0, 1, 2]], "positions must have shape"),
        (np.zeros((3, 3)), [[0, 1, 3]], "faces index vertices"),
        (np.zeros((3, 3)), [[0, 1]], "faces must have shape"),
        (np.array([[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), [[0, 1, 2]], "NaN"),
        (np.zeros((3, 3)), [[0.0, 1.0, 2.0]], "integers"),
    ],
)
def test_bad_meshes_are_refused(positions, faces, match):
    with pytest.raises(RenderError, match=match):
        build_bvh(positions, faces)


def test_bad_leaf_size_and_ids_are_refused():
    with pytest.raises(RenderError, match="max_leaf"):
        build_bvh(np.eye(3), [[0, 1, 2]], max_leaf=0)
    with pytest.raises(RenderError, match="ids"):
        build_bvh(np.eye(3), [[0, 1, 2]], ids=[1, 2])

import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components as scipy_components

from durer.errors import DurerError
from durer.geometry import topology as T
from durer.geometry.mesh import TriangleMesh, concatenate
from durer.geometry.primitives import box, cone, icosphere, plane_grid, torus, uv_sphere

ICO = icosphere(1.0, 1)  # 42 vertices, 80 faces, no duplicated vertices


def voxel_surface(occupied):
    """Oracle mesh: the outer faces of a set of unit cubes, welded by position.

    occupied : (X, Y, Z) bool.  A cube side is kept where the neighbour across it is empty.
    The genus of a slab with k through-holes is k.
    """
    occ = np.pad(occupied, 1)
    parts = []
    steps = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]  # box side order
    for idx in zip(*np.nonzero(occ)):
        cube = box(1.0, center=idx)
        keep = [k for k, s in enumerate(steps) if not occ[tuple(np.add(idx, s))]]
        rows = np.concatenate([[2 * k, 2 * k + 1] for k in keep])
        parts.append(TriangleMesh(cube.vertices, cube.faces[rows]))
    return concatenate(parts).welded


def test_weld_merges_equal_positions_in_first_appearance_order():
    v = np.array([[1, 0, 0], [0, 0, 0], [1, 0, 0], [0, -0.0, 0], [2, 0, 0]], float)
    keep, inverse = T.weld_vertices(v)
    np.testing.assert_array_equal(keep, [0, 1, 4])
    np.testing.assert_array_equal(inverse, [0, 1, 0, 1, 2])
    np.testing.assert_array_equal(v[keep][inverse], v)
    with pytest.raises(DurerError):
        T.weld_vertices(np.array([[np.nan, 0, 0]]))


def test_edges_match_trimesh_and_euler_of_an_icosphere():
    ref = trimesh.Trimesh(ICO.vertices, ICO.faces, process=False)
    np.testing.assert_array_equal(T.unique_edges(ICO.faces), ref.edges_unique[np.lexsort(ref.edges_unique.T[::-1])])
    assert T.euler_characteristic(ICO.faces) == ref.euler_number == 2
    assert T.is_closed(ICO.faces) and ref.is_watertight


@settings(max_examples=40, deadline=None)
@given(st.lists(st.booleans(), min_size=80, max_size=80))
def test_face_subsets_of_an_icosphere_agree_with_trimesh_and_scipy(keep):
    f = np.array(ICO.faces)[np.array(keep)]
    if len(f) == 0:
        return
    ref = trimesh.Trimesh(ICO.vertices, f, process=False)
    assert T.euler_characteristic(f) == ref.euler_number
    assert T.is_closed(f) == ref.is_watertight
    e = T.unique_edges(f)
    counts = {tuple(x): 0 for x in e}
    for a, b, c in f:  # oracle: count faces per edge in a dict
        for x, y in ((a, b), (b, c), (c, a)):
            counts[(min(x, y), max(x, y))] += 1
    boundary = {tuple(sorted(x)) for x in T.boundary_edges(f)}
    assert boundary == {k for k, c in counts.items() if c == 1}
    # components: scipy on the vertex graph, faces labelled by their first vertex
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(42, 42))
    n, lab = scipy_components(g, directed=False)
    ours = T.connected_components(f)
    assert ours.max() + 1 == len(np.unique(lab[f[:, 0]]))
    assert len(set(zip(ours, lab[f[:, 0]]))) == ours.max() + 1  # same partition


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 300), st.integers(0, 600), st.integers(0, 2**32 - 1))
def test_vertex_components_match_scipy(n, k, seed):
    rng = np.random.default_rng(seed)
    a, b = rng.integers(0, n, k), rng.integers(0, n, k)
    root = T.vertex_components(n, a, b)
    count, lab = scipy_components(coo_matrix((np.ones(k), (a, b)), shape=(n, n)), directed=False)
    assert len(np.unique(root)) == count
    assert len(set(zip(root, lab))) == count
    assert np.all(root <= np.arange(n)) and np.all(root[root] == root)


def test_boundary_edges_follow_their_faces_direction():
    g = plane_grid(nx=3, nz=2)
    d = {tuple(x) for x in T.directed_edges(g.faces)}
    b = T.boundary_edges(g.faces)
    assert len(b) == 2 * (3 + 2) and all(tuple(x) in d for x in b)
    assert T.boundary_loop_count(g.faces) == 1


def test_box_with_a_side_removed_is_open_with_four_boundary_edges():
    b = box()
    assert b.is_closed and b.genus == 0 and b.euler_characteristic == 2
    open_box = TriangleMesh(b.vertices, b.faces[2:])
    assert not open_box.is_closed
    assert len(open_box.boundary_edges) == 4
    assert open_box.euler_characteristic == 1 and open_box.genus == 0 and open_box.is_manifold


def test_genus_of_spheres_tori_and_a_two_holed_slab():
    assert uv_sphere(1.0, 12, 6).genus == 0 and icosphere(1.0, 2).genus == 0
    t = torus(2.0, 0.5, 24, 12)
    assert t.genus == 1 and t.euler_characteristic == 0 and t.is_closed
    punctured = TriangleMesh(t.vertices, t.faces[1:])
    assert punctured.genus == 1 and punctured.euler_characteristic == -1
    slab = np.ones((5, 3, 1), bool)
    slab[1, 1, 0] = slab[3, 1, 0] = False
    s = voxel_surface(slab)
    ref = trimesh.Trimesh(s.vertices, s.faces, process=False)
    assert s.is_closed and s.is_manifold and ref.is_watertight
    assert s.euler_characteristic == ref.euler_number == -2
    assert s.genus == 2


def test_genus_adds_over_pieces():
    both = concatenate(
        [
            uv_sphere(1.0, 8, 4),
            torus(1.0, 0.3, 12, 8).transformed(np.array([[1, 0, 0, 5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])),
        ]
    )
    assert both.n_components == 2 and both.genus == 1 and both.euler_characteristic == 2


def test_non_manifold_meshes_are_detected():
    _vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    fin = [[0, 1, 2], [1, 0, 3], [0, 1, 4]]  # three faces on edge (0, 1)
    assert not T.is_edge_manifold(fin) and not T.is_manifold(fin)
    flipped = np.array(ICO.faces)
    flipped[0] = flipped[0, ::-1]
    assert T.is_closed(flipped) and T.is_edge_manifold(flipped)
    assert not T.is_consistently_oriented(flipped) and not T.is_manifold(flipped)
    with pytest.raises(DurerError, match="manifold"):
        T.genus(flipped)
    assert not T.is_edge_manifold([[0, 0, 1]])
    assert T.is_manifold([[0, 1, 2]]) and T.genus([[0, 1, 2]]) == 0
    bow_tie = [[0, 1, 2], [0, 3, 4]]  # two triangles sharing only vertex 0: two fans there
    assert T.is_edge_manifold(bow_tie) and not T.is_vertex_manifold(bow_tie)
    assert T.is_vertex_manifold([[0, 1, 2], [0, 2, 3], [0, 3, 4]])  # one open fan


def test_two_cones_touching_at_the_apex_are_not_vertex_manifold():
    c = cone(1.0, 2.0, 8)
    flip = np.diag([1.0, -1.0, -1.0, 1.0])  # a half turn about x: apex to -1
    flip[1, 3] = 2.0  # then up by 2: the apexes meet at y = 1
    pair = concatenate([c, c.transformed(flip)]).welded
    assert pair.n_vertices == 2 * 10 - 1  # apex, 8 rim, base centre; apexes shared
    assert pair.is_closed and T.is_edge_manifold(pair.faces)
    assert T.is_consistently_oriented(pair.faces)
    assert not T.is_vertex_manifold(pair.faces) and not pair.is_manifold
    assert T.is_vertex_manifold(c.welded.faces)


def test_moebius_strip_is_not_orientable():
    k = 12
    t = 2 * np.pi * np.arange(k) / k
    rows = []
    for s in (-0.3, 0.3):  # a band whose width direction turns half a turn round the loop
        w = s * np.stack([np.cos(t / 2) * np.cos(t), np.sin(t / 2), np.cos(t / 2) * np.sin(t)], 1)
        rows.append(np.stack([np.cos(t), 0 * t, np.sin(t)], 1) + w)
    _vertices = np.concatenate(rows)  # the band itself: the faces below are its topology
    j = np.arange(k)
    jn = (j + 1) % k
    top = np.where(jn == 0, j * 0, k + jn)  # after the last step the sides swap
    bot = np.where(jn == 0, k + 0 * j, jn)
    f = np.concatenate([np.stack([j, bot, k + j], 1), np.stack([k + j, bot, top], 1)])
    assert T.is_edge_manifold(f) and not T.is_closed(f)
    assert T.euler_characteristic(f) == 0 and T.boundary_loop_count(f) == 1
    assert not T.is_consistently_oriented(f)
    with pytest.raises(DurerError):
        T.genus(f)


def test_empty_and_bad_faces():
    assert not T.is_closed(np.zeros((0, 3), int))
    assert T.genus(np.zeros((0, 3), int)) == 0
    with pytest.raises(DurerError):
        T.unique_edges(np.array([[0.5, 1, 2]]))
    with pytest.raises(DurerError):
        T.unique_edges(np.array([[-1, 1, 2]]))

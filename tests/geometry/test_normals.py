import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import DurerError
from durer.geometry.normals import (
    VERTEX_NORMAL_FALLBACK,
    face_normals,
    normal_matrix,
    transform_normals,
    vertex_normals_area_weighted,
)
from tests.geometry.helpers import random_closed_mesh, slow_vertex_normals


def test_face_normals_match_trimesh(rng):
    v, f = random_closed_mesh(rng, 2)
    ref = trimesh.Trimesh(v, f, process=False).face_normals
    np.testing.assert_allclose(face_normals(v, f), ref, atol=1e-12)


def test_face_normal_of_known_triangle_and_degenerate_face():
    v = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0], [4, 0, 0]], float)
    n = face_normals(v, [[0, 1, 2], [0, 2, 1], [0, 1, 3]])
    np.testing.assert_array_equal(n, [[0, 0, 1], [0, 0, -1], [0, 0, 0]])


def test_vertex_normals_match_slow_oracle(rng):
    v, f = random_closed_mesh(rng, 2, jitter=0.5)
    np.testing.assert_allclose(vertex_normals_area_weighted(v, f), slow_vertex_normals(v, f), atol=1e-12)


def test_vertex_normals_weight_by_area():
    # Vertex 0 has a big face facing +z and a small one facing +x: the normal leans to +z.
    v = np.array([[0, 0, 0], [10, 0, 0], [0, 10, 0], [0, 1, 0], [0, 0, 1]], float)
    n = vertex_normals_area_weighted(v, [[0, 1, 2], [0, 3, 4]])
    expected = np.array([1 * 1 / 2, 0, 100 / 2]) / np.hypot(0.5, 50)
    np.testing.assert_allclose(n[0], expected, atol=1e-12)


def test_isolated_and_degenerate_vertices_get_the_fallback():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [5, 5, 5], [2, 0, 0], [3, 0, 0], [4, 0, 0]], float)
    n = vertex_normals_area_weighted(v, [[0, 1, 2], [4, 5, 6]])
    np.testing.assert_array_equal(n[3], VERTEX_NORMAL_FALLBACK)  # used by no face
    np.testing.assert_array_equal(n[4:], [VERTEX_NORMAL_FALLBACK] * 3)  # only a zero-area face
    np.testing.assert_array_equal(n[0], [0, 0, 1])
    custom = vertex_normals_area_weighted(v, [[0, 1, 2]], fallback=(1, 0, 0))
    np.testing.assert_array_equal(custom[3], [1, 0, 0])


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=9, max_size=9), st.integers(0, 2**32 - 1))
def test_transformed_normals_stay_perpendicular_to_surfaces(entries, seed):
    m = np.array(entries).reshape(3, 3)
    if abs(np.linalg.det(m)) < 1e-2:
        return
    rng = np.random.default_rng(seed)
    tangents = rng.normal(size=(2, 3))
    normal = np.cross(tangents[0], tangents[1])
    moved = tangents @ m.T  # tangents move with the points
    n = transform_normals(normal[None], m)[0]
    assert abs(np.linalg.norm(n) - 1.0) < 1e-12
    np.testing.assert_allclose(moved @ n, 0.0, atol=1e-8 * np.abs(moved).max())
    # and it is the same direction as the cross product of the moved tangents
    ref = np.cross(moved[0], moved[1]) * np.sign(np.linalg.det(m))
    np.testing.assert_allclose(n, ref / np.linalg.norm(ref), atol=1e-7)


def test_normal_matrix_rejects_singular_and_bad_shapes():
    with pytest.raises(DurerError, match="singular"):
        normal_matrix(np.diag([1.0, 0.0, 1.0, 1.0]))
    with pytest.raises(DurerError, match="shape"):
        normal_matrix(np.eye(2))
    with pytest.raises(DurerError, match="non-finite"):
        normal_matrix(np.full((4, 4), np.nan))

import numpy as np
import pytest
from scipy import stats

from durer.errors import DurerError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import PointCloud, sample_point_cloud
from durer.geometry.primitives import icosphere, uv_sphere
from durer.geometry.sampling import sample_surface

# Four triangles of areas 0.5, 1, 1.5 and 0 (the last is degenerate).
V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 2, 0], [0, 3, 0], [3, 0, 1], [4, 0, 1], [5, 0, 1]], float)
F = np.array([[0, 1, 2], [0, 1, 3], [0, 1, 4], [5, 6, 7]])
MESH = TriangleMesh(V, F)


def test_same_seed_same_points_and_generators_work():
    a, b = sample_surface(MESH, 500, seed=7), sample_surface(MESH, 500, seed=7)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = sample_surface(MESH, 500, seed=8)
    assert not np.array_equal(a.points, c.points)
    g1, g2 = np.random.default_rng(3), np.random.default_rng(3)
    np.testing.assert_array_equal(sample_surface(MESH, 50, g1).points, sample_surface(MESH, 50, g2).points)
    assert sample_surface(MESH, 0, 1).points.shape == (0, 3)


def test_points_lie_on_their_faces():
    s = sample_surface(icosphere(1.0, 1), 2000, seed=1)
    assert np.all(s.barycentric >= 0) and np.allclose(s.barycentric.sum(axis=1), 1.0)
    m = icosphere(1.0, 1)
    corners = m.vertices[m.faces[s.face_index]]
    np.testing.assert_allclose(np.einsum("nk,nkd->nd", s.barycentric, corners), s.points, atol=1e-15)
    offset = np.einsum("nd,nd->n", s.points - corners[:, 0], m.face_normals[s.face_index])
    np.testing.assert_allclose(offset, 0.0, atol=1e-14)


def test_faces_are_hit_in_proportion_to_area():
    n = 60_000
    counts = np.bincount(sample_surface(MESH, n, seed=11).face_index, minlength=4)
    assert counts[3] == 0  # the degenerate face is never drawn
    expected = n * np.array([0.5, 1.0, 1.5]) / 3.0
    chi2 = np.sum((counts[:3] - expected) ** 2 / expected)
    assert chi2 < stats.chi2.ppf(0.999, df=2)


def test_points_are_uniform_inside_a_triangle():
    tri = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    p = sample_surface(tri, 20_000, seed=5).points
    # The marginal density of x over the triangle is 2 (1 - x): CDF 1 - (1 - x)^2.
    assert stats.kstest(p[:, 0], lambda x: 1 - (1 - x) ** 2).pvalue > 1e-3
    assert stats.kstest(p[:, 1], lambda y: 1 - (1 - y) ** 2).pvalue > 1e-3
    assert np.all(p[:, 0] + p[:, 1] <= 1 + 1e-15)


def test_sphere_samples_are_balanced_and_have_radial_normals():
    cloud = sample_point_cloud(uv_sphere(2.0, 64, 32), 20_000, seed=2)
    assert len(cloud) == 20_000
    np.testing.assert_allclose(cloud.centroid, 0.0, atol=0.05)  # about 6 standard errors (0.008)
    radial = cloud.points / np.linalg.norm(cloud.points, axis=1, keepdims=True)
    assert np.min(np.sum(radial * cloud.normals, axis=1)) > 0.999
    np.testing.assert_allclose(np.linalg.norm(cloud.normals, axis=1), 1.0)
    # Uniform on a sphere: each coordinate is uniform on [-r, r] (Archimedes' hat-box theorem).
    assert stats.kstest(cloud.points[:, 1], stats.uniform(-2, 4).cdf).pvalue > 1e-3


def test_colors_are_interpolated():
    tri = TriangleMesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], colors=[[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    s = sample_surface(tri, 10, seed=4)
    cloud = sample_point_cloud(tri, 10, seed=4)
    np.testing.assert_allclose(cloud.colors, s.barycentric, atol=1e-15)
    np.testing.assert_allclose(cloud.normals, [[0, 0, 1]] * 10)


def test_bad_sampling_requests_raise():
    flat = TriangleMesh([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [[0, 1, 2]])
    with pytest.raises(DurerError, match="no area"):
        sample_surface(flat, 10)
    with pytest.raises(DurerError):
        sample_surface(MESH, -1)
    with pytest.raises(DurerError):
        sample_surface(MESH, 2.5)
    with pytest.raises(DurerError):
        sample_surface(MESH, 3, seed="x")


def test_point_cloud_basics():
    p = np.array([[0, 0, 0], [1, 2, 3], [-1, 5, 0]], float)
    c = PointCloud(p, normals=np.tile([0, 0, 1.0], (3, 1)), colors=np.ones((3, 4)))
    np.testing.assert_array_equal(c.bounds, [[-1, 0, 0], [1, 5, 3]])
    assert c.n_points == 3 and not c.points.flags.writeable
    m = np.diag([2.0, 1.0, 0.5, 1.0])
    m[:3, 3] = (1, 1, 1)
    t = c.transformed(m)
    np.testing.assert_allclose(t.points, p * [2, 1, 0.5] + 1)
    np.testing.assert_allclose(t.normals, [[0, 0, 1]] * 3)
    for bad in (
        dict(points=np.zeros((3, 2))),
        dict(points=p, normals=np.zeros((2, 3))),
        dict(points=p, colors=np.zeros((3, 2))),
        dict(points=[[np.nan, 0, 0]]),
    ):
        with pytest.raises(DurerError):
            PointCloud(**bad)
    with pytest.raises(DurerError):
        _ = PointCloud(np.zeros((0, 3))).bounds

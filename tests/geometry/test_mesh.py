import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from durer.errors import DurerError
from durer.geometry.mesh import MeshMaterial, TriangleMesh, concatenate
from durer.geometry.primitives import box, icosphere, plane_grid, uv_sphere
from tests.geometry.helpers import random_closed_mesh, slow_vertex_normals


def affine(rotvec=(0.3, -0.2, 0.9), scale=(1.0, 2.0, 0.5), shift=(1.0, -2.0, 3.0)):
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix() @ np.diag(scale)
    m[:3, 3] = shift
    return m


def test_cached_properties_match_trimesh_and_are_read_only(rng):
    v, f = random_closed_mesh(rng, 2)
    mesh, ref = TriangleMesh(v, f), trimesh.Trimesh(v, f, process=False)
    np.testing.assert_allclose(mesh.face_normals, ref.face_normals, atol=1e-12)
    np.testing.assert_allclose(mesh.face_areas, ref.area_faces, rtol=1e-12)
    assert mesh.area == pytest.approx(ref.area, rel=1e-12)
    assert mesh.volume == pytest.approx(ref.volume, rel=1e-10)
    np.testing.assert_array_equal(mesh.bounds, ref.bounds)
    np.testing.assert_allclose(mesh.centroid, ref.centroid, atol=1e-12)
    np.testing.assert_allclose(mesh.center, ref.bounds.mean(axis=0))
    assert mesh.diagonal == pytest.approx(np.linalg.norm(ref.extents))
    assert mesh.is_closed == ref.is_watertight and mesh.euler_characteristic == ref.euler_number
    np.testing.assert_allclose(mesh.vertex_normals, slow_vertex_normals(v, f), atol=1e-12)
    assert mesh.face_normals is mesh.face_normals  # computed once
    for a in (mesh.vertices, mesh.faces, mesh.face_normals, mesh.vertex_normals, mesh.edges):
        with pytest.raises(ValueError):
            a[0] = 0


def test_the_callers_arrays_stay_writeable():
    v = np.zeros((3, 3))
    f = np.array([[0, 1, 2]], dtype=np.int32)
    TriangleMesh(v, f)
    v[0, 0] = 1.0
    f[0, 0] = 0


def test_a_seam_split_sphere_is_closed_and_smooth():
    s = uv_sphere(1.0, 16, 8, uvs=True)
    assert s.n_vertices > s.welded.n_vertices == 2 + 16 * 7
    assert s.is_closed and s.genus == 0 and s.is_manifold
    derived = TriangleMesh(s.vertices, s.faces)  # drop the stored normals: derive them
    n = derived.vertex_normals
    seam = np.flatnonzero(np.isclose(s.uvs[:, 0], 1.0))  # u = 1 copies of the u = 0 meridian
    np.testing.assert_array_equal(n[seam], n[seam - 16])  # both copies get one normal
    assert np.all(np.sum(n * s.vertices, axis=1) > 0.98)  # close to the radial direction
    assert np.all(np.isin(derived.edges, np.arange(s.n_vertices)))


def test_stored_normals_win():
    g = plane_grid()
    mine = np.tile([0.0, 0.0, 1.0], (4, 1))
    assert np.array_equal(TriangleMesh(g.vertices, g.faces, normals=mine).vertex_normals, mine)
    np.testing.assert_allclose(TriangleMesh(g.vertices, g.faces).vertex_normals, [[0, 1, 0]] * 4, atol=1e-15)


def test_transformed_matches_pointwise_formula_and_keeps_normals_perpendicular():
    s = icosphere(1.0, 2)
    m = affine()
    t = s.transformed(m)
    expected = (m @ np.c_[s.vertices, np.ones(s.n_vertices)].T).T[:, :3]  # column vectors
    np.testing.assert_allclose(t.vertices, expected, atol=1e-12)
    det = np.prod([1.0, 2.0, 0.5])
    assert t.volume == pytest.approx(s.volume * det, rel=1e-12)
    np.testing.assert_allclose(np.linalg.norm(t.normals, axis=1), 1.0)
    # A flat grid's normals are exactly perpendicular to its edges; under a non-uniform scale
    # and a shear they must stay so (the naive m @ n would not).
    shear = np.eye(4)
    shear[1, 0] = 0.7  # y += 0.7 x tilts the grid but leaves its naive normal alone
    m = m @ shear
    g = plane_grid(2.0, 3.0, 4, 5).transformed(m)
    edges = g.vertices[g.edges[:, 1]] - g.vertices[g.edges[:, 0]]
    np.testing.assert_allclose(edges @ g.normals[0], 0.0, atol=1e-12)
    np.testing.assert_allclose(g.normals, np.tile(g.face_normals[0], (g.n_vertices, 1)), atol=1e-12)
    naive = m[:3, :3] @ [0.0, 1.0, 0.0]
    assert np.abs(edges @ (naive / np.linalg.norm(naive))).max() > 0.1


def test_a_mirror_keeps_faces_outward():
    s = icosphere(1.0, 1).transformed(np.diag([-1.0, 1.0, 1.0, 1.0]))
    assert s.volume > 0 and s.is_manifold
    np.testing.assert_allclose(s.normals, s.vertices, atol=1e-12)  # still radial, outward
    assert np.all(np.sum(s.face_normals * s.vertices[s.faces].mean(axis=1), axis=1) > 0)


def test_transformed_rejects_bad_matrices():
    with pytest.raises(DurerError, match="affine"):
        box().transformed(np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 0.0]]))
    with pytest.raises(DurerError, match="singular"):
        box().transformed(np.diag([1.0, 1.0, 0.0, 1.0]))
    with pytest.raises(DurerError, match="shape"):
        box().transformed(np.eye(3))


def test_triangle_soup_and_copy():
    b = box((1.0, 2.0, 3.0))
    soup = b.triangle_soup()
    assert soup.n_vertices == 3 * b.n_faces
    np.testing.assert_array_equal(soup.vertices, b.vertices[b.faces.reshape(-1)])
    np.testing.assert_array_equal(soup.uvs, b.uvs[b.faces.reshape(-1)])
    assert soup.area == pytest.approx(b.area) and soup.volume == pytest.approx(6.0)
    assert soup.is_closed  # welding puts the soup back together
    flat = icosphere(1.0, 1).triangle_soup(flat_normals=True)
    np.testing.assert_allclose(flat.normals[::3], flat.face_normals)
    c = b.copy()
    assert c.vertices is not b.vertices and np.array_equal(c.vertices, b.vertices)
    assert np.array_equal(c.normals, b.normals) and c.name == b.name


def test_concatenate_keeps_groups_materials_and_attributes():
    red, blue = MeshMaterial("red", kd=(1, 0, 0)), MeshMaterial("blue", kd=(0, 0, 1))
    a = box()
    a = TriangleMesh(
        a.vertices,
        a.faces,
        uvs=a.uvs,
        face_groups=np.repeat([0, 1], 6),
        group_names=["left", "right"],
        materials=[red, blue],
        name="a",
    )
    b = icosphere(1.0, 0)
    b = TriangleMesh(b.vertices + 3.0, b.faces, colors=np.full((12, 4), 0.5), name="ball")
    m = concatenate([a, b], name="both")
    assert m.n_vertices == 24 + 12 and m.n_faces == 12 + 20 and m.name == "both"
    np.testing.assert_array_equal(m.faces[12:], b.faces + 24)
    assert m.group_names == ["left", "right", "ball"]
    assert [x.name for x in m.materials] == ["red", "blue", "default"]
    np.testing.assert_array_equal(m.face_groups, [0] * 6 + [1] * 6 + [2] * 20)
    np.testing.assert_array_equal(m.uvs[24:], 0.0)
    np.testing.assert_array_equal(m.colors[:24], 1.0)
    np.testing.assert_array_equal(m.colors[24:], 0.5)
    assert m.normals is None
    assert m.area == pytest.approx(a.area + b.area) and m.n_components == 2
    plain = concatenate([icosphere(1.0, 0), box()])
    assert plain.face_groups is None and plain.normals is not None
    with pytest.raises(DurerError):
        concatenate([])


def test_empty_mesh():
    e = TriangleMesh(np.zeros((0, 3)), np.zeros((0, 3), int))
    assert e.area == 0.0 and not e.is_closed and e.n_components == 0 and e.genus == 0
    with pytest.raises(DurerError):
        _ = e.bounds


def test_face_indices_are_range_checked_unless_a_reader_vouches_for_integers():
    v = np.zeros((3, 3))
    with pytest.raises(DurerError, match="out of range"):
        TriangleMesh(v, [[0, 1, 3]])
    with pytest.raises(DurerError, match="out of range"):
        TriangleMesh(v, [[0, 1, -1]])
    # the private flag skips the scan for integer indices only: floats are still checked
    with pytest.raises(DurerError, match="out of range"):
        TriangleMesh(v, np.array([[0.0, 1.0, 3.0]]), _faces_in_range=True)
    m = TriangleMesh(v, np.array([[0, 1, 2]], np.int64), _faces_in_range=True)
    assert m.faces.dtype == np.int32 and m.faces.tolist() == [[0, 1, 2]]

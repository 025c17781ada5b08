import numpy as np
import pytest
import trimesh
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import DurerError
from durer.geometry.primitives import box, cone, cylinder, icosphere, plane_grid, torus, uv_sphere


def check_outward(mesh):
    """Faces agree with the stored normals at their corners (so they wind counter-clockwise)."""
    corner_normals = mesh.normals[mesh.faces]  # (m, 3, 3)
    dots = np.einsum("md,mkd->mk", mesh.face_normals, corner_normals)
    assert np.all(dots > 0)
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-14)


def regular_polygon_area(r, k):
    return 0.5 * k * r * r * np.sin(2 * np.pi / k)


@settings(max_examples=25, deadline=None)
@given(st.integers(3, 40), st.integers(2, 20), st.booleans(), st.floats(0.1, 10))
def test_uv_sphere_counts_and_shape(seg, rings, uvs, r):
    s = uv_sphere(r, seg, rings, uvs=uvs)
    n_v = 2 + seg * (rings - 1) if not uvs else (seg + 1) * (rings - 1) + 2 * seg
    assert (s.n_vertices, s.n_faces) == (n_v, 2 * seg * (rings - 1))
    np.testing.assert_allclose(np.linalg.norm(s.vertices, axis=1), r, rtol=1e-14)
    np.testing.assert_allclose(s.normals * r, s.vertices, atol=1e-13 * r)
    check_outward(s)
    assert s.is_closed and s.is_manifold and s.genus == 0 and s.volume > 0
    assert s.welded.n_vertices == 2 + seg * (rings - 1)
    assert s.bounds[1, 1] == r and s.bounds[0, 1] == -r  # the poles
    if uvs:
        u = s.uvs[s.faces, 0]
        assert np.all(np.ptp(u, axis=1) <= 1.0 / seg + 1e-12)  # no face wraps round the seam
        ring = slice(seg, len(s.uvs) - seg)
        np.testing.assert_allclose(s.vertices[ring, 1], r * np.cos(np.pi * (1 - s.uvs[ring, 1])), atol=1e-12 * r)
        az = np.mod(np.arctan2(-s.vertices[ring, 2], s.vertices[ring, 0]), 2 * np.pi)
        u_ring = s.uvs[ring, 0]
        ok = np.isclose(az / (2 * np.pi), u_ring, atol=1e-12) | (np.isclose(u_ring, 1.0) & np.isclose(az, 0.0))
        assert np.all(ok)


def test_uv_sphere_of_a_million_triangles():
    s = uv_sphere(1.0, segments=1000, rings=500)
    assert (s.n_vertices, s.n_faces) == (499_002, 998_000)  # 2 x 1000 fans + 2 x 1000 x 498
    np.testing.assert_array_equal(s.bounds, [[-1, -1, -1], [1, 1, 1]])


def test_uv_sphere_places_segment_zero_on_x_and_the_equator():
    s = uv_sphere(2.0, 8, 4)
    np.testing.assert_array_equal(s.vertices[0], [0, 2, 0])
    np.testing.assert_array_equal(s.vertices[1 + 8], [2, 0, 0])  # parallel 2 of 3: the equator
    np.testing.assert_array_equal(s.vertices[1 + 8 + 2], [0, 0, -2])  # a quarter turn: -Z
    np.testing.assert_array_equal(s.bounds, [[-2, -2, -2], [2, 2, 2]])


def test_icosphere_counts_and_agreement_with_trimesh():
    for k in range(4):
        s = icosphere(1.5, k)
        assert (s.n_vertices, s.n_faces) == (10 * 4**k + 2, 20 * 4**k)
        ref = trimesh.creation.icosphere(subdivisions=k, radius=1.5)
        assert s.area == pytest.approx(ref.area, rel=1e-12)
        assert s.volume == pytest.approx(ref.volume, rel=1e-12)
        assert s.is_closed and s.genus == 0 and s.welded is s
        check_outward(s)
    edges = s.vertices[s.edges[:, 0]] - s.vertices[s.edges[:, 1]]
    length = np.linalg.norm(edges, axis=1)
    assert length.max() / length.min() < 1.4  # geodesic: nearly uniform edges


@pytest.mark.parametrize("seg", [3, 8, 33])
def test_cylinder_is_a_prism_over_a_regular_polygon(seg):
    c = cylinder(0.5, 3.0, seg)
    assert c.volume == pytest.approx(3.0 * regular_polygon_area(0.5, seg), rel=1e-12)
    side = 2 * seg * 0.5 * np.sin(np.pi / seg) * 3.0  # perimeter x height
    assert c.area == pytest.approx(side + 2 * regular_polygon_area(0.5, seg), rel=1e-12)
    assert c.is_closed and c.genus == 0 and c.is_manifold
    check_outward(c)
    np.testing.assert_allclose(c.bounds[:, 1], [-1.5, 1.5])
    tube = cylinder(0.5, 3.0, seg, capped=False)
    assert not tube.is_closed and tube.topology.boundary_loop_count == 2 and tube.genus == 0
    np.testing.assert_allclose(tube.normals[:, 1], 0.0)


def test_cylinder_and_cone_converge_to_the_round_solids():
    c = cylinder(1.0, 2.0, 256)
    assert c.area == pytest.approx(2 * np.pi * 2 + 2 * np.pi, rel=1e-3)
    k = cone(1.0, 2.0, 256)
    assert k.area == pytest.approx(np.pi * (1 + np.sqrt(5)), rel=1e-3)
    assert k.volume == pytest.approx(2 * np.pi / 3, rel=1e-3)


def test_cone_volume_and_normals():
    k = cone(2.0, 3.0, 12)
    assert k.volume == pytest.approx(3.0 * regular_polygon_area(2.0, 12) / 3, rel=1e-12)
    assert k.is_closed and k.genus == 0 and k.is_manifold
    check_outward(k)
    apex = np.array([0.0, 1.5, 0.0])
    ring = np.flatnonzero(np.isclose(k.vertices[:, 1], -1.5) & (k.normals[:, 1] > -0.5))
    assert len(ring) == 13  # side ring, seam duplicated
    np.testing.assert_allclose(
        np.sum((apex - k.vertices[ring]) * k.normals[ring], axis=1), 0, atol=1e-12
    )  # smooth normals are perpendicular to the slope


def test_torus_shape_and_topology():
    big, small = 2.0, 0.5
    t = torus(big, small, 64, 32)
    assert (t.n_vertices, t.n_faces) == (65 * 33, 2 * 64 * 32)
    assert t.genus == 1 and t.euler_characteristic == 0 and t.is_closed and t.is_manifold
    check_outward(t)
    centre = t.vertices * [1, 0, 1]
    centre *= big / np.linalg.norm(centre, axis=1, keepdims=True)
    np.testing.assert_allclose(t.vertices - centre, small * t.normals, atol=1e-12)
    assert t.area == pytest.approx(4 * np.pi**2 * big * small, rel=5e-3)
    # The tube's cross-section is a 32-gon: its area is short of the circle's by about 0.6 %.
    assert t.volume == pytest.approx(2 * np.pi**2 * big * small**2, rel=1e-2)
    assert t.volume < 2 * np.pi**2 * big * small**2
    np.testing.assert_allclose(t.bounds, [[-2.5, -0.5, -2.5], [2.5, 0.5, 2.5]], atol=1e-15)


def test_plane_grid():
    g = plane_grid(4.0, 2.0, 4, 3)
    assert (g.n_vertices, g.n_faces) == (5 * 4, 2 * 4 * 3)
    assert g.area == pytest.approx(8.0)
    np.testing.assert_allclose(g.face_normals, [[0, 1, 0]] * g.n_faces, atol=1e-15)
    np.testing.assert_array_equal(g.bounds, [[-2, 0, -1], [2, 0, 1]])
    uv_of = {tuple(p): tuple(uv) for p, uv in zip(g.vertices, g.uvs)}
    assert uv_of[(-2.0, 0.0, 1.0)] == (0.0, 0.0) and uv_of[(2.0, 0.0, -1.0)] == (1.0, 1.0)
    assert g.topology.boundary_loop_count == 1 and g.euler_characteristic == 1


def test_box_matches_trimesh():
    b = box((1.0, 2.0, 3.0), center=(1.0, 1.0, 1.0))
    ref = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    assert b.volume == pytest.approx(6.0, rel=1e-14) and b.area == pytest.approx(ref.area)
    np.testing.assert_allclose(b.bounds, ref.bounds + 1.0)
    check_outward(b)
    np.testing.assert_allclose(b.normals, b.face_normals[np.repeat(np.arange(0, 12, 2), 4)])
    assert b.is_closed and b.genus == 0 and b.welded.n_vertices == 8
    assert np.all((b.uvs == 0) | (b.uvs == 1))


@pytest.mark.parametrize(
    "build",
    [
        lambda: uv_sphere(0.0),
        lambda: uv_sphere(1.0, 2),
        lambda: uv_sphere(1.0, 8, 1),
        lambda: uv_sphere(1.0, 8.5),
        lambda: uv_sphere(np.nan),
        lambda: icosphere(-1.0),
        lambda: icosphere(1.0, -1),
        lambda: icosphere(1.0, 12),
        lambda: cylinder(1.0, 0.0),
        lambda: cylinder(1.0, 1.0, 2),
        lambda: cone(0.0),
        lambda: torus(1.0, 1.0),
        lambda: torus(1.0, 0.5, 2),
        lambda: plane_grid(1.0, 1.0, 0),
        lambda: box(0.0),
        lambda: box((1.0, -1.0, 1.0)),
        lambda: box((1.0, 1.0)),
        lambda: box(1.0, center=(np.inf, 0, 0)),
        lambda: uv_sphere(True),
    ],
)
def test_invalid_parameters_raise(build):
    with pytest.raises(DurerError):
        build()

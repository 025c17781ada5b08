"""VRML97 geometry nodes as meshes, against analytic solids, the spec's own rules worked by
hand, and trimesh for closedness."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from durer.errors import DurerError
from durer.geometry.primitives import icosphere
from durer.io.vrml import geometry as vg
from tests.io.conftest import area, volume


def face_normals(m):
    t = m.positions[m.faces]
    c = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return c / np.linalg.norm(c, axis=1, keepdims=True)


def closed(m) -> bool:
    """Watertight and consistently wound, by trimesh, once seams are welded by position."""
    tm = trimesh.Trimesh(m.positions, m.faces, process=True)
    return bool(tm.is_watertight and tm.is_winding_consistent)


def shoelace(p):
    return 0.5 * np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])


def circle(n, radius, clockwise=True):
    """n + 1 points round a circle in (x, z), the last equal to the first; clockwise in
    (x, z) is counter-clockwise about +Y (x cross z = -y), the outward-facing order."""
    a = (-1.0 if clockwise else 1.0) * 2 * np.pi * np.arange(n + 1) / n
    p = radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    p[-1] = p[0]
    return p


def ring(m, points):
    """Whether every one of ``points`` (k, 3) is a vertex of ``m`` (to 1e-12)."""
    d = np.linalg.norm(m.positions[None, :, :] - points[:, None, :], axis=2)
    return bool(np.all(d.min(axis=1) < 1e-12))


# --- Extrusion ------------------------------------------------------------------------------
def test_square_along_a_straight_spine_is_a_box():
    m = vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0, 0), (0, 3, 0)], scale=[(0.5, 2.0)])
    np.testing.assert_allclose(volume(m.positions, m.faces), 1.0 * 4.0 * 3.0)
    np.testing.assert_allclose(m.positions.min(axis=0), [-0.5, 0, -2])
    np.testing.assert_allclose(m.positions.max(axis=0), [0.5, 3, 2])
    n = face_normals(m)
    centre = np.array([0.0, 1.5, 0.0])
    assert np.all(np.einsum("ij,ij->i", n, m.positions[m.faces].mean(axis=1) - centre) > 0)
    assert len(m.faces) == 12 and len(m.positions) == 24  # crease 0: flat, 4 corners a side
    np.testing.assert_allclose(np.abs(m.normals).sum(axis=1), 1.0)  # axis-aligned unit
    assert np.all(np.einsum("ij,ij->i", m.normals[m.faces[:, 0]], n) > 1 - 1e-12)
    assert closed(m)
    assert m.faces.dtype == np.int64 and m.positions.dtype == np.float64


def test_circle_round_a_closed_circle_is_a_torus():
    big, small, n_spine, n_cs = 2.0, 0.5, 64, 24
    b = 2 * np.pi * np.arange(n_spine + 1) / n_spine
    spine = np.stack([big * np.cos(b), 0 * b, big * np.sin(b)], axis=1)
    spine[-1] = spine[0]
    m = vg.extrusion(circle(n_cs, small), spine, begin_cap=False, end_cap=False, crease_angle=1.0)
    # Each cross-section lies in a meridian plane; between two planes Delta apart the solid
    # sweeps every point at radius rho along a chord, volume sin(Delta) * area * centroid rho.
    section = 0.5 * n_cs * small**2 * np.sin(2 * np.pi / n_cs)
    expected = n_spine * np.sin(2 * np.pi / n_spine) * section * big
    np.testing.assert_allclose(volume(m.positions, m.faces), expected, rtol=1e-12)
    np.testing.assert_allclose(expected, 2 * np.pi**2 * big * small**2, rtol=0.02)
    assert closed(m)
    # smooth normals close to the torus's own: from the spine circle out to the point
    p = m.positions
    centre = big * p * [1, 0, 1] / np.linalg.norm(p[:, [0, 2]], axis=1)[:, None]
    exact = (p - centre) / np.linalg.norm(p - centre, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", m.normals, exact).min() > np.cos(2 * np.pi / n_cs)
    assert len(np.unique(p.round(9), axis=0)) == n_spine * n_cs  # seams welded for normals


def test_scale_and_orientation_apply_per_spine_point_within_the_scp():
    spine = np.array([(0, 0, 0), (0, 1, 0), (0, 3, 0)], float)
    scale = np.array([(1, 1), (2, 0.5), (0.5, 3)])
    turn = np.array([0.0, np.pi / 4, np.pi / 2])
    orient = np.column_stack([np.tile([0, 1, 0], (3, 1)), turn])
    cs = np.array(vg.DEFAULT_CROSS_SECTION, float)
    m = vg.extrusion(cs, spine, scale, orient, begin_cap=False, end_cap=False)
    for i in range(3):  # a straight spine along +Y: the SCP is the identity
        local = np.column_stack([scale[i, 0] * cs[:, 0], np.zeros(5), scale[i, 1] * cs[:, 1]])
        expect = Rotation.from_rotvec([0, turn[i], 0]).apply(local) + spine[i]
        assert ring(m, expect)
    assert len(np.unique(m.positions.round(9), axis=0)) == 12


def test_scaled_square_gives_a_frustum():
    m = vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0, 0), (0, 2, 0)], [(1, 1), (0.5, 0.5)])
    a1, a2 = 4.0, 1.0
    np.testing.assert_allclose(volume(m.positions, m.faces), 2 / 3 * (a1 + a2 + np.sqrt(a1 * a2)))
    assert closed(m)


def star(points=5, outer=1.0, inner=0.35):
    a = -np.pi * np.arange(2 * points + 1) / points  # clockwise in (x, z): facing out
    r = np.where(np.arange(2 * points + 1) % 2 == 0, outer, inner)
    p = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    p[-1] = p[0]
    return p


@pytest.mark.parametrize("convex", [False, True])
def test_concave_star_caps_are_triangulated_exactly(convex):
    cs = star()
    m = vg.extrusion(cs, [(0, 0, 0), (0, 2, 0)], scale=[(1.5, 0.5)], convex=convex)
    cap_area = abs(shoelace(cs[:-1])) * 1.5 * 0.5
    n = face_normals(m)
    y = m.positions[m.faces][:, :, 1]
    top, bottom = np.all(y == 2, axis=1), np.all(y == 0, axis=1)
    assert top.sum() == bottom.sum() == len(cs) - 3  # a polygon of 10 corners: 8 triangles
    t = m.positions[m.faces]
    tri_area = 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)
    # no triangle folded over: every one faces out, and their unsigned areas add up exactly
    assert np.all(n[top, 1] > 1 - 1e-12) and np.all(n[bottom, 1] < -1 + 1e-12)
    np.testing.assert_allclose(tri_area[top].sum(), cap_area, rtol=1e-12)
    np.testing.assert_allclose(tri_area[bottom].sum(), cap_area, rtol=1e-12)
    np.testing.assert_allclose(volume(m.positions, m.faces), 2 * cap_area, rtol=1e-12)
    assert closed(m)


def test_open_cross_section_caps_close_it_with_its_first_point():
    cs = np.array([(1, 0), (0, -1), (-1, 0)], float)  # a half-diamond: an open cross-section
    m = vg.extrusion(cs, [(0, 0, 0), (0, 1, 0)])
    assert len(m.faces) == 2 * 2 + 2  # two side quads, a triangle per cap
    np.testing.assert_allclose(area(m.positions, m.faces), 2 * np.sqrt(2) + 2 * 1.0)


#: A cross-section with no symmetry, so that its corners pin the frame down.
KITE = np.array([(1.0, 0.0), (0.0, -2.0), (-3.0, 0.0), (0.0, 1.0), (1.0, 0.0)])


def frame_at(m, spine_point, x_axis, z_axis):
    """Whether the kite's corners (x, z) sit at spine_point + x X + z Z."""
    cs = KITE[:4]
    return ring(m, spine_point + cs[:, :1] * x_axis + cs[:, 1:] * z_axis)


def test_collinear_spine_turns_plus_y_onto_it():
    # +Y onto +X is a quarter turn about -Z: X -> -Y, Z -> Z
    m = vg.extrusion(KITE, [(0, 0, 0), (1, 0, 0), (3, 0, 0)])
    for p in [(0, 0, 0), (1, 0, 0), (3, 0, 0)]:
        assert frame_at(m, np.array(p, float), np.array([0, -1, 0]), np.array([0, 0, 1]))
    assert volume(m.positions, m.faces) > 0


def test_scp_first_defined_z_is_used_before_it():
    # points 0 and 1 are on a line: undefined Z there; point 2 gives
    # Z = (1, 1, 0) x (0, -1, 0) = (0, 0, -1), used at 0, 1 and (open end) 3
    spine = np.array([(0, 0, 0), (0, 1, 0), (0, 2, 0), (1, 3, 0)], float)
    m = vg.extrusion(KITE, spine)
    z = np.array([0, 0, -1.0])
    assert frame_at(m, spine[0], np.cross([0, 1, 0], z), z)  # Y along the first segment
    assert frame_at(m, spine[1], np.cross([0, 1, 0], z), z)  # Y = spine[2] - spine[0]
    y2 = np.array([1, 2, 0]) / np.sqrt(5)  # spine[3] - spine[1]
    assert frame_at(m, spine[2], np.cross(y2, z), z)
    y3 = np.array([1, 1, 0]) / np.sqrt(2)
    assert frame_at(m, spine[3], np.cross(y3, z), z)


def test_scp_z_flips_to_follow_the_previous_one():
    # zig-zag: Z at point 1 is (0, 0, -2); at point 2 the cross product is (0, 0, 2),
    # against the previous one, so it is flipped to -Z
    spine = np.array([(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0)], float)
    m = vg.extrusion(KITE, spine)
    z = np.array([0, 0, -1.0])
    assert frame_at(m, spine[2], np.cross([1, 0, 0], z), z)
    assert not frame_at(m, spine[2], np.cross([1, 0, 0], -z), -z)


def test_closed_spine_shares_one_scp_at_its_ends():
    spine = np.array([(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1), (0, 0, 0)], float)
    m = vg.extrusion(KITE, spine, begin_cap=False, end_cap=False)
    # Y = spine[1] - spine[3] = (1, 0, -1); Z = (spine[1] - spine[0]) x (spine[3] - spine[0])
    y, z = np.array([1, 0, -1]) / np.sqrt(2), np.array([0, -1.0, 0])
    assert frame_at(m, spine[0], np.cross(y, z), z)
    assert len(np.unique(m.positions.round(12), axis=0)) == 4 * 4  # first ring == last ring
    assert closed(m)


def test_coincident_spine_points_share_their_scp():
    spine = np.array([(0, 0, 0), (1, 1, 0), (1, 1, 0), (2, 0, 0)], float)
    orient = [(0, 0, 1, 0), (0, 1, 0, 0), (0, 1, 0, np.pi / 2), (0, 0, 1, 0)]
    m = vg.extrusion(KITE, spine, orientation=orient, begin_cap=False, end_cap=False)
    # point 1's SCP: Y = (2, 0, 0) normalised, Z = (1, -1, 0) x (-1, -1, 0) normalised
    y, z = np.array([1.0, 0, 0]), np.array([0, 0, -1.0])
    x = np.cross(y, z)
    assert frame_at(m, spine[1], x, z)
    assert frame_at(m, spine[1], -z, x)  # the same SCP, turned a quarter about its Y


def test_ccw_false_reverses_every_face():
    args = (star(), [(0, 0, 0), (0, 1, 0), (1, 2, 0)])
    a, b = vg.extrusion(*args), vg.extrusion(*args, ccw=False)
    np.testing.assert_allclose(volume(b.positions, b.faces), -volume(a.positions, a.faces))
    np.testing.assert_array_equal(b.positions[b.faces], a.positions[a.faces][:, ::-1])
    np.testing.assert_allclose(b.normals[b.faces], -a.normals[a.faces], atol=1e-15)


def test_extrusion_texture_coordinates():
    cs = np.array([(2, 1), (2, -1), (-2, -1), (-2, 1), (2, 1)], float)  # sides 2 and 4
    m = vg.extrusion(cs, [(0, 0, 0), (0, 1, 0), (0, 4, 0)])
    side = np.abs(m.normals[:, 1]) < 0.5
    p, uv = m.positions, m.uvs
    # s by length round the cross-section: 0, 2/12, 6/12, 8/12, 1; t by length up the spine
    for (x, z), s in zip(cs[:4], [0, 2 / 12, 6 / 12, 8 / 12]):
        at = side & (p[:, 0] == x) & (p[:, 2] == z)
        assert set(np.round(uv[at, 0], 12)) >= {round(s, 12)}
        assert set(np.round(uv[at, 1], 12)) == {0.0, 0.25, 1.0}
    assert np.any(side & (uv[:, 0] == 1.0))  # the closing point: s = 1
    cap = ~side  # (x, z) over the bounding box's larger side, 4
    np.testing.assert_allclose(uv[cap], (p[cap][:, [0, 2]] - [-2, -1]) / 4.0)


def test_extrusion_bad_values_name_the_field():
    with pytest.raises(DurerError, match="scale"):
        vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0, 0), (0, 1, 0), (0, 2, 0)], scale=[(1, 1), (2, 2)])
    with pytest.raises(DurerError, match="scale"):
        vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0, 0), (0, 1, 0)], scale=[(1, -1)])
    with pytest.raises(DurerError, match="spine"):
        vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0), (0, 1)])
    assert len(vg.extrusion(vg.DEFAULT_CROSS_SECTION, [(0, 0, 0)]).faces) == 0


# --- ElevationGrid ----------------------------------------------------------------------------
def test_elevation_grid_of_a_plane():
    xd, zd, xs, zs, a, b = 5, 4, 0.5, 2.0, 0.3, -0.7
    i, j = np.meshgrid(np.arange(xd), np.arange(zd))
    h = (a * xs * i + b * zs * j + 1.0).reshape(-1)
    normal = np.array([-a, 1, -b]) / np.sqrt(1 + a * a + b * b)
    for crease in (0.0, 0.5, 4.0):
        m = vg.elevation_grid(h, xd, zd, xs, zs, crease_angle=crease)
        np.testing.assert_allclose(m.normals, np.tile(normal, (len(m.normals), 1)), atol=1e-12)
        np.testing.assert_allclose(face_normals(m), np.tile(normal, (len(m.faces), 1)), atol=1e-12)
        assert len(m.positions) == xd * zd and len(m.faces) == 2 * (xd - 1) * (zd - 1)
    np.testing.assert_allclose(area(m.positions, m.faces), (xd - 1) * xs * (zd - 1) * zs * np.sqrt(1 + a * a + b * b))
    flipped = vg.elevation_grid(h, xd, zd, xs, zs, ccw=False)
    np.testing.assert_allclose(face_normals(flipped), -face_normals(m), atol=1e-12)
    np.testing.assert_allclose(flipped.normals[flipped.faces], -m.normals[m.faces], atol=1e-12)


def test_elevation_grid_layout_and_texture_corners():
    m = vg.elevation_grid(np.arange(6.0), 3, 2, 1.5, 4.0)
    at = {tuple(p): tuple(uv) for p, uv in zip(m.positions.tolist(), m.uvs.tolist())}
    # P[i, j] = (xSpacing i, height[i + j xDimension], zSpacing j); s along +X, t along +Z
    assert at[(0.0, 0.0, 0.0)] == (0.0, 0.0)
    assert at[(3.0, 2.0, 0.0)] == (1.0, 0.0)
    assert at[(0.0, 3.0, 4.0)] == (0.0, 1.0)
    assert at[(3.0, 5.0, 4.0)] == (1.0, 1.0)
    assert at[(1.5, 4.0, 4.0)] == (0.5, 1.0)
    given = np.arange(12.0).reshape(6, 2) / 10
    m = vg.elevation_grid(np.zeros(6), 3, 2, tex_coord=given)
    grid = (m.positions[:, 0] + 3 * m.positions[:, 2]).astype(int)
    np.testing.assert_allclose(m.uvs, given[grid])


def test_elevation_grid_colours_per_quad_and_per_vertex():
    xd, zd = 4, 3
    quad = np.random.default_rng(1).uniform(size=((xd - 1) * (zd - 1), 3))
    m = vg.elevation_grid(np.zeros(xd * zd), xd, zd, color=quad, color_per_vertex=False, crease_angle=1.0)
    corner = m.positions[m.faces].mean(axis=1)  # a triangle's centroid lies in its quad
    qi, qj = np.floor(corner[:, 0]).astype(int), np.floor(corner[:, 2]).astype(int)
    for k in range(3):
        np.testing.assert_array_equal(m.colors[m.faces[:, k]], quad[qi + qj * (xd - 1)])
    vertex = np.random.default_rng(2).uniform(size=(xd * zd, 3))
    m = vg.elevation_grid(np.zeros(xd * zd), xd, zd, color=vertex)
    grid = (m.positions[:, 0] + xd * m.positions[:, 2]).astype(int)
    np.testing.assert_array_equal(m.colors, vertex[grid])
    assert len(m.positions) == xd * zd


def test_elevation_grid_given_normals():
    quad = np.array([(0, 2, 0), (1, 1, 0)], float)
    m = vg.elevation_grid(np.zeros(6), 3, 2, normal=quad, normal_per_vertex=False)
    cx = m.positions[m.faces].mean(axis=1)[:, 0]
    expect = np.where((cx < 1)[:, None], [0, 1, 0], [2**-0.5, 2**-0.5, 0])
    np.testing.assert_allclose(m.normals[m.faces[:, 0]], expect)
    with pytest.raises(DurerError, match="normal"):
        vg.elevation_grid(np.zeros(6), 3, 2, normal=quad)  # per vertex needs 6
    with pytest.raises(DurerError, match="height"):
        vg.elevation_grid(np.zeros(5), 3, 2)
    assert len(vg.elevation_grid([1.0], 1, 1).faces) == 0


# --- creaseAngle ------------------------------------------------------------------------------
def test_cube_crease_splits_every_corner_three_ways():
    cube = trimesh.creation.box()
    r = vg.crease_normals(cube.vertices, cube.faces, None, 0.5)
    assert len(r.positions) == 24
    np.testing.assert_allclose(np.abs(r.normals).sum(axis=1), 1.0)
    assert np.all(np.einsum("ij,ij->i", r.normals[r.faces[:, 0]], cube.face_normals) > 1 - 1e-12)
    np.testing.assert_array_equal(r.positions, cube.vertices[r.source])
    np.testing.assert_array_equal(r.positions[r.faces], cube.vertices[cube.faces])
    smooth = vg.crease_normals(cube.vertices, cube.faces, None, np.pi)
    assert len(smooth.positions) == 8
    np.testing.assert_allclose(np.abs(smooth.normals), 3**-0.5)


def test_fine_sphere_with_a_crease_is_smooth():
    ico = icosphere(1.0, 4)
    r = vg.crease_normals(ico.vertices, ico.faces, None, 0.5)
    assert len(r.positions) == len(ico.vertices)
    assert np.einsum("ij,ij->i", r.normals, r.positions).min() > 1 - 1e-4
    flat = vg.crease_normals(ico.vertices, ico.faces, None, 0.0)
    np.testing.assert_allclose(
        flat.normals[flat.faces[:, 1]], trimesh.Trimesh(ico.vertices, ico.faces, process=False).face_normals, atol=1e-12
    )


def test_crease_rule_is_per_face_not_transitive():
    # three triangles meeting only at the origin, each with a 60 degree corner there, normals
    # tilted 0, 40 and 80 degrees about X; with a 50 degree crease the middle one averages all
    # three, each outer one only itself and the middle one
    tilt = np.radians([0.0, 40.0, 80.0])
    n = np.stack([0 * tilt, np.cos(tilt), np.sin(tilt)], axis=1)
    e1 = np.tile([1.0, 0, 0], (3, 1))
    e2 = np.cross(n, e1)
    pts = [np.zeros(3)]
    for k in range(3):
        pts += [e1[k], 0.5 * e1[k] + np.sqrt(0.75) * e2[k]]
    faces = np.array([[0, 1, 2], [0, 3, 4], [0, 5, 6]])
    r = vg.crease_normals(np.array(pts), faces, None, np.radians(50))
    expect = [n[0] + n[1], n.sum(axis=0), n[1] + n[2]]
    for k in range(3):
        e = expect[k] / np.linalg.norm(expect[k])
        np.testing.assert_allclose(r.normals[r.faces[k, 0]], e, atol=1e-12)
    assert len(set(r.faces[:, 0].tolist())) == 3


def test_polygons_share_their_normal():
    # a non-planar quad of two triangles counts as one face: one normal, the sum of both
    p = np.array([(0, 0, 0), (1, 0, 0), (1, 1, 0.2), (0, 1, 0)], float)
    f = np.array([[0, 1, 2], [0, 2, 3]])
    r = vg.crease_normals(p, f, [7, 7], 0.0)
    c = np.cross(p[1] - p[0], p[2] - p[0]) + np.cross(p[2] - p[0], p[3] - p[0])
    np.testing.assert_allclose(r.normals, np.tile(c / np.linalg.norm(c), (4, 1)))
    assert len(r.positions) == 4


# --- Box, Cone, Cylinder, Sphere --------------------------------------------------------------
@pytest.mark.parametrize(
    "make, exact, rtol",
    [
        (lambda: vg.box((1, 2, 3)), 6.0, 1e-12),
        (lambda: vg.sphere(1.5, 64, 32), 4 / 3 * np.pi * 1.5**3, 0.01),
        (lambda: vg.cylinder(0.5, 3.0, segments=64), np.pi * 0.25 * 3, 0.005),
        (lambda: vg.cone(0.5, 3.0, segments=64), np.pi * 0.25 * 3 / 3, 0.005),
    ],
)
def test_closed_primitives_are_watertight_with_positive_volume(make, exact, rtol):
    m = make()
    assert closed(m)
    np.testing.assert_allclose(volume(m.positions, m.faces), exact, rtol=rtol)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0)
    assert m.faces.dtype == np.int64


@pytest.mark.parametrize("side, bottom", [(True, True), (True, False), (False, True), (False, False)])
def test_cone_parts(side, bottom):
    r, h, k = 0.8, 2.5, 48
    m = vg.cone(r, h, side=side, bottom=bottom, segments=k)
    assert len(m.faces) == k * (side + bottom)
    chord = 2 * r * np.sin(np.pi / k)
    lateral = k * 0.5 * chord * np.hypot(h, r * np.cos(np.pi / k))  # k triangles to the apex
    disc = 0.5 * k * r * r * np.sin(2 * np.pi / k)
    np.testing.assert_allclose(area(m.positions, m.faces) if len(m.faces) else 0.0, side * lateral + bottom * disc)
    if side:
        np.testing.assert_allclose(lateral, np.pi * r * np.hypot(r, h), rtol=0.005)
        assert m.positions[:, 1].max() == h / 2  # the apex at +height/2
        assert np.all(m.positions[m.positions[:, 1] == h / 2][:, [0, 2]] == 0)


@pytest.mark.parametrize(
    "side, top, bottom", [(True, True, True), (True, False, True), (False, True, False), (True, False, False)]
)
def test_cylinder_parts(side, top, bottom):
    r, h, k = 0.7, 1.5, 40
    m = vg.cylinder(r, h, side=side, top=top, bottom=bottom, segments=k)
    assert len(m.faces) == k * (2 * side + top + bottom)
    band = k * 2 * r * np.sin(np.pi / k) * h
    disc = 0.5 * k * r * r * np.sin(2 * np.pi / k)
    np.testing.assert_allclose(area(m.positions, m.faces), side * band + (top + bottom) * disc)
    np.testing.assert_allclose(band, 2 * np.pi * r * h, rtol=0.005)
    up = face_normals(m)[:, 1]
    assert (up > 0.99).sum() == top * k and (up < -0.99).sum() == bottom * k


def test_round_side_normals():
    m = vg.cylinder(2.0, 1.0, top=False, bottom=False)
    np.testing.assert_allclose(m.normals, m.positions * [0.5, 0, 0.5], atol=1e-15)
    m = vg.sphere(2.0)
    np.testing.assert_allclose(m.normals, m.positions / 2, atol=1e-15)
    r, h = 1.0, 3.0
    m = vg.cone(r, h, bottom=False)
    slant = np.array([r, -h]) / np.hypot(r, h)  # down the side, in the (rho, y) plane
    rho = m.normals[:, [0, 2]]
    np.testing.assert_allclose(np.linalg.norm(rho, axis=1) * slant[0] + m.normals[:, 1] * slant[1], 0, atol=1e-15)


def test_round_texture_seam_at_the_back_counter_clockwise_from_above():
    for m in (vg.sphere(1.0, 16, 8), vg.cylinder(1.0, 2.0, top=False, bottom=False), vg.cone(1.0, 2.0, bottom=False)):
        p, s = m.positions, m.uvs[:, 0]
        ring_pts = np.linalg.norm(p[:, [0, 2]], axis=1) > 0.5
        for value, direction in ((0.0, (0, -1)), (0.25, (-1, 0)), (0.5, (0, 1)), (0.75, (1, 0)), (1.0, (0, -1))):
            at = ring_pts & np.isclose(s, value)
            assert at.any()
            d = p[at][:, [0, 2]] / np.linalg.norm(p[at][:, [0, 2]], axis=1, keepdims=True)
            np.testing.assert_allclose(d, np.tile(direction, (at.sum(), 1)), atol=1e-12)
        t = m.uvs[:, 1]
        np.testing.assert_allclose(t[p[:, 1] == p[:, 1].max()], 1.0)
        np.testing.assert_allclose(t[p[:, 1] == p[:, 1].min()], 0.0)


def test_cap_textures_upright():
    m = vg.cylinder(2.0, 2.0, side=False, segments=4)
    uv = {tuple(np.round(p, 12)): tuple(t) for p, t in zip(m.positions, m.uvs)}
    # top: right side up with the top tilted to +Z, so -Z is up (t = 1) and +X right
    assert uv[(0.0, 1.0, -2.0)] == (0.5, 1.0) and uv[(2.0, 1.0, 0.0)] == (1.0, 0.5)
    # bottom: right side up with the top tilted to -Z, so +Z is up
    assert uv[(0.0, -1.0, 2.0)] == (0.5, 1.0) and uv[(2.0, -1.0, 0.0)] == (1.0, 0.5)
    assert uv[(0.0, 1.0, 0.0)] == uv[(0.0, -1.0, 0.0)] == (0.5, 0.5)
    c = vg.cone(2.0, 2.0, side=False, segments=4)
    np.testing.assert_allclose(c.uvs, m.uvs[m.positions[:, 1] < 0])


def test_box_sides_map_the_whole_texture_upright():
    m = vg.box((2.0, 4.0, 6.0))
    np.testing.assert_allclose(m.positions.min(axis=0), [-1, -2, -3])
    n, p, uv = m.normals, m.positions, m.uvs
    # (normal, right, up) as seen from outside; +Y seen with -Z up, -Y with +Z up
    views = [
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
        ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
        ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
        ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    ]
    for normal, right, up in views:
        at = np.all(n == normal, axis=1)
        assert at.sum() == 4
        s, t = (np.sign(p[at] @ np.array(v, float)) for v in (right, up))
        np.testing.assert_array_equal(uv[at], np.stack([(s + 1) / 2, (t + 1) / 2], axis=1))
    with pytest.raises(DurerError):
        vg.box((1, 0, 1))

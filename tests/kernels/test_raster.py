"""Rasterization, depth test and resolve, against exact coverage and ray-casting oracles."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyglm import glm
from scipy.spatial import Delaunay

from durer.errors import RenderError
from durer.kernels._jit import get_num_threads, set_num_threads
from durer.render import pipeline as pl
from tests.kernels.oracles_raster import coverage_oracle, cyclic_overlap_triangles, icosphere, raycast


def window_matrix(width, height):
    """clip_from_world taking world (x, y) to window (x, y) exactly (powers of two), z to NDC z."""
    return np.array([[2.0 / width, 0, 0, -1], [0, -2.0 / height, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]])


def camera(eye, target=(0, 0, 0), fov_deg=45.0, aspect=1.0, near=0.1, far=50.0):
    view = np.array(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*target), glm.dvec3(0, 1, 0)), np.float64)
    proj = np.array(glm.perspective(glm.radians(fov_deg), aspect, near, far), np.float64)
    return proj @ view, view


def coverage_count(p, f, m, width, height, cull="none", order=None):
    """(H, W) number of fragments per pixel, every fragment kept (compare "always")."""
    fr = pl.rasterize_fragments(
        p,
        f,
        m,
        width,
        height,
        cull=cull,
        depth_compare="always",
        order=order,
        depth_buffer=np.ones((height, width), np.float32),
    )
    return np.bincount(fr.pixel, minlength=width * height).reshape(height, width), fr


def face_image(frags, width, height):
    img = np.full(width * height, -1)
    img[frags.pixel] = frags.face
    return img.reshape(height, width)


# --- coverage and the fill rule --------------------------------------------------------------------

grid = st.integers(-8, 8 * 32 + 8).map(lambda k: k / 8)  # eighths of a pixel: many centres on edges


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(grid, grid), min_size=3, max_size=3))
def test_single_triangle_covers_exactly_the_oracle_pixels(corners):
    width = height = 32
    tri = np.array(corners)
    p = np.column_stack([tri, np.zeros(3)])
    f = np.array([[0, 1, 2]], np.int32)
    expect = coverage_oracle(tri, width, height)
    count, _ = coverage_count(p, f, window_matrix(width, height), width, height)
    np.testing.assert_array_equal(count, expect.astype(int))  # the fragment list, pixel by pixel
    fr, _ = pl.rasterize(p, f, window_matrix(width, height), width, height, cull="none")
    np.testing.assert_array_equal(face_image(fr, width, height) == 0, expect)  # the z-buffer (row spans)


def test_fill_rule_on_shared_edges_of_a_fan():
    width = height = 32
    centre = np.array([16.0, 16.0])
    ang = np.linspace(0, 2 * np.pi, 13)[:-1]
    rim = centre + 40 * np.column_stack([np.cos(ang), np.sin(ang)])  # reaches past the image
    p = np.column_stack([np.vstack([centre, rim]), np.zeros(13)])
    f = np.array([[0, 1 + k, 1 + (k + 1) % 12] for k in range(12)], np.int32)
    count, _ = coverage_count(p, f, window_matrix(width, height), width, height)
    np.testing.assert_array_equal(count, 1)  # the fan covers the image: every pixel exactly once
    # an axis-aligned grid puts pixel centres exactly on horizontal, vertical and diagonal edges
    xs = np.arange(0, 33, 4.0) - 0.5
    gx, gy = np.meshgrid(xs, xs)
    q = np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])
    n = len(xs)
    quads = [
        (r * n + c, r * n + c + 1, (r + 1) * n + c + 1, (r + 1) * n + c) for r in range(n - 1) for c in range(n - 1)
    ]
    f2 = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))], np.int32)
    count, _ = coverage_count(q, f2, window_matrix(width, height), width, height)
    assert np.all(count[:31, :31] == 1)


@settings(max_examples=8, deadline=None)
@given(st.integers(0, 2**31), st.sampled_from([10.0, 1e7]))
def test_delaunay_triangulation_covers_each_pixel_once(seed, extent):
    """Random triangulations of a square around the image: each pixel once (clipped at 1e7 px)."""
    width, height = 32, 16
    rng = np.random.default_rng(seed)
    pts = np.vstack(
        [
            rng.uniform(0, [width, height], (40, 2)),
            [
                [-extent, -extent],
                [width + extent, -extent],
                [-extent, height + extent],
                [width + extent, height + extent],
            ],
        ]
    )
    tri = Delaunay(pts).simplices.astype(np.int32)
    p = np.column_stack([pts, rng.uniform(-0.5, 0.5, len(pts))])
    count, _ = coverage_count(p, tri, window_matrix(width, height), width, height)
    np.testing.assert_array_equal(count, 1)
    fr, _ = pl.rasterize(p, tri, window_matrix(width, height), width, height, cull="none", depth_compare="always")
    assert len(fr) == width * height  # the z-buffer path leaves no hole either


@pytest.mark.parametrize("far", [1e5, 1e9])
def test_huge_triangle_is_clipped_to_the_guard_band_without_moving_its_edges(far):
    """Corners far outside the image are clipped (x and y, in clip space); the edges stay put."""
    width = height = 32
    tri = np.array([[10.3, 5.7], [far, 0.31 * far], [-0.2 * far, far]])
    p = np.column_stack([tri, np.zeros(3)])
    f = np.array([[0, 1, 2]], np.int32)
    fr, _ = pl.rasterize(p, f, window_matrix(width, height), width, height, cull="none")
    got = face_image(fr, width, height) == 0
    # pixel centres at least 0.01 px from every edge line: snapping the clipped corners cannot move them
    j, i = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    near_edge = np.zeros_like(got)
    for a, b in ((0, 1), (1, 2), (2, 0)):
        d = tri[b] - tri[a]
        near_edge |= np.abs((j - tri[a, 0]) * d[1] - (i - tri[a, 1]) * d[0]) / np.hypot(*d) < 0.01
    expect = coverage_oracle(tri, width, height)
    assert expect.sum() > 100
    np.testing.assert_array_equal(got[~near_edge], expect[~near_edge])


def test_perspective_grid_through_the_near_plane_is_watertight():
    """A ground grid running from behind the camera to far away: no pixel twice, none missing."""
    width, height = 48, 32
    m, _ = camera((0.0, 0.3, 0.0), (0.0, 0.0, -5.0), aspect=width / height, near=0.1)
    xs = np.linspace(-6, 6, 9)
    zs = np.linspace(3, -30, 12)
    gx, gz = np.meshgrid(xs, zs)
    p = np.column_stack([gx.ravel(), np.zeros(gx.size), gz.ravel()])
    n = len(xs)
    f = np.array(
        [
            t
            for r in range(len(zs) - 1)
            for c in range(n - 1)
            for a, b, cc, d in [(r * n + c, r * n + c + 1, (r + 1) * n + c + 1, (r + 1) * n + c)]
            for t in ((a, b, cc), (a, cc, d))
        ],
        np.int32,
    )
    count, fr = coverage_count(p, f, m, width, height)
    face, _, _, reliable = raycast(p, f, m, width, height)
    assert count.max() == 1
    np.testing.assert_array_equal((count == 1)[reliable], (face >= 0)[reliable])
    img = face_image(fr, width, height)
    np.testing.assert_array_equal(img[reliable], face[reliable])


def test_closed_mesh_has_no_holes():
    v, f = icosphere(2)
    rng = np.random.default_rng(7)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))  # a random rotation: no edge on a pixel centre by design
    v = v @ q.T
    m, _ = camera((0, 0, 3.2), aspect=1.0)
    both, _ = coverage_count(v, f, m, 40, 40, cull="none")
    front, _ = coverage_count(v, f, m, 40, 40, cull="back")
    back, _ = coverage_count(v, f, m, 40, 40, cull="front")
    assert set(np.unique(both)) == {0, 2}  # every ray through the silhouette meets two layers
    np.testing.assert_array_equal(front, both // 2)
    np.testing.assert_array_equal(back, both // 2)
    assert front.sum() > 0.3 * 40 * 40


# --- depth, order, clipping ------------------------------------------------------------------------


def overlapping_triangles():
    p = np.array(
        [
            [-1, -1, -0.5],
            [1, -1, -0.5],
            [0, 1, 0.5],  # tilted
            [-1, 0.8, 0],
            [-0.2, -1, 0],
            [1, 0.6, 0],  # flat at z = 0, clockwise
            [-0.8, 0, 0.3],
            [0.9, -0.9, -0.6],
            [0.4, 0.9, 0.1],
        ],
        float,
    )
    return p, np.arange(9, dtype=np.int32).reshape(3, 3)


@pytest.mark.parametrize("order", [(0, 1, 2), (2, 1, 0), (1, 0, 2), (2, 0, 1)])
def test_nearer_triangle_wins_whatever_the_order(order):
    p, f = overlapping_triangles()
    m, _ = camera((0.2, 0.1, 3.0), aspect=1.5)
    width, height = 36, 24
    fr, depth = pl.rasterize(p, f, m, width, height, cull="none", order=np.array(order))
    face, zd, _, reliable = raycast(p, f, m, width, height)
    img = face_image(fr, width, height)
    np.testing.assert_array_equal(img[reliable], face[reliable])
    hit = reliable & (face >= 0)
    np.testing.assert_allclose(depth[hit], zd[hit], atol=1e-5)  # vertices snapped to 1/256 px
    np.testing.assert_array_equal(depth.ravel()[fr.pixel], fr.depth)


def test_greater_keeps_the_farthest():
    p, f = overlapping_triangles()
    m, _ = camera((0.2, 0.1, 3.0), aspect=1.5)
    far, _, _, rel = raycast(p, f, m, 36, 24, farthest=True)
    fr, depth = pl.rasterize(p, f, m, 36, 24, cull="none", depth_compare="greater")
    img = face_image(fr, 36, 24)
    assert np.all(depth[img < 0] == 0.0)  # cleared to 0 for greater-like compares
    np.testing.assert_array_equal(img[rel], far[rel])


def _zbuffer_reference(frags_always, width, height, compare):
    """A sequential z-buffer over the fragments in draw order: the compare applied one by one."""
    ops = {
        "never": lambda z, d: False,
        "less": np.less,
        "equal": np.equal,
        "less_equal": np.less_equal,
        "greater": np.greater,
        "not_equal": np.not_equal,
        "greater_equal": np.greater_equal,
        "always": lambda z, d: True,
    }
    clear = np.float32(0.0 if compare in ("greater", "greater_equal") else 1.0)
    depth = np.full(width * height, clear, np.float32)
    face = np.full(width * height, -1)
    for px, fc, z in zip(frags_always.pixel, frags_always.face, frags_always.depth, strict=True):
        if ops[compare](z, depth[px]):
            depth[px], face[px] = z, fc
    return face.reshape(height, width), depth.reshape(height, width)


@pytest.mark.parametrize("compare", pl.DEPTH_COMPARES)
def test_depth_compares_match_a_sequential_zbuffer(compare):
    p, f = overlapping_triangles()
    p = np.vstack([p, p[3:6]])  # a coplanar copy of face 1: equal depths exercise the ties
    f = np.vstack([f, [[9, 10, 11]]]).astype(np.int32)
    m, _ = camera((0.2, 0.1, 3.0), aspect=1.5)
    _, fr = coverage_count(p, f, m, 36, 24)
    face, depth = _zbuffer_reference(fr, 36, 24, compare)
    vis = pl.rasterize_visibility(p, f, m, 36, 24, cull="none", depth_compare=compare)
    np.testing.assert_array_equal(vis.face_ids(), face)
    np.testing.assert_array_equal(vis.depth, depth)


def test_fragments_follow_draw_order_and_the_depth_buffer():
    p, f = overlapping_triangles()
    m, _ = camera((0.2, 0.1, 3.0), aspect=1.5)
    order = np.array([2, 0, 1, 0])  # a face may be drawn twice
    db = np.full((24, 36), 1.0, np.float32)
    db[:, :18] = 0.5
    fr = pl.rasterize_fragments(p, f, m, 36, 24, cull="none", depth_buffer=db, order=order)
    assert np.all(fr.depth < db.ravel()[fr.pixel])
    alone = {k: coverage_count(p, f[[k]], m, 36, 24)[0].ravel() > 0 for k in range(3)}
    for px in np.unique(fr.pixel):
        expect = [k for k in order if alone[k][px]]
        seq = list(fr.face[fr.pixel == px])
        it = iter(expect)
        assert all(any(k == e for e in it) for k in seq)  # a subsequence of the draw order
        if db.ravel()[px] == 1.0:
            assert seq == expect  # nothing filtered: exactly the draw order
    full = pl.rasterize_fragments(p, f, m, 36, 24, cull="none", depth_buffer=np.ones_like(db), order=order)
    assert len(full) > len(fr) and np.sum(full.face == 0) == 2 * np.sum(coverage_count(p, f[:1], m, 36, 24)[0])


def test_triangle_through_the_near_plane_renders_the_clipped_polygon():
    width, height = 40, 30
    m, _ = camera((0, 0, 0), (0, 0, -1), fov_deg=60, aspect=width / height, near=0.5)
    p = np.array([[-3.0, -1.0, 1.0], [3.0, -1.5, 1.0], [0.5, 1.2, -6.0]])  # two corners behind the eye
    f = np.array([[0, 1, 2]], np.int32)
    fr, _ = pl.rasterize(p, f, m, width, height, cull="none")
    face, _, bary, reliable = raycast(p, f, m, width, height)
    img = face_image(fr, width, height)
    assert 0 < np.sum(face >= 0) < width * height
    np.testing.assert_array_equal(img[reliable], face[reliable])
    ok = (img >= 0) & reliable
    got = np.zeros((height * width, 3))
    got[fr.pixel] = fr.bary
    np.testing.assert_allclose(got.reshape(height, width, 3)[ok], bary[ok], atol=2e-4)
    np.testing.assert_allclose(fr.bary.sum(1), 1.0, atol=1e-5)


def test_geometry_behind_the_camera_never_appears_and_w0_does_not_wrap():
    width, height = 32, 32
    m, _ = camera((0, 0, 0), (0, 0, -1), fov_deg=70, near=0.2)
    behind = np.array([[-1.0, -1, 2], [1, -1, 2], [0, 1, 2]])  # z > 0: behind the eye
    assert len(pl.rasterize(behind, [[0, 1, 2]], m, width, height, cull="none")[0]) == 0
    # corners behind the eye (w < 0), and one exactly in the eye's plane (w = 0)
    straddle = np.array([[-0.6, -0.5, -2.0], [0.6, -0.5, -2.0], [0.3, 0.4, 0.3], [-0.5, 0.5, 0.0]])
    f = np.array([[0, 1, 2], [1, 0, 3]], np.int32)
    fr, _ = pl.rasterize(straddle, f, m, width, height, cull="none")
    face, _, _, reliable = raycast(straddle, f, m, width, height)
    img = face_image(fr, width, height)
    np.testing.assert_array_equal(img[reliable], face[reliable])
    # dividing by w < 0 without clipping would have drawn the first face on the wrong side
    clip = np.column_stack([straddle[:3], np.ones(3)]) @ m.T
    naive = (clip[:, :2] / clip[:, 3:] * [1, -1] + 1) / 2 * [width, height]
    wrapped = coverage_oracle(naive, width, height) & (face < 0) & reliable
    assert wrapped.sum() > 10 and np.all(img[wrapped] == -1)


def test_cull_modes():
    width = height = 16
    ccw = np.array([[-0.5, -0.5, 0], [0.5, -0.5, 0], [0, 0.5, 0]])
    p = np.vstack([ccw, ccw[[0, 2, 1]] + [0, 0, 0.1]])
    f = np.array([[0, 1, 2], [3, 4, 5]], np.int32)
    m = np.eye(4)
    faces_seen = {
        cull: set(pl.rasterize(p, f, m, width, height, cull=cull, depth_compare="always")[0].face)
        for cull in pl.CULL_MODES
    }
    assert faces_seen == {"back": {0}, "front": {1}, "none": {1}}  # "none": the last one drawn wins
    assert set(coverage_count(p, f, m, width, height, cull="none")[1].face) == {0, 1}


def test_painters_algorithm_fails_on_cyclic_overlap():
    p, f = cyclic_overlap_triangles()
    width, height = 64, 64
    m, view = camera((0, 0, 6), fov_deg=40)
    wins = []
    for a, b in ((0, 1), (1, 2), (0, 2)):  # the scene: each pair overlaps with one winner ...
        pair, _, _, rel = raycast(p, f[[a, b]], m, width, height)
        ca, cb = (coverage_count(p, f[[k]], m, width, height)[0] > 0 for k in (a, b))
        both = rel & ca & cb
        winners = set(pair[both])
        assert both.sum() > 3 and len(winners) == 1
        wins.append((a, b)[winners.pop()])
    assert sorted(wins) == [0, 1, 2]  # ... and every face wins once: a cycle
    face, _, _, reliable = raycast(p, f, m, width, height)
    zbuf = face_image(pl.rasterize(p, f, m, width, height, cull="none")[0], width, height)
    np.testing.assert_array_equal(zbuf[reliable], face[reliable])
    order = pl.painter_order(p, f, view)
    painter = face_image(
        pl.rasterize(p, f, m, width, height, cull="none", depth_compare="always", order=order)[0], width, height
    )
    assert np.any(painter[reliable] != face[reliable])


def test_painter_order_is_back_to_front():
    p, f = overlapping_triangles()
    _, view = camera((0.2, 0.1, 3.0))
    order = pl.painter_order(p, f, view)
    zc = (np.column_stack([p, np.ones(len(p))]) @ view.T)[f][:, :, 2].mean(1)
    assert np.all(np.diff(zc[order]) >= 0)  # most negative (farthest) first


# --- perspective-correct barycentrics and their derivatives ---------------------------------------


def test_perspective_correct_interpolation_on_a_grazing_plane():
    width, height = 48, 32
    eye = np.array([0.0, 0.25, 2.0])
    m, _ = camera(eye, (0.0, 0.0, -4.0), fov_deg=50, aspect=width / height)
    p = np.array([[-4.0, 0, 3.0], [4.0, 0, 3.0], [4.0, 0, -40.0], [-4.0, 0, -40.0]])  # the plane y = 0
    f = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    fr, _ = pl.rasterize(p, f, m, width, height)
    assert len(fr) > 0.3 * width * height
    world = np.einsum("fk,fkc->fc", fr.bary.astype(np.float64), p[f[fr.face]])
    # analytic: the ray through the pixel centre meets y = 0 at eye + t d, t = -eye_y / d_y
    col, row = fr.pixel % width + 0.5, fr.pixel // width + 0.5
    ndc = np.column_stack([2 * col / width - 1, 1 - 2 * row / height, np.zeros_like(col), np.ones_like(col)])
    q = ndc @ np.linalg.inv(m).T
    d = q[:, :3] / q[:, 3:] - eye
    exact = eye + (-eye[1] / d[:, 1])[:, None] * d
    err = np.linalg.norm(world - exact, axis=1) / np.linalg.norm(exact - eye, axis=1)
    assert err.max() < 2e-3
    # interpolating affinely in screen space (no perspective correction) is far off
    win = pl.window_transform(pl.vertex_processing(p, m), width, height)
    a, b, c = (win[f[fr.face, k], :2] for k in range(3))
    px = np.column_stack([col, row])
    den = (b - a)[:, 0] * (c - a)[:, 1] - (c - a)[:, 0] * (b - a)[:, 1]
    l1 = ((px - a)[:, 0] * (c - a)[:, 1] - (c - a)[:, 0] * (px - a)[:, 1]) / den
    l2 = ((b - a)[:, 0] * (px - a)[:, 1] - (px - a)[:, 0] * (b - a)[:, 1]) / den
    affine = np.einsum("fk,fkc->fc", np.column_stack([1 - l1 - l2, l1, l2]), p[f[fr.face]])
    assert (np.linalg.norm(affine - exact, axis=1) / np.linalg.norm(exact - eye, axis=1)).max() > 50 * err.max()


def test_derivatives_match_finite_differences():
    width, height = 48, 40
    m, _ = camera((0.5, 0.8, 2.5), fov_deg=50, aspect=width / height)
    p = np.array([[-1.5, -0.2, 1.0], [1.2, -0.4, -1.5], [0.0, 0.9, -3.0]])
    f = np.array([[0, 1, 2]], np.int32)
    fr, _ = pl.rasterize(p, f, m, width, height, cull="none", derivatives=True)
    assert fr.dbdx.shape == fr.bary.shape == (len(fr), 3) and fr.dbdx.dtype == np.float32
    b = np.full((height * width, 3), np.nan)
    b[fr.pixel] = fr.bary
    b = b.reshape(height, width, 3)
    i, j = fr.pixel // width, fr.pixel % width
    checked = 0
    for k in range(len(fr)):
        r, c = i[k], j[k]
        if 0 < c < width - 1 and not np.isnan(b[r, c - 1, 0] + b[r, c + 1, 0]):
            np.testing.assert_allclose(fr.dbdx[k], (b[r, c + 1] - b[r, c - 1]) / 2, atol=2e-4)
            checked += 1
        if 0 < r < height - 1 and not np.isnan(b[r - 1, c, 0] + b[r + 1, c, 0]):
            np.testing.assert_allclose(fr.dbdy[k], (b[r + 1, c] - b[r - 1, c]) / 2, atol=2e-4)
    assert checked > 100
    assert np.abs(fr.dbdy).max() > 1e-3  # and not trivially zero
    assert pl.rasterize(p, f, m, width, height, cull="none")[0].dbdx is None


# --- determinism, input errors ---------------------------------------------------------------------


def test_result_does_not_depend_on_threads():
    v, f = icosphere(2)
    m, _ = camera((0.3, 0.5, 2.6))
    before = get_num_threads()
    try:
        results = []
        for n in sorted({1, before}):
            set_num_threads(n)
            fr, depth = pl.rasterize(v, f, m, 64, 48, derivatives=True)
            results.append((fr, depth))
    finally:
        set_num_threads(before)
    (a, da), (b, db) = results[0], results[-1]
    np.testing.assert_array_equal(a.pixel, b.pixel)
    np.testing.assert_array_equal(a.bary, b.bary)
    np.testing.assert_array_equal(da, db)


def test_empty_inputs():
    fr, depth = pl.rasterize(np.zeros((0, 3)), np.zeros((0, 3), np.int32), np.eye(4), 8, 4)
    assert len(fr) == 0 and depth.shape == (4, 8) and np.all(depth == 1.0)
    assert fr.pixel.dtype == np.int64 and fr.face.dtype == np.int32 and fr.bary.shape == (0, 3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(faces=[[0, 1, 5]]), "out of range"),
        (dict(faces=[[0, 1, -1]]), "out of range"),
        (dict(faces=[[0.5, 1, 2]]), "integer"),
        (dict(faces=np.array([[0, 1, 2**32 + 1]])), "int32"),  # would wrap to 1 if cast blindly
        (dict(order=[0, 3]), "out of range"),
        (dict(order=[[0]]), "1-D"),
        (dict(cull="sideways"), "cull"),
        (dict(depth_compare="lesser"), "depth_compare"),
        (dict(positions=[[0, 0, 0], [1, np.nan, 0], [0, 1, 0]]), "non-finite"),
        (dict(width=0), "positive"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = dict(positions=np.eye(3), faces=[[0, 1, 2]], clip_from_world=np.eye(4), width=8, height=8)
    args.update(kwargs)
    with pytest.raises(RenderError, match=match):
        pl.rasterize(
            args.pop("positions"),
            args.pop("faces"),
            args.pop("clip_from_world"),
            args.pop("width"),
            args.pop("height"),
            **args,
        )
    with pytest.raises(RenderError):
        pl.rasterize_fragments(np.eye(3), [[0, 1, 2]], np.eye(4), 8, 8, depth_buffer=np.ones((4, 4), np.float32))

"""Lines: the midpoint algorithm against the nearest-pixel rule, clipping, depth test, edges."""

import numpy as np
import pytest
import trimesh
from pyglm import glm

from durer.errors import RenderError
from durer.render import pipeline as pl
from tests.kernels.oracles_raster import line_oracle

W = H = 32


def window_matrix(width, height):
    """clip_from_world taking world (x, y) to window (x, y) exactly (powers of two)."""
    return np.array([[2.0 / width, 0, 0, -1], [0, -2.0 / height, 0, 1], [0, 0, 1, 0], [0, 0, 0, 1]])


def drawn(img):
    return {(int(r), int(c)) for r, c in zip(*np.nonzero(img[..., 0]), strict=True)}


def draw_pixels(a, b, width=W, height=H):
    """Draw one segment between pixels a = (row, col) and b, through their centres."""
    p = np.array([[a[1] + 0.5, a[0] + 0.5, 0.0], [b[1] + 0.5, b[0] + 0.5, 0.0]])
    return pl.draw_edges(p, [[0, 1]], window_matrix(width, height), width, height, (1, 1, 1))


@pytest.mark.parametrize("angle", np.arange(0, 360, 7.5))
def test_every_octant_matches_the_nearest_pixel_rule(angle):
    a = (16, 16)
    t = np.radians(angle)
    b = (16 + round(13 * np.sin(t)), 16 + round(13 * np.cos(t)))
    expect = line_oracle(a, b)
    assert drawn(draw_pixels(a, b)) == expect
    assert drawn(draw_pixels(b, a)) == expect  # either direction, the same pixels


def test_ties_and_degenerate_segments():
    # slopes 1/2 and 3/2 put the exact line half-way between two pixels: ties go to the larger index
    for a, b in [((4, 2), (5, 4)), ((4, 2), (7, 4)), ((10, 10), (10, 10)), ((3, 0), (3, 31)), ((0, 5), (31, 5))]:
        assert drawn(draw_pixels(a, b)) == line_oracle(a, b)
    assert (5, 3) in line_oracle((4, 2), (5, 4))  # half-way at column 3: the larger row


def test_off_screen_parts_are_skipped_not_moved():
    # a segment leaving the image draws the same on-screen pixels as the full line would
    a, b = (5, 3), (40, 60)
    big = drawn(draw_pixels(a, b, 64, 64))
    small = drawn(draw_pixels(a, b, 32, 32))
    assert small == {(r, c) for r, c in big if r < 32 and c < 32}
    assert len(drawn(draw_pixels((-50, -50), (-10, -3)))) == 0


def camera(eye, target=(0, 0, 0), near=0.1):
    view = np.array(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*target), glm.dvec3(0, 1, 0)), np.float64)
    return np.array(glm.perspective(glm.radians(60.0), 1.0, near, 50.0), np.float64) @ view, view


def test_segment_through_the_near_plane_is_clipped_there():
    m, _ = camera((0, 0, 0), (0, 0, -1), near=0.5)
    p = np.array([[0.8, 0.3, -3.0], [-0.4, -0.2, 2.0]])  # the second end is behind the eye
    img = pl.draw_edges(p, [[0, 1]], m, 64, 64, (1, 0, 0))
    # analytic: the segment meets the near plane z = -0.5 (view space = world space here)
    t = (-0.5 - p[0, 2]) / (p[1, 2] - p[0, 2])
    q = np.vstack([p[0], p[0] + t * (p[1] - p[0])])
    clip = np.column_stack([q, np.ones(2)]) @ m.T
    ends = (clip[:, :2] / clip[:, 3:] * [1, -1] + 1) / 2 * 64  # window (x, y)
    pix = np.array(sorted(drawn(img)), float)[:, ::-1] + 0.5  # centres, (x, y)
    d = ends[1] - ends[0]
    s = np.clip(((pix - ends[0]) @ d) / (d @ d), 0, 1)
    dist = np.linalg.norm(pix - (ends[0] + s[:, None] * d), axis=1)
    assert dist.max() < 1.0  # on the clipped segment, nothing wrapped to the other side
    assert len(pix) >= int(np.abs(d).max())


def test_hidden_lines_behind_the_surface_are_not_drawn():
    box = trimesh.creation.box((1, 1, 1))
    v, f = np.asarray(box.vertices, float), np.asarray(box.faces, np.int32)
    eye = np.array([2.0, 1.6, 2.4])
    m, _ = camera(eye)
    _, depth = pl.rasterize(v, f, m, 64, 64)
    n = box.face_normals
    front = np.einsum("ij,ij->i", n, eye - box.triangles_center) > 0
    # classify the cube's 12 edges (the 6 face diagonals excluded) by the faces around them
    edges, on_front = [], []
    for e in box.edges_unique:
        touching = [k for k in range(len(f)) if set(e) <= set(f[k])]
        if len(touching) == 2 and not np.allclose(n[touching[0]], n[touching[1]]):
            edges.append(e)
            on_front.append([front[k] for k in touching])
    edges, on_front = np.array(edges), np.array(on_front)
    near_edges, far_edges = edges[on_front.all(1)], edges[~on_front.any(1)]
    assert len(near_edges) == 3 and len(far_edges) == 3
    plain = drawn(pl.draw_edges(v, far_edges, m, 64, 64, (1, 1, 1)))
    hidden = drawn(pl.draw_edges(v, far_edges, m, 64, 64, (1, 1, 1), depth_buffer=depth))
    assert len(plain) > 25 and len(hidden) <= 3  # only where the far edges reach the silhouette
    seen = drawn(pl.draw_edges(v, near_edges, m, 64, 64, (1, 1, 1), depth_buffer=depth))
    assert len(seen) > 25 and seen == drawn(pl.draw_edges(v, near_edges, m, 64, 64, (1, 1, 1)))


def test_mesh_edges_match_trimesh_and_coverage():
    box = trimesh.creation.box((1, 1, 1))
    e = pl.mesh_edges(box.faces)
    expect = np.unique(np.sort(box.edges_unique, axis=1), axis=0)
    np.testing.assert_array_equal(e, expect)
    assert e.dtype == np.int32 and len(e) == 18
    img = np.zeros((H, W, 4), np.float32)
    cov = np.zeros((H, W), np.float32)
    m, _ = camera((2.0, 1.5, 2.5))
    out = pl.draw_mesh_edges(box.vertices, box.faces, m, W, H, (0.2, 0.4, 0.6), img, coverage=cov)
    assert out is img
    lit = img[..., 3] > 0
    assert lit.sum() > 30 and np.array_equal(lit, cov == 1.0)
    np.testing.assert_allclose(img[lit], [[0.2, 0.4, 0.6, 1.0]] * lit.sum(), rtol=1e-6)


def test_bad_input():
    p = np.zeros((2, 3))
    m = np.eye(4)
    with pytest.raises(RenderError):
        pl.draw_edges(p, [[0, 2]], m, 8, 8, (1, 1, 1))
    with pytest.raises(RenderError):
        pl.draw_edges(p, [[0, 1, 1]], m, 8, 8, (1, 1, 1))
    with pytest.raises(RenderError):
        pl.draw_edges(p, [[0, 1]], m, 8, 8, (1, 1))
    with pytest.raises(RenderError):
        pl.draw_edges(p, [[0, 1]], m, 8, 8, (1, 1, 1), np.zeros((8, 8, 3), np.float64))
    with pytest.raises(RenderError):
        pl.draw_edges(p, [[0, 1]], m, 8, 8, (1, 1, 1), depth_buffer=np.ones((4, 4), np.float32))
    with pytest.raises(RenderError, match="non-finite"):
        pl.draw_edges([[0, 0, 0], [np.inf, 0, 0]], [[0, 1]], m, 8, 8, (1, 1, 1))

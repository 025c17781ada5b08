"""Clipping in homogeneous clip space: classification, pieces, and the exact covered region."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.kernels.clip import MAX_PIECES
from durer.render import pipeline as pl

CT = pl.ClippedTriangles


def _distances(c, g=(1.0, 1.0)):
    """(..., 6) plane values, >= 0 inside: |x| <= gx w, |y| <= gy w, -w <= z <= w."""
    x, y, z, w = c[..., 0], c[..., 1], c[..., 2], c[..., 3]
    return np.stack([x + g[0] * w, g[0] * w - x, y + g[1] * w, g[1] * w - y, z + w, w - z], -1)


def test_inside_outside_and_crossing():
    clip = np.array(
        [
            [-0.5, -0.5, 0, 1],
            [0.5, -0.5, 0, 1],
            [0, 0.5, 0, 1],  # inside
            [2, 0, 0, 1],
            [3, 0, 0, 1],
            [2, 1, 0, 1],  # right of the view volume
            [0, 0, -2, 1],
            [0.5, 0, 0.5, 1],
            [0, 0.5, 0.5, 1],  # through the near plane
        ],
        float,
    )
    faces = np.arange(9, dtype=np.int32).reshape(3, 3)
    r = pl.clip_triangles(clip, faces)
    np.testing.assert_array_equal(r.status, [CT.INSIDE, CT.OUTSIDE, CT.CLIPPED])
    assert len(r.clip) >= 1 and np.all(r.face == 2)
    assert np.all(_distances(r.clip) >= -1e-12)
    # each piece corner is the source face's corners weighted by its barycentrics
    np.testing.assert_allclose(np.einsum("pkj,jc->pkc", r.bary, clip[6:9]), r.clip, atol=1e-12)


def test_near_plane_cut_is_the_exact_polygon():
    # in the plane y = 0: a triangle from z = -3 (behind the near plane at z = -w) to z = 0.5
    clip = np.array([[-0.5, 0, -3, 1], [0.5, 0, -3, 1], [0, 0, 0.5, 1]], float)
    r = pl.clip_triangles(clip, [[0, 1, 2]])
    assert r.status[0] == CT.CLIPPED and len(r.clip) == 1  # the tip stays a triangle
    # the cut is at z = -1: 1.5 of the 3.5 height remains, so the width is 1 * 1.5 / 3.5
    pts = r.clip[0]
    on_near = np.isclose(pts[:, 2], -1.0)
    assert on_near.sum() == 2
    width = np.ptp(pts[on_near, 0])
    assert width == pytest.approx(1.5 / 3.5, rel=1e-12)


def test_behind_the_eye_is_rejected_and_w0_straddle_clipped():
    # all corners with w < 0 (behind a perspective camera) lie outside the near plane z >= -w
    behind = np.array([[0, 0, 2, -1], [1, 0, 2, -1], [0, 1, 2, -1]], float)
    assert pl.clip_triangles(behind, [[0, 1, 2]]).status[0] == CT.OUTSIDE
    straddle = np.array([[0, 0, 0.5, 1], [0.2, 0, 0.5, 1], [0, 0.3, 3, -1]], float)
    r = pl.clip_triangles(straddle, [[0, 1, 2]])
    assert r.status[0] == CT.CLIPPED and np.all(r.clip[..., 3] > 0)


def test_pieces_keep_winding_and_fan_limit():
    rng = np.random.default_rng(5)
    big = rng.uniform(-3, 3, (30, 3, 4))
    big[..., 3] = rng.uniform(0.5, 2, (30, 3))
    r = pl.clip_triangles(big.reshape(-1, 4), np.arange(90, dtype=np.int32).reshape(30, 3))
    for f in np.flatnonzero(r.status == CT.CLIPPED):
        pieces = r.bary[r.face == f]
        assert len(pieces) <= MAX_PIECES
        # in barycentric coordinates the source face is counter-clockwise; so is every piece
        u, v = pieces[:, :, 1] - pieces[:, :1, 1], pieces[:, :, 2] - pieces[:, :1, 2]
        cross = u[:, 1] * v[:, 2] - u[:, 2] * v[:, 1]
        assert np.all(cross > 0)


def _inside_some_piece(beta, pieces):
    for B in pieces:
        if abs(np.linalg.det(B)) < 1e-14:
            continue
        lam = beta @ np.linalg.inv(B)
        if np.all(lam >= -1e-9):
            return True
    return False


coord = st.floats(-3, 3, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.tuples(coord, coord, coord, st.floats(-1, 3, allow_nan=False)), min_size=3, max_size=3),
    st.sampled_from([(1.0, 1.0), (1.5, 2.0)]),
    st.integers(0, 2**31),
)
def test_pieces_cover_exactly_the_inside_part(corners, guard, seed):
    """A point of the triangle is inside the view volume iff it lies in one of the pieces."""
    c = np.array(corners, float)
    r = pl.clip_triangles(c, [[0, 1, 2]], guard=guard)
    rng = np.random.default_rng(seed)
    beta = rng.dirichlet((1, 1, 1), 60)
    d = _distances(beta @ c, guard)
    pieces = {CT.CLIPPED: r.bary, CT.INSIDE: np.eye(3)[None], CT.OUTSIDE: np.zeros((0, 3, 3))}[r.status[0]]
    for b, dist in zip(beta, d, strict=True):
        margin = dist.min() / (np.abs(beta @ c).max() + 1)
        if abs(margin) < 1e-6:
            continue  # on a plane: either answer is right
        assert _inside_some_piece(b, pieces) == (margin > 0)


def test_bad_input():
    with pytest.raises(RenderError):
        pl.clip_triangles(np.zeros((3, 4)), [[0, 1, 3]])
    with pytest.raises(RenderError):
        pl.clip_triangles(np.zeros((3, 3)), [[0, 1, 2]])
    with pytest.raises(RenderError):
        pl.clip_triangles(np.zeros((3, 4)), [[0, 1, 2]], guard=(0.5, 1))

"""Vertex processing, window transform and culling, against PyGLM and closed forms."""

import numpy as np
import pytest
from pyglm import glm

from durer.errors import RenderError
from durer.render import pipeline as pl


def camera(eye=(0.3, 0.4, 3.0), target=(0, 0, 0), fov_deg=50.0, aspect=1.5, near=0.1, far=20.0):
    view = np.array(glm.lookAt(glm.vec3(*eye), glm.vec3(*target), glm.vec3(0, 1, 0)), np.float64)
    proj = np.array(glm.perspective(glm.radians(fov_deg), aspect, near, far), np.float64)
    return proj @ view, view


def test_vertex_processing_matches_glm():
    rng = np.random.default_rng(1)
    p = rng.uniform(-2, 2, (200, 3))
    m, _ = camera()
    clip = pl.vertex_processing(p, m)
    glm_m = glm.dmat4(*[glm.dvec4(*m[:, k]) for k in range(4)])  # columns
    expect = np.array([list(glm_m * glm.dvec4(*q, 1.0)) for q in p])
    assert clip.shape == (200, 4) and clip.dtype == np.float64
    np.testing.assert_allclose(clip, expect, rtol=1e-12, atol=1e-12)


def test_window_transform_matches_glm_project():
    rng = np.random.default_rng(2)
    width, height = 64, 48
    m, view = camera(aspect=width / height)
    p = rng.uniform(-1, 1, (100, 3))
    win = pl.window_transform(pl.vertex_processing(p, m), width, height)
    proj = m @ np.linalg.inv(view)
    for q, w in zip(p, win, strict=True):
        g = glm.projectNO(
            glm.dvec3(*q),
            glm.dmat4(*[glm.dvec4(*view[:, k]) for k in range(4)]),
            glm.dmat4(*[glm.dvec4(*proj[:, k]) for k in range(4)]),
            glm.dvec4(0, 0, width, height),
        )
        # glm's window y grows upward from the bottom row; durer's grows downward from the top
        assert abs(w[0] - g.x) <= 1 / 512 + 1e-9
        assert abs(w[1] - (height - g.y)) <= 1 / 512 + 1e-9
        assert abs(w[2] - g.z) < 1e-12


def test_window_transform_closed_form_and_snapping():
    clip = np.array([[-1, -1, -1, 1], [1, 1, 1, 1], [0.5, -0.25, 0, 2.0], [0.123456789, 0.3, 0.1, 1.0]])
    win = pl.window_transform(clip, 100, 50)
    np.testing.assert_allclose(win[0], [0, 50, 0, 1])  # NDC (-1, -1) is the bottom-left corner
    np.testing.assert_allclose(win[1], [100, 0, 1, 1])  # (1, 1) the top-right one
    np.testing.assert_allclose(win[2], [62.5, 28.125, 0.5, 0.5])
    x_exact = (0.123456789 + 1) / 2 * 100
    assert win[3, 0] * 256 == np.round(win[3, 0] * 256)  # on the 1/256 grid
    assert abs(win[3, 0] - x_exact) <= 1 / 512


def test_signed_area_sign_and_culling():
    # counter-clockwise in NDC: a front face; its mirror image is a back face
    clip = np.array([[-0.5, -0.5, 0, 1], [0.5, -0.5, 0, 1], [0, 0.5, 0, 1]], float)
    win = pl.window_transform(clip, 32, 32)
    faces = np.array([[0, 1, 2], [0, 2, 1], [0, 0, 1]], np.int32)
    area = pl.signed_area(win, faces)
    assert area[0] < 0 < area[1] and area[2] == 0
    assert abs(area[0]) == pytest.approx(16 * 16)  # doubled area: base 16 px, height 16 px
    np.testing.assert_array_equal(pl.cull_mask(win, faces, "back"), [True, False, False])
    np.testing.assert_array_equal(pl.cull_mask(win, faces, "front"), [False, True, False])
    np.testing.assert_array_equal(pl.cull_mask(win, faces, "none"), [True, True, False])


def test_front_face_is_the_one_facing_the_camera():
    m, view = camera(eye=(1.0, 2.0, 3.0))
    eye = np.linalg.inv(view)[:3, 3]
    rng = np.random.default_rng(3)
    p = rng.uniform(-0.5, 0.5, (60, 3))
    faces = np.arange(60, dtype=np.int32).reshape(20, 3)
    a, b, c = p[faces[:, 0]], p[faces[:, 1]], p[faces[:, 2]]
    facing = np.einsum("ij,ij->i", np.cross(b - a, c - a), eye - a) > 0  # CCW seen from the eye
    keep = pl.cull_mask(pl.window_transform(pl.vertex_processing(p, m), 64, 64), faces, "back")
    np.testing.assert_array_equal(keep, facing)


@pytest.mark.parametrize("bad", [np.zeros((3, 2)), np.zeros(3), [[0, 0, np.nan]], [[np.inf, 0, 0]]])
def test_vertex_processing_rejects_bad_positions(bad):
    with pytest.raises(RenderError):
        pl.vertex_processing(bad, np.eye(4))


def test_bad_matrix_and_sizes():
    with pytest.raises(RenderError):
        pl.vertex_processing(np.zeros((1, 3)), np.eye(3))
    with pytest.raises(RenderError):
        pl.vertex_processing(np.zeros((1, 3)), np.full((4, 4), np.nan))
    with pytest.raises(RenderError):
        pl.window_transform(np.zeros((1, 4)), 0, 10)
    with pytest.raises(RenderError):
        pl.window_transform(np.zeros((1, 4)), 10, 10**6)
    with pytest.raises(RenderError):
        pl.cull_mask(np.zeros((3, 4)), [[0, 1, 2]], "sideways")

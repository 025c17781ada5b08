"""Faces of double-sided materials are never culled; single-sided ones still are."""

import numpy as np
import pytest

from durer.geometry.mesh import TriangleMesh
from durer.math.transform import translate
from durer.render.raster import render_raster
from durer.render.raytrace import render_raytrace
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

QUAD = TriangleMesh(
    np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float), np.array([[0, 1, 2], [0, 2, 3]])
)  # faces +Z


def scene(double_sided_left, double_sided_right, opacity=1.0):
    mats = [
        Material(color=(1, 0, 0), double_sided=double_sided_left, opacity=opacity),
        Material(color=(0, 1, 0), double_sided=double_sided_right, opacity=opacity),
    ]
    return RenderScene.from_instances(
        [Instance(QUAD, mats[0], translate((-1.2, 0, 0))), Instance(QUAD, mats[1], translate((1.2, 0, 0)))],
        lights=[AmbientLight(intensity=0.2), DirectionalLight(direction=(0, 0, 1))],
    )


BEHIND = Camera.look_at((0, 0, -6), (0, 0, 0), fov_y_deg=50)  # sees the quads' backs
FRONT = Camera.look_at((0, 0, 6), (0, 0, 0), fov_y_deg=50)


def covered(fb):
    return np.isfinite(fb.depth)


@pytest.mark.parametrize(
    "camera",
    [BEHIND, FRONT, Camera.look_at((0, 0, -6), (0, 0, 0), kind="orthographic", left=-3, right=3, bottom=-2, top=2)],
)
def test_only_single_sided_back_faces_are_culled(camera):
    fb = render_raster(scene(True, False), camera, width=96, height=64)
    left, right = covered(fb)[:, :48], covered(fb)[:, 48:]
    seen_from_behind = camera is not FRONT
    # from behind, the image is mirrored: the red (double-sided, x < 0) quad is on the right
    red_side, green_side = (right, left) if seen_from_behind else (left, right)
    assert red_side.sum() > 500  # double-sided: drawn from either side
    assert (green_side.sum() == 0) == seen_from_behind  # single-sided: culled from behind only
    if camera is BEHIND:  # and lit on the back, as the ray tracer does: the flipped normal
        rt = render_raytrace(scene(True, False), camera, width=96, height=64)
        np.testing.assert_array_equal(covered(rt)[:, 48:], red_side)
        lit, traced = fb.color[:, 48:][red_side], rt.color[:, 48:][red_side]
        np.testing.assert_allclose(lit.mean(axis=0), traced.mean(axis=0), atol=0.03)


def test_cull_none_and_front_with_double_sided_faces():
    none = render_raster(scene(True, False), BEHIND, width=96, height=64, cull="none")
    assert covered(none)[:, :48].sum() > 500 and covered(none)[:, 48:].sum() > 500
    front = render_raster(scene(True, False), FRONT, width=96, height=64, cull="front")
    assert covered(front)[:, :48].sum() > 500 and covered(front)[:, 48:].sum() == 0


def test_transparent_double_sided_faces_are_blended_from_behind():
    fb = render_raster(scene(True, False, opacity=0.5), BEHIND, width=96, height=64)
    assert fb.alpha[:, 48:].max() == pytest.approx(0.5, abs=0.01) and fb.alpha[:, :48].max() == 0.0


def test_scenes_without_double_sided_faces_cull_as_before():
    a = render_raster(scene(False, False), BEHIND, width=96, height=64)
    assert not covered(a).any()

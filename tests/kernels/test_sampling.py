"""The ray tracer's samples: the per-sample hash, camera rays against an independent
unprojection by durer.math.camera's matrices, and the adaptive anti-aliasing edge test."""

import math

import numpy as np
import pytest

from durer.kernels.sampling import camera_ray, edge_pixels, hash_uniform
from durer.math import camera as mc
from durer.render.rays import camera_table, primary_rays
from durer.scene.camera import Camera


def test_the_sample_hash_is_deterministic_and_uniform():
    n = 20000
    u = np.array([hash_uniform(7, p, k) for p in range(n // 4) for k in range(4)])
    again = np.array([hash_uniform(7, p, k) for p in range(n // 4) for k in range(4)])
    np.testing.assert_array_equal(u, again)
    assert u.min() >= 0.0 and u.max() < 1.0
    counts = np.histogram(u, bins=20, range=(0, 1))[0]
    chi2 = ((counts - n / 20) ** 2 / (n / 20)).sum()
    assert chi2 < 45  # 19 degrees of freedom: p < 0.001 above 43.8
    other = np.array([hash_uniform(8, p, k) for p in range(n // 4) for k in range(4)])
    assert abs(np.corrcoef(u, other)[0, 1]) < 0.05  # seeds give unrelated streams
    assert hash_uniform(1, 2**40 + 5, 0) != hash_uniform(1, 5, 0)  # high bits count


def test_successive_sample_numbers_are_independent_pairs():
    """(x, y) = two successive counters of a pixel fill the unit square evenly: a 2D chi-square
    over 8 x 8 cells, and no correlation between neighbours."""
    n = 16000
    xy = np.array([(hash_uniform(3, p, 0), hash_uniform(3, p, 1)) for p in range(n)])
    counts = np.histogram2d(xy[:, 0], xy[:, 1], bins=8, range=((0, 1), (0, 1)))[0]
    chi2 = ((counts - n / 64) ** 2 / (n / 64)).sum()
    assert chi2 < 110  # 63 degrees of freedom: p < 0.001 above 103.4
    assert abs(np.corrcoef(xy[:, 0], xy[:, 1])[0, 1]) < 0.05
    assert all(h == int(h * 16777216.0) / 16777216.0 for h in xy[:50, 0])  # 24-bit values


CAMERAS = [
    Camera.look_at((1, 2, 5), (0, 0, 0), fov_y_deg=50, near=0.1, far=50),
    Camera.look_at(
        (0, 0, 3), (0, 0, 0), kind="frustum", left=-0.1, right=0.05, bottom=-0.04, top=0.06, near=0.1, far=10
    ),
    Camera.look_at((0, 0, 3), (1, 0, 0), kind="orthographic", left=-2, right=2, bottom=-1, top=1, near=-1, far=10),
]


@pytest.mark.parametrize("camera", CAMERAS)
def test_kernel_camera_rays_are_the_public_primary_rays(camera):
    w, h = 7, 5
    o, d, far = primary_rays(camera, w, h, return_far=True)
    m = camera_table(camera, w, h)
    for pix in range(w * h):
        i, j = divmod(pix, w)
        r = camera_ray(m, j + 0.5, i + 0.5)
        np.testing.assert_allclose(r[:3], o[pix], atol=1e-12)
        np.testing.assert_allclose(r[3:6], d[pix], atol=1e-12)
        assert r[6] == pytest.approx(far[pix])


def _unproject(world_from_clip, x, y, z, w, h):
    """World point of window point (x, y) (row 0 at the top) at NDC depth z."""
    q = world_from_clip @ np.array([2.0 * x / w - 1.0, 1.0 - 2.0 * y / h, z, 1.0])
    return q[:3] / q[3]


@pytest.mark.parametrize(
    ("clip_from_view", "perspective"),
    [
        (mc.perspective(math.radians(60.0), 4 / 3, 0.5, 20.0), True),
        (mc.frustum(-0.3, 0.1, -0.2, 0.25, 0.4, 9.0), True),
        (mc.ortho(-3.0, 2.0, -1.5, 2.0, 0.5, 12.0), False),
    ],
)
def test_camera_rays_unproject_the_window_through_the_camera_matrices(clip_from_view, perspective):
    """camera_ray(x, y) runs from the near-plane image of window point (x, y) to its far-plane
    image under (clip_from_view @ view_from_world)^-1, built here from durer.math.camera's
    matrices, and every point on it projects back onto (x, y)."""
    w, h = 40, 30
    view_from_world = mc.look_at((2.0, 1.0, 4.0), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0))
    clip_from_world = clip_from_view @ view_from_world
    world_from_clip = np.linalg.inv(clip_from_world)
    # the (6, 3) table: the near point and the near-to-far vector, affine in (x, y)
    near = [_unproject(world_from_clip, x, y, -1.0, w, h) for x, y in ((0, 0), (1, 0), (0, 1))]
    far = [_unproject(world_from_clip, x, y, 1.0, w, h) for x, y in ((0, 0), (1, 0), (0, 1))]
    span = [f - n for n, f in zip(near, far)]
    cam = np.array([near[0], near[1] - near[0], near[2] - near[0], span[0], span[1] - span[0], span[2] - span[0]])
    rng = np.random.default_rng(2)
    for x, y in rng.uniform((0, 0), (w, h), size=(25, 2)):
        ox, oy, oz, dx, dy, dz, dist = camera_ray(cam, x, y)
        o, d = np.array([ox, oy, oz]), np.array([dx, dy, dz])
        a = _unproject(world_from_clip, x, y, -1.0, w, h)
        b = _unproject(world_from_clip, x, y, 1.0, w, h)
        np.testing.assert_allclose(o, a, atol=1e-9)
        assert np.linalg.norm(d) == pytest.approx(1.0, abs=1e-12)
        assert dist == pytest.approx(np.linalg.norm(b - a), rel=1e-9)
        np.testing.assert_allclose(o + dist * d, b, atol=1e-8)
        for t in (0.1, 0.5, 0.9):
            c = clip_from_world @ np.append(o + t * dist * d, 1.0)
            ndc = c[:3] / c[3]
            np.testing.assert_allclose([(ndc[0] + 1) * w / 2, (1 - ndc[1]) * h / 2], [x, y], atol=1e-7)
        if perspective:  # a perspective ray starts on the line from the eye
            eye = np.linalg.inv(view_from_world)[:3, 3]
            assert np.linalg.norm(np.cross(o - eye, d)) < 1e-9


def test_edge_pixels_follow_povray_method_1():
    rng = np.random.default_rng(3)
    w, h = 9, 7
    img = rng.choice([0.0, 0.12, 0.4, 1.4], size=(h, w, 3)).astype(np.float32)
    ids = edge_pixels(img.reshape(-1, 3), w, h, 0.3)
    c = np.clip(img, 0, 1)
    left = np.zeros((h, w), bool)
    up = np.zeros((h, w), bool)
    left[:, 1:] = np.abs(c[:, 1:] - c[:, :-1]).sum(axis=2) > 0.3
    up[1:] = np.abs(c[1:] - c[:-1]).sum(axis=2) > 0.3
    np.testing.assert_array_equal(ids, np.flatnonzero((left | up).ravel()))
    flat = np.full((h * w, 3), 0.5, np.float32)
    assert len(edge_pixels(flat, w, h, 0.3)) == 0

"""The recursion driver's own step (durer.kernels.whitted): the ray footprint that picks a
texture's level of detail. Its parts have files of their own: test_optics, test_sampling,
test_lighting, test_surface."""

import numpy as np
import pytest

from durer.kernels.lighting import P_FIELDS, P_FOOT0, P_FOOT1
from durer.kernels.sampling import camera_ray
from durer.kernels.whitted import _footprint
from durer.render.rays import camera_table
from durer.scene.camera import Camera


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def test_a_secondary_rays_footprint_is_a_square_across_it():
    """Reflected and refracted rays: two offsets perpendicular to d and to each other, each
    P_FOOT0 + P_FOOT1 x path length wide (times the sample step), for any direction."""
    params = np.zeros(P_FIELDS)
    params[P_FOOT0], params[P_FOOT1] = 0.002, 0.01
    cam = np.zeros((6, 3))
    rng = np.random.default_rng(0)
    dirs = [unit(rng.normal(size=3)) for _ in range(50)] + [np.array([0.0, 0.0, -1.0]), np.array([0.0, 0.0, 1.0])]
    for d in dirs:
        step, path, t = 0.5, 3.0, 1.5
        f = np.array(_footprint(cam, params, step, False, path, t, 1e300, tuple(d)))
        a, b = f[0:3], f[3:6]
        wide = (0.002 + 0.01 * (path + t)) * step
        assert np.linalg.norm(a) == pytest.approx(wide) and np.linalg.norm(b) == pytest.approx(wide)
        assert abs(a @ d) < 1e-12 * wide and abs(b @ d) < 1e-12 * wide and abs(a @ b) < 1e-12
        np.testing.assert_array_equal(f[6:], d)


def test_a_camera_rays_footprint_is_its_change_per_pixel_step():
    """The camera ray's offsets are the differences between the points at the same fraction
    of the way from near to far on the rays through neighbouring window points."""
    camera = Camera.look_at((1, 2, 5), (0, 0, 0), fov_y_deg=50, near=0.1, far=50)
    w, h = 64, 48
    cam = camera_table(camera, w, h)
    params = np.zeros(P_FIELDS)

    def point(x, y, s):
        r = camera_ray(cam, x, y)
        return np.array(r[:3]) + s * r[6] * np.array(r[3:6])

    for x, y, t in ((10.5, 7.5, 3.0), (40.2, 30.9, 20.0), (0.5, 47.5, 0.4)):
        r = camera_ray(cam, x, y)
        s = t / r[6]
        f = np.array(_footprint(cam, params, 1.0, True, 0.0, t, r[6], r[3:6]))
        np.testing.assert_allclose(f[0:3], point(x + 1, y, s) - point(x, y, s), atol=1e-12)
        np.testing.assert_allclose(f[3:6], point(x, y + 1, s) - point(x, y, s), atol=1e-12)
        half = np.array(_footprint(cam, params, 0.5, True, 0.0, t, r[6], r[3:6]))
        np.testing.assert_allclose(half[:6], 0.5 * f[:6])  # a finer sample grid: half of it

"""The whole rasterizer, scene to framebuffer, against independent truths."""

import numpy as np
import pytest

from durer.errors import RenderError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.primitives import uv_sphere
from durer.render.raster import RasterSettings, render_raster
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene


def quad(z, color, opacity=1.0, size=1.0):
    v = np.array([[-size, -size, z], [size, -size, z], [size, size, z], [-size, size, z]], float)
    mesh = TriangleMesh(v, [[0, 1, 2], [0, 2, 3]])
    return Instance(mesh, Material(color=color, ka=1.0, kd=0.0, ks=0.0, opacity=opacity, shading="unlit"))


FRONT = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=60, near=0.1, far=10)


def test_depth_buffer_holds_metric_view_depth():
    scene = RenderScene.from_instances([quad(-1.0, (1, 1, 1), size=20)])
    fb = render_raster(scene, FRONT, width=32, height=24)
    assert fb.mask.all()
    np.testing.assert_allclose(fb.depth, 4.0, rtol=1e-5)  # plane z = -1 seen from z = 3
    empty = render_raster(RenderScene.from_instances([quad(-1.0, (1, 1, 1), size=0.1)]), FRONT, width=32, height=24)
    assert np.isinf(empty.depth[0, 0]) and empty.object_id[0, 0] == -1


def test_unlit_colour_and_object_ids():
    scene = RenderScene.from_instances([quad(0.0, (0.25, 0.5, 1.0), size=0.5)])
    fb = render_raster(scene, FRONT, width=40, height=40, background=(0.1, 0.1, 0.1))
    np.testing.assert_allclose(fb.color[20, 20], [0.25, 0.5, 1.0], atol=1e-6)
    np.testing.assert_allclose(fb.color[0, 0], [0.1, 0.1, 0.1], atol=1e-6)
    assert fb.object_id[20, 20] == 0 and fb.alpha[20, 20] == 1.0 and fb.alpha[0, 0] == 0.0


def test_transparent_faces_blend_back_to_front_over_the_opaque_ones():
    blue = quad(-1.0, (0, 0, 1), size=3)
    red = quad(0.0, (1, 0, 0), opacity=0.5, size=0.5)
    green = quad(0.5, (0, 1, 0), opacity=0.5, size=0.5)
    fb = render_raster(RenderScene.from_instances([green, blue, red]), FRONT, width=40, height=40)
    # back to front: blue, then red over it, then green: 0.5 g + 0.5 (0.5 r + 0.5 b)
    np.testing.assert_allclose(fb.color[20, 20], [0.25, 0.5, 0.25], atol=1e-6)
    # a transparent face behind an opaque one is hidden
    fb2 = render_raster(RenderScene.from_instances([quad(-2.0, (1, 0, 0), 0.5, 0.5), blue]), FRONT, width=40, height=40)
    np.testing.assert_allclose(fb2.color[20, 20], [0, 0, 1], atol=1e-6)


def test_supersampling_gives_fractional_coverage_on_edges_and_keeps_flat_regions():
    # a quad covering the left half of the image exactly along a pixel column boundary is crisp;
    # a diagonal edge is not: its pixels get intermediate coverage
    v = np.array([[-5, -5, 0], [5, -5, 0], [-5, 5, 0]], float)
    tri = Instance(TriangleMesh(v, [[0, 1, 2]]), Material(color=(1, 1, 1), shading="unlit"))
    cam = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=60)
    one = render_raster(RenderScene.from_instances([tri]), cam, width=32, height=32)
    four = render_raster(RenderScene.from_instances([tri]), cam, width=32, height=32, ssaa=4)
    assert set(np.unique(one.alpha)) <= {0.0, 1.0}
    partial = (four.alpha > 0.05) & (four.alpha < 0.95)
    assert partial.sum() >= 20  # the diagonal
    np.testing.assert_allclose(four.color[-1, 0], [1, 1, 1], atol=1e-6)  # inside stays flat
    tent = render_raster(RenderScene.from_instances([tri]), cam, width=32, height=32, ssaa=4, ssaa_filter="tent")
    assert np.all(np.abs(tent.alpha.sum() - four.alpha.sum()) < 0.05 * four.alpha.sum())


def test_phong_highlight_sits_where_the_mirror_direction_points_at_the_eye():
    sphere = uv_sphere(1.0, 128, 64)
    mat = Material(color=(0.5, 0.5, 0.5), ka=0.0, kd=0.2, ks=0.8, shininess=200)
    light = DirectionalLight(direction=(0.0, 0.0, -1.0))  # light travels along -z, from the eye's side
    cam = Camera.look_at((0, 0, 5), (0, 0, 0), fov_y_deg=30, near=0.1, far=20)
    fb = render_raster(RenderScene.from_instances([Instance(sphere, mat)], [light]), cam, width=101, height=101)
    lum = fb.color.sum(axis=2)
    i, j = np.unravel_index(np.argmax(lum), lum.shape)
    # L = V (almost) at the point facing the camera: the highlight is at the image centre
    assert abs(i - 50) <= 1 and abs(j - 50) <= 1


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(width=0),
        dict(height=-4),
        dict(width=10**6, height=10**6),
        dict(ssaa=0),
        dict(cull="sideways"),
        dict(depth_compare="sooner"),
    ],
)
def test_bad_settings_are_refused_before_allocating(kwargs):
    with pytest.raises(RenderError):
        RasterSettings(**kwargs)


def test_empty_scene_is_refused():
    empty = TriangleMesh(np.zeros((0, 3)), np.zeros((0, 3), int))
    with pytest.raises(RenderError, match="no faces"):
        render_raster(RenderScene.from_instances([empty]), FRONT)


def test_fragment_shader_sees_interpolated_varyings():
    sphere = uv_sphere(1.0, 64, 32)
    scene = RenderScene.from_instances([Instance(sphere, Material(shading="normals"))])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40)
    builtin = render_raster(scene, cam, width=64, height=64)
    custom = render_raster(scene, cam, width=64, height=64, fragment_shader=lambda f: 0.5 * (f.normal + 1.0))
    np.testing.assert_allclose(custom.color, builtin.color, atol=2e-3)
    with pytest.raises(RenderError, match="must return"):
        render_raster(scene, cam, width=16, height=16, fragment_shader=lambda f: f.normal[:5])


def test_toon_shader_quantises_lighting():
    def toon(f):
        ndotl = np.clip(f.normal @ (np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)), 0.0, 1.0)
        return f.base_color * (np.floor(ndotl * 3.0 + 0.5) / 3.0)[:, None]

    sphere = uv_sphere(1.0, 64, 32)
    scene = RenderScene.from_instances([Instance(sphere, Material(color=(1, 1, 1)))])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40)
    fb = render_raster(scene, cam, width=64, height=64, fragment_shader=toon)
    red = fb.color[fb.mask][:, 0]
    bands = np.array([0.0, 1 / 3, 2 / 3, 1.0])
    assert np.abs(red[:, None] - bands[None, :]).min(axis=1).max() < 1e-6  # only the four tones
    assert len(np.unique(np.round(red, 4))) >= 3


def test_wireframe_draws_edges_over_the_image():
    scene = RenderScene.from_instances([quad(0.0, (1, 1, 1), size=0.5)])
    plain = render_raster(scene, FRONT, width=64, height=64)
    wire = render_raster(scene, FRONT, width=64, height=64, wireframe="over", line_color=(1, 0, 0))
    red = (wire.color[..., 0] == 1) & (wire.color[..., 1] == 0)
    assert red.sum() > 4 * 20  # four sides and a diagonal of a quad about 28 pixels wide
    assert not ((plain.color[..., 0] == 1) & (plain.color[..., 1] == 0)).any()
    only = render_raster(scene, FRONT, width=64, height=64, wireframe="only", line_color=(1, 1, 1))
    assert 0 < only.color[..., 0].astype(bool).sum() < plain.mask.sum()


def test_threads_do_not_change_the_image():
    sphere = uv_sphere(1.0, 48, 24)
    scene = RenderScene.from_instances([Instance(sphere)], [AmbientLight(), DirectionalLight(direction=(-1, -1, -1))])
    cam = Camera.look_at((0, 0.5, 4), (0, 0, 0), fov_y_deg=40)
    a = render_raster(scene, cam, width=80, height=60, threads=1)
    b = render_raster(scene, cam, width=80, height=60)
    np.testing.assert_array_equal(a.color, b.color)


def test_painter_fails_on_cyclic_overlap_where_the_zbuffer_does_not():
    from durer.scene.showcase import cyclic_overlap

    scene, camera = cyclic_overlap()
    w = h = 96
    zb = render_raster(scene, camera, width=w, height=h, cull="none")
    painter = render_raster(scene, camera, width=w, height=h, cull="none", hidden_surface="painter")
    # oracle: the nearest triangle per pixel centre by ray casting (ray-plane and inside tests)
    eye = camera.eye
    j, i = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    t = np.tan(np.radians(camera.fov_y_deg) / 2)
    d = np.stack([(2 * j / w - 1) * t, (1 - 2 * i / h) * t, -np.ones_like(j)], -1).reshape(-1, 3)
    best = np.full(len(d), np.inf)
    owner = np.full(len(d), -1)
    for k in range(scene.n_faces):
        a, b, c = scene.positions[scene.faces[k]]
        n = np.cross(b - a, c - a)
        s = ((a - eye) @ n) / (d @ n)
        p = eye + s[:, None] * d
        inside = np.ones(len(d), bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.cross(v - u, p - u) @ n >= 0
        hit = inside & (s > 0) & (s < best)
        best[hit], owner[hit] = s[hit], k
    owner = owner.reshape(h, w)
    assert np.mean(zb.object_id == owner) > 0.995  # only pixels on edges may differ
    wrong = (painter.object_id != owner) & (zb.object_id == owner)
    assert wrong.sum() > 30  # a whole crossing drawn in the wrong order, not just edge pixels

import io

import numpy as np
from PIL import Image

from durer.math.color import srgb_from_linear
from durer.render.framebuffer import Framebuffer


def _fb(h=4, w=5, transparent=False):
    rng = np.random.default_rng(0)
    color = rng.uniform(0, 1, (h, w, 3)).astype(np.float32)
    alpha = np.ones((h, w), np.float32)
    alpha[0, 0] = 0.0
    depth = rng.uniform(1, 3, (h, w)).astype(np.float32)
    depth[0, 0] = np.inf
    return Framebuffer(color, alpha, depth, transparent_background=transparent)


def test_uint8_is_srgb_rounded_to_nearest():
    fb = _fb()
    expected = np.rint(srgb_from_linear(fb.color.astype(np.float64)) * 255)
    assert np.abs(fb.to_uint8().astype(int) - expected).max() <= 1  # float32 vs float64 rounding
    np.testing.assert_array_equal(fb.to_uint8(srgb=False), np.rint(fb.color * 255).astype(np.uint8))


def test_transparent_background_adds_alpha_and_png_round_trips():
    fb = _fb(transparent=True)
    rgba = fb.to_uint8()
    assert rgba.shape == (4, 5, 4) and rgba[0, 0, 3] == 0 and rgba[1, 1, 3] == 255
    png = Image.open(io.BytesIO(fb._repr_png_()))
    assert png.mode == "RGBA"
    np.testing.assert_array_equal(np.asarray(png), rgba)


def test_depth_uint16_scales_covered_pixels_and_marks_the_background():
    fb = _fb()
    d16 = fb.depth_uint16()
    hit = np.isfinite(fb.depth)
    assert d16[0, 0] == 65535
    assert d16[hit].min() == 0 and d16[hit].max() == 65534
    order = np.argsort(fb.depth[hit])
    assert np.all(np.diff(d16[hit][order].astype(int)) >= 0)  # monotone in depth
    assert fb.mask.sum() == fb.alpha.size - 1


def test_encoding_from_fragments_equals_encoding_the_dense_buffer():
    from durer.geometry.primitives import torus
    from durer.render.raster import render_raster
    from durer.scene.camera import Camera
    from durer.scene.light import AmbientLight, DirectionalLight
    from durer.scene.render_scene import RenderScene

    scene = RenderScene.from_instances([torus(1.0, 0.4, 32, 16)], [AmbientLight(), DirectionalLight()])
    cam = Camera.look_at((0, 3, 3), (0, 0, 0), fov_y_deg=50)
    for bg, transparent in (((0.0, 0.0, 0.0), False), ((0.2, 0.5, 0.1), True)):
        fb = render_raster(scene, cam, width=48, height=40, background=bg, transparent_background=transparent)
        sparse = fb.to_uint8()  # straight from the fragments
        dense = Framebuffer(fb.color, fb.alpha, transparent_background=transparent)
        np.testing.assert_array_equal(sparse, dense.to_uint8())
        np.testing.assert_array_equal(fb.to_uint8(srgb=False), dense.to_uint8(srgb=False))
        assert 0 < fb.mask.mean() < 1


def test_has_says_which_buffers_are_there_without_computing_the_lazy_ones():
    made = []
    fb = Framebuffer(size=(2, 3), lazy={"depth": lambda: made.append("depth") or np.ones((2, 3), np.float32)})
    assert fb.has("depth") and not fb.has("normal") and not made
    assert fb.depth.shape == (2, 3) and made == ["depth"]
    assert fb.has("depth")  # computed now, and still there
    try:
        fb.has("colour")
    except ValueError as err:
        assert "colour" in str(err)
    else:
        raise AssertionError("an unknown buffer name was accepted")

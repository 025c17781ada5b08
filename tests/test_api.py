"""The top-level API: save_image writes one channel, computing only that one."""

import warnings

import numpy as np
import pytest
from PIL import Image

import durer
from durer import save_image
from durer.api import _mean_edge_pixels, default_lights
from durer.errors import DurerError, DurerWarning, RenderError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.primitives import icosphere
from durer.render.framebuffer import Framebuffer
from durer.render.settings import RasterSettings
from durer.render.shading import stretch_depth_grey
from durer.scene.camera import Camera, frame_bounds, view_direction
from durer.scene.light import DirectionalLight


def _lazy_fb(made):
    h, w = 4, 6
    rng = np.random.default_rng(1)

    def maker(name, value):
        return lambda: made.append(name) or value

    color = rng.uniform(0, 1, (h, w, 3)).astype(np.float32)
    depth = rng.uniform(1, 2, (h, w)).astype(np.float32)
    normal = np.zeros((h, w, 3), np.float32)
    normal[..., 2] = 1.0
    return (
        Framebuffer(
            color,
            np.ones((h, w), np.float32),
            size=(h, w),
            lazy={"depth": maker("depth", depth), "normal": maker("normal", normal)},
        ),
        color,
        depth,
    )


def test_saving_the_colour_computes_no_other_buffer(tmp_path):
    made = []
    fb, _, _ = _lazy_fb(made)
    save_image(fb, tmp_path / "c.png")
    assert made == []  # depth and normals were never asked for
    png = np.asarray(Image.open(tmp_path / "c.png"))
    np.testing.assert_array_equal(png, fb.to_uint8())


def test_saving_a_lazy_channel_computes_that_one_only(tmp_path):
    made = []
    fb, _, depth = _lazy_fb(made)
    save_image(fb, tmp_path / "d.npy", "depth")
    assert made == ["depth"]
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), depth)


def test_a_channel_the_framebuffer_lacks_is_a_clear_error(tmp_path):
    fb = Framebuffer(np.zeros((2, 2, 3), np.float32))
    with pytest.raises(RenderError, match="no object_id buffer"):
        save_image(fb, tmp_path / "ids.png", "object_id")
    assert not (tmp_path / "ids.png").exists()


# --- lights, framing and checks of durer.render ---------------------------------------------------
BLUE_LIT = """nodes:
  - {type: light, kind: directional, direction: [0, 0, -1], color: [0, 0, 1]}
  - {type: shape, geometry: {type: sphere}, material: {color: [1, 1, 1], ks: 0}}
"""


def _quiet(fn, *args, **kwargs):
    """fn's result, failing on any DurerWarning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", DurerWarning)
        return fn(*args, **kwargs)


def test_lights_given_replace_a_scene_files_lights(tmp_path):
    path = tmp_path / "blue.yaml"
    path.write_text(BLUE_LIT)
    blue = _quiet(durer.render, path, width=48, height=36)
    red = _quiet(
        durer.render, path, width=48, height=36, lights=[DirectionalLight(color=(1, 0, 0), direction=(0, 0, -1))]
    )
    cov = blue.alpha > 0
    assert blue.color[cov][:, 2].max() > 0.5 and blue.color[cov][:, :2].max() == 0
    assert red.color[cov][:, 0].max() > 0.5 and red.color[cov][:, 1:].max() == 0


def test_a_scene_without_lights_gets_the_default_ones_with_a_warning(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / "box.gltf"
    trimesh.creation.box(extents=(1, 1, 1)).export(path)
    with pytest.warns(DurerWarning, match="the scene has no lights: using the default lights"):
        lit = durer.render(path, width=48, height=36)
    assert lit.color[lit.alpha > 0].max() > 0.3
    same = _quiet(durer.render, path, width=48, height=36, lights=default_lights)  # what a mesh gets
    np.testing.assert_array_equal(lit.color, same.color)
    with pytest.warns(DurerWarning, match="every covered pixel is black: check the lights and materials"):
        dark = durer.render(path, width=48, height=36, lights=[])
    assert dark.alpha.any() and dark.color.max() == 0


def test_default_lights_ride_with_the_camera():
    b = np.array([[-1.0, -1, -1], [1, 1, 1]])
    key = default_lights(frame_bounds(b))[1].direction
    # the default framing sees the benchmarks' world light, (-1, -1, -1)
    np.testing.assert_allclose(key, -np.ones(3) / np.sqrt(3), atol=1e-12)
    front = frame_bounds(b)
    back = frame_bounds(b, 40, 1, *view_direction("back"))
    key_back = default_lights(back)[1].direction
    # the same direction in each camera's own frame: the side in view is lit from behind the eye
    np.testing.assert_allclose(back.view_from_world[:3, :3] @ key_back, front.view_from_world[:3, :3] @ key, atol=1e-12)
    assert key_back @ back.forward > 0.5


def test_a_camera_function_frames_the_model():
    mesh = icosphere(1.0, 2)
    _, cam = durer.prepare(mesh, camera=lambda b, aspect: frame_bounds(b, 30, aspect, ortho=True), width=80, height=40)
    assert cam.kind == "orthographic" and cam.right / cam.top == pytest.approx(2.0)
    with pytest.raises(DurerError, match="not a Camera"):
        durer.prepare(mesh, camera=lambda b, aspect: None)


def test_stretch_depth_grey_spans_the_visible_depths_and_keeps_edge_blends():
    near, far, bg = 1.0, 11.0, 0.2
    z = np.array([[2.0, 6.0, 4.0, np.inf]], np.float32)  # two full pixels, an edge, background
    a = np.array([[1.0, 1.0, 0.25, 0.0]], np.float32)
    g = np.where(np.isfinite(z), (far - z) / (far - near), 0.0)
    color = np.repeat((a * g + (1 - a) * bg)[..., None], 3, axis=2).astype(np.float32)
    out = stretch_depth_grey(color, a, z, near, far, (bg, bg, bg))
    # nearest white, farthest black, the edge's blend of g' = 0.5 with the background kept
    np.testing.assert_allclose(out[0, :, 0], [1.0, 0.0, 0.25 * 0.5 + 0.75 * bg, bg], atol=1e-6)


def test_depth_shading_of_a_render_runs_from_white_to_black():
    fb = durer.render(icosphere(1.0, 3), shading="depth", width=64, height=48)
    z = fb.depth
    full = fb.alpha == 1
    lo, hi = z[full].min(), z[full].max()
    np.testing.assert_allclose(fb.color[full][:, 0], (hi - z[full]) / (hi - lo), atol=1e-4)
    assert fb.color[full][:, 0].min() < 0.01 and fb.color[full][:, 0].max() > 0.99


def test_line_colour_contrasts_with_the_background_unless_given():
    assert RasterSettings().line_color == (1.0, 1.0, 1.0)  # over the default black
    assert RasterSettings(background=(1, 1, 1)).line_color == (0.0, 0.0, 0.0)
    assert RasterSettings(background=(0.1, 0.1, 0.1)).line_color == (1.0, 1.0, 1.0)
    assert RasterSettings(background=(0.3, 0.3, 0.3)).line_color == (0.0, 0.0, 0.0)
    assert RasterSettings().replace(background=(0.9, 0.9, 0.9)).line_color == (0.0, 0.0, 0.0)
    assert RasterSettings(line_color=(1, 0, 0)).replace(background=(1, 1, 1)).line_color == (1.0, 0.0, 0.0)


def test_mean_edge_pixels_of_a_square_seen_orthographically():
    # a unit square of two triangles, an orthographic view 4 units wide over 200 pixels
    square = TriangleMesh(np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]), np.array([[0, 1, 2], [0, 2, 3]]))
    cam = Camera.look_at(
        (0.5, 0.5, 5), (0.5, 0.5, 0), kind="orthographic", left=-2, right=2, bottom=-1.5, top=1.5, near=0.1, far=10
    )
    side = 200 / 4
    got = _mean_edge_pixels(square.vertices, square.faces, cam.clip_from_world(200 / 150), 200, 150)
    assert got == pytest.approx(side * (2 + np.sqrt(2)) / 3)  # each triangle: two sides, one diagonal
    behind = Camera.look_at((0.5, 0.5, -5), (0.5, 0.5, -10), fov_y_deg=40)
    assert _mean_edge_pixels(square.vertices, square.faces, behind.clip_from_world(1.0), 64, 64) == np.inf

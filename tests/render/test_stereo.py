"""Stereo rendering: per-eye cameras, parallax, the composed frame, anaglyphs and pairs."""

import numpy as np
import pytest

import durer
from durer.errors import RenderError
from durer.geometry.primitives import icosphere
from durer.render import distortion as dist
from durer.render.stereo import (
    DUBOIS_LEFT,
    DUBOIS_RIGHT,
    StereoFrame,
    anaglyph,
    free_viewing,
    project_pixels,
    render_stereo,
    stereo_cameras,
    vertical_parallax,
)
from durer.scene.camera import Camera
from durer.scene.hmd import EYES, HMD
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

SMALL = HMD.preset("viewmaster").replace(resolution=(384, 216))  # the optics at a fifth the pixels
HEAD = Camera.look_at((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), near=0.05, far=500.0)


def ball(center, radius, color=(0.8, 0.8, 0.8)):
    m = np.eye(4)
    m[:3, :3] *= radius
    m[:3, 3] = center
    return Instance(icosphere(1.0, 3), Material(color=color, ka=0.3, kd=0.7, ks=0.0), m)


def scene_of(*instances):
    return RenderScene.from_instances(
        list(instances), lights=[AmbientLight(intensity=1.0), DirectionalLight(direction=(-0.3, -0.5, -1.0))]
    )


def relative_to_lens(hmd, eye, xy):
    """Pixel position relative to the eye's lens centre (screen pixels)."""
    vx, vy, _, _ = hmd.viewport(eye)
    cx, cy = hmd.lens_center(eye)
    return np.asarray(xy) + (vx, vy) - (cx, cy)


def test_no_parallax_at_infinity_and_the_predicted_disparity_at_the_image_distance():
    cams = stereo_cameras(SMALL, HEAD)
    w, h = SMALL.viewport("left")[2:]
    far = project_pixels([(0.0, 0.0, -1e7)], cams["left"], w, h)
    far_r = project_pixels([(0.0, 0.0, -1e7)], cams["right"], w, h)
    np.testing.assert_allclose(relative_to_lens(SMALL, "left", far), 0.0, atol=1e-4)
    np.testing.assert_allclose(relative_to_lens(SMALL, "right", far_r), 0.0, atol=1e-4)
    # a point on the centre line at the virtual image's distance D: the left eye sees it IPD/2 to
    # its right on the image, i.e. IPD / (2 M) mm on the screen from its lens centre
    D = SMALL.eye_to_image * 1e-3
    p = [(0.0, 0.0, -D)]
    xl = relative_to_lens(SMALL, "left", project_pixels(p, cams["left"], w, h))[0]
    xr = relative_to_lens(SMALL, "right", project_pixels(p, cams["right"], w, h))[0]
    expect = SMALL.ipd / SMALL.magnification * SMALL.pixels_per_mm[0]
    assert xl[0] - xr[0] == pytest.approx(expect, rel=1e-9)
    assert xl[0] == pytest.approx(expect / 2, rel=1e-9) and xl[1] == pytest.approx(0.0, abs=1e-9)


def test_a_rendered_far_ball_sits_on_both_lens_centres():
    scene = scene_of(ball((0.0, 0.0, -200.0), 10.0))
    frame = render_stereo(scene, SMALL, head=HEAD, distortion=False)
    for eye in EYES:
        m = frame.eye(eye).mask
        ys, xs = np.nonzero(m)
        assert len(xs) > 50
        centre = relative_to_lens(SMALL, eye, (xs.mean() + 0.5, ys.mean() + 0.5))
        np.testing.assert_allclose(centre, 0.0, atol=0.35)  # 0.03 m at 200 m: 0.01 pixels


def test_vertical_parallax_zero_off_axis_but_not_toe_in():
    rng = np.random.default_rng(3)
    pts = rng.uniform((-0.4, -0.3, -2.0), (0.4, 0.3, -0.3), (200, 3))
    w, h = SMALL.viewport("left")[2:]
    off = stereo_cameras(SMALL, HEAD)
    assert np.abs(vertical_parallax(pts, off["left"], off["right"], w, h)).max() < 1e-9
    toe = stereo_cameras(SMALL, HEAD, mode="toe-in")
    vp = vertical_parallax(pts, toe["left"], toe["right"], w, h)
    corner = (np.abs(pts[:, 0]) > 0.2) & (np.abs(pts[:, 1]) > 0.15) & (pts[:, 2] > -0.8)
    assert np.abs(vp[corner]).min() > 0.02 and np.abs(vp).max() > 0.5
    level = pts.copy()
    level[:, 1] = 0.0  # in the plane of the eyes: no vertical parallax even toed in
    assert np.abs(vertical_parallax(level, toe["left"], toe["right"], w, h)).max() < 1e-9
    # toe-in cameras look at the convergence point: it projects to both image centres
    c = [(0.0, 0.0, -SMALL.eye_to_image * 1e-3)]
    for e in EYES:
        np.testing.assert_allclose(project_pixels(c, toe[e], w, h)[0], (w / 2, h / 2), atol=1e-9)


def test_the_composed_frame_and_each_eye():
    scene = scene_of(ball((0.0, 0.0, -1.0), 0.25))
    frame = render_stereo(scene, SMALL, head=HEAD)
    W, H = SMALL.resolution
    assert isinstance(frame, StereoFrame) and frame.distorted
    assert frame.color.shape == (H, W, 3) and frame.alpha.shape == (H, W)
    for eye in EYES:
        fb = frame.eye(eye)
        x0, y0, x1, y1 = frame.regions[eye]
        assert (fb.height, fb.width) == (y1 - y0, x1 - x0)
        assert np.isfinite(fb.depth[fb.mask]).all() and not np.isfinite(fb.depth[~fb.mask]).any()
        # metric depth of the ball's nearest point, in the eye's frame: about 0.75 m
        assert fb.depth[fb.mask].min() == pytest.approx(np.hypot(1.0, SMALL.eye_offset(eye)) - 0.25, abs=0.01)
    # the ball shows in both halves, inside the lenses
    assert frame.mask[:, : W // 2].any() and frame.mask[:, W // 2 :].any()
    assert repr(frame).startswith("<StereoFrame 384x216")


def test_what_the_eye_sees_of_the_corrected_frame_is_the_undistorted_one():
    scene = scene_of(ball((0.0, 0.0, -1.0), 0.3), ball((0.2, 0.1, -1.5), 0.2, (0.9, 0.3, 0.2)))
    plain = render_stereo(scene, SMALL, head=HEAD, distortion=False)
    corrected = render_stereo(scene, SMALL, head=HEAD)
    seen, _ = dist.preview_lens(corrected.color, corrected.alpha, SMALL)
    H, W = seen.shape[:2]
    y, x = np.mgrid[0:H, 0:W] + 0.5
    ax = 1.0 / (SMALL.pixels_per_mm[0] * SMALL.lens_to_screen)
    ay = 1.0 / (SMALL.pixels_per_mm[1] * SMALL.lens_to_screen)
    inner = np.zeros((H, W), bool)
    for e in EYES:
        cx, cy = SMALL.lens_center(e)
        vx, _, vw, _ = SMALL.viewport(e)
        inner |= (np.hypot((x - cx) * ax, (y - cy) * ay) < 0.9 * SMALL.lens_radius_tan) & (x >= vx) & (x < vx + vw)
    diff = np.abs(seen - plain.color)[inner]
    assert diff.mean() < 0.01 and np.percentile(diff, 99) < 0.15  # resampled twice: edges soften
    wrong = np.abs(corrected.color - plain.color)[inner]  # the correction alone is not the image
    assert wrong.mean() > 3 * diff.mean()


def test_both_renderers_see_the_same_eyes():
    scene = scene_of(ball((0.0, 0.0, -1.0), 0.3))
    a = render_stereo(scene, SMALL, "raster", head=HEAD, distortion=False)
    b = render_stereo(scene, SMALL, "raytrace", head=HEAD, distortion=False)
    for e in EYES:
        ma, mb = a.eye(e).mask, b.eye(e).mask
        assert (ma & mb).sum() / (ma | mb).sum() > 0.97


def test_anaglyph_and_free_viewing():
    rng = np.random.default_rng(0)
    left, right = rng.random((2, 8, 6, 3)).astype(np.float32)
    out = anaglyph(left, right)
    np.testing.assert_allclose(out, np.clip(left @ DUBOIS_LEFT.T + right @ DUBOIS_RIGHT.T, 0, 1), atol=1e-6)
    white = np.ones((2, 2, 3), np.float32)
    np.testing.assert_allclose(anaglyph(white, white), 1.0, atol=2e-3)  # grey stays grey
    only_left = anaglyph(white, 0 * white)
    assert only_left[0, 0, 0] > 0.9 and only_left[0, 0, 1:].max() == 0.0  # the left eye in red
    pair = free_viewing(left, right)
    np.testing.assert_array_equal(pair[:, :6], left)
    np.testing.assert_array_equal(free_viewing(left, right, cross=True, gap=2)[:, 8:], left)
    scene = scene_of(ball((0.0, 0.0, -1.0), 0.3))
    frame = render_stereo(scene, SMALL, head=HEAD, mode="screen", distortion=False)
    assert anaglyph(frame).shape == (216, 192, 3)
    with pytest.raises(RenderError, match="distortion=False"):
        anaglyph(render_stereo(scene, SMALL, head=HEAD))


def test_screen_mode_has_no_parallax_at_the_convergence_distance():
    cams = stereo_cameras(SMALL, HEAD, mode="screen", convergence=2.0)
    w, h = SMALL.viewport("left")[2:]
    p = [(0.1, -0.2, -2.0)]
    np.testing.assert_allclose(project_pixels(p, cams["left"], w, h), project_pixels(p, cams["right"], w, h), atol=1e-9)


def test_refused_options():
    scene = scene_of(ball((0.0, 0.0, -1.0), 0.3))
    with pytest.raises(RenderError, match="HMD's resolution"):
        render_stereo(scene, SMALL, head=HEAD, width=100)
    with pytest.raises(RenderError, match="renderer"):
        render_stereo(scene, SMALL, "opengl", head=HEAD)
    with pytest.raises(RenderError, match="method"):
        render_stereo(scene, SMALL, head=HEAD, method="shader")
    with pytest.raises(RenderError, match="stereo mode"):
        render_stereo(scene, SMALL, head=HEAD, mode="parallel")
    with pytest.raises(RenderError, match="needs an HMD"):
        render_stereo(scene, "viewmaster", head=HEAD)
    with pytest.raises(RenderError, match="method, border have no effect without lens distortion"):
        render_stereo(scene, SMALL, head=HEAD, distortion=False, method="vertex", border=(1, 0, 0))
    with pytest.raises(RenderError, match="mesh_size"):
        render_stereo(scene, SMALL, head=HEAD, mesh_size=20)


def test_the_short_way_in_and_a_scene_files_hmd(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "hmd: {preset: viewmaster, resolution: [256, 144], ipd: 62}\n"
        "nodes:\n"
        "  - {type: light, kind: directional, direction: [0, 0, -1]}\n"
        "  - type: transform\n"
        "    translation: [0, 0, -4]\n"
        "    children: [{type: shape, geometry: sphere, material: {color: [1, 1, 1]}}]\n"
        "  - type: transform\n"
        "    children: [{type: camera, near: 0.05, far: 50}]\n"
    )
    frame = durer.render_stereo(path)
    assert frame.hmd.ipd == 62.0 and (frame.width, frame.height) == (256, 144)
    assert frame.left.mask.any() and frame.right.mask.any()
    mesh_frame = durer.render_stereo(icosphere(0.1, 2), "viewmaster-ideal", eye_buffer_scale=1.0)
    assert (mesh_frame.width, mesh_frame.height) == (1920, 1080)


def test_a_rendered_straight_bar_is_seen_straight_through_the_lens():
    from durer.geometry.primitives import box

    hmd = HMD.preset("viewmaster")
    m = np.eye(4)
    m[:3, 3] = (0.55, 0.0, -2.0)  # a thin upright bar right of the head, 2 m ahead
    bar = Instance(box((0.02, 3.0, 0.02)), Material(color=(1, 1, 1), shading="unlit"), m)
    scene = RenderScene.from_instances([bar])
    frame = render_stereo(scene, hmd, head=HEAD, ssaa=2)
    seen, _ = dist.preview_lens(frame.color, frame.alpha, hmd)
    vx, _, vw, vh = hmd.viewport("left")
    cam = stereo_cameras(hmd, HEAD)["left"]
    x_at = project_pixels([(0.55, 0.0, -2.0)], cam, vw, vh)[0, 0] + vx  # where the eye image has it
    cx, cy = hmd.lens_center("left")
    assert 150 < x_at - cx < 350
    rows = np.arange(int(cy) - 250, int(cy) + 250)
    lo, hi = int(x_at) - 25, int(x_at) + 25
    band = seen[rows, lo:hi, 1].astype(np.float64)
    centres = (band * (np.arange(lo, hi) + 0.5)).sum(1) / band.sum(1)
    fit = np.polyval(np.polyfit(rows, centres, 1), rows)
    assert np.abs(centres - fit).max() < 0.5 and np.abs(centres - x_at).max() < 0.5
    shown = frame.color[rows, int(x_at) - 120 : hi, 1].astype(np.float64)  # on the screen: bowed
    on_screen = (shown * (np.arange(int(x_at) - 120, hi) + 0.5)).sum(1) / shown.sum(1)
    assert np.ptp(on_screen) > 10


def test_a_scene_without_lights_gets_the_default_lights_in_stereo_too():
    import warnings as _warnings

    from durer.errors import DurerWarning
    from durer.scene.graph import Scene
    from durer.scene.node import Shape
    from durer.stereo import render_stereo as facade

    scene = Scene()
    scene.add(Shape("sphere"))
    with pytest.warns(DurerWarning, match="the scene has no lights: using the default lights"):
        lit = facade(scene, "viewmaster", distortion=False)
    assert lit.color.max() > 0.3
    with _warnings.catch_warnings():
        _warnings.simplefilter("ignore")
        dark = facade(scene, "viewmaster", distortion=False, lights=[])
    assert dark.color.max() == 0.0 and dark.alpha.max() == 1.0  # drawn, unlit

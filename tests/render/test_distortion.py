"""Lens-distortion correction: the mapping and its inverse, the warps, what the eye sees."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.render import distortion as dist
from durer.render.framebuffer import Framebuffer
from durer.scene.hmd import EYES, HMD

VM = HMD.preset("viewmaster")
PIXEL_TAN = 1.0 / (VM.pixels_per_mm[0] * VM.lens_to_screen)  # one screen pixel in tan units (x)
PIXEL_TAN_Y = 1.0 / (VM.pixels_per_mm[1] * VM.lens_to_screen)  # (y; the pixels are not quite square)


def tan_radius(x, y, cx, cy):
    return np.hypot((x - cx) * PIXEL_TAN, (y - cy) * PIXEL_TAN_Y)


def test_distort_is_the_radial_polynomial():
    t = np.array([[0.3, -0.4], [0.0, 0.0], [-0.1, 0.2]])
    r2 = (t**2).sum(1, keepdims=True)
    np.testing.assert_allclose(dist.distort(t, 0.441, 0.156), t * (1 + 0.441 * r2 + 0.156 * r2**2))


@settings(max_examples=300, deadline=None)
@given(
    st.floats(0.0, 1.0),
    st.floats(0.0, 2 * np.pi),
    st.sampled_from([(0.441, 0.156), (0.22, 0.24), (-0.2, 0.0), (0.0, 0.0)]),
)
def test_undistort_inverts_distort_over_the_lens_disc(u, angle, k):
    r = VM.lens_radius_tan * np.sqrt(u)
    p = np.array([[r * np.cos(angle), r * np.sin(angle)]])
    back = dist.undistort(dist.distort(p, *k), *k)
    assert np.abs(back - p).max() < 1e-6 * PIXEL_TAN  # 1e-6 pixels


def test_undistort_agrees_with_polynomial_roots():
    for rho in (0.05, 0.4, 0.9, 1.2):
        roots = np.roots([0.156, 0, 0.441, 0, 1.0, -rho])  # k2 r^5 + k1 r^3 + r - rho = 0
        real = roots[np.abs(roots.imag) < 1e-12].real
        r = real[real >= 0].min()
        got = dist.undistort(np.array([[rho, 0.0]]), 0.441, 0.156)[0, 0]
        assert got == pytest.approx(r, abs=1e-13)


def test_eye_buffer_region_holds_every_sample():
    for eye in EYES:
        x0, y0, x1, y1 = dist.eye_buffer_region(VM, eye)
        vx, vy, vw, vh = VM.viewport(eye)
        cx, cy = VM.lens_center(eye)
        y, x = np.mgrid[vy : vy + vh : 3, vx : vx + vw : 3] + 0.5
        t = np.stack([(x - cx).ravel() * PIXEL_TAN, (y - cy).ravel() * PIXEL_TAN_Y], 1)
        inside = (t**2).sum(1) <= VM.lens_radius_tan**2
        for s in VM.chromatic:
            q = dist.distort(t[inside], VM.k1, VM.k2) * s / (PIXEL_TAN, PIXEL_TAN_Y) + (cx, cy)
            assert q[:, 0].min() >= x0 and q[:, 0].max() <= x1
            assert q[:, 1].min() >= y0 and q[:, 1].max() <= y1
    assert dist.eye_buffer_region(VM, "left", distortion=False) == (0, 0, 960, 1080)
    assert dist.eye_buffer_region(VM, "left", scale=2.0)[2] - dist.eye_buffer_region(VM, "left", scale=2.0)[0] >= 1920


def _lines_image(region, xs, sigma=1.2):
    """Vertical lines (a Gaussian profile) at screen x positions xs over an eye-buffer region."""
    x0, y0, x1, y1 = region
    x = np.arange(x0, x1) + 0.5
    v = sum(np.exp(-0.5 * ((x - xc) / sigma) ** 2) for xc in xs)
    img = np.repeat(np.clip(v, 0, 1)[None, :, None], y1 - y0, axis=0)
    return np.repeat(img, 3, axis=2).astype(np.float32)


def _eyes(images):
    return {e: (img, np.ones(img.shape[:2], np.float32), dist.eye_buffer_region(VM, e)) for e, img in images.items()}


def _line_centres(rgb, x_lo, x_hi, rows, channel=1):
    """Per row, the intensity-weighted centre x of the line within columns [x_lo, x_hi)."""
    band = rgb[rows, x_lo:x_hi, channel].astype(np.float64)
    band = np.clip(band - 0.05, 0, None)
    return (band * (np.arange(x_lo, x_hi) + 0.5)).sum(1) / band.sum(1)


def test_straight_lines_come_out_straight_through_the_lens():
    cx, cy = VM.lens_center("left")
    line_x = cx + 250.0  # a vertical line 250 pixels right of the left lens centre
    regions = {e: dist.eye_buffer_region(VM, e) for e in EYES}
    eyes = _eyes({e: _lines_image(regions[e], [line_x]) for e in EYES})
    rgb, alpha = dist.predistort(eyes, VM)
    rows = np.arange(int(cy) - 280, int(cy) + 280)
    bent = _line_centres(rgb, int(line_x) - 120, int(line_x) + 40, rows)
    assert np.ptp(bent) > 10  # pre-distorted: bowed (barrel), here by about 19 pixels
    seen_rgb, _ = dist.preview_lens(rgb, alpha, VM)
    seen = _line_centres(seen_rgb, int(line_x) - 40, int(line_x) + 40, rows)
    fit = np.polyval(np.polyfit(rows, seen, 1), rows)
    assert np.abs(seen - fit).max() < 0.5  # straight again: residual curvature under half a pixel
    assert np.abs(seen - line_x).max() < 0.5  # and where the eye image had it


def test_chromatic_correction_lands_the_channels_together():
    cx, cy = VM.lens_center("left")
    line_x = cx + 300.0
    regions = {e: dist.eye_buffer_region(VM, e) for e in EYES}
    eyes = _eyes({e: _lines_image(regions[e], [line_x]) for e in EYES})
    rows = np.arange(int(cy) - 5, int(cy) + 5)

    def centres(rgb):
        return [_line_centres(rgb, int(line_x) - 30, int(line_x) + 30, rows, c).mean() for c in range(3)]

    corrected = dist.preview_lens(*dist.predistort(eyes, VM), VM)[0]
    r, g, b = centres(corrected)
    assert abs(r - g) < 0.1 and abs(b - g) < 0.1
    uncorrected = dist.preview_lens(*dist.predistort(eyes, VM, chromatic=False), VM)[0]
    r, g, b = centres(uncorrected)
    # without it, each channel is seen scaled by its own factor about the lens centre
    sr, _, sb = VM.chromatic
    assert r - g == pytest.approx((sr - 1) * 300.0, abs=0.15)
    assert b - g == pytest.approx((sb - 1) * 300.0, abs=0.15)


def test_border_outside_the_lens_and_identity_at_its_centre():
    regions = {e: dist.eye_buffer_region(VM, e) for e in EYES}
    rng = np.random.default_rng(1)
    images = {e: rng.random((r[3] - r[1], r[2] - r[0], 3)).astype(np.float32) for e, r in regions.items()}
    rgb, alpha = dist.predistort(_eyes(images), VM, border=(0.25, 0.5, 0.75))
    H, W = rgb.shape[:2]
    y, x = np.mgrid[0:H, 0:W] + 0.5
    for e in EYES:
        cx, cy = VM.lens_center(e)
        vx, _, vw, _ = VM.viewport(e)
        mine = (x >= vx) & (x < vx + vw)
        r = tan_radius(x, y, cx, cy)
        outside = mine & (r > VM.lens_radius_tan + 1e-9)
        np.testing.assert_array_equal(rgb[outside], np.broadcast_to([0.25, 0.5, 0.75], (outside.sum(), 3)))
        assert (alpha[outside] == 0).all() and (alpha[mine & (r < VM.lens_radius_tan - PIXEL_TAN)] == 1).all()
        # at the lens centre the mapping is the identity: the pixel there is the eye image's
        i, j = int(cy), int(cx)
        x0, y0 = regions[e][:2]
        t = np.array([[(j + 0.5 - cx) * PIXEL_TAN, (i + 0.5 - cy) * PIXEL_TAN_Y]])
        q = dist.distort(t, VM.k1, VM.k2)[0] / (PIXEL_TAN, PIXEL_TAN_Y) + (cx, cy) - (x0, y0)  # green's sample
        fx, fy = q - 0.5
        a, b = int(fx), int(fy)
        wx, wy = fx - a, fy - b
        img = images[e][:, :, 1]
        want = (
            (1 - wx) * (1 - wy) * img[b, a]
            + wx * (1 - wy) * img[b, a + 1]
            + (1 - wx) * wy * img[b + 1, a]
            + wx * wy * img[b + 1, a + 1]
        )
        assert rgb[i, j, 1] == pytest.approx(want, abs=2e-6)


def test_empty_space_skipping_changes_nothing():
    regions = {e: dist.eye_buffer_region(VM, e) for e in EYES}
    rng = np.random.default_rng(7)
    images, content = {}, {}
    for e, (x0, y0, x1, y1) in regions.items():
        img = np.full((y1 - y0, x1 - x0, 3), (0.1, 0.2, 0.3), np.float32)
        for _ in range(6):  # a few patches of content, the rest plain background
            a, b = rng.integers(0, img.shape[0] - 60), rng.integers(0, img.shape[1] - 60)
            img[a : a + rng.integers(1, 60), b : b + rng.integers(1, 60)] = rng.random(3)
        images[e] = img
        content[e] = dist.content_blocks(img, fill=(0.1, 0.2, 0.3))
        assert 0 < content[e][0].mean() < 0.5
    eyes = _eyes(images)
    for border in ((0.0, 0.0, 0.0), (0.1, 0.2, 0.3), (0.5, 0.5, 0.5)):
        full = dist.predistort(eyes, VM, border=border)
        fast = dist.predistort(eyes, VM, border=border, content=content)
        np.testing.assert_array_equal(full[0], fast[0])
        np.testing.assert_array_equal(full[1], fast[1])


def test_per_vertex_and_per_fragment_agree_within_a_level():
    regions = {e: dist.eye_buffer_region(VM, e) for e in EYES}
    images = {}
    for e, (x0, y0, x1, y1) in regions.items():  # a smooth image: the mesh is exact at its vertices
        y, x = np.mgrid[y0:y1, x0:x1] + 0.5
        images[e] = np.stack(
            [0.5 + 0.4 * np.sin(x / 37.0), 0.5 + 0.4 * np.cos(y / 29.0), 0.5 + 0.4 * np.sin((x + y) / 53.0)], -1
        ).astype(np.float32)
    eyes = _eyes(images)
    a = Framebuffer(*dist.predistort(eyes, VM)).to_uint8().astype(int)
    b = Framebuffer(*dist.predistort_mesh(eyes, VM)).to_uint8().astype(int)
    H, W = a.shape[:2]
    y, x = np.mgrid[0:H, 0:W] + 0.5
    inner = np.zeros((H, W), bool)
    for e in EYES:
        cx, cy = VM.lens_center(e)
        vx, _, vw, _ = VM.viewport(e)
        inner |= (tan_radius(x, y, cx, cy) < VM.lens_radius_tan - 2 * PIXEL_TAN) & (x >= vx) & (x < vx + vw)
    assert inner.sum() > 0.4 * H * W
    assert np.abs(a - b)[inner].max() <= 1


def test_distortion_mesh_covers_the_lens_disc():
    screen, uv, faces = dist.distortion_mesh(VM, "left", 40)
    assert screen.shape == (1600, 2) and faces.shape == (2 * 39 * 39, 3)
    cx, cy = VM.lens_center("left")
    r = tan_radius(screen[:, 0], screen[:, 1], cx, cy)
    assert r.max() == pytest.approx(VM.lens_radius_tan)  # boundary vertices on the lens circle
    tri = screen[faces]
    e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert (area < 0).all()  # all one way round on the screen (y down): counter-clockwise y up
    disc = np.pi * (VM.lens_radius_tan / PIXEL_TAN) * (VM.lens_radius_tan / PIXEL_TAN_Y)  # in pixels
    assert abs(area).sum() == pytest.approx(disc, rel=2e-3)


def test_bad_arguments():
    eyes = _eyes({e: np.zeros((4, 4, 3), np.float32) for e in EYES})
    with pytest.raises(RenderError, match="region"):
        dist.predistort(eyes, VM)
    with pytest.raises(RenderError, match="border"):
        dist.predistort(eyes, VM, border=(1, 2))
    with pytest.raises(RenderError, match="between 1 and 4"):
        dist.eye_buffer_region(VM, "left", scale=0.5)
    with pytest.raises(RenderError, match="2 to 1024"):
        dist.distortion_mesh(VM, "left", 1)
    with pytest.raises(RenderError, match="contiguous"):
        dist.predistort(eyes, VM, out=(np.zeros((1080, 1920, 3)), None))

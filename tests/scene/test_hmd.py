"""The HMD model: thin-lens optics, per-eye frusta, view matrices, viewports, bad parameters."""

import math

import numpy as np
import pytest

from durer.errors import SceneError
from durer.scene.hmd import HMD, HMD_PRESETS, check_radial_monotonic, dispersion_scales

VM = HMD.preset("viewmaster")
F, DP, IPD, W_MM, H_MM = 45.0, 42.0, 60.0, 132.5, 74.5  # the preset's published geometry


def test_virtual_image_by_the_thin_lens_formula():
    d = VM.image_distance
    assert 1.0 / d + 1.0 / DP == pytest.approx(1.0 / F, rel=1e-12)  # Gauss: 1/d + 1/d' = 1/f
    assert d < 0  # virtual, on the screen's side
    assert d == pytest.approx(-630.0)
    assert VM.magnification == pytest.approx(15.0)
    # the magnification is the ratio of image to object distance
    assert VM.magnification == pytest.approx(-d / DP)
    assert VM.eye_to_image == pytest.approx(630.0 + VM.eye_relief)


def test_frusta_by_similar_triangles_for_z_near_1():
    D = -F * DP / (DP - F) + VM.eye_relief  # |d| + d_eye, from the lens formula
    M = F / (F - DP)
    top = M * H_MM / 2 / D
    left = VM.frustum_bounds("left", 1.0)
    np.testing.assert_allclose(left, [-M * (W_MM - IPD) / 2 / D, M * (IPD / 2) / D, -top, top], rtol=1e-12)
    right = VM.frustum_bounds("right", 1.0)
    np.testing.assert_allclose(right, [-left[1], -left[0], left[2], left[3]], rtol=1e-12)  # the mirror
    # bounds scale with the near plane
    np.testing.assert_allclose(VM.frustum_bounds("left", 0.05), 0.05 * np.array(left), rtol=1e-12)


def test_eye_cameras_and_view_matrices():
    head = np.eye(4)
    head[:3, 3] = (1.0, 2.0, 3.0)  # head_from_world: a translation
    cam = VM.eye_camera("left", head, near=0.1, far=10.0)
    assert cam.kind == "frustum" and cam.near == 0.1
    # the left eye sits at -IPD/2 in head space, so its matrix translates by +IPD/2 (metres)
    np.testing.assert_allclose(cam.view_from_world[:3, 3], (1.0 + 0.03, 2.0, 3.0))
    np.testing.assert_allclose(VM.view_from_head("right")[0, 3], -0.03)
    mm = VM.replace(meters_per_unit=0.001)  # a scene in millimetres
    np.testing.assert_allclose(mm.view_from_head("left")[0, 3], 30.0)
    # the eye's position in the world is where the matrix says
    np.testing.assert_allclose(cam.eye, [-1.0 - 0.03, -2.0, -3.0])


def test_viewports_and_lens_centres():
    assert VM.viewport("left") == (0, 0, 960, 1080)
    assert VM.viewport("right") == (960, 0, 960, 1080)
    px = 1920 / W_MM
    cx, cy = VM.lens_center("left")
    assert cx == pytest.approx((W_MM / 2 - IPD / 2) * px) and cy == pytest.approx(540.0)
    assert cx != pytest.approx(480.0)  # not the centre of the half-screen
    rx, _ = VM.lens_center("right")
    assert rx - cx == pytest.approx(IPD * px)  # the lens centres are IPD apart
    # the frustum's optical axis (0 on the near plane) maps to the lens centre
    left, right, _, _ = VM.frustum_bounds("left", 1.0)
    assert 960 * (0 - left) / (right - left) == pytest.approx(cx)


def test_lens_radius_seen_through_the_rim():
    # the ray from the eye past the lens rim meets the virtual image at r D / d_eye, which is the
    # screen point r D / (d_eye M)
    r = 12.5 * VM.eye_to_image / VM.eye_relief / VM.magnification
    assert VM.lens_radius_screen == pytest.approx(r)
    assert VM.lens_radius_tan == pytest.approx(r / DP)


def test_dispersion_of_an_acrylic_lens():
    red, green, blue = dispersion_scales(F, DP, 18.0)
    assert green == 1.0 and red < 1.0 < blue  # blue is bent more, its image larger
    # with the eye at the lens the angular size is h / d', whatever the focal length: no
    # lateral colour
    np.testing.assert_allclose(dispersion_scales(F, DP, 1e-9), 1.0, atol=1e-9)
    assert VM.chromatic == (red, green, blue)


@pytest.mark.parametrize(
    "k1,k2,r_max",
    [(-1.0, 0.0, 0.7), (-1.0, 0.0, 0.5), (0.441, 0.156, 0.714), (0.5, -0.6, 0.9), (0.5, -0.6, 0.5), (-0.2, 0.01, 3.0)],
)
def test_monotonic_check_agrees_with_sampling(k1, k2, r_max):
    t = np.linspace(0.0, r_max, 20001)
    increasing = bool(np.all(np.diff(t * (1 + k1 * t**2 + k2 * t**4)) > 0))
    if increasing:
        check_radial_monotonic(k1, k2, r_max)
    else:
        with pytest.raises(SceneError, match="non-monotonic"):
            check_radial_monotonic(k1, k2, r_max)


@pytest.mark.parametrize(
    "changes,words",
    [
        ({"ipd": 140.0}, "ipd"),
        ({"lens_to_screen": 45.0}, "lens_to_screen"),
        ({"lens_to_screen": 50.0}, "virtual image"),
        ({"lens_diameter": 70.0}, "lens_diameter"),
        ({"focal_length": 0.0}, "focal_length must be a positive"),
        ({"screen_height": -3.0}, "screen_height must be a positive"),
        ({"eye_relief": float("nan")}, "eye_relief"),
        ({"k1": -3.0}, "non-monotonic"),
        ({"resolution": (1921, 1080)}, "resolution width must be even"),
        ({"resolution": (0, 1080)}, "resolution"),
        ({"chromatic": (1.0, 0.0, 1.0)}, "chromatic"),
        ({"colour": 1}, "unknown parameter 'colour'"),
    ],
)
def test_bad_parameters_are_named(changes, words):
    with pytest.raises(SceneError, match=words):
        VM.replace(**changes)


def test_presets_and_dicts():
    assert set(HMD_PRESETS) >= {"viewmaster", "viewmaster-ideal"}
    ideal = HMD.preset("viewmaster-ideal")
    assert ideal.k1 == ideal.k2 == 0.0 and ideal.chromatic == (1.0, 1.0, 1.0)
    h = HMD.from_dict({"preset": "viewmaster", "ipd": 64, "resolution": [1280, 720]})
    assert h.ipd == 64.0 and h.resolution == (1280, 720) and h.focal_length == F
    assert HMD.from_dict(h.to_dict()) == h
    with pytest.raises(SceneError, match="unknown hmd preset 'oculus'"):
        HMD.preset("oculus")
    with pytest.raises(SceneError, match="mapping"):
        HMD.from_dict([1, 2])


def test_frustum_of_a_larger_region():
    # an eye buffer of twice the viewport about the lens centre has twice the bounds
    cx, cy = VM.lens_center("left")
    region = (cx - 2 * cx, cy - 2 * 540, cx + 2 * (960 - cx), cy + 2 * 540)
    np.testing.assert_allclose(
        VM.frustum_bounds("left", 1.0, region), 2 * np.array(VM.frustum_bounds("left", 1.0)), rtol=1e-12
    )
    assert math.isclose(VM.frustum_bounds("left", 1.0)[3], -VM.frustum_bounds("left", 1.0)[2])


# --- in scene files -------------------------------------------------------------------------
SCENE = """\
hmd: {preset: viewmaster, ipd: 63.5, resolution: [1280, 720], chromatic: [0.99, 1.0, 1.01]}
nodes:
  - {type: light, kind: ambient, intensity: 0.5}
  - {type: shape, geometry: sphere}
"""


def test_a_scene_files_hmd_block_is_read_and_written_back(tmp_path):
    from durer.scene.build import load_scene, save_scene

    path = tmp_path / "s.yaml"
    path.write_text(SCENE)
    scene = load_scene(path)
    assert scene.hmd == VM.replace(ipd=63.5, resolution=(1280, 720), chromatic=(0.99, 1.0, 1.01))
    for name in ("again.yaml", "again.glb"):
        save_scene(scene, tmp_path / name)
        assert load_scene(tmp_path / name).hmd == scene.hmd
    (tmp_path / "preset.yaml").write_text("hmd: viewmaster-ideal\nnodes: []\n")
    assert load_scene(tmp_path / "preset.yaml").hmd == HMD.preset("viewmaster-ideal")
    (tmp_path / "none.yaml").write_text("nodes: []\n")
    assert load_scene(tmp_path / "none.yaml").hmd is None


@pytest.mark.parametrize(
    "block,words",
    [
        ("hmd: {ipd: 300}", r"s.yaml:1: hmd 'viewmaster'|s.yaml:1: hmd: ipd"),
        ("hmd: {focal_lenght: 40}", r"s.yaml:1: hmd: unknown key 'focal_lenght' \(did you mean 'focal_length'\?\)"),
        ("hmd: {ipd: -2}", r"s.yaml:1: hmd: ipd must be > 0"),
        ("hmd: {resolution: [640.5, 480]}", r"s.yaml:1: hmd: resolution must be two whole numbers"),
        ("hmd: {preset: rift}", r"s.yaml:1: unknown hmd preset 'rift'"),
        ("hmd: [1, 2]", r"s.yaml:1: scene: hmd must be a mapping"),
    ],
)
def test_bad_hmd_blocks_name_the_file_and_line(tmp_path, block, words):
    from durer.scene.build import load_scene

    path = tmp_path / "s.yaml"
    path.write_text(block + "\nnodes: []\n")
    with pytest.raises(SceneError, match=words):
        load_scene(path)

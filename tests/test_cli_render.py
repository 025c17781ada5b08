"""`durer render` through the real command line: camera control, default lights, flags over a
scene file's settings, line colours, depth shading's range, --texture, both renderers."""

import shutil
import warnings
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from durer.cli import main
from durer.errors import DurerWarning
from durer.geometry.primitives import box, icosphere
from durer.io import save
from durer.math.color import srgb_from_linear

DATA = Path(__file__).resolve().parent / "data"
BUNNY = DATA / "stanford-bunny.obj"
NOTE = "durer: note: the scene has no lights: using the default lights (--no-default-lights keeps it dark)"


def render(capsys, tmp_path, *args, name="out.png"):
    """(exit status, stderr, image (h, w, c) uint8 or None, covered (h, w) bool or None)."""
    out, depth = tmp_path / name, tmp_path / (name + ".depth.npy")
    rc = main(["render", *map(str, args), "-o", str(out), "--depth", str(depth)])
    err = capsys.readouterr().err
    if rc != 0:
        return rc, err, None, None
    return rc, err, np.asarray(Image.open(out)), np.isfinite(np.load(depth))


def extent(covered):
    rows, cols = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    return rows[0], rows[-1], cols[0], cols[-1]


# --- camera -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "view",
    [
        [],
        ["--view", "front"],
        ["--view", "top"],
        ["--view", "iso", "--ortho"],
        ["--azimuth", "120", "--elevation", "-20"],
        ["--view", "left", "--fov", "70"],
    ],
)
def test_the_framed_bunny_fits_in_the_image(capsys, tmp_path, view):
    rc, err, _, covered = render(capsys, tmp_path, BUNNY, "--size", "120x80", *view)
    assert rc == 0, err
    top, bottom, left, right = extent(covered)
    # the whole model in view: nothing touches the border
    assert top > 0 and left > 0 and bottom < 79 and right < 119
    # and framed, not lost in the middle: it spans most of the side that binds
    assert max((bottom - top + 1) / 80, (right - left + 1) / 120) > 0.6


PYRAMID = """OFF
5 6 0
-0.5 -0.5 0
0.5 -0.5 0
0.5 0.5 0
-0.5 0.5 0
0 0 2
3 0 2 1
3 0 3 2
3 0 1 4
3 1 2 4
3 2 3 4
3 3 0 4
"""


def test_up_axis_z_stands_a_z_up_model_upright(capsys, tmp_path):
    path = tmp_path / "pyramid.off"  # base on z = 0, apex at z = 2: a Z-up model
    path.write_text(PYRAMID)
    rc, err, _, upright = render(capsys, tmp_path, path, "--size", "80x80", "--up-axis", "z", "--view", "front")
    assert rc == 0, err
    top, bottom, left, right = extent(upright)
    assert (bottom - top) > 1.6 * (right - left)  # 2 tall, 1 wide
    widths = upright.sum(axis=1)
    assert widths[top + 2] < widths[bottom - 2] / 3  # the apex at the top of the image
    # read as Y-up (the default) the front view looks down on the apex: about as wide as tall
    rc, err, _, lying = render(capsys, tmp_path, path, "--size", "80x80", "--view", "front")
    top, bottom, left, right = extent(lying)
    assert 0.7 < (bottom - top + 1) / (right - left + 1) < 1.3


def _two_spheres(tmp_path):
    near = icosphere(0.5, 3)
    far = icosphere(0.5, 3)
    far_v = far.vertices + (0.0, 0.0, -3.0)
    near_v = near.vertices + (1.2, 0.0, 0.0)
    from durer.geometry.mesh import TriangleMesh

    mesh = TriangleMesh(np.vstack([near_v, far_v]), np.vstack([near.faces, far.faces + len(near_v)]))
    path = tmp_path / "two.obj"
    save(mesh, path)
    return path


def test_ortho_keeps_sizes_where_perspective_does_not(capsys, tmp_path):
    path = _two_spheres(tmp_path)  # equal spheres, one 3 units behind the other
    sizes = {}
    for mode in ([], ["--ortho"]):
        rc, err, _, covered = render(capsys, tmp_path, path, "--size", "120x80", "--view", "front", *mode)
        assert rc == 0, err
        left, right = covered[:, :60].sum(), covered[:, 60:].sum()  # far one left, near one right
        sizes[bool(mode)] = right / left
    assert sizes[True] == pytest.approx(1.0, abs=0.05)
    assert sizes[False] > 1.3


def test_eye_and_target_place_the_camera(capsys, tmp_path):
    path = tmp_path / "ball.obj"
    save(icosphere(1.0, 3), path)
    rc, err, _, centred = render(capsys, tmp_path, path, "--size", "81x61", "--eye", "0,0,6", "--target", "0,0,0")
    assert rc == 0, err
    ys, xs = np.nonzero(centred)
    assert abs(xs.mean() - 40) < 0.5 and abs(ys.mean() - 30) < 0.5
    rc, err, _, aside = render(capsys, tmp_path, path, "--size", "81x61", "--eye", "0,0,6", "--target", "1,0,0")
    assert np.nonzero(aside)[1].mean() < 35  # looking to the right of the ball moves it left
    rc, err, _, _ = render(capsys, tmp_path, path, "--target", "1,0,0")
    assert rc == 1 and "--target needs --eye" in err
    rc, err, _, _ = render(capsys, tmp_path, path, "--eye", "0,0,6", "--view", "top")
    assert rc == 1 and "does not go with" in err


CAMERAS = """camera: {active}
nodes:
  - {{type: transform, translation: [0, 0, 6], children: [{{type: camera, name: front, fov_y_deg: 40}}]}}
  - {{type: transform, translation: [6, 0, 0], axis_angle_deg: [0, 1, 0, 90],
     children: [{{type: camera, name: side, fov_y_deg: 40}}]}}
  - {{type: light, kind: directional, direction: [0, 0, -1]}}
  - {{type: transform, translation: [1, 0, 0], children: [{{type: shape, geometry: {{type: sphere}}}}]}}
"""


def test_camera_picks_one_of_the_files_cameras(capsys, tmp_path):
    for active in ("front", "side"):
        (tmp_path / f"{active}.yaml").write_text(CAMERAS.format(active=active))
    rc, err, chosen, _ = render(capsys, tmp_path, tmp_path / "front.yaml", "--size", "64x48", "--camera", "side")
    assert rc == 0, err
    _, _, side, _ = render(capsys, tmp_path, tmp_path / "side.yaml", "--size", "64x48", name="side.png")
    _, _, front, _ = render(capsys, tmp_path, tmp_path / "front.yaml", "--size", "64x48", name="front.png")
    np.testing.assert_array_equal(chosen, side)
    assert not np.array_equal(chosen, front)
    rc, err, _, _ = render(capsys, tmp_path, tmp_path / "front.yaml", "--camera", "top")
    assert rc == 1 and "'front', 'side'" in err and len(err.strip().splitlines()) == 1


# --- lights -------------------------------------------------------------------------------------
def test_a_lightless_gltf_is_lit_by_default_and_says_so(capsys, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / "box.glb"
    trimesh.creation.box(extents=(1, 1, 1)).export(path)  # exporters write no lights
    rc, err, img, covered = render(capsys, tmp_path, path, "--size", "64x48")
    assert rc == 0, err
    assert NOTE in err.splitlines()
    assert covered.sum() > 200 and img[covered].max() > 100
    with pytest.warns(DurerWarning, match="every covered pixel is black: check the lights and materials"):
        rc, err, img, covered = render(capsys, tmp_path, path, "--size", "64x48", "--no-default-lights")
    assert rc == 0 and NOTE not in err
    assert covered.sum() > 200 and img[covered].max() == 0


def test_a_vrml_headlight_counts_as_a_light(capsys, tmp_path):
    shape = "Shape { appearance Appearance { material Material {} } geometry Box {} }\n"
    lit, dark = tmp_path / "lit.wrl", tmp_path / "dark.wrl"
    lit.write_text("#VRML V2.0 utf8\n" + shape)  # the headlight is on unless NavigationInfo says not
    dark.write_text("#VRML V2.0 utf8\nNavigationInfo { headlight FALSE }\n" + shape)
    rc, err, img, covered = render(capsys, tmp_path, lit, "--size", "48x36")
    assert rc == 0 and NOTE not in err and img[covered].max() > 100
    rc, err, img, covered = render(capsys, tmp_path, dark, "--size", "48x36")
    assert rc == 0 and NOTE in err and img[covered].max() > 100


# --- flags over the file's settings -------------------------------------------------------------
SPHERE = """render: {{width: 64, height: 48, background: [1, 1, 1]{ssaa}}}
nodes:
  - {{type: light, kind: directional, direction: [-1, -1, -1]}}
  - {{type: shape, geometry: {{type: sphere}}}}
"""


def test_flags_override_the_files_render_settings(capsys, tmp_path):
    (tmp_path / "aa.yaml").write_text(SPHERE.format(ssaa=", ssaa: 2"))
    (tmp_path / "plain.yaml").write_text(SPHERE.format(ssaa=""))
    _, _, smooth, _ = render(capsys, tmp_path, tmp_path / "aa.yaml", name="a.png")
    _, _, plain, _ = render(capsys, tmp_path, tmp_path / "plain.yaml", name="p.png")
    rc, err, undone, _ = render(capsys, tmp_path, tmp_path / "aa.yaml", "--ssaa", "1", name="u.png")
    assert rc == 0, err
    assert not np.array_equal(smooth, plain)  # the file's ssaa 2 is applied ...
    np.testing.assert_array_equal(undone, plain)  # ... and --ssaa 1 undoes it
    rc, err, small, _ = render(capsys, tmp_path, tmp_path / "aa.yaml", "--size", "32x24", "--background", "black")
    assert small.shape[:2] == (24, 32) and plain.shape[:2] == (48, 64)
    assert small[0, 0].tolist() == [0, 0, 0] and plain[0, 0].tolist() == [255, 255, 255]


# --- wireframe ----------------------------------------------------------------------------------
@pytest.fixture
def cube(tmp_path):
    path = tmp_path / "cube.obj"
    save(box(1.0), path)
    return path


def test_line_colour_contrasts_with_the_background_and_can_be_chosen(capsys, tmp_path, cube):
    def lines(*extra):
        with warnings.catch_warnings(record=True) as caught:
            rc, err, img, _ = render(capsys, tmp_path, cube, "--size", "64x48", "--wireframe", "only", *extra)
        assert rc == 0, err
        assert not caught, [str(w.message) for w in caught]  # not too dense, and lines are no black render
        return img

    white = lines()  # the default background is black
    drawn = (white != 0).any(axis=2)
    assert drawn.sum() > 50 and np.all(white[drawn] == 255)
    black = lines("--background", "white")
    drawn_b = (black != 255).any(axis=2)
    assert np.array_equal(drawn_b, drawn) and np.all(black[drawn_b] == 0)
    red = lines("--line-color", "#ff0000")
    assert np.array_equal((red != 0).any(axis=2), drawn) and np.all(red[drawn] == (255, 0, 0))


def test_a_wireframe_too_dense_for_the_image_is_warned(capsys, tmp_path):
    with pytest.warns(DurerWarning, match="the wireframe will cover the surface"):
        rc, _, _, _ = render(capsys, tmp_path, BUNNY, "--size", "96x72", "--wireframe", "over")
    assert rc == 0


# --- depth shading ------------------------------------------------------------------------------
def test_depth_shading_spans_the_grey_levels_by_depth(capsys, tmp_path):
    rc, err, img, covered = render(capsys, tmp_path, BUNNY, "--size", "120x80", "--shading", "depth")
    assert rc == 0, err
    grey = img[..., 0].astype(int)
    assert grey[covered].min() <= 2 and grey[covered].max() >= 253
    # independent truth: the metric depth image, nearest white and farthest black, sRGB-encoded
    z = np.load(tmp_path / "out.png.depth.npy")
    lo, hi = z[covered].min(), z[covered].max()
    want = np.rint(srgb_from_linear((hi - z[covered]) / (hi - lo)) * 255)
    assert np.abs(grey[covered] - want).max() <= 2


# --- texture ------------------------------------------------------------------------------------
def test_texture_paints_spot_with_its_image(capsys, tmp_path):
    shutil.copy(DATA / "spot.obj", tmp_path / "spot.obj")  # names no material library
    rc, err, painted, covered = render(
        capsys,
        tmp_path,
        tmp_path / "spot.obj",
        "--size",
        "96x72",
        "--shading",
        "unlit",
        "--texture",
        DATA / "spot_texture.png",
    )
    assert rc == 0, err
    # the same mesh given the image through an MTL file: the same pixels
    for name in ("spot.mtl", "spot_texture.png"):
        shutil.copy(DATA / name, tmp_path / name)
    (tmp_path / "spot_mtl.obj").write_text("mtllib spot.mtl\nusemtl spot\n" + (DATA / "spot.obj").read_text())
    _, _, mtl, _ = render(
        capsys, tmp_path, tmp_path / "spot_mtl.obj", "--size", "96x72", "--shading", "unlit", name="mtl.png"
    )
    np.testing.assert_array_equal(painted, mtl)
    _, _, bare, _ = render(
        capsys, tmp_path, tmp_path / "spot.obj", "--size", "96x72", "--shading", "unlit", name="bare.png"
    )
    assert len(np.unique(bare[covered], axis=0)) <= 2  # untextured: one grey (and edge blends)
    assert len(np.unique(painted[covered], axis=0)) > 50
    rc, err, _, _ = render(capsys, tmp_path, BUNNY, "--texture", DATA / "spot_texture.png")
    assert rc == 1 and "no texture coordinates" in err


# --- both renderers -----------------------------------------------------------------------------
def test_the_ray_tracer_takes_the_camera_and_lights_of_the_command_line(capsys, tmp_path, cube):
    masks = {}
    for renderer in ("raster", "raytrace"):
        rc, err, img, covered = render(
            capsys,
            tmp_path,
            cube,
            "--size",
            "64x48",
            "--view",
            "iso",
            "--ortho",
            "--renderer",
            renderer,
            name=f"{renderer}.png",
        )
        assert rc == 0, err
        assert img[covered].max() > 100
        masks[renderer] = covered
    a, b = masks.values()
    assert (a & b).sum() / (a | b).sum() > 0.95


@pytest.mark.parametrize(
    "renderer, flag",
    [
        ("raytrace", ["--hidden-surface", "painter"]),
        ("raytrace", ["--filter", "tent"]),
        ("raster", ["--adaptive"]),
        ("raster", ["--max-depth", "3"]),
        ("raytrace", ["--shading", "normals"]),
        ("raytrace", ["--cull", "none"]),
        ("raytrace", ["--wireframe", "over"]),
        ("raytrace", ["--transparent"]),
        ("raytrace", ["--line-color", "1,0,0"]),
    ],
)
def test_a_flag_the_renderer_lacks_is_refused_in_one_line(capsys, tmp_path, cube, renderer, flag):
    from durer.render.settings import RasterSettings, RaytraceSettings

    field = {
        "--hidden-surface": "hidden_surface",
        "--filter": "ssaa_filter",
        "--adaptive": "adaptive",
        "--max-depth": "max_depth",
        "--shading": "shading",
        "--cull": "cull",
        "--wireframe": "wireframe",
        "--transparent": "transparent_background",
        "--line-color": "line_color",
    }[flag[0]]
    settings = RaytraceSettings if renderer == "raytrace" else RasterSettings
    rc, err, _, _ = render(capsys, tmp_path, cube, "--size", "32x24", "--renderer", renderer, *flag)
    if field in {f.name for f in fields(settings)}:  # the renderer has it: passed through
        assert rc == 0, err
    else:
        who = "the ray tracer" if renderer == "raytrace" else "the rasterizer"
        assert rc == 1 and len(err.strip().splitlines()) == 1
        assert err.startswith(f"durer: error: {flag[0]}: {who}")

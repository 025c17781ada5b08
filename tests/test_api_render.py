"""durer.render and durer.prepare through the Python API: every kind of input, camera= and
lights= given, each renderer's options, a scene's render settings honoured as `durer render
FILE` honours them, and the scene graph written and read back (save_scene, load_scene)."""

import math
import warnings

import numpy as np
import pytest
from PIL import Image

import durer
from durer.cli import main
from durer.errors import DurerError, DurerWarning, RenderError
from durer.geometry.primitives import box, icosphere
from durer.io import save

W, H = 48, 36


def srgb8(linear):
    """The 8-bit sRGB code of a linear value (IEC 61966-2-1), computed here on its own."""
    c = np.asarray(linear, float)
    s = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    return np.rint(255 * s).astype(int)


@pytest.fixture(scope="module")
def sphere():
    return icosphere(0.5, subdivisions=3)


@pytest.fixture
def camera():
    return durer.Camera.look_at(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov_y_deg=40.0)


def covered(fb):
    return fb.alpha > 0


def quiet_render(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DurerWarning)
        return durer.render(*args, **kwargs)


# --- what render takes ------------------------------------------------------------------------
def test_a_mesh_a_list_and_a_file_give_the_same_pixels(tmp_path, sphere):
    path = tmp_path / "s.ply"
    save(sphere, path)
    one = durer.render(sphere, width=W, height=H)
    listed = durer.render([sphere], width=W, height=H)
    filed = durer.render(path, width=W, height=H)
    assert one.color.shape == (H, W, 3)
    np.testing.assert_array_equal(listed.color, one.color)
    np.testing.assert_allclose(filed.color, one.color, atol=1e-5)  # PLY keeps float32 vertices
    assert covered(one).sum() > 0.1 * W * H  # framed: the sphere fills a good part of the image


def test_a_sphere_seen_by_a_given_camera_covers_its_projected_disc(sphere, camera):
    # a sphere of radius r at distance d subtends a cone of half-angle asin(r / d): on the image
    # its silhouette is a disc of radius tan(asin(r / d)) / tan(fov / 2) half-heights
    size = 96
    fb = durer.render(sphere, camera=camera, width=size, height=size)
    radius_px = 0.5 * size * math.tan(math.asin(0.5 / 3.0)) / math.tan(math.radians(20.0))
    area = covered(fb).sum()
    assert area == pytest.approx(math.pi * radius_px**2, rel=0.04)
    rows, cols = np.nonzero(covered(fb))
    assert rows.mean() == pytest.approx((size - 1) / 2, abs=0.5)  # centred: the camera aims at it
    assert cols.mean() == pytest.approx((size - 1) / 2, abs=0.5)


def test_lights_given_replace_the_default_lights(sphere, camera):
    lit = durer.render(sphere, camera=camera, width=W, height=H)
    flat = durer.render(sphere, camera=camera, width=W, height=H, lights=[durer.AmbientLight(intensity=1.0)])
    on = covered(flat)
    # ambient light alone is the same on every point: one colour over the whole disc
    assert np.ptp(flat.color[on], axis=0).max() < 1e-6
    assert np.ptp(lit.color[covered(lit)], axis=0).max() > 0.1  # the key light shades it
    with pytest.warns(DurerWarning, match="every covered pixel is black"):
        dark = durer.render(sphere, camera=camera, width=W, height=H, lights=[])
    assert dark.color.max() == 0.0 and covered(dark).any()


def test_a_scene_graph_renders_as_its_flat_render_scene(sphere):
    material = durer.Material(color=(0.9, 0.4, 0.2))
    scene = durer.Scene()
    moved = scene.add(durer.Transform(name="ball", translation=(0.2, 0.0, 0.0)))
    moved.add(durer.Shape(sphere, material))
    scene.add(durer.LightNode(durer.DirectionalLight(direction=(-1.0, -1.0, -1.0))))
    scene.add(durer.Transform(translation=(0.0, 0.0, 3.0))).add(durer.CameraNode(fov_y_deg=40.0))
    graph = durer.render(scene, width=W, height=H)

    flat = durer.RenderScene.from_instances(
        [durer.Instance(sphere, material, durer.translate((0.2, 0.0, 0.0)))],
        lights=[durer.DirectionalLight(direction=(-1.0, -1.0, -1.0))],
    )
    _, camera = durer.prepare(scene, width=W, height=H)  # the camera node's, planes fitted
    assert np.allclose(camera.eye, (0.0, 0.0, 3.0)) and camera.fov_y_deg == 40.0
    direct = durer.render(flat, camera=camera, width=W, height=H)
    np.testing.assert_allclose(graph.color, direct.color, atol=2e-6)
    _, cols = np.nonzero(covered(graph))
    assert cols.mean() > (W - 1) / 2 + 2  # moved right, +x on the image


def test_a_render_scene_is_rendered_as_it_is(sphere, camera):
    scene = durer.RenderScene.from_instances([durer.Instance(sphere)], lights=[durer.AmbientLight(intensity=1.0)])
    prepared, cam = durer.prepare(scene, camera=camera, width=W, height=H)
    assert prepared is scene and cam is camera  # nothing added: its lights are its own
    fb = durer.render(scene, camera=camera, width=W, height=H)
    direct = durer.render_raster(scene, camera, durer.RasterSettings(width=W, height=H))
    np.testing.assert_array_equal(fb.color, direct.color)


def test_render_refuses_what_it_cannot_draw():
    with pytest.raises(DurerError, match="cannot render a dict"):
        durer.render({"type": "sphere"})
    with pytest.raises(DurerError, match="renderer must be"):
        durer.render(box(), renderer="pathtrace")


# --- options of each renderer -----------------------------------------------------------------
def test_rasterizer_options(sphere, camera):
    base = durer.render(sphere, camera=camera, width=W, height=H)
    grey = (0.5, 0.5, 0.5)
    fb = durer.render(sphere, camera=camera, width=W, height=H, ssaa=3, background=grey, shading="normals")
    assert fb.color.shape == (H, W, 3)
    np.testing.assert_allclose(fb.color[0, 0], grey)  # a corner: background
    # edges are blended with supersampling, so some pixels are partly covered
    assert ((fb.alpha > 0) & (fb.alpha < 1)).any() and set(np.unique(base.alpha)) <= {0.0, 1.0}
    # normals shading: the centre faces the camera, n = +z, drawn as 0.5 (n + 1)
    np.testing.assert_allclose(fb.color[H // 2, W // 2], (0.5, 0.5, 1.0), atol=0.06)
    # a convex closed mesh, back faces culled: no two drawn faces overlap, so the painter's
    # algorithm (no depth test) draws what the z-buffer draws
    settings = durer.RasterSettings(width=W, height=H, hidden_surface="painter")
    painted = durer.render(sphere, camera=camera, settings=settings)
    np.testing.assert_allclose(painted.color, base.color, atol=1e-6)


def test_ray_tracer_options(sphere, camera):
    fb = durer.render(sphere, camera=camera, renderer="raytrace", width=W, height=H, samples=2)
    assert fb.stats["camera_rays"] == 4 * W * H  # 2 x 2 rays a pixel
    adaptive = durer.render(sphere, camera=camera, renderer="raytrace", width=W, height=H, adaptive=True, max_depth=1)
    refined = adaptive.stats["supersampled_pixels"]
    assert 0 < refined < W * H  # the silhouette's pixels, not the flat background
    assert adaptive.stats["camera_rays"] == W * H + refined * 9  # 3 x 3 more where refined
    settings = durer.RaytraceSettings(width=W, height=H, shadows=False)
    direct = durer.render_raytrace(durer.prepare(sphere, camera=camera, width=W, height=H)[0], camera, settings)
    np.testing.assert_array_equal(
        durer.render(sphere, camera=camera, renderer="raytrace", settings=settings).color, direct.color
    )


@pytest.mark.parametrize(
    "renderer,option,named",
    [
        ("raytrace", {"hidden_surface": "painter"}, "hidden_surface"),
        ("raytrace", {"ssaa": 2}, "ssaa"),
        ("raster", {"adaptive": True}, "adaptive"),
        ("raster", {"max_depth": 3}, "max_depth"),
        ("raster", {"samples": 2}, "samples"),
    ],
)
def test_an_option_the_renderer_lacks_is_refused_naming_it(renderer, option, named):
    with pytest.raises(RenderError, match=named):
        durer.render(box(), renderer=renderer, width=8, height=8, **option)


def test_settings_of_the_other_renderer_are_refused():
    with pytest.raises(DurerError, match="takes RaytraceSettings, got RasterSettings"):
        durer.render(box(), renderer="raytrace", settings=durer.RasterSettings())


# --- prepare ----------------------------------------------------------------------------------
def test_prepare_frames_and_lights_a_mesh():
    mesh = box((1.0, 2.0, 0.5))
    scene, camera = durer.prepare(mesh, width=W, height=H)
    assert isinstance(scene, durer.RenderScene) and scene.n_faces == 12
    kinds = sorted(type(x).__name__ for x in scene.lights)
    assert kinds == ["AmbientLight", "DirectionalLight"]  # the default lights
    lo, hi = mesh.bounds
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    h = np.c_[corners, np.ones(8)] @ camera.clip_from_world(W / H).T
    ndc = h[:, :2] / h[:, 3:]
    assert (h[:, 3] > 0).all() and np.abs(ndc).max() < 1.0  # the whole box in view


def test_prepare_calls_the_camera_and_light_functions():
    mesh = box(1.0)
    seen = {}

    def framing(bounds, aspect):
        seen["bounds"], seen["aspect"] = bounds, aspect
        return durer.Camera.look_at(eye=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0))

    def lights(camera):
        seen["camera"] = camera
        return [durer.PointLight(position=tuple(camera.eye))]

    scene, camera = durer.prepare(mesh, camera=framing, lights=lights, width=W, height=H)
    np.testing.assert_allclose(seen["bounds"], mesh.bounds)
    assert seen["aspect"] == W / H and seen["camera"] is camera
    assert len(scene.lights) == 1 and np.allclose(scene.lights[0].position, (0.0, 0.0, 4.0))
    with pytest.raises(DurerError, match="not a Camera"):
        durer.prepare(mesh, camera=lambda b, a: None)


def test_prepare_uses_a_scene_graphs_camera_and_lights():
    scene = durer.Scene()
    scene.add(durer.Shape(box(1.0)))
    light = scene.add(durer.LightNode(durer.PointLight(position=(0.0, 2.0, 0.0))))
    scene.add(durer.Transform(translation=(0.0, 0.0, 5.0))).add(durer.CameraNode(fov_y_deg=30.0))
    flat, camera = durer.prepare(scene, width=W, height=H)
    assert camera.fov_y_deg == 30.0 and np.allclose(camera.eye, (0.0, 0.0, 5.0))
    assert [type(x).__name__ for x in flat.lights] == ["PointLight"]
    scene.root.remove(light)
    with pytest.warns(DurerWarning, match="no lights"):
        unlit, _ = durer.prepare(scene, width=W, height=H)
    assert len(unlit.lights) == 2  # the default lights, said so


# --- a scene's render settings: the Python API as `durer render FILE` -------------------------
SCENE = """
render: {{width: 40, height: 30, background: [0.25, 0.5, 0.1], ssaa: {ssaa}}}
nodes:
  - {{type: light, kind: directional, direction: [-1, -1, -1]}}
  - {{type: transform, translation: [0, 0, 3], children: [{{type: camera, fov_y_deg: 40}}]}}
  - {{type: transform, scale: 0.6, children: [{{type: shape, geometry: {{type: sphere}}}}]}}
"""


def test_render_settings_are_a_declared_attribute_of_the_scene(tmp_path):
    assert durer.Scene().render_settings == {}
    assert durer.Scene(render_settings={"width": 10}).render_settings == {"width": 10}
    path = tmp_path / "s.yaml"
    path.write_text(SCENE.format(ssaa=2))
    loaded = durer.load_scene(path)
    assert loaded.render_settings == {"width": 40, "height": 30, "background": [0.25, 0.5, 0.1], "ssaa": 2}


def cli_render(tmp_path, path, *flags):
    out = tmp_path / f"cli{len(list(tmp_path.iterdir()))}.png"
    assert main(["render", str(path), "-o", str(out), *flags]) == 0
    return np.asarray(Image.open(out))


@pytest.mark.parametrize("renderer", ["raster", "raytrace"])
@pytest.mark.parametrize(
    "flags,options",
    [
        ([], {}),
        (["--shading", "flat"], {"shading": "flat"}),
        (["--size", "24x20", "--background", "white"], {"width": 24, "height": 20, "background": (1.0, 1.0, 1.0)}),
    ],
)
def test_python_and_command_line_honour_the_files_settings_alike(tmp_path, renderer, flags, options):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE.format(ssaa=2))
    fb = quiet_render(path, renderer=renderer, **options)
    cli = cli_render(tmp_path, path, "--renderer", renderer, *flags)
    np.testing.assert_array_equal(cli, fb.to_uint8())
    w, h = options.get("width", 40), options.get("height", 30)
    assert cli.shape == (h, w, 3)
    background = options.get("background", (0.25, 0.5, 0.1))
    assert cli[0, 0].tolist() == srgb8(background).tolist()  # a corner shows the background
    # the file's ssaa (samples to the ray tracer) was applied: a render without it differs
    once = quiet_render(path, renderer=renderer, **{"samples" if renderer == "raytrace" else "ssaa": 1}, **options)
    assert not np.array_equal(once.to_uint8(), cli)
    on_scene = quiet_render(durer.load_scene(path), renderer=renderer, **options)  # a Scene as well
    np.testing.assert_array_equal(on_scene.to_uint8(), cli)


def test_settings_given_replace_the_files(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE.format(ssaa=2))
    fb = quiet_render(path, settings=durer.RasterSettings(width=16, height=12))
    assert fb.color.shape == (12, 16, 3) and fb.color[0, 0].tolist() == [0.0, 0.0, 0.0]


# --- writing scenes ---------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["copy.yaml", "copy.glb"])
def test_save_scene_writes_what_load_scene_reads(tmp_path, name):
    source = tmp_path / "scene.yaml"
    source.write_text(SCENE.format(ssaa=1))
    scene = durer.load_scene(source)
    written = durer.save_scene(scene, tmp_path / name)
    assert written == tmp_path / name and written.is_file()
    again = durer.load_scene(written)
    assert again.render_settings == scene.render_settings
    np.testing.assert_allclose(quiet_render(again).color, quiet_render(scene).color, atol=2e-3)
    with pytest.raises(DurerError, match="save_scene writes a Scene"):
        durer.save_scene(box(), tmp_path / "mesh.yaml")


def test_the_node_classes_are_the_scene_graphs():
    from durer.scene import node

    for name in ("Group", "Transform", "Switch", "Shape", "MaterialNode", "TextureNode", "LightNode", "CameraNode"):
        assert getattr(durer, name) is getattr(node, name) and name in durer.__all__
    for name in ("render_raytrace", "RaytraceSettings", "save_scene", "LOD", "Node"):
        assert name in durer.__all__ and hasattr(durer, name)


def test_stereo_honours_the_files_settings_as_durer_stereo_does(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE.format(ssaa=2) + "hmd: {preset: viewmaster, resolution: [64, 36]}\n")
    frame = quiet_render_stereo(path, distortion=False)
    out = tmp_path / "sbs.png"
    assert main(["stereo", str(path), "-o", str(out), "--no-distortion"]) == 0
    cli = np.asarray(Image.open(out))
    np.testing.assert_array_equal(cli, frame.to_uint8())
    assert cli.shape[:2] == (36, 64)  # the HMD's resolution, not the file's size
    assert cli[0, 0].tolist() == srgb8((0.25, 0.5, 0.1)).tolist()  # the file's background
    plain = quiet_render_stereo(path, distortion=False, ssaa=1)
    assert not np.array_equal(plain.to_uint8(), cli)  # and its ssaa


def quiet_render_stereo(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DurerWarning)
        return durer.render_stereo(*args, **kwargs)

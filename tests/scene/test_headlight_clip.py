"""The headlight (a light that rides with the camera) and clip planes fitted to the scene."""

import math

import numpy as np
import pytest

import durer
from durer.errors import DurerWarning, SceneError
from durer.scene.build import load_scene, save_scene
from durer.scene.camera import Camera, fit_clip_planes

SCENE = """headlight: {headlight}
camera: cam
nodes:
  - {{type: transform, translation: {eye}, {turn}children: [{{type: camera, name: cam, fov_y_deg: 30}}]}}
  - {{type: shape, geometry: {{type: sphere}}, material: {{color: [1, 1, 1], ka: 0, kd: 1, ks: 0}}}}
"""


def scene_file(tmp_path, headlight="true", eye="[0, 0, 5]", turn=""):
    path = tmp_path / "s.yaml"
    path.write_text(SCENE.format(headlight=headlight, eye=eye, turn=turn))
    return path


@pytest.mark.parametrize("renderer", ["raster", "raytrace"])
def test_headlight_lights_what_the_camera_faces(tmp_path, renderer):
    # Lambert with the light along the view: the sphere's centre pixel faces it (N.L = 1) and
    # the brightness falls as N.L = sqrt(1 - (r / R)^2) towards the silhouette
    fb = durer.render(scene_file(tmp_path), width=65, height=65, renderer=renderer)
    assert fb.color[32, 32] == pytest.approx([1, 1, 1], abs=0.02)
    # seen from the side, the side it faces is lit: the light followed the camera
    side = scene_file(tmp_path, eye="[5, 0, 0]", turn="axis_angle_deg: [0, 1, 0, 90], ")
    fb2 = durer.render(side, width=65, height=65, renderer=renderer)
    assert fb2.color[32, 32] == pytest.approx([1, 1, 1], abs=0.02)
    # off centre: the projected ray of pixel (32, 44) meets the sphere at a known N.L
    cam = load_scene(scene_file(tmp_path)).camera()
    x_ndc = (44.5 / 65) * 2 - 1
    d = np.array([x_ndc * math.tan(math.radians(15)), 0.0, -1.0])
    d /= np.linalg.norm(d)
    o = cam.eye
    t = -o @ d - math.sqrt((o @ d) ** 2 - (o @ o - 1))  # the near root of |o + t d| = 1
    n = o + t * d
    assert fb.color[32, 44, 0] == pytest.approx(max(n @ -cam.forward, 0), abs=0.03)


def test_no_headlight_and_its_colour(tmp_path):
    with pytest.warns(DurerWarning, match="no lights"):  # no light at all: the default lights
        lit = durer.render(scene_file(tmp_path, "false"), width=33, height=33)
    assert lit.color.max() > 0.5
    dark = durer.render(scene_file(tmp_path, "false"), width=33, height=33, lights=[])
    assert dark.color.max() == 0.0  # asked for no light: black
    red = durer.render(scene_file(tmp_path, "{color: [1, 0, 0], intensity: 0.5}"), width=33, height=33)
    assert red.color[16, 16] == pytest.approx([0.5, 0, 0], abs=0.01)


@pytest.mark.parametrize("ext", [".yaml", ".glb", ".gltf"])
def test_headlight_round_trips(tmp_path, ext):
    s = load_scene(scene_file(tmp_path, "{color: [1, 0.5, 0.25], intensity: 2}"))
    save_scene(s, tmp_path / f"back{ext}")
    h = load_scene(tmp_path / f"back{ext}").headlight
    assert h.intensity == 2 and list(h.color) == [1, 0.5, 0.25] and list(h.direction) == [0, 0, -1]


def test_headlight_errors_name_the_line(tmp_path):
    with pytest.raises(SceneError, match=r"s.yaml:1.*unknown key 'power'"):
        load_scene(scene_file(tmp_path, "{power: 2}"))


def test_fit_clip_planes_analytic():
    box = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    view = Camera.look_at((0, 0, 5), (0, 0, 0)).view_from_world
    near, far = fit_clip_planes(view, box)
    pad = 0.02 * 2 * math.sqrt(3)  # 2 % of the diagonal, which is longer than the depth span
    assert (near, far) == pytest.approx((4 - pad, 6 + pad))  # corners at depths 4..6
    inside = Camera.look_at((0, 0, 0.5), (0, 0, 0)).view_from_world
    near, far = fit_clip_planes(inside, box)
    assert far == pytest.approx(1.5 + pad) and near == pytest.approx(far * 1e-3)
    behind = Camera.look_at((0, 0, 5), (0, 0, 10)).view_from_world
    assert fit_clip_planes(behind, box) == (0.1, 100.0)
    near, far = fit_clip_planes(view, box, "orthographic")
    assert (near, far) == pytest.approx((4 - pad, 6 + pad))


def test_camera_without_planes_sees_a_model_in_millimetres(tmp_path):
    # a 200 mm model seen from 1.5 m: the old defaults (far = 100) showed nothing
    path = tmp_path / "mm.yaml"
    path.write_text("""camera: cam
nodes:
  - {type: transform, translation: [0, 0, 1500], children: [{type: camera, name: cam}]}
  - {type: transform, scale: 100, children: [{type: shape, geometry: {type: sphere}}]}
""")
    cam = load_scene(path).camera()
    pad = 0.02 * 200 * math.sqrt(3)
    assert cam.near == pytest.approx(1400 - pad) and cam.far == pytest.approx(1600 + pad)
    fb = durer.render(path, width=64, height=64)
    assert np.isfinite(fb.depth).sum() > 50
    path.write_text(path.read_text().replace("name: cam}", "name: cam, near: 0.1, far: 100}"))
    assert load_scene(path).camera().far == 100  # given planes are kept

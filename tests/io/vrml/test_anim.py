"""VRML ROUTE chains (TimeSensor -> interpolator -> field) as durer animation, and the
NavigationInfo's headlight and clip planes."""

import math
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from durer.errors import DurerWarning
from durer.io.vrml.scene import parse_vrml_scene
from durer.scene.build import build_scene

ANIMATED = """#VRML V2.0 utf8
DEF Clock TimeSensor { cycleInterval 4 loop TRUE }
DEF Mover PositionInterpolator { key [0 0.5 1] keyValue [0 0 0, 2 0 0, 2 4 0] }
DEF Turner OrientationInterpolator { key [0 1] keyValue [0 1 0 0, 0 1 0 3] }
DEF Tint ColorInterpolator { key [0 1] keyValue [1 0 0, 0 0 1] }
DEF Dimmer ScalarInterpolator { key [0 1] keyValue [1 0] }
DEF Rig Transform { children [
  Shape { appearance Appearance { material DEF Paint Material { } }
          geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2] } } ] }
DEF Lamp PointLight { location 0 5 0 }
ROUTE Clock.fraction_changed TO Mover.set_fraction
ROUTE Clock.fraction_changed TO Turner.set_fraction
ROUTE Clock.fraction_changed TO Tint.set_fraction
ROUTE Clock.fraction_changed TO Dimmer.set_fraction
ROUTE Mover.value_changed TO Rig.set_translation
ROUTE Turner.value_changed TO Rig.set_rotation
ROUTE Tint.value_changed TO Paint.set_diffuseColor
ROUTE Dimmer.value_changed TO Lamp.set_intensity
"""


def lin(c):
    """IEC 61966-2-1 sRGB decoding, written out as the independent truth."""
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@pytest.fixture
def scene():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # every ROUTE here is modelled: no warning
        return build_scene(parse_vrml_scene(ANIMATED, "a.wrl"))


def test_interpolators_drive_the_transform(scene):
    rig = scene.find("Rig")
    for t, want in (
        (0.0, [0, 0, 0]),
        (1.0, [1, 0, 0]),
        (2.0, [2, 0, 0]),
        (3.0, [2, 2, 0]),
        (5.0, [1, 0, 0]),
    ):  # the key fractions times cycleInterval 4; loop TRUE repeats
        scene.advance(t)
        np.testing.assert_allclose(rig.translation, want, atol=1e-12)
    scene.advance(2.0)  # halfway through the orientation keys: 1.5 rad about +Y (slerp)
    want = Rotation.from_rotvec([0, 1.5, 0]).as_quat()  # (x, y, z, w)
    got = np.asarray(rig.rotation.array)
    assert np.allclose(np.roll(got, -1), want) or np.allclose(np.roll(got, -1), -want)


def test_colour_and_light_parameters(scene):
    scene.advance(2.0)
    shape = next(n for n in scene.root.traverse() if type(n).__name__ == "Shape")
    # browsers blend the file's display values: halfway is sRGB (0.5, 0, 0.5), decoded
    np.testing.assert_allclose(shape.material.color, lin([0.5, 0, 0.5]), rtol=1e-12)
    scene.advance(0.3)  # between the sampled keys, within 0.002 of the display blend
    np.testing.assert_allclose(shape.material.color, lin([1 - 0.075, 0, 0.075]), atol=0.002)
    lamp = scene.find("Lamp")
    assert lamp.light.intensity == pytest.approx(1 - 0.075)


def test_one_shot_timer_holds_its_last_value():
    text = ANIMATED.replace("loop TRUE", "loop FALSE")
    s = build_scene(parse_vrml_scene(text, "a.wrl"))
    s.advance(9.0)
    np.testing.assert_allclose(s.find("Rig").translation, [2, 4, 0])


def test_unmodelled_routes_warn_by_kind():
    text = ANIMATED + "DEF Touch TouchSensor { }\nROUTE Touch.touchTime TO Clock.set_startTime\n"
    with pytest.warns(DurerWarning, match=r"ROUTE TouchSensor.touchTime -> TimeSensor.startTime x1"):
        parse_vrml_scene(text, "a.wrl")


def test_navigation_info_headlight_and_planes():
    quad = "Shape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } coordIndex [0 1 2] } }\n"
    head = "#VRML V2.0 utf8\nViewpoint { }\n"
    assert parse_vrml_scene(head + quad)["headlight"]["intensity"] == 1.0  # on by default
    off = parse_vrml_scene(head + "NavigationInfo { headlight FALSE }\n" + quad)
    assert "headlight" not in off
    d = parse_vrml_scene(head + "NavigationInfo { avatarSize [0.5 1.6 0.75] visibilityLimit 300 }\n" + quad)
    cam = d["root"]["children"][0]["children"][0]
    assert (cam["near"], cam["far"]) == (0.25, 300.0)  # avatarSize[0] / 2, visibilityLimit
    plain = parse_vrml_scene(head + quad)["root"]["children"][0]["children"][0]
    assert "near" not in plain and "far" not in plain  # fitted to the scene when rendered
    cam = build_scene(parse_vrml_scene(head + quad)).camera()  # default Viewpoint at z = 10
    pad = 0.02 * math.sqrt(2)  # the quad lies at depth 10: 2 % of its diagonal either side
    assert cam.near == pytest.approx(10 - pad) and cam.far == pytest.approx(10 + pad)
    assert math.isclose(cam.fov_y_deg, math.degrees(0.785398))

"""Scene values as plain data and back."""

import json

import numpy as np

from durer.scene.light import SpotLight
from durer.scene.material import Material
from durer.scene.node import Group, MaterialNode, Shape, Transform
from durer.scene.serialize import (
    light_fields,
    light_from_dict,
    material_fields,
    material_from_dict,
    plain,
)


def test_plain_values_are_json_and_read_back_equal():
    m = Material(color=(0.1, 0.2, 0.3), ks=0.5, name="m")
    light = SpotLight(position=(1, 2, 3), direction=(0, -1, 0), name="s")
    d = {
        "m": plain(m),
        "l": plain(light),
        "n": plain(np.float32(0.5)),
        "t": plain(((1, 2), np.int64(3))),
        "a": plain(np.eye(2)),
    }
    back = json.loads(json.dumps(d))  # every value is plain JSON data
    assert material_from_dict(back["m"]) == m
    again = light_from_dict(back["l"])
    assert type(again) is SpotLight and again.name == "s"
    for k in ("position", "direction", "color", "attenuation"):
        np.testing.assert_array_equal(getattr(again, k), getattr(light, k))
    assert back["n"] == 0.5 and back["t"] == [[1, 2], 3] and back["a"] == [[1, 0], [0, 1]]
    big = np.zeros((5, 5))
    assert plain(big) is big  # images and large arrays stay arrays


def test_fields_leave_out_the_defaults_unless_asked():
    m = Material(ks=0.5)
    assert material_fields(m) == {"ks": 0.5}
    assert material_fields(m, defaults=True)["kd"] == Material().kd
    assert light_fields(SpotLight(intensity=2.0)) == {"type": "spot", "intensity": 2.0}


def test_node_to_dict_is_json_for_a_tree_of_plain_nodes():
    root = Group(
        [MaterialNode(Material(name="m")), Transform(translation=(1, 2, 3), children=[Shape("box", name="b")])]
    )
    d = json.loads(json.dumps(root.to_dict()))
    assert d["type"] == "group" and [c["type"] for c in d["children"]] == ["material", "transform"]
    assert d["children"][1]["translation"] == [1, 2, 3]
    assert d["children"][1]["children"][0] == {
        "type": "shape",
        "geometry": "box",
        "material": None,
        "extent": 100.0,
        "name": "b",
    }

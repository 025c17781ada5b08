"""Every example scene through YAML -> GLB -> YAML -> GLB: the same pictures (still and animated),
materials and lights.

glTF stores float32 vertices, so the first GLB is compared with the YAML it came from within a
float32 tolerance; from then on nothing may change: each later file renders to the same bits and
holds the same materials and lights as the one before it.
"""

import warnings
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import durer
from durer.errors import DurerWarning
from durer.scene.build import convert_scene, load_scene, read_description
from durer.scene.flatten import flatten
from durer.scene.material import Material
from durer.scene.node import Shape

EXAMPLES = sorted((Path(__file__).resolve().parents[2] / "examples").glob("*.yaml"))
SIZE = {"width": 96, "height": 72}


def same(a, b) -> bool:
    """Exact equality of nested description values (dicts, lists, numbers, arrays)."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return type(a) is type(b) and a == b


def drawn_materials(scene) -> dict:
    """{material name: every field} of the materials shapes are drawn with."""
    out = {}
    for node in scene.root.traverse():
        if isinstance(node, Shape):
            m = node.material or Material()
            out[m.name] = {f.name: getattr(m, f.name) for f in fields(m)}
    return out


def world_lights(scene) -> list:
    """Every light in world space, as (kind, {field: value}), in the order flatten meets them."""
    rs = flatten(scene, scene.camera(), SIZE["width"], SIZE["height"])
    return sorted(
        ((light.kind, {f.name: getattr(light, f.name) for f in fields(light)}) for light in rs.lights),
        key=lambda kl: (kl[0], str(kl[1].get("name"))),
    )


def description_lights(desc) -> list:
    out = []

    def walk(node):
        if node["type"] == "light":
            out.append(node["light"])
        for c in node.get("children", ()):
            walk(c)

    walk(desc["root"])
    return out


@pytest.fixture(scope="module")
def trips(tmp_path_factory):
    """{example name: (yaml0, glb1, yaml2, glb2) paths}."""
    out = {}
    for example in EXAMPLES:
        folder = tmp_path_factory.mktemp(example.stem)
        glb1, yaml2, glb2 = folder / "first.glb", folder / "again" / "second.yaml", folder / "third.glb"
        yaml2.parent.mkdir()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DurerWarning)  # glTF has no parameter tracks: warned
            convert_scene(example, glb1)
            convert_scene(glb1, yaml2)
            convert_scene(yaml2, glb2)
        out[example.name] = (example, glb1, yaml2, glb2)
    return out


def test_there_are_examples():
    assert {"showcase.yaml", "lod.yaml", "animated.yaml"} <= {p.name for p in EXAMPLES}


@pytest.mark.parametrize("name", [p.name for p in EXAMPLES])
def test_renders_are_exactly_the_same(trips, name):
    yaml0, *files = trips[name]
    colours = [durer.render(p, **SIZE).color for p in (yaml0, *files)]
    assert len(np.unique(colours[1])) > 100  # a picture, not an empty frame
    for other in colours[2:]:
        assert np.array_equal(colours[1], other)
    # the first GLB holds float32 vertices: the picture moves by float32 rounding only
    assert np.abs(colours[0] - colours[1]).max() < 1e-4


@pytest.mark.parametrize("name", [p.name for p in EXAMPLES])
def test_animations_are_exactly_the_same(trips, name):
    """Mid-animation (light intensities included), the files still draw the same picture."""
    colours = []
    for path in trips[name]:
        scene = load_scene(path)
        scene.advance(1.3)
        colours.append(durer.render(scene, **SIZE).color)
    for other in colours[2:]:
        assert np.array_equal(colours[1], other)
    assert np.abs(colours[0] - colours[1]).max() < 1e-4


@pytest.mark.parametrize("name", [p.name for p in EXAMPLES])
def test_materials_are_exactly_the_same(trips, name):
    scenes = [load_scene(p) for p in trips[name]]
    want = drawn_materials(scenes[0])
    assert None not in want and len(want) >= 3
    for s in scenes[1:]:
        assert same(drawn_materials(s), want)
    d1, d3 = read_description(trips[name][1]), read_description(trips[name][3])
    assert same(d1["materials"], d3["materials"])
    for m in d1["materials"].values():  # every durer parameter is in the file, default or not
        assert {f.name for f in fields(Material)} - {"texture", "normal_map"} <= set(m)


@pytest.mark.parametrize("name", [p.name for p in EXAMPLES])
def test_lights_are_exactly_the_same(trips, name):
    scenes = [load_scene(p) for p in trips[name]]
    lights = [world_lights(s) for s in scenes]
    assert lights[0] and [k for k, _ in lights[0]] == [k for k, _ in lights[1]]
    for (_, a), (_, b) in zip(lights[0], lights[1]):  # YAML -> glTF: directions become rotations
        assert a.keys() == b.keys()
        for key in a:
            if key in ("position", "direction"):
                assert np.allclose(a[key], b[key], rtol=0, atol=1e-12), key
            else:
                assert same(a[key], b[key]), key
    for other in lights[2:]:
        assert same(other, lights[1])
    d1, d3 = read_description(trips[name][1]), read_description(trips[name][3])
    assert same(description_lights(d1), description_lights(d3))

"""The built-in showcase is examples/showcase.yaml exactly."""

from pathlib import Path

import numpy as np
from PIL import Image

import durer
from durer.scene.showcase import SHOWCASE_FILE, brick_texture, checker_texture, showcase, showcase_scene

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "showcase.yaml"


def test_the_example_file_renders_the_built_in_showcase_exactly():
    for renderer in ("raster", "raytrace"):
        built_in = durer.render(renderer=renderer, width=120, height=90)
        example = durer.render(EXAMPLE, renderer=renderer, width=120, height=90)
        np.testing.assert_array_equal(built_in.color, example.color)
        np.testing.assert_array_equal(built_in.object_id, example.object_id)
    assert tuple(showcase_scene().render_settings["background"]) == (0.02, 0.02, 0.03)
    np.testing.assert_allclose(built_in.color[0, 0], [0.02, 0.02, 0.03], rtol=1e-6)  # the sky: the background


def test_its_textures_are_the_images_the_functions_make():
    for name, make in (("checker.png", checker_texture), ("bricks.png", brick_texture)):
        for folder in (SHOWCASE_FILE.parent, EXAMPLE.parent):
            np.testing.assert_array_equal(np.asarray(Image.open(folder / "textures" / name)), make())


def test_the_cone_stands_on_the_floor():
    scene, _ = showcase()
    cone = scene.object_names.index("cone")
    ys = scene.positions[np.unique(scene.faces[scene.face_object == cone])][:, 1]
    assert abs(ys.min()) < 1e-12 and abs(ys.max() - 1.2) < 1e-12

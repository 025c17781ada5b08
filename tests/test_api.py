"""The top-level API: save_image writes one channel, computing only that one."""

import numpy as np
import pytest
from PIL import Image

from durer import save_image
from durer.errors import RenderError
from durer.render.framebuffer import Framebuffer


def _lazy_fb(made):
    h, w = 4, 6
    rng = np.random.default_rng(1)

    def maker(name, value):
        return lambda: made.append(name) or value

    color = rng.uniform(0, 1, (h, w, 3)).astype(np.float32)
    depth = rng.uniform(1, 2, (h, w)).astype(np.float32)
    normal = np.zeros((h, w, 3), np.float32)
    normal[..., 2] = 1.0
    return Framebuffer(color, np.ones((h, w), np.float32), size=(h, w),
                       lazy={"depth": maker("depth", depth), "normal": maker("normal", normal)}), color, depth


def test_saving_the_colour_computes_no_other_buffer(tmp_path):
    made = []
    fb, color, _ = _lazy_fb(made)
    save_image(fb, tmp_path / "c.png")
    assert made == []  # depth and normals were never asked for
    png = np.asarray(Image.open(tmp_path / "c.png"))
    np.testing.assert_array_equal(png, fb.to_uint8())


def test_saving_a_lazy_channel_computes_that_one_only(tmp_path):
    made = []
    fb, _, depth = _lazy_fb(made)
    save_image(fb, tmp_path / "d.npy", "depth")
    assert made == ["depth"]
    np.testing.assert_array_equal(np.load(tmp_path / "d.npy"), depth)


def test_a_channel_the_framebuffer_lacks_is_a_clear_error(tmp_path):
    fb = Framebuffer(np.zeros((2, 2, 3), np.float32))
    with pytest.raises(RenderError, match="no object_id buffer"):
        save_image(fb, tmp_path / "ids.png", "object_id")
    assert not (tmp_path / "ids.png").exists()

"""save_image in every format durer writes: what each holds, checked with Pillow and OpenEXR."""

import numpy as np
import pytest
from PIL import Image

import durer
from durer.errors import DurerError
from durer.geometry.primitives import icosphere
from durer.render.framebuffer import Framebuffer
from durer.scene.render_scene import Instance


@pytest.fixture(scope="module")
def fb():
    return durer.render(icosphere(1.0, 2), width=48, height=32)


@pytest.mark.parametrize("ext", [".jpg", ".tif", ".webp", ".bmp"])
def test_pillow_formats_hold_the_srgb_image(fb, tmp_path, ext):
    durer.save_image(fb, tmp_path / f"c{ext}")
    got = np.asarray(Image.open(tmp_path / f"c{ext}").convert("RGB")).astype(int)
    want = fb.to_uint8(True).astype(int)
    tolerance = 0 if ext in (".tif", ".bmp") else 40  # lossless, or JPEG / WebP's own loss
    assert got.shape == want.shape and np.abs(got - want).mean() <= max(tolerance / 8, 0)
    assert np.abs(got - want).max() <= tolerance or ext in (".jpg", ".webp")


def test_exr_holds_linear_float_channels(fb, tmp_path):
    OpenEXR = pytest.importorskip("OpenEXR")
    for channel, name in (("color", "RGB"), ("depth", "Z"), ("normal", "XYZ"), ("object_id", "id")):
        durer.save_image(fb, tmp_path / f"{channel}.exr", channel)
        px = OpenEXR.File(str(tmp_path / f"{channel}.exr")).channels()[name].pixels
        want = getattr(fb, channel) if channel != "object_id" else np.maximum(fb.object_id + 1, 0)
        np.testing.assert_array_equal(px, want)  # linear, exact: no sRGB, no rounding


def test_object_ids_above_255_are_16_bit_never_wrapped(tmp_path):
    h, w = 4, 600
    ids = np.arange(h * w, dtype=np.int32).reshape(h, w) % 1000 - 1  # ids -1 .. 998
    fb = Framebuffer(
        np.zeros((h, w, 3), np.float32), np.ones((h, w), np.float32), size=(h, w), lazy={"object_id": lambda: ids}
    )
    durer.save_image(fb, tmp_path / "ids.png", "object_id")  # bits=8 is the colour default
    img = np.asarray(Image.open(tmp_path / "ids.png"))
    assert img.dtype == np.uint16 and img.max() == 999
    np.testing.assert_array_equal(img, ids + 1)
    big = Framebuffer(
        np.zeros((1, 1, 3), np.float32),
        np.ones((1, 1), np.float32),
        size=(1, 1),
        lazy={"object_id": lambda: np.array([[70000]], np.int32)},
    )
    with pytest.raises(DurerError, match="ids reach 70000, more than a 16-bit PNG holds"):
        durer.save_image(big, tmp_path / "big.png", "object_id")
    with pytest.raises(DurerError, match="object ids need 16 bits or more"):
        durer.save_image(fb, tmp_path / "ids.jpg", "object_id")


def test_formats_durer_does_not_write_are_refused_before_anything_is_written(fb, tmp_path):
    with pytest.raises(DurerError, match=r"x\.gif: images are written as .png, .npy, .jpg"):
        durer.save_image(fb, tmp_path / "x.gif")
    transparent = durer.render(Instance(icosphere(1.0, 1)), width=8, height=8, transparent_background=True)
    with pytest.raises(DurerError, match="JPEG has no alpha channel"):
        durer.save_image(transparent, tmp_path / "t.jpg")
    assert not list(tmp_path.iterdir())

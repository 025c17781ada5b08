"""Images: Pillow decodes what durer writes (and the reverse), row 0 at the top, 16-bit grey."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from durer.errors import DurerError, MeshFormatError
from durer.io import read_image, write_image, write_npy, write_png

RNG = np.random.default_rng(11)


@pytest.mark.parametrize("shape", [(5, 7), (5, 7, 1), (5, 7, 2), (5, 7, 3), (5, 7, 4)])
def test_png_8_bit_round_trip_and_pillow_agrees(tmp_path, shape):
    a = RNG.integers(0, 256, shape, dtype=np.uint8)
    write_png(tmp_path / "a.png", a)
    with Image.open(tmp_path / "a.png") as img:
        assert (
            img.size == (7, 5)
            and img.mode == {1: "L", 2: "LA", 3: "RGB", 4: "RGBA"}[1 if len(shape) == 2 else shape[2]]
        )
        np.testing.assert_array_equal(np.asarray(img).reshape(a.shape), a)
    np.testing.assert_array_equal(read_image(tmp_path / "a.png").reshape(a.shape), a)


def test_png_16_bit_grey(tmp_path):
    depth = RNG.integers(0, 65536, (6, 9), dtype=np.uint16)
    write_png(tmp_path / "d.png", depth)
    with Image.open(tmp_path / "d.png") as img:
        np.testing.assert_array_equal(np.asarray(img).astype(np.uint16), depth)
    back = read_image(tmp_path / "d.png")
    assert back.dtype == np.uint16 and back.shape == (6, 9, 1)
    np.testing.assert_array_equal(back[..., 0], depth)


def test_row_zero_is_the_top(tmp_path):
    a = np.zeros((4, 4, 3), np.uint8)
    a[0] = 255  # top row white
    write_png(tmp_path / "t.png", a)
    with Image.open(tmp_path / "t.png") as img:
        assert img.getpixel((0, 0)) == (255, 255, 255) and img.getpixel((0, 3)) == (0, 0, 0)


def test_palette_and_other_modes_decode_to_rgb(tmp_path):
    Image.new("P", (3, 2), 0).save(tmp_path / "p.png")
    assert read_image(tmp_path / "p.png").shape == (2, 3, 3)
    Image.new("CMYK", (3, 2), (0, 0, 0, 0)).save(tmp_path / "c.jpg")
    c = read_image(tmp_path / "c.jpg")
    assert c.shape == (2, 3, 3) and c.min() > 240  # no ink: white


def test_write_image_by_extension(tmp_path):
    a = RNG.integers(0, 256, (4, 5, 3), dtype=np.uint8)
    write_image(tmp_path / "x.bmp", a)
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "x.bmp")), a)
    f = RNG.random((3, 3)).astype(np.float32)
    write_image(tmp_path / "f.npy", f)
    np.testing.assert_array_equal(np.load(tmp_path / "f.npy"), f)
    write_npy(tmp_path / "g.npy", f)
    np.testing.assert_array_equal(np.load(tmp_path / "g.npy"), f)


@pytest.mark.parametrize(
    "array, words",
    [
        (np.zeros((2, 2), np.float32), "uint8 or uint16"),
        (np.zeros((2, 2, 5), np.uint8), "shape"),
        (np.zeros((0, 2), np.uint8), "empty"),
        (np.zeros((2, 2, 3), np.uint16), "grey images only"),
    ],
)
def test_write_png_refuses(tmp_path, array, words):
    with pytest.raises(DurerError, match=words):
        write_png(tmp_path / "r.png", array)
    assert not list(tmp_path.iterdir())


def test_read_errors(tmp_path):
    with pytest.raises(MeshFormatError, match="no such image"):
        read_image(tmp_path / "none.png")
    (tmp_path / "junk.png").write_bytes(b"\x89PNG\r\n\x1a\nnot really")
    with pytest.raises(MeshFormatError, match="junk.png"):
        read_image(tmp_path / "junk.png")

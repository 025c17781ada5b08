"""MTL materials: every statement read, options skipped, bad lines named."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial
from durer.io.mtl import map_file_name, read_mtl, write_mtl


def test_every_field(tmp_path):
    Image.fromarray(np.full((2, 3, 3), 200, np.uint8)).save(tmp_path / "wood grain.png")
    Image.fromarray(np.full((4, 4), 7, np.uint8)).save(tmp_path / "bump.png")
    (tmp_path / "a.mtl").write_text(
        "# materials\nnewmtl wood\nKa 0.1 0.2 0.3\nKd 0.5\nKs 1 1 1\nKe 0 0 0.5\nNs 96\n"
        "Tr 0.25\nillum 2\nNi 1.5\nmap_Kd -blendu on -o 0.5 0.5 -s 2 2 1 wood grain.png\n"
        "bump -bm 0.3 bump.png\n\nnewmtl glass\nd 0.1\nKd 0 0 1 # blue\n")
    mats = read_mtl(tmp_path / "a.mtl")
    assert list(mats) == ["wood", "glass"]
    w = mats["wood"]
    assert (w.ka, w.kd, w.ks, w.ke, w.ns, w.illum) == (
        (0.1, 0.2, 0.3), (0.5, 0.5, 0.5), (1.0, 1.0, 1.0), (0.0, 0.0, 0.5), 96.0, 2)
    assert w.opacity == pytest.approx(0.75)
    assert w.diffuse_map == str(tmp_path / "wood grain.png") and w.diffuse_image.shape == (2, 3, 3)
    assert w.bump_map == str(tmp_path / "bump.png") and w.bump_image.shape == (4, 4, 1)
    assert mats["glass"].opacity == 0.1 and mats["glass"].kd == (0.0, 0.0, 1.0)


@pytest.mark.parametrize("args, name", [
    (["a.png"], "a.png"), (["-bm", "0.5", "a.png"], "a.png"),
    (["-o", "1", "2", "a.png"], "a.png"), (["-s", "1", "a b.png"], "a b.png"),
    (["-clamp", "on", "-mm", "0", "1", "x.tga"], "x.tga"), (["-bm", "1"], None),
])
def test_map_options_are_skipped(args, name):
    assert map_file_name(args) == name


@pytest.mark.parametrize("text, line", [
    ("newmtl a\nKd 1 x 1\n", 2), ("newmtl a\nNs\n", 2), ("Kd 1 1 1\n", 1),
    ("newmtl a\n\nillum 2.5\n", 3), ("newmtl a\nmap_Kd -bm 2\n", 2),
])
def test_bad_statements_are_named(tmp_path, text, line):
    (tmp_path / "b.mtl").write_text(text)
    with pytest.raises(MeshFormatError) as e:
        read_mtl(tmp_path / "b.mtl")
    assert e.value.line == line and "b.mtl" in str(e.value)


def test_unreadable_texture_warns(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"not a png at all")
    (tmp_path / "c.mtl").write_text("newmtl a\nmap_Kd bad.png\n")
    with pytest.warns(DurerWarning, match="bad.png"):
        mats = read_mtl(tmp_path / "c.mtl")
    assert mats["a"].diffuse_image is None


def test_write_read_round_trip(tmp_path):
    mats = [MeshMaterial(name="a", ka=(0.1, 0.2, 0.3), kd=(0.3, 0.2, 0.1), ks=(0.5, 0.5, 0.5),
                         ke=(0.0, 0.1, 0.0), ns=12.5, opacity=0.3, illum=1)]
    write_mtl(tmp_path / "w.mtl", mats)
    back = read_mtl(tmp_path / "w.mtl")["a"]
    for f in ("ka", "kd", "ks", "ke", "ns", "opacity", "illum"):
        assert getattr(back, f) == getattr(mats[0], f)

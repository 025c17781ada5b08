"""MTL materials: every statement read, options skipped, bad lines named."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from PIL import Image

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial
from durer.io import read_obj
from durer.io.mtl import map_file_name, read_mtl, write_mtl


def test_every_field(tmp_path):
    Image.fromarray(np.full((2, 3, 3), 200, np.uint8)).save(tmp_path / "wood grain.png")
    Image.fromarray(np.full((4, 4), 7, np.uint8)).save(tmp_path / "bump.png")
    (tmp_path / "a.mtl").write_text(
        "# materials\nnewmtl wood\nKa 0.1 0.2 0.3\nKd 0.5\nKs 1 1 1\nKe 0 0 0.5\nNs 96\n"
        "Tr 0.25\nillum 2\nNi 1.5\nmap_Kd -blendu on -o 0.5 0.5 -s 2 2 1 wood grain.png\n"
        "bump -bm 0.3 bump.png\n\nnewmtl glass\nd 0.1\nKd 0 0 1 # blue\n"
    )
    mats = read_mtl(tmp_path / "a.mtl")
    assert list(mats) == ["wood", "glass"]
    w = mats["wood"]
    assert (w.ka, w.kd, w.ks, w.ke, w.ns, w.illum) == (
        (0.1, 0.2, 0.3),
        (0.5, 0.5, 0.5),
        (1.0, 1.0, 1.0),
        (0.0, 0.0, 0.5),
        96.0,
        2,
    )
    assert w.opacity == pytest.approx(0.75)
    assert w.diffuse_map == str(tmp_path / "wood grain.png") and w.diffuse_image.shape == (2, 3, 3)
    assert w.bump_map == str(tmp_path / "bump.png") and w.bump_image.shape == (4, 4, 1)
    assert mats["glass"].opacity == 0.1 and mats["glass"].kd == (0.0, 0.0, 1.0)


@pytest.mark.parametrize(
    "args, name",
    [
        (["a.png"], "a.png"),
        (["-bm", "0.5", "a.png"], "a.png"),
        (["-o", "1", "2", "a.png"], "a.png"),
        (["-s", "1", "a b.png"], "a b.png"),
        (["-clamp", "on", "-mm", "0", "1", "x.tga"], "x.tga"),
        (["-bm", "1"], None),
    ],
)
def test_map_options_are_skipped(args, name):
    assert map_file_name(args) == name


@pytest.mark.parametrize(
    "text, line",
    [
        ("newmtl a\nKd 1 x 1\n", 2),
        ("newmtl a\nNs\n", 2),
        ("Kd 1 1 1\n", 1),
        ("newmtl a\n\nillum 2.5\n", 3),
        ("newmtl a\nmap_Kd -bm 2\n", 2),
    ],
)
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
    mats = [
        MeshMaterial(
            name="a",
            ka=(0.1, 0.2, 0.3),
            kd=(0.3, 0.2, 0.1),
            ks=(0.5, 0.5, 0.5),
            ke=(0.0, 0.1, 0.0),
            ns=12.5,
            opacity=0.3,
            illum=1,
        )
    ]
    write_mtl(tmp_path / "w.mtl", mats)
    back = read_mtl(tmp_path / "w.mtl")["a"]
    for f in ("ka", "kd", "ks", "ke", "ns", "opacity", "illum"):
        assert getattr(back, f) == getattr(mats[0], f)


# --- Tr and d as exporters write them ---------------------------------------------------------


@pytest.mark.parametrize(
    "lines, opacity, words",
    [
        ("d 0.4\n", 0.4, None),
        ("Tr 0.25\n", 0.75, None),  # Tr alone: 1 - opacity
        ("Tr 0\n", 1.0, None),
        ("d 0.4\nTr 0.6\n", 0.4, None),  # both, and they agree
        ("Tr 1\n", 1.0, "'Tr 1' alone read as opaque"),  # opacity 0 would hide it: Tr as opacity
        ("d 1\nTr 1\n", 1.0, "'Tr' is not 1 - 'd'; d is used"),  # d wins
        ("Tr 0.3\nd 0.9\n", 0.9, "'Tr' is not 1 - 'd'; d is used"),  # whatever the order
    ],
)
def test_d_wins_over_tr_and_tr_1_alone_is_opaque(tmp_path, lines, opacity, words):
    (tmp_path / "t.mtl").write_text("newmtl a\n" + lines + "newmtl b\nKd 1 1 1\n")
    with warnings.catch_warnings(record=True) as record:
        warnings.simplefilter("always")
        mats = read_mtl(tmp_path / "t.mtl")
    assert mats["a"].opacity == pytest.approx(opacity) and mats["b"].opacity == 1.0
    got = [str(w.message) for w in record if issubclass(w.category, DurerWarning)]
    if words is None:
        assert got == []
    else:
        assert len(got) == 1 and words in got[0] and "t.mtl:" in got[0]


def test_ambiguous_tr_warns_once_with_a_count(tmp_path):
    (tmp_path / "m.mtl").write_text("".join(f"newmtl m{i}\nTr 1\n" for i in range(5)))
    with pytest.warns(DurerWarning, match=r"m.mtl:2: 'Tr 1' .* \(5 materials\)") as record:
        mats = read_mtl(tmp_path / "m.mtl")
    assert len(record) == 1 and all(m.opacity == 1.0 for m in mats.values())


def test_latin1_material_names_warn_and_match_the_obj(tmp_path):
    (tmp_path / "l.mtl").write_bytes(b"# mat\xe9riaux\nnewmtl rouge fonc\xe9\nKd 0.5 0 0\n")
    (tmp_path / "l.obj").write_bytes(b"mtllib l.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl rouge fonc\xe9\nf 1 2 3\n")
    with pytest.warns(DurerWarning) as record:
        m = read_obj(tmp_path / "l.obj")
    assert sorted(str(w.message).split(": ", 1)[0].rsplit("/", 1)[-1] for w in record) == ["l.mtl:1", "l.obj:5"]
    assert all("text that is not UTF-8 read as Latin-1" in str(w.message) for w in record)
    assert m.materials[0].name == "rouge fonc\u00e9" and m.materials[0].kd == (0.5, 0.0, 0.0)


# --- Ns: the Phong exponent, and Ns 0 ---------------------------------------------------------


def test_ns_0_means_no_highlight(tmp_path):
    (tmp_path / "n.mtl").write_text(
        "newmtl zero\nKs 1 1 1\nNs 0\nnewmtl none\nKs 1 1 1\nnewmtl shiny\nKs 1 1 1\nNs 100\n"
    )
    mats = read_mtl(tmp_path / "n.mtl")
    assert mats["zero"].ks == (0.0, 0.0, 0.0) and mats["none"].ks == (0.0, 0.0, 0.0)
    assert mats["shiny"].ks == (1.0, 1.0, 1.0) and mats["shiny"].ns == 100.0


def white_fraction(tmp_path, ns) -> float:
    """Share of the sphere's pixels that are pure white, the sphere's MTL having Ks 1, Ns ns."""
    from durer import render
    from durer.geometry.primitives import uv_sphere
    from durer.io import save

    save(uv_sphere(1.0, 24, 12), tmp_path / "s.obj")
    text = (tmp_path / "s.obj").read_text()
    (tmp_path / "s.obj").write_text("mtllib s.mtl\nusemtl m\n" + text)
    (tmp_path / "s.mtl").write_text(f"newmtl m\nKd 0.5 0.5 0.5\nKs 1 1 1\nNs {ns}\n")
    fb = render(str(tmp_path / "s.obj"), width=64, height=64)
    img, covered = fb.to_uint8(True)[..., :3], fb.alpha > 0.5
    assert covered.sum() > 500  # the sphere fills a good part of the frame
    return float(np.count_nonzero((img.min(axis=2) >= 250) & covered) / covered.sum())


def test_a_sphere_with_ns_0_and_ks_1_is_not_flooded_white(tmp_path):
    assert white_fraction(tmp_path, 0) == 0.0  # no highlight at all (exponent 1: a quarter)
    assert 0.0 < white_fraction(tmp_path, 100) < 0.02  # a real exponent: a small highlight


def test_latin1_0x85_is_no_line_break(tmp_path):
    # 0x85 is an ellipsis in Windows-1252 and U+0085 (a line break to str.splitlines) in Latin-1
    (tmp_path / "e.mtl").write_bytes(b"newmtl a\x85\nKd 1 0 0\nKs 1 x 1\n")
    with pytest.warns(DurerWarning, match="e.mtl:1:"), pytest.raises(MeshFormatError) as e:
        read_mtl(tmp_path / "e.mtl")
    assert e.value.line == 3

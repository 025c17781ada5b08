"""load / save: the format comes from the content first, the extension second."""

from __future__ import annotations

import numpy as np
import pytest

from durer.errors import MeshFormatError
from durer.io import detect_format, load, save
from tests.io.conftest import cube, soup

FORMATS = {"obj": ".obj", "off": ".off", "stl": ".stl", "ply": ".ply", "vrml": ".wrl"}


@pytest.mark.parametrize(
    "fmt, options",
    [
        ("obj", {}),
        ("off", {}),
        ("stl", {}),
        ("stl", {"ascii": True}),
        ("ply", {}),
        ("ply", {"ascii": True}),
        ("vrml", {}),
    ],
)
def test_content_wins_over_a_wrong_or_missing_extension(tmp_path, fmt, options):
    good = tmp_path / f"c{FORMATS[fmt]}"
    save(cube(), good, **options)
    for name in ("mislabelled.obj" if fmt != "obj" else "mislabelled.ply", "noext"):
        other = tmp_path / name
        other.write_bytes(good.read_bytes())
        assert detect_format(other) == fmt
        np.testing.assert_allclose(soup(load(other)), soup(cube()))


def test_binary_stl_whose_header_says_solid(tmp_path):
    save(cube(), tmp_path / "c.stl")
    data = bytearray((tmp_path / "c.stl").read_bytes())
    data[:5] = b"solid"
    (tmp_path / "s.bin").write_bytes(bytes(data))
    assert detect_format(tmp_path / "s.bin") == "stl"
    assert load(tmp_path / "s.bin").n_faces == 12


def test_off_without_keyword_needs_its_extension(tmp_path):
    (tmp_path / "k.off").write_text("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    assert load(tmp_path / "k.off").n_faces == 1


def test_explicit_format(tmp_path):
    save(cube(), tmp_path / "c.data", format="ply")
    assert load(tmp_path / "c.data", format="PLY").n_faces == 12


@pytest.mark.parametrize("content", [b"hello, world\n", b"\x00\x01\x02" * 10, b""])
def test_not_a_mesh(tmp_path, content):
    (tmp_path / "x.txt").write_bytes(content)
    with pytest.raises(MeshFormatError) as e:
        load(tmp_path / "x.txt")
    assert "x.txt" in str(e.value)


def test_missing_and_folder(tmp_path):
    with pytest.raises(MeshFormatError, match="no such file"):
        load(tmp_path / "missing.obj")
    with pytest.raises(MeshFormatError, match="folder"):
        load(tmp_path)


def test_save_needs_a_known_format(tmp_path):
    with pytest.raises(MeshFormatError, match="extension '.xyz'"):
        save(cube(), tmp_path / "c.xyz")
    with pytest.raises(MeshFormatError, match="unknown mesh format 'fbx'"):
        save(cube(), tmp_path / "c.obj", format="fbx")


@pytest.mark.parametrize("ext", [".stl", ".ply", ".obj", ".off", ".wrl"])
def test_values_a_file_cannot_hold_are_refused_on_write(tmp_path, ext):
    import numpy as np

    from durer.errors import MeshFormatError
    from durer.geometry.mesh import TriangleMesh
    from durer.io import save

    huge = TriangleMesh(np.array([[0, 0, 0], [1e300, 0, 0], [0, 1, 0]], float), [[0, 1, 2]])
    nan = TriangleMesh(np.array([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], float), [[0, 1, 2]])
    with pytest.raises(MeshFormatError, match="vertex 1 is not finite"):
        save(nan, tmp_path / f"n{ext}")
    if ext in (".stl", ".ply"):  # float32 files: 1e300 would be written as inf
        with pytest.raises(MeshFormatError, match="beyond the float32 range"):
            save(huge, tmp_path / f"h{ext}")
    else:
        save(huge, tmp_path / f"h{ext}")  # text formats hold it exactly
    assert not list(tmp_path.glob("n*")) and not list(tmp_path.glob(f"h{ext}" if ext in (".stl", ".ply") else "none"))

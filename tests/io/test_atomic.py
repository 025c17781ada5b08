"""Atomic writes: an interrupted write leaves the old file as it was and no temporary file."""

from __future__ import annotations

import os

import numpy as np
import pytest

from durer.io import atomic, atomic_write, save, write_npy, write_png
from tests.io.conftest import cube, grouped_cube


def test_success_replaces_and_keeps_permissions(tmp_path):
    p = tmp_path / "f.txt"
    p.write_text("old")
    os.chmod(p, 0o640)
    with atomic_write(p, "w") as f:
        f.write("new")
    assert p.read_text() == "new" and (os.stat(p).st_mode & 0o777) == 0o640
    assert os.listdir(tmp_path) == ["f.txt"]


def test_exception_inside_the_block(tmp_path):
    p = tmp_path / "f.bin"
    p.write_bytes(b"old")
    with pytest.raises(RuntimeError):
        with atomic_write(p) as f:
            f.write(b"half of the new")
            raise RuntimeError("disk on fire")
    assert p.read_bytes() == b"old" and os.listdir(tmp_path) == ["f.bin"]


def test_new_file_not_created_on_failure(tmp_path):
    with pytest.raises(ValueError):
        with atomic_write(tmp_path / "n.txt", "w") as f:
            f.write("x")
            raise ValueError
    assert os.listdir(tmp_path) == []


WRITERS = {
    "obj": lambda p: save(grouped_cube(), p.with_suffix(".obj")),
    "off": lambda p: save(cube(), p.with_suffix(".off")),
    "stl": lambda p: save(cube(), p.with_suffix(".stl")),
    "stl-ascii": lambda p: save(cube(), p.with_suffix(".stl"), ascii=True),
    "ply": lambda p: save(cube(), p.with_suffix(".ply")),
    "wrl": lambda p: save(cube(), p.with_suffix(".wrl")),
    "png": lambda p: write_png(p.with_suffix(".png"), np.zeros((2, 2, 3), np.uint8)),
    "npy": lambda p: write_npy(p.with_suffix(".npy"), np.zeros(3)),
}


@pytest.mark.parametrize("kind", list(WRITERS))
@pytest.mark.parametrize("fail", ["fsync", "replace"])
def test_every_writer_is_atomic(tmp_path, monkeypatch, kind, fail):
    ext = "." + kind.split("-")[0]
    target = (tmp_path / "out").with_suffix(ext)
    target.write_bytes(b"previous contents")
    before = set(os.listdir(tmp_path))

    def boom(*args, **kwargs):
        raise OSError("interrupted")

    monkeypatch.setattr(atomic.os, fail, boom)  # after the data went to the temporary file
    with pytest.raises(OSError, match="interrupted"):
        WRITERS[kind](tmp_path / "out")
    monkeypatch.undo()
    assert target.read_bytes() == b"previous contents"
    left = set(os.listdir(tmp_path)) - before
    assert not [n for n in left if n.endswith(".tmp")]


def test_a_missing_folder_is_named_with_the_path_asked_for(tmp_path):
    from durer.io.atomic import write_bytes_atomic

    target = tmp_path / "no" / "such" / "out.png"
    with pytest.raises(OSError) as info:
        write_bytes_atomic(target, b"x")
    assert info.value.filename == str(target)  # not the hidden temporary file
    assert "does not exist" in info.value.strerror and str(tmp_path / "no" / "such") in info.value.strerror
    assert not (tmp_path / "no").exists()

"""The durer command, in-process (main) and once as a real process (no traceback on errors)."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from durer.cli import main
from durer.geometry.primitives import box
from durer.io import load, save


@pytest.fixture
def cube_obj(tmp_path):
    path = tmp_path / "cube.obj"
    save(box((2.0, 2.0, 2.0)), path)
    return path


def test_info_prints_topology_and_measures(cube_obj, capsys):
    assert main(["info", str(cube_obj)]) == 0
    out = capsys.readouterr().out
    assert "euler characteristic  2" in out
    assert "genus                 0" in out
    assert "closed                yes" in out
    assert "volume                8" in out and "surface area          24" in out


def test_convert_between_formats(cube_obj, tmp_path, capsys):
    dst = tmp_path / "cube.ply"
    assert main(["convert", str(cube_obj), str(dst)]) == 0
    a, b = load(cube_obj), load(dst)
    assert b.n_faces == a.n_faces
    assert b.volume == pytest.approx(a.volume, rel=1e-6)


def test_render_a_mesh_with_depth(cube_obj, tmp_path):
    out, depth = tmp_path / "cube.png", tmp_path / "cube_depth.npy"
    assert main(["render", str(cube_obj), "-o", str(out), "--size", "64x48", "--depth", str(depth)]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (48, 64, 3) and img.max() > 0
    d = np.load(depth)
    assert d.shape == (48, 64) and np.isfinite(d).any() and np.isinf(d).any()


def test_user_errors_are_one_line_and_non_zero(tmp_path, capsys):
    bad = tmp_path / "bad.obj"
    bad.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    assert main(["info", str(bad)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("durer: error: ") and "bad.obj:4" in err and err.count("\n") == 1
    assert main(["info", str(tmp_path / "missing.obj")]) == 1
    assert main(["render", str(bad), "-o", str(tmp_path / "x.jpg")]) == 1
    with pytest.raises(SystemExit) as e:
        main(["render", "--size", "big"])
    assert e.value.code == 2


def test_the_installed_command_prints_no_traceback(tmp_path):
    bad = tmp_path / "empty.stl"
    bad.write_bytes(b"")
    r = subprocess.run([sys.executable, "-m", "durer", "info", str(bad)], capture_output=True, text=True)
    assert r.returncode == 1
    assert "Traceback" not in r.stderr and r.stderr.startswith("durer: error: ")

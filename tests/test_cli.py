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


# --- durer stereo ---------------------------------------------------------------------------
@pytest.fixture
def small_hmd(tmp_path):
    path = tmp_path / "hmd.yaml"
    path.write_text("preset: viewmaster\nresolution: [320, 180]\n")
    return path


def test_stereo_writes_the_side_by_side_image_and_the_lens_preview(cube_obj, small_hmd, tmp_path, capsys):
    out, preview = tmp_path / "sbs.png", tmp_path / "seen.png"
    assert main(["stereo", str(cube_obj), "-o", str(out), "--hmd", str(small_hmd), "--border", "#808080",
                 "--preview-lens", str(preview)]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (180, 320, 3)
    assert (img[0, 0] == 128).all() and (img[0, -1] == 128).all()  # the corners lie outside the lenses
    assert img[90, 80:100].max() > 128 and img[90, 240:260].max() > 128  # the cube in each half
    assert np.asarray(Image.open(preview)).shape == (180, 320, 3)
    assert "pre-distorted" in capsys.readouterr().out


def test_stereo_options_change_the_picture(cube_obj, small_hmd, tmp_path):
    def run(*extra):
        out = tmp_path / "x.png"
        assert main(["stereo", str(cube_obj), "-o", str(out), "--hmd", str(small_hmd), *extra]) == 0
        return np.asarray(Image.open(out)).astype(int)

    base = run()
    for extra in (["--no-distortion"], ["--ipd", "64"], ["--k1", "0.2"], ["--toe-in"], ["--method", "vertex"],
                  ["--renderer", "raytrace"], ["--eye-buffer-scale", "1.6"], ["--no-chromatic"]):
        assert run(*extra).shape == base.shape
    assert np.abs(run("--no-distortion") - base).max() > 50
    assert np.abs(run("--method", "vertex") - base).mean() < 1.0  # the other correction, the same picture
    ana = run("--anaglyph")
    assert ana.shape == (180, 160, 3) and ana[..., 0].max() > 0
    assert run("--free-viewing", "cross").shape == (180, 320, 3)


@pytest.mark.parametrize("args,words", [
    (["--k1", "-3"], "non-monotonic"),
    (["--ipd", "200"], "ipd (200 mm) must be less than the screen width"),
    (["-o", "x.exr"], "must be a .png or .npy"),
    (["--anaglyph", "--preview-lens", "p.png"], "does not go with --anaglyph"),
    (["--anaglyph", "--free-viewing", "cross"], "choose one"),
    (["--hmd", "oculus"], "unknown hmd 'oculus'"),
    (["--eye-buffer-scale", "9"], "between 1 and 4"),
    (["--no-distortion", "--method", "vertex"], "--method: no lens correction with --no-distortion"),
    (["--anaglyph", "--border", "#ff0000", "--no-chromatic"], "--no-chromatic, --border: no lens correction"),
    (["--mesh-size", "20"], "give method='vertex'"),
])
def test_stereo_refuses_bad_options_in_one_line(cube_obj, tmp_path, capsys, args, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["stereo", str(cube_obj), *args]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("durer: error: ") and words in err[0]
    assert not list(tmp_path.glob("*.png")) and not list(tmp_path.glob("*.exr"))  # nothing written


def test_stereo_hmd_file_errors_name_the_file_and_field(cube_obj, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("preset: viewmaster\nlens_to_screen: 50\n")
    assert main(["stereo", str(cube_obj), "-o", str(tmp_path / "x.png"), "--hmd", str(bad)]) == 1
    err = capsys.readouterr().err
    assert "lens_to_screen (50 mm) must be less than the focal length" in err and "virtual image" in err


def test_animate_stereo_frames_have_the_hmds_resolution(tmp_path):
    scene = tmp_path / "a.yaml"
    scene.write_text(
        "hmd: {preset: viewmaster, resolution: [96, 54]}\n"
        "nodes:\n"
        "  - {type: light, kind: directional, direction: [0, 0, -1]}\n"
        "  - {type: transform, name: ball, translation: [0, 0, -3],\n"
        "     children: [{type: shape, geometry: sphere, material: {color: [1, 1, 1]}}]}\n"
        "  - {type: transform, children: [{type: camera, name: cam, near: 0.05, far: 50}]}\n"
        "animations:\n"
        "  - tracks: [{target: ball, property: translation, times: [0, 1],\n"
        "              values: [[-0.5, 0, -3], [0.5, 0, -3]]}]\n")
    out = tmp_path / "frames" / "f_%02d.png"
    out.parent.mkdir()
    assert main(["animate", str(scene), "--stereo", "--frames", "2", "--fps", "1", "-o", str(out),
                 "--no-progress"]) == 0
    a, b = (np.asarray(Image.open(tmp_path / "frames" / f"f_{i:02d}.png")) for i in (0, 1))
    assert a.shape == (54, 96, 3) and np.abs(a.astype(int) - b).max() > 0  # the ball moved
    assert main(["animate", str(scene), "--stereo", "--size", "64x48", "-o", str(out)]) == 1

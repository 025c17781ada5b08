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
    r = subprocess.run([sys.executable, "-m", "durer", "info", str(bad)], capture_output=True, text=True, check=False)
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
    assert (
        main(
            [
                "stereo",
                str(cube_obj),
                "-o",
                str(out),
                "--hmd",
                str(small_hmd),
                "--border",
                "#808080",
                "--preview-lens",
                str(preview),
            ]
        )
        == 0
    )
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
    for extra in (
        ["--no-distortion"],
        ["--ipd", "64"],
        ["--k1", "0.2"],
        ["--toe-in"],
        ["--method", "vertex"],
        ["--renderer", "raytrace"],
        ["--eye-buffer-scale", "1.6"],
        ["--no-chromatic"],
    ):
        assert run(*extra).shape == base.shape
    assert np.abs(run("--no-distortion") - base).max() > 50
    assert np.abs(run("--method", "vertex") - base).mean() < 1.0  # the other correction, the same picture
    ana = run("--anaglyph")
    assert ana.shape == (180, 160, 3) and ana[..., 0].max() > 0
    assert run("--free-viewing", "cross").shape == (180, 320, 3)


@pytest.mark.parametrize(
    "args,words",
    [
        (["--k1", "-3"], "non-monotonic"),
        (["--ipd", "200"], "ipd (200 mm) must be less than the screen width"),
        (["-o", "x.gif"], "images are written as .png, .npy"),
        (["--anaglyph", "--preview-lens", "p.png"], "does not go with --anaglyph"),
        (["--anaglyph", "--free-viewing", "cross"], "choose one"),
        (["--hmd", "oculus"], "unknown hmd 'oculus'"),
        (["--eye-buffer-scale", "9"], "between 1 and 4"),
        (["--no-distortion", "--method", "vertex"], "--method: no lens correction with --no-distortion"),
        (["--anaglyph", "--border", "#ff0000", "--no-chromatic"], "--no-chromatic, --border: no lens correction"),
        (["--mesh-size", "20"], "give method='vertex'"),
    ],
)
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
        "              values: [[-0.5, 0, -3], [0.5, 0, -3]]}]\n"
    )
    out = tmp_path / "frames" / "f_%02d.png"
    out.parent.mkdir()
    assert (
        main(["animate", str(scene), "--stereo", "--frames", "2", "--fps", "1", "-o", str(out), "--no-progress"]) == 0
    )
    a, b = (np.asarray(Image.open(tmp_path / "frames" / f"f_{i:02d}.png")) for i in (0, 1))
    assert a.shape == (54, 96, 3) and np.abs(a.astype(int) - b).max() > 0  # the ball moved
    assert main(["animate", str(scene), "--stereo", "--size", "64x48", "-o", str(out)]) == 1


# --- durer info: the printed counts add up --------------------------------------------------
def _info_numbers(out: str) -> dict:
    """The leading integer of each row of `durer info`'s output, by row name."""
    rows = {}
    for line in out.splitlines():
        key, _, value = line.partition("  ")
        first = (value.split() or [""])[0]
        if first.lstrip("-").isdigit():
            rows[key.strip()] = int(first)
    return rows


def test_info_counts_add_up_on_a_cube_split_per_side(cube_obj, capsys):
    assert main(["info", str(cube_obj)]) == 0  # box(): 24 vertices, 4 per side for flat normals
    out = capsys.readouterr().out
    n = _info_numbers(out)
    assert (n["vertices"], n["welded vertices"], n["edges"], n["faces"]) == (24, 8, 18, 12)
    assert n["welded vertices"] - n["edges"] + n["faces"] == n["euler characteristic"] == 2
    assert "welded" in out.split("euler characteristic")[1].splitlines()[0]
    assert "(welded)" in out.split("genus")[1].splitlines()[0]


def test_info_counts_add_up_on_spot_through_the_installed_command():
    from tests.io.conftest import DATA

    path = DATA / "spot.obj"  # UV seams split its vertices; a closed genus-0 surface
    r = subprocess.run([sys.executable, "-m", "durer", "info", str(path)], check=False, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    n = _info_numbers(r.stdout)
    v = np.array([line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")], float)
    assert n["vertices"] == load(path).n_vertices > len(v)  # split where the UVs differ
    assert n["welded vertices"] == len(np.unique(v, axis=0))  # the file's distinct positions
    assert n["welded vertices"] - n["edges"] + n["faces"] == n["euler characteristic"] == 2 - 2 * n["genus"]
    assert n["genus"] == 0


def test_info_on_a_vrml_scene_counts_its_primitives(tmp_path, capsys):
    path = tmp_path / "p.wrl"
    path.write_text(
        "#VRML V2.0 utf8\nDirectionalLight { }\n"
        "Transform { translation 3 0 0 children Shape { geometry Box { size 2 2 2 } } }\n"
        "Shape { geometry Sphere { } }\nShape { geometry Cone { } }\n"
        "Shape { geometry Cylinder { } }\n"
        "Shape { geometry ElevationGrid { xDimension 2 zDimension 2 height [0 0 0 0] } }\n"
    )
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "file geometry  5 (Box 1, Cone 1, Cylinder 1, ElevationGrid 1, Sphere 1)" in out
    assert "lights         2 (DirectionalLight 1, headlight 1)" in out
    mesh = out.split("as one mesh")[1]
    n = _info_numbers(mesh)
    box_faces, grid_faces = 12, 2  # the tessellated round solids make up the rest
    assert n["faces"] > box_faces + grid_faces + 3 * 48
    assert "[-1, -1, -1] .. [4, 1, 1]" in mesh  # the box moved to x = 3 is in the merged mesh


def test_info_on_a_yaml_scene(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text(
        "nodes:\n  - {type: light, kind: point, position: [0, 2, 0]}\n"
        "  - {type: transform, translation: [0, 0, -2], children: [{type: shape, geometry: sphere}]}\n"
    )
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "shapes        1 (sphere 1)" in out and "lights        1 (PointLight 1)" in out
    assert "cameras       0 (framed automatically)" in out
    assert "bounding box  [-1, -1, -3] .. [1, 1, -1]" in out

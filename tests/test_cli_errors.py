"""The command line's own messages: one-line usage errors, and the compile notice."""

import io
import subprocess
import sys

import pytest
from numba import njit

from durer.cli import _CompileNotice, main


@pytest.mark.parametrize(
    "args, words",
    [
        (
            ["render", "--size", "12"],
            "argument --size: size must look like 800x600, got '12' (see durer render --help)",
        ),
        (["rendr"], "invalid choice: 'rendr'"),
        (["animate"], "the following arguments are required"),
    ],
)
def test_usage_errors_are_one_line(args, words, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("durer: error: ") and words in err


def test_the_compile_notice_appears_when_a_kernel_compiles_and_only_then():
    stream = io.StringIO()

    @njit  # a new function: numba must compile it here
    def twice(x):
        return 2 * x

    with _CompileNotice(stream):
        assert twice(21) == 42
    assert stream.getvalue() == "durer: compiling kernels (first run only)...\n"
    again = io.StringIO()
    with _CompileNotice(again):
        assert twice(4) == 8  # compiled already: nothing to say
    assert again.getvalue() == ""


def test_the_installed_command_says_nothing_more_once_compiled(tmp_path):
    from tests.io.conftest import DATA

    run = [
        sys.executable,
        "-m",
        "durer",
        "render",
        str(DATA / "suzanne.obj"),
        "-o",
        str(tmp_path / "s.png"),
        "--size",
        "32x24",
    ]
    subprocess.run(run, check=True, capture_output=True)  # compiles, or finds the kernels cached
    r = subprocess.run(run, check=True, capture_output=True, text=True)
    assert "compiling" not in r.stderr


def _mesh(tmp_path):
    from durer.geometry.primitives import icosphere
    from durer.io import save

    save(icosphere(1.0, 1), tmp_path / "ball.obj")
    return str(tmp_path / "ball.obj")


def test_outputs_are_checked_before_rendering_and_none_is_left_half_written(tmp_path, capsys):
    mesh = _mesh(tmp_path)
    out = tmp_path / "a.png"
    assert main(["render", mesh, "-o", str(out), "--depth", str(tmp_path / "d.exr2")]) == 1
    assert "d.exr2: images are written as" in capsys.readouterr().err and not out.exists()
    assert main(["render", mesh, "-o", str(out), "--depth", str(tmp_path / "no" / "d.png")]) == 1
    assert "the folder" in capsys.readouterr().err and not out.exists()
    (tmp_path / "n.png").mkdir()  # a folder where the normals should go: their write fails
    assert main(["render", mesh, "-o", str(out), "--normals", str(tmp_path / "n.png"), "--size", "16x12"]) == 1
    capsys.readouterr()
    assert not out.exists()  # the colour image written first was removed again
    deep = tmp_path / "new" / "deeper" / "a.jpg"
    assert (
        main(["render", mesh, "-o", str(deep), "--depth", str(deep.with_name("d.exr")), "--mkdir", "--size", "16x12"])
        == 0
    )
    assert deep.is_file() and deep.with_name("d.exr").is_file()


def test_stereo_outputs_follow_the_same_rule(tmp_path, capsys):
    mesh = _mesh(tmp_path)
    assert main(["stereo", mesh, "-o", str(tmp_path / "no" / "s.png")]) == 1
    assert "(--mkdir creates it)" in capsys.readouterr().err
    assert not (tmp_path / "no").exists()


def test_huge_coordinates_are_refused_in_one_line_on_every_path(tmp_path, capsys):
    big = tmp_path / "big.obj"
    big.write_text("v 0 0 0\nv 1e300 0 0\nv 0 1e300 0\nf 1 2 3\n")
    scene = tmp_path / "s.yaml"
    scene.write_text("nodes:\n  - {type: shape, geometry: {type: mesh, file: big.obj}}\n")
    for args in (
        ["render", str(big), "-o", str(tmp_path / "a.png")],
        ["render", str(scene), "-o", str(tmp_path / "b.png")],
        ["convert", str(big), str(tmp_path / "c.stl")],
        ["convert", str(big), str(tmp_path / "c.glb")],
    ):
        assert main(args) == 1, args
        err = capsys.readouterr().err
        assert "overflow" not in err and "error:" in err and "1e+300" in err, err
    assert not [p for p in tmp_path.iterdir() if p.suffix in (".png", ".stl", ".glb")]


def test_a_mesh_converts_to_a_scene_file(tmp_path, capsys):
    from tests.io.conftest import DATA

    assert main(["convert", str(DATA / "spot.obj"), str(tmp_path / "spot.glb")]) == 0
    assert main(["info", str(tmp_path / "spot.glb")]) == 0
    out = capsys.readouterr().out
    assert "shapes        1 (mesh 1)" in out and "faces                 5856" in out

"""`durer animate` through the real command line, where a user meets it: resume only while the
scene, its files and the options are unchanged; scenes without a camera framed as `durer render`
frames them; cameras by name; output paths checked before anything is written."""

import numpy as np
import pytest
from PIL import Image

from durer.cli import main

SCENE = """\
nodes:
  - {type: light, kind: ambient, intensity: 0.3}
  - {type: light, kind: directional, direction: [0, -0.5, -1]}
  - type: transform
    name: ball
    children:
      - {type: shape, geometry: sphere, material: {color: COLOUR TEXTURE}}
animations:
  - tracks: [{target: ball, property: translation, times: [0, 1], values: [[-3, 0, 0], [3, 1, 0]]}]
"""


def _write(path, colour="[1, 0, 0]", texture=""):
    path.write_text(SCENE.replace("COLOUR", colour).replace("TEXTURE", texture))
    return path


def _run(capsys, *args):
    """(exit code, stdout, stderr) of ``durer animate ...``."""
    code = main(["animate", *map(str, args), "--no-progress"])
    out = capsys.readouterr()
    return code, out.out, out.err


def _frame(path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def _mean_of_drawn(a) -> np.ndarray:
    """Mean colour of the pixels that are not background (black)."""
    drawn = a.sum(axis=2) > 0
    assert drawn.sum() > 20
    return a[drawn].mean(axis=0)


def test_help_shows_the_frame_pattern_as_typed(capsys):
    with pytest.raises(SystemExit):
        main(["animate", "--help"])
    out = capsys.readouterr().out
    assert "frames/%04d.png" in out and "%%" not in out and "--mkdir" in out and "--camera" in out


def test_a_changed_colour_renders_every_frame_again_and_nothing_changed_reuses(tmp_path, capsys):
    scene = _write(tmp_path / "s.yaml")
    out = tmp_path / "frames" / "%02d.png"
    assert _run(capsys, scene, "--frames", 3, "--fps", 2, "--size", "48x36", "-o", out, "--mkdir")[0] == 0
    red = _mean_of_drawn(_frame(tmp_path / "frames" / "00.png"))
    assert red[0] > 3 * max(red[1], red[2])
    before = (tmp_path / "frames" / "02.png").read_bytes()
    code, stdout, stderr = _run(capsys, scene, "--frames", 3, "--fps", 2, "--size", "48x36", "-o", out)
    assert code == 0 and "0 rendered, 3 reused" in stdout and stderr == ""
    assert (tmp_path / "frames" / "02.png").read_bytes() == before
    _write(scene, colour="[0, 0, 1]")
    code, stdout, stderr = _run(capsys, scene, "--frames", 3, "--fps", 2, "--size", "48x36", "-o", out)
    assert code == 0 and "3 rendered, 0 reused" in stdout
    assert "the scene (s.yaml) changed since the frames were made: rendering all 3 again" in stderr
    blue = _mean_of_drawn(_frame(tmp_path / "frames" / "00.png"))
    assert blue[2] > 3 * max(blue[0], blue[1])
    code, stdout, stderr = _run(capsys, scene, "--frames", 3, "--fps", 4, "--size", "48x36", "-o", out)
    assert "3 rendered" in stdout and "the options (fps) changed" in stderr


def test_a_changed_texture_renders_every_frame_again(tmp_path, capsys):
    Image.fromarray(np.full((4, 4, 3), (255, 0, 0), np.uint8)).save(tmp_path / "skin.png")
    scene = _write(tmp_path / "s.yaml", colour="[1, 1, 1]", texture=", texture: skin.png")
    out = tmp_path / "f"
    assert _run(capsys, scene, "--frames", 2, "--size", "40x30", "-o", out)[0] == 0
    assert _run(capsys, scene, "--frames", 2, "--size", "40x30", "-o", out)[1].count("2 reused") == 1
    Image.fromarray(np.full((4, 4, 3), (0, 255, 0), np.uint8)).save(tmp_path / "skin.png")
    code, stdout, stderr = _run(capsys, scene, "--frames", 2, "--size", "40x30", "-o", out)
    assert code == 0 and "2 rendered" in stdout and "skin.png" in stderr
    green = _mean_of_drawn(_frame(out / "0000.png"))
    assert green[1] > 3 * max(green[0], green[2])


def test_a_scene_without_a_camera_is_framed_as_durer_render_frames_it(tmp_path, capsys):
    still = tmp_path / "still.yaml"
    still.write_text(SCENE.replace("COLOUR TEXTURE", "[1, 0.5, 0]").split("animations:")[0])
    assert main(["render", str(still), "--size", "64x48", "-o", str(tmp_path / "r.png")]) == 0
    code, _, stderr = _run(capsys, still, "--frames", 1, "--size", "64x48", "-o", tmp_path / "a")
    assert code == 0, stderr
    np.testing.assert_array_equal(_frame(tmp_path / "a" / "0000.png"), _frame(tmp_path / "r.png"))
    moving = _write(tmp_path / "s.yaml")  # framed once for the whole path: the ball in every frame
    assert _run(capsys, moving, "--frames", 5, "--fps", 4, "--size", "64x48", "-o", tmp_path / "m")[0] == 0
    centres = []
    for i in range(5):
        a = _frame(tmp_path / "m" / f"{i:04d}.png")
        drawn = a.sum(axis=2) > 0
        assert not drawn[:, [0, -1]].any() and not drawn[[0, -1], :].any()  # inside the frame
        centres.append(np.nonzero(drawn)[1].mean())
    assert np.all(np.diff(centres) > 5)  # and moving left to right across it


CAMERAS = """\
nodes:
  - {type: light, kind: ambient, intensity: 1}
  - {type: transform, name: red box, translation: [-10, 0, 0],
     children: [{type: shape, geometry: box, material: {color: [1, 0, 0]}}]}
  - {type: transform, name: blue box, translation: [10, 0, 0],
     children: [{type: shape, geometry: box, material: {color: [0, 0, 1]}}]}
  - {type: transform, translation: [-10, 0, 6], children: [{type: camera, name: left}]}
  - {type: transform, translation: [10, 0, 6], children: [{type: camera, name: right}]}
"""


def test_camera_picks_one_of_the_files_cameras(tmp_path, capsys):
    scene = tmp_path / "two.yaml"
    scene.write_text(CAMERAS)
    assert _run(capsys, scene, "--frames", 1, "--size", "32x24", "-o", tmp_path / "d")[0] == 0
    assert _run(capsys, scene, "--frames", 1, "--size", "32x24", "-o", tmp_path / "r", "--camera", "right")[0] == 0
    left, right = (_mean_of_drawn(_frame(tmp_path / d / "0000.png")) for d in ("d", "r"))
    assert left[0] > 3 * left[2] and right[2] > 3 * right[0]  # the first camera, then the one asked for
    code, stdout, stderr = _run(capsys, scene, "--frames", 1, "-o", tmp_path / "x.gif", "--camera", "top")
    assert code == 1 and stdout == "" and stderr.count("\n") == 1
    assert stderr.startswith("durer: error: ") and "no camera named 'top'" in stderr
    assert "'left', 'right'" in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "r", "two.yaml"]


def test_bad_patterns_and_missing_folders_fail_with_one_line_and_create_nothing(tmp_path, capsys):
    scene = _write(tmp_path / "s.yaml")
    (tmp_path / "frames").mkdir()
    for out, says in (
        (tmp_path / "frames" / "%d_%d.png", "exactly one integer field"),
        (tmp_path / "frames" / "%s.png", "exactly one integer field"),
        (tmp_path / "missing" / "x.gif", f"the folder {tmp_path / 'missing'} does not exist"),
        (tmp_path / "missing" / "%03d.png", f"the folder {tmp_path / 'missing'} does not exist"),
    ):
        code, stdout, stderr = _run(capsys, scene, "--frames", 2, "-o", out)
        assert code == 1 and stdout == "" and stderr.count("\n") == 1, stderr
        assert stderr.startswith("durer: error: ") and says in stderr and "Traceback" not in stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "s.yaml"]
    assert list((tmp_path / "frames").iterdir()) == []
    out = tmp_path / "missing" / "deeper" / "x.gif"
    assert _run(capsys, scene, "--frames", 2, "--size", "32x24", "-o", out, "--mkdir")[0] == 0
    assert sorted(p.name for p in out.parent.iterdir()) == ["x.gif"]  # its frames cleaned up
    with Image.open(out) as im:
        assert im.n_frames == 2


def test_a_failed_run_leaves_no_frame_folder_behind(tmp_path, capsys):
    empty = tmp_path / "empty.yaml"
    empty.write_text("nodes:\n  - {type: light, kind: ambient}\n")
    for out in (tmp_path / "x.gif", tmp_path / "frames", tmp_path / "f_%02d.png"):
        code, _, stderr = _run(capsys, empty, "--frames", 2, "-o", out)
        assert code == 1 and "nothing to render" in stderr and stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty.yaml"]

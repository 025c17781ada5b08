"""durer.precompile: the commands it runs at install time are real commands of the CLI, on files
that load, so what it compiles is what those commands load later."""

import pytest

import durer
from durer import precompile
from durer.cli import _parser


@pytest.mark.parametrize("group", list(precompile.GROUPS))
def test_every_command_is_one_the_cli_accepts(group, tmp_path):
    names = dict(precompile._inputs(str(tmp_path)), tmp=str(tmp_path))
    for command in precompile.GROUPS[group]:
        args = [a.format(**names) for a in command]
        parsed = _parser().parse_args(args)
        assert parsed.command == args[0]


def test_the_inputs_load_as_the_meshes_they_stand_for(tmp_path):
    names = precompile._inputs(str(tmp_path))
    smooth, textured = durer.load(names["mesh"]), durer.load(names["textured"])
    assert len(smooth.faces) == 2 * 24 * (12 - 1)  # a uv sphere: two pole fans and quad halves
    assert textured.uvs is not None and len(textured.uvs) > 0
    from PIL import Image

    assert Image.open(names["bricks"]).size[0] > 0


def test_every_mode_the_cli_offers_is_compiled(tmp_path):
    """Each --shading and --wireframe choice of `durer render` is among the commands."""
    flat = [a for c in precompile.GROUPS["raster"] for a in c]
    from durer.render.settings import WIREFRAMES
    from durer.scene.material import SHADINGS

    given = {flat[i + 1] for i, a in enumerate(flat) if a == "--shading"}
    assert set(SHADINGS) - {"phong"} <= given  # phong: the default, in the plain commands
    wires = {flat[i + 1] for i, a in enumerate(flat) if a == "--wireframe"}
    assert {"over", "only", "hidden-line"} <= wires <= set(WIREFRAMES)


def test_an_unknown_group_is_refused(capsys):
    with pytest.raises(SystemExit) as stop:
        precompile.main(["nonsense"])
    assert stop.value.code == 2
    assert "unknown group" in capsys.readouterr().err

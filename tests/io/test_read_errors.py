"""Every reader reports a file it cannot open the same way: the path first, then why."""

import errno
import os

import pytest

from durer.errors import MeshFormatError, SceneError
from durer.io import load, read_obj, read_off, read_ply, read_stl, read_vrml
from durer.io.gltf import read_gltf
from durer.io.scene_file import read_scene_yaml
from durer.io.vrml import read_vrml_scene

# reader, extension, error class, the word for the file in "no such ..." / "cannot read the ..."
READERS = [
    (load, ".obj", MeshFormatError, "file"),
    (read_obj, ".obj", MeshFormatError, "file"),
    (read_off, ".off", MeshFormatError, "file"),
    (read_stl, ".stl", MeshFormatError, "file"),
    (read_ply, ".ply", MeshFormatError, "file"),
    (read_vrml, ".wrl", MeshFormatError, "file"),
    (read_vrml_scene, ".wrl", MeshFormatError, "file"),
    (read_scene_yaml, ".yaml", SceneError, "scene file"),
    (read_gltf, ".glb", SceneError, "glTF file"),
]
IDS = [f"{r.__name__}{ext}" for r, ext, _, _ in READERS]


@pytest.mark.parametrize("reader,ext,error,kind", READERS, ids=IDS)
def test_a_missing_file(tmp_path, reader, ext, error, kind):
    path = tmp_path / f"missing{ext}"
    with pytest.raises(error) as e:
        reader(path)
    assert str(e.value) == f"{path}: no such {kind}"


@pytest.mark.parametrize("reader,ext,error,kind", READERS, ids=IDS)
def test_a_folder(tmp_path, reader, ext, error, kind):
    path = tmp_path / f"folder{ext}"
    path.mkdir()
    with pytest.raises(error) as e:
        reader(path)
    assert str(e.value) == f"{path}: is a folder, not a file"


@pytest.mark.parametrize("reader,ext,error,kind", READERS, ids=IDS)
def test_an_unreadable_path_names_the_reason(tmp_path, reader, ext, error, kind):
    (tmp_path / "plain").write_bytes(b"")
    path = tmp_path / "plain" / f"inside{ext}"  # a file where a folder should be: ENOTDIR
    with pytest.raises(error) as e:
        reader(path)
    assert str(e.value) == f"{path}: cannot read the {kind} ({os.strerror(errno.ENOTDIR)})"


def test_bytes_that_are_not_utf8_name_their_line(tmp_path):
    yaml_path = tmp_path / "s.yaml"
    yaml_path.write_bytes(b"name: x\nnodes: []\n# caf\xe9\n")
    with pytest.raises(SceneError) as e:
        read_scene_yaml(yaml_path)
    assert str(e.value) == f"{yaml_path}:3: byte 0xe9 is not UTF-8 text"
    wrl_path = tmp_path / "s.wrl"
    wrl_path.write_bytes(b"#VRML V2.0 utf8\n\nShape {}  # \xff\n")
    with pytest.raises(MeshFormatError) as e:
        read_vrml_scene(wrl_path)
    assert e.value.line == 3 and str(e.value) == f"{wrl_path}:3: byte 0xff is not UTF-8 text"

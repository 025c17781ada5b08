"""durer.io: files <-> plain data. Two kinds of reader, kept apart:

- mesh readers give a :class:`~durer.geometry.mesh.TriangleMesh` (``load(path)`` picks one by
  content, then extension; ``save(mesh, path)`` the writer by extension): ``obj`` and
  ``obj_write`` (with ``mtl``), ``off``, ``stl``, ``ply/``, and ``vrml/`` (``read_vrml``, a
  VRML file merged into one mesh); ``registry`` is the table of these formats.
- scene readers give the plain scene description (documented in :mod:`durer.io.scene_file`),
  which durer.scene.build turns into a scene graph: ``scene_file/`` (durer's YAML files),
  ``gltf/`` (glTF 2.0, read and written), ``vrml/`` (``read_vrml_scene``, import only).

Beside them: ``image`` (textures in, renders out), ``atomic`` (every writer replaces its file
atomically), and the private helpers ``_text`` (reading files, numbers in bulk), ``_corners``
and ``_polygon`` that the mesh readers share. Every reader raises
:class:`durer.errors.MeshFormatError` (a ValueError; :class:`durer.errors.SceneError` for YAML
and glTF scenes) naming the file and the line or byte offset of bad input; a missing material
library or texture is a DurerWarning.
"""

from durer.io._text import resolve as referenced_path
from durer.io.atomic import atomic_write, write_bytes_atomic, write_text_atomic
from durer.io.image import read_image, write_image, write_npy, write_png
from durer.io.mtl import read_mtl, write_mtl
from durer.io.obj import read_obj
from durer.io.obj_write import write_obj
from durer.io.off import read_off, write_off
from durer.io.ply import read_ply, write_ply
from durer.io.registry import FORMATS, detect_format, load, save
from durer.io.stl import read_stl, write_stl
from durer.io.vrml import VrmlDocument, VrmlNode, parse_vrml, read_vrml, write_vrml

__all__ = [
    "load",
    "save",
    "detect_format",
    "FORMATS",
    "referenced_path",
    "read_obj",
    "write_obj",
    "read_mtl",
    "write_mtl",
    "read_off",
    "write_off",
    "read_stl",
    "write_stl",
    "read_ply",
    "write_ply",
    "read_vrml",
    "write_vrml",
    "parse_vrml",
    "VrmlNode",
    "VrmlDocument",
    "read_image",
    "write_png",
    "write_npy",
    "write_image",
    "atomic_write",
    "write_bytes_atomic",
    "write_text_atomic",
]

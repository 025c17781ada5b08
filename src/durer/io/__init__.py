"""durer.io: files <-> plain data. Mesh formats (OBJ + MTL, OFF, STL, PLY, VRML 2.0), images,
atomic writes.

``load(path)`` picks the reader by content, then extension; ``save(mesh, path)`` the writer by
extension. Every writer replaces its file atomically. Every reader raises
:class:`durer.errors.MeshFormatError` (a ValueError) naming the file and the line or byte
offset of bad input; a missing material library or texture is a DurerWarning.
"""

from durer.io.atomic import atomic_write, write_bytes_atomic, write_text_atomic
from durer.io.image import read_image, write_image, write_npy, write_png
from durer.io.mtl import read_mtl, write_mtl
from durer.io.obj import read_obj
from durer.io.obj_write import write_obj
from durer.io.off import read_off, write_off
from durer.io.ply import read_ply
from durer.io.ply_write import write_ply
from durer.io.registry import FORMATS, detect_format, load, save
from durer.io.stl import read_stl, write_stl
from durer.io.vrml import read_vrml
from durer.io.vrml_parse import VrmlDocument, VrmlNode, parse_vrml
from durer.io.vrml_write import write_vrml

__all__ = [
    "load", "save", "detect_format", "FORMATS",
    "read_obj", "write_obj", "read_mtl", "write_mtl", "read_off", "write_off",
    "read_stl", "write_stl", "read_ply", "write_ply", "read_vrml", "write_vrml",
    "parse_vrml", "VrmlNode", "VrmlDocument",
    "read_image", "write_png", "write_npy", "write_image",
    "atomic_write", "write_bytes_atomic", "write_text_atomic",
]

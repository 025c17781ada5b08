"""VRML 2.0 (VRML97): files -> one TriangleMesh or a plain scene description; a mesh -> a file.

| module | what |
|---|---|
| lex | tokens; bracketed number lists handed to numpy in one piece |
| node | ``VrmlNode``, ``VrmlDocument``: the generic node tree |
| parse | ``parse_vrml``, ``load_vrml``: the grammar, DEF/USE, ROUTEs |
| proto | PROTO and EXTERNPROTO declarations and their expansion |
| document | the files a document draws on: plain or gzip, Inline, EXTERNPROTO |
| faces | IndexedFaceSet decoding, colours and transforms |
| geometry | Box, Cone, Cylinder, Sphere, ElevationGrid, Extrusion as meshes; creaseAngle normals |
| shapes | a geometry node -> arrays: face sets, generated meshes, point and line sets |
| anim | ROUTEd interpolators -> tracks |
| scene | ``read_vrml_scene``: the one walk over the nodes -> description |
| mesh | ``read_vrml``: that scene merged in world space into one mesh |
| write | ``write_vrml``: a TriangleMesh, one Shape per face group |
"""

from durer.io.vrml.mesh import read_vrml
from durer.io.vrml.parse import VrmlDocument, VrmlNode, load_vrml, parse_vrml
from durer.io.vrml.scene import parse_vrml_scene, read_vrml_scene
from durer.io.vrml.write import write_vrml

__all__ = [
    "VrmlDocument",
    "VrmlNode",
    "load_vrml",
    "parse_vrml",
    "parse_vrml_scene",
    "read_vrml",
    "read_vrml_scene",
    "write_vrml",
]

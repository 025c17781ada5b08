"""durer's YAML scene files and the plain scene description every scene reader gives.

| module | what |
|---|---|
| file | ``read_scene_yaml``, ``parse_scene_yaml``, ``write_scene_yaml``, ``dump_scene_yaml`` |
| schema | a parsed YAML document -> the description, every key checked |
| check | the value checkers of the schema and ``scene_error`` (file and line in messages) |
| tracks | animation tracks: keys checked, Euler keys as quaternions |
| geometry | the geometry a description names as meshes: mesh files, data, primitives |
| assets | meshes and images held as data written as files beside a scene, references rebased |

The plain description (the same for YAML, glTF and VRML files; :mod:`durer.scene.build` turns
it into nodes) is a dict::

    {"type": "scene", "name": str, "_source": path, "_line": 1,
     "root": {"type": "group", "children": [node, ...]},
     "materials": {name: material}, "meshes": {name: geometry},
     "active_camera": name, "animations": [animation], "render": {width, height, ...}}

A node is ``{"type": ..., "name": ..., "_line": n, parameters..., "children": [...]}`` with the
parameters of the scene-graph class of that type (durer.scene.node); transforms hold
``translation``, ``rotation`` (a unit quaternion w, x, y, z), ``scale``, ``center`` or
``matrix``; a light node holds ``"light": {"type": kind, fields...}``; a shape holds
``geometry`` (a dict with a type: sphere, plane, box, mesh with a ``file`` or with ``data``, a
TriangleMesh, or a primitive) or ``mesh`` (a name in ``meshes``), and ``material`` (a name in
``materials`` or the fields of a durer Material, textures as file names or image arrays).
A track is ``{"target": node name or id, "property": ..., "times", "values", ...}``. Keys that
start with ``_`` (``_source``, ``_line``, and ``_where`` naming a glTF object) and ``id`` (what
glTF tracks target) are bookkeeping, not parameters.
"""

from durer.io.scene_file.file import (
    dump_scene_yaml,
    parse_scene_yaml,
    read_scene_yaml,
    write_scene_yaml,
)

__all__ = ["dump_scene_yaml", "parse_scene_yaml", "read_scene_yaml", "write_scene_yaml"]

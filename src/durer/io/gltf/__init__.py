"""glTF 2.0 scenes: .gltf (JSON) and .glb (binary) files <-> durer's plain scene description.

Read with :func:`read_gltf`, written with :func:`write_gltf`. The description is the one YAML
scene files give (durer.io.scene_file); durer.scene.build turns it into a scene graph. The
format is parsed with the standard library's JSON reader and numpy (no glTF package), so that
every error can name where it is: ``scene.gltf: meshes[2].primitives[0]: accessor 7 out of
range (5 accessors)``. What is read and written, and how glTF's physically based materials map
onto durer's Phong model, is in :mod:`durer.io.gltf.read`, :mod:`durer.io.gltf.material`,
:mod:`durer.io.gltf.mesh`, :mod:`durer.io.gltf.anim`, :mod:`durer.io.gltf.write` (with
:mod:`durer.io.gltf.resources`), and in docs/scene-format.md.

| module | what |
|---|---|
| file | ``read_gltf``, ``parse_gltf``, ``write_gltf``: the JSON and GLB containers |
| data | ``GltfFile``: the parsed JSON, its buffers and accessors; ``BufferBuilder`` for writing |
| read | glTF document -> description: nodes, cameras, lights, materials, meshes |
| mesh | primitives <-> TriangleMesh (fans and strips triangulated) |
| material | metallic-roughness PBR <-> durer's Phong material, images |
| anim | animations <-> tracks (LINEAR, STEP, CUBICSPLINE) |
| write | description -> glTF document |
| resources | the materials, images and meshes of a document being written, each once |
"""

from durer.io.gltf.file import parse_gltf, read_gltf, write_gltf

__all__ = ["parse_gltf", "read_gltf", "write_gltf"]

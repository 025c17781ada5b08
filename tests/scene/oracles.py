"""A slow, obviously right RenderScene builder: one placement at a time, one vertex at a time.

It shares nothing with durer.scene.assemble but the tessellation of the analytic shapes
(durer.geometry.shapes, the definition of what stands for them) and Material.from_mesh_material
(the definition of a file material's durer material), so that comparing flatten or
RenderScene.from_instances with it tests their assembly.
"""

import numpy as np

from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet
from durer.geometry.shapes import tessellate
from durer.scene.material import Material
from durer.scene.render_scene import ShapeInstance

SHAPE_IDS = {"sphere": 0, "plane": 1, "box": 2}  # the kernels' SHAPE_SPHERE, SHAPE_PLANE, SHAPE_BOX


def _transform_point(m, p):
    h = m @ np.array([p[0], p[1], p[2], 1.0])  # homogeneous point, w stays 1 for an affine m
    return h[:3]


def _transform_normal(m, n):
    v = np.linalg.inv(m[:3, :3]).T @ np.asarray(n, np.float64)  # normals map by the inverse transpose
    length = np.sqrt(v @ v)
    return v / length if length > 0 else np.zeros(3)


class _Table:
    """Materials by identity, in first-use order."""

    def __init__(self):
        self.rows, self.converted = [], []

    def id(self, m):
        for k, row in enumerate(self.rows):
            if row is m:
                return k
        self.rows.append(m)
        return len(self.rows) - 1

    def of_file(self, mm, default):
        if mm is None:
            return self.id(default)
        for src, m in self.converted:
            if src is mm:
                return self.id(m)
        self.converted.append((mm, Material.from_mesh_material(mm)))
        return self.id(self.converted[-1][1])


def _unlit(material):
    if material is None:
        return np.ones(3)
    e = np.asarray(material.emissive, np.float64)
    return e if e.any() else np.asarray(material.color, np.float64)


def build_render_scene(instances) -> dict:
    """The arrays and tables of a RenderScene of ``instances`` (Instance or ShapeInstance).

    Faces without a material take a material equal to ``Material(name="default")``.
    """
    default = Material(name="default")
    table = _Table()
    out = {
        k: []
        for k in (
            "positions",
            "normals",
            "uvs",
            "colors",
            "faces",
            "face_material",
            "face_object",
            "face_shape",
            "line_positions",
            "line_colors",
            "line_object",
            "point_positions",
            "point_colors",
            "point_object",
        )
    }
    shapes = {"type": [], "world": [], "material": [], "object": []}
    names, has_uvs = [], False
    for k, inst in enumerate(instances):
        m = np.eye(4) if inst.world_from_object is None else np.asarray(inst.world_from_object, float)
        is_shape = isinstance(inst, ShapeInstance)
        g = tessellate(inst.kind, inst.extent) if is_shape else inst.mesh
        names.append(inst.name or (inst.kind if is_shape else g.name) or f"object{k}")
        if not isinstance(g, TriangleMesh):
            _add_unlit(out, g, m, inst.material, k)
            continue
        has_uvs = has_uvs or g.uvs is not None
        start = len(out["positions"])
        for i in range(g.n_vertices):
            out["positions"].append(_transform_point(m, g.vertices[i]))
            out["normals"].append(_transform_normal(m, g.vertex_normals[i]))
            out["uvs"].append(g.uvs[i] if g.uvs is not None else np.zeros(2))
            out["colors"].append(g.colors[i, :3] if g.colors is not None else np.ones(3))
        mirrored = np.linalg.det(m[:3, :3]) < 0
        for f in range(g.n_faces):
            a, b, c = (int(x) + start for x in g.faces[f])
            out["faces"].append((a, c, b) if mirrored else (a, b, c))  # a mirror flips the winding
            if inst.material is not None:
                mat = table.id(inst.material)
            elif g.materials and g.face_groups is not None:
                group = min(max(int(g.face_groups[f]), 0), len(g.materials) - 1)
                mat = table.of_file(g.materials[group], default)
            else:
                mat = table.id(default)
            out["face_material"].append(mat)
            out["face_object"].append(k)
            out["face_shape"].append(len(shapes["type"]) if is_shape else -1)
        if is_shape:
            shapes["type"].append(SHAPE_IDS[inst.kind])
            shapes["world"].append(m)
            shapes["material"].append(out["face_material"][-1])
            shapes["object"].append(k)
    return _arrays(out, shapes, tuple(table.rows), tuple(names), has_uvs)


def _add_unlit(out, g, m, material, k):
    points = [_transform_point(m, p) for p in g.points]
    if isinstance(g, LineSet):
        for s, (i, j) in enumerate(g.segments):
            out["line_positions"].append([points[i], points[j]])
            if g.colors is not None:
                out["line_colors"].append([g.colors[i], g.colors[j]])
            elif g.segment_colors is not None:
                out["line_colors"].append([g.segment_colors[s]] * 2)
            else:
                out["line_colors"].append([_unlit(material)] * 2)
            out["line_object"].append(k)
        return
    for i, p in enumerate(points):
        out["point_positions"].append(p)
        out["point_colors"].append(g.colors[i, :3] if g.colors is not None else _unlit(material))
        out["point_object"].append(k)


def _arrays(out, shapes, materials, names, has_uvs):
    def arr(values, shape, dtype):
        return np.array(values, dtype).reshape(shape)

    return {
        "positions": arr(out["positions"], (-1, 3), np.float64),
        "normals": arr(out["normals"], (-1, 3), np.float64),
        "uvs": arr(out["uvs"], (-1, 2), np.float64),
        "colors": arr(out["colors"], (-1, 3), np.float64),
        "faces": arr(out["faces"], (-1, 3), np.int32),
        "face_material": arr(out["face_material"], (-1,), np.int32),
        "face_object": arr(out["face_object"], (-1,), np.int32),
        "face_shape": arr(out["face_shape"], (-1,), np.int32),
        "shape_type": arr(shapes["type"], (-1,), np.int32),
        "shape_world_from_object": arr(shapes["world"], (-1, 4, 4), np.float64),
        "shape_material": arr(shapes["material"], (-1,), np.int32),
        "shape_object": arr(shapes["object"], (-1,), np.int32),
        "line_positions": arr(out["line_positions"], (-1, 2, 3), np.float64),
        "line_colors": arr(out["line_colors"], (-1, 2, 3), np.float32),
        "line_object": arr(out["line_object"], (-1,), np.int32),
        "point_positions": arr(out["point_positions"], (-1, 3), np.float64),
        "point_colors": arr(out["point_colors"], (-1, 3), np.float32),
        "point_object": arr(out["point_object"], (-1,), np.int32),
        "materials": materials,
        "object_names": names,
        "has_uvs": has_uvs,
    }

"""Flatten a scene graph into the RenderScene the renderers read.

One pass over the tree, top down and left to right, carrying the world matrix and the inherited
properties (material, texture). Switch and LOD nodes are resolved for the camera, and subtrees
whose world bounding box lies outside the view frustum are skipped: the 8 corners of the box,
in clip space, all beyond one of the 6 planes (x < -w, x > w, y < -w, y > w, z < -w, z > w).
That test is conservative: a box it keeps may still be invisible, one it drops never is.
Groups holding lights or cameras are never culled, so lights outside the view still shine.

The result equals ``RenderScene.from_instances`` of the drawn shapes in traversal order, but is
built faster: the placements of one mesh are transformed together as batched matrix products,
not one instance at a time.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.scene.camera import Camera
from durer.scene.graph import Scene
from durer.scene.lod import LOD
from durer.scene.material import Material
from durer.scene.node import (IDENTITY, Group, LightNode, MaterialNode, Node, Shape, Switch,
                              TextureNode)
from durer.scene.render_scene import (ARRAY_FIELDS, SHAPE_KINDS, RenderScene, ShapeInstance, check_vertices,
                                      primitive_arrays)

__all__ = ["flatten", "outside_frustum"]

_DEFAULT = Material(name="default")  # what from_instances gives faces without a material
_CORNER_BITS = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)])
_TESSELLATIONS: dict = {}  # (kind, extent) -> mesh: analytic shapes are tessellated once


def outside_frustum(clip_from_object, boxes) -> np.ndarray:
    """Which boxes lie wholly outside the view frustum.

    clip_from_object : (4, 4) or (k, 4, 4) float64; boxes : (2, 3) or (k, 2, 3) float64 [min, max]
    in object space. Returns (k,) bool (or a bool): True where all 8 corners are beyond one plane.
    """
    m = np.asarray(clip_from_object, dtype=np.float64)
    b = np.asarray(boxes, dtype=np.float64)
    single = b.ndim == 2
    m, b = m.reshape(-1, 4, 4), b.reshape(-1, 2, 3)
    corners = b[:, _CORNER_BITS, np.arange(3)]  # (k, 8, 3)
    h = np.matmul(corners, np.transpose(m[:, :, :3], (0, 2, 1))) + m[:, None, :, 3]  # (k, 8, 4)
    w = h[..., 3]
    out = np.zeros(len(b), bool)
    for axis in range(3):
        out |= np.all(h[..., axis] < -w, axis=1) | np.all(h[..., axis] > w, axis=1)
    return bool(out[0]) if single else out


def flatten(scene, camera: Camera | None = None, width: int = 800, height: int = 600, *,
            cull: bool = True) -> RenderScene:
    """The RenderScene of ``scene`` (a Scene or a root Node) as ``camera`` sees it.

    camera : None takes the scene's active camera; with no camera at all nothing is culled and
        every LOD draws its finest level. width, height : the image, in pixels (the aspect ratio
        of the frustum and the screen sizes of LOD). cull : skip what lies outside the frustum.
    """
    root = scene.root if isinstance(scene, Scene) else scene
    if not isinstance(root, Node):
        raise SceneError(f"flatten needs a Scene or a Node, got {type(scene).__name__}")
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise SceneError(f"{name} must be a positive integer, got {v!r}")
    if camera is None and isinstance(scene, Scene) and scene.active_camera is not None:
        camera = scene.camera()
    if camera is not None and not isinstance(camera, Camera):
        raise SceneError(f"flatten needs a durer Camera, got {type(camera).__name__}")
    walker = _Walker(camera, int(width), int(height), cull)
    walker.visit(root, np.eye(4), (None, None))
    records = walker.records
    shapes = len(records)
    if walker.clip is not None and records:
        keep = ~outside_frustum(walker.clip @ np.stack([r[1] for r in records]),
                                np.stack([_box(r[0]) for r in records]))
        records = [r for r, k in zip(records, keep) if k]
    lights = walker.lights
    headlight = getattr(scene, "headlight", None)
    if headlight is not None and camera is not None:  # it rides with the camera (VRML's headlight)
        lights = lights + [headlight.transformed(camera.world_from_view)]
    out = _assemble(records, lights)
    outside = walker.culled + shapes - len(records)
    if outside:
        object.__setattr__(out, "outside_view", outside)
    return out


def _box(shape):
    b = shape.summary()[0]
    return b if b is not None else np.array([[-np.inf] * 3, [np.inf] * 3])  # kept: nothing to draw


class _Walker:
    """The state of one traversal: what has been collected, and how to choose and cull."""

    def __init__(self, camera, width, height, cull):
        self.camera, self.height = camera, height
        self.clip = camera.clip_from_world(width / height) if (camera is not None and cull) else None
        self.records = []  # (shape, world_from_shape, material or None), in traversal order
        self.culled = 0  # shapes of the groups culled whole
        self.lights = []
        self._textured = {}  # (id(material), id(texture node)) -> the textured material

    def visit(self, node, world, state):
        """Visit ``node`` under ``world`` (its parent's world matrix) with the inherited state
        (material, texture node); returns the state its following siblings inherit."""
        m = node.local_matrix
        if m is not IDENTITY:
            world = world @ m
        if isinstance(node, Group):
            if self.clip is not None:
                b, n, emits = node.summary()
                # one shape is culled with the leaves, all at once; a group is tested here
                if n >= 2 and not emits and b is not None and outside_frustum(self.clip @ world, b):
                    self.culled += n
                    return state
            inner = state
            for child in self._shown(node, world):
                inner = self.visit(child, world, inner)
            return state  # a group is a separator: nothing inside leaks out
        if isinstance(node, Shape):
            self.records.append((node, world, self._material(node, state)))
        elif isinstance(node, MaterialNode):
            return node.material, state[1]
        elif isinstance(node, TextureNode):
            return state[0], node
        elif isinstance(node, LightNode):
            self.lights.append(node.world_light(world))
        return state

    def _shown(self, node, world):
        if isinstance(node, Switch):
            return () if node.active is None else (node.active,)
        if isinstance(node, LOD):
            kids = node.children
            return kids[node.select(world, self.camera, self.height):][:1] if kids else ()
        return node._children

    def _material(self, shape, state):
        if shape.material is not None:
            return shape.material
        material, texture = state
        if texture is None:
            return material
        key = (id(material), id(texture))
        if key not in self._textured:  # one material per combination, so shapes share it
            self._textured[key] = texture.apply(material)
        return self._textured[key]


def _tessellation(kind, extent):
    key = (kind, extent if kind == "plane" else None)
    if key not in _TESSELLATIONS:
        _TESSELLATIONS[key] = ShapeInstance(kind, extent=extent).tessellate()
    return _TESSELLATIONS[key]


class _Materials:
    """Material ids in first-use order, as RenderScene.from_instances assigns them."""

    def __init__(self):
        self.table, self._index, self._converted, self._file_ids = [], {}, {}, {}

    def id(self, m) -> int:
        if id(m) not in self._index:
            self._index[id(m)] = len(self.table)
            self.table.append(m)
        return self._index[id(m)]

    def faces_of(self, mesh):
        """(m,) int32 ids of a mesh's faces from its file materials (registered once)."""
        if id(mesh) not in self._file_ids:
            ids = []
            for mm in mesh.materials:
                if mm is None:
                    ids.append(self.id(_DEFAULT))
                    continue
                if id(mm) not in self._converted:
                    self._converted[id(mm)] = Material.from_mesh_material(mm)
                ids.append(self.id(self._converted[id(mm)]))
            ids = np.array(ids, np.int32)
            self._file_ids[id(mesh)] = ids[np.clip(mesh.face_groups, 0, len(ids) - 1)]
        return self._file_ids[id(mesh)]


def _assemble(records, lights) -> RenderScene:
    """The RenderScene of (shape, world_from_shape, material) records, in their order."""
    # a mesh per record; None for points and lines, which have no faces
    meshes = [r[0].geometry if isinstance(r[0].geometry, TriangleMesh) else
              _tessellation(r[0].geometry, r[0].extent) if isinstance(r[0].geometry, str) else None
              for r in records]
    worlds = np.stack([r[1] for r in records]) if records else np.zeros((0, 4, 4))
    if not np.all(np.isfinite(worlds)):
        bad = int(np.nonzero(~np.all(np.isfinite(worlds), axis=(1, 2)))[0][0])
        raise SceneError(f"{records[bad][0].path}: its world matrix is not finite")
    mats = _Materials()
    face_ids = [None if mesh is None else mats.id(m) if m is not None else
                (mats.faces_of(mesh) if mesh.materials and mesh.face_groups is not None
                 else mats.id(_DEFAULT)) for (_, _, m), mesh in zip(records, meshes)]
    nv = np.array([0 if m is None else m.n_vertices for m in meshes], np.int64)
    nf = np.array([0 if m is None else m.n_faces for m in meshes], np.int64)
    v_off = np.concatenate([[0], np.cumsum(nv)])
    f_off = np.concatenate([[0], np.cumsum(nf)])
    if v_off[-1] >= 2**31:
        raise SceneError("more than 2**31 vertices in one scene")
    out = dict(positions=np.zeros((v_off[-1], 3)), normals=np.zeros((v_off[-1], 3)),
               uvs=np.zeros((v_off[-1], 2)), colors=np.ones((v_off[-1], 3)),
               faces=np.zeros((f_off[-1], 3), np.int32), face_material=np.zeros(f_off[-1], np.int32),
               face_object=np.zeros(f_off[-1], np.int32))
    groups = defaultdict(list)
    for k, mesh in enumerate(meshes):
        if mesh is not None:
            groups[id(mesh)].append(k)
    for ks in groups.values():
        _place_group(meshes[ks[0]], np.array(ks), worlds, v_off, f_off, face_ids, records, out)
    names = tuple(r[0].name or (r[0].geometry if isinstance(r[0].geometry, str) else r[0].geometry.name)
                  or f"object{k}" for k, r in enumerate(records))
    prims = [(k, r[0].geometry, r[1], r[2]) for k, (r, m) in enumerate(zip(records, meshes)) if m is None]
    scene = RenderScene(**out, materials=tuple(mats.table), lights=tuple(lights), object_names=names,
                        has_uvs=any(m is not None and m.uvs is not None for m in meshes),
                        **_shape_table(records, face_ids, f_off), **primitive_arrays(prims))
    for name in ARRAY_FIELDS:
        getattr(scene, name).flags.writeable = False
    return scene


def _rows(off, ks, count):
    """Destination rows of the blocks of ``count`` rows of records ``ks`` (ascending): a slice
    when the records are consecutive (the usual case, and a plain copy), else an index array."""
    if ks[-1] - ks[0] == len(ks) - 1:
        return slice(int(off[ks[0]]), int(off[ks[0]]) + len(ks) * count)
    return (off[ks][:, None] + np.arange(count)).reshape(-1)


def _place_group(mesh, ks, worlds, v_off, f_off, face_ids, records, out):
    """Write the k placements of one mesh into the output arrays, as batched products."""
    check_vertices(mesh.vertices, mesh.name or records[ks[0]][0].path)
    lin = worlds[ks, :3, :3]
    det = np.linalg.det(lin)
    if np.any(np.abs(det) < 1e-300):
        bad = records[ks[np.argmax(np.abs(det) < 1e-300)]][0]
        raise SceneError(f"{bad.path}: its world matrix is singular")
    n, f = mesh.n_vertices, mesh.n_faces
    rows, frows = _rows(v_off, ks, n), _rows(f_off, ks, f)
    pos = np.matmul(mesh.vertices, np.transpose(lin, (0, 2, 1))) + worlds[ks, None, :3, 3]
    out["positions"][rows] = pos.reshape(-1, 3)
    nrm = np.matmul(np.asarray(mesh.vertex_normals, np.float64), np.linalg.inv(lin))  # inverse transpose
    length = np.linalg.norm(nrm, axis=2, keepdims=True)
    out["normals"][rows] = np.divide(nrm, length, out=np.zeros_like(nrm), where=length > 0).reshape(-1, 3)
    if mesh.uvs is not None:
        out["uvs"][rows] = np.broadcast_to(mesh.uvs, (len(ks), n, 2)).reshape(-1, 2)
    if mesh.colors is not None:
        out["colors"][rows] = np.broadcast_to(mesh.colors[:, :3], (len(ks), n, 3)).reshape(-1, 3)
    faces = np.asarray(mesh.faces, np.int64)
    # a mirror flips the winding; swap two corners to keep the front counter-clockwise
    placed = np.where((det < 0)[:, None, None], faces[:, [0, 2, 1]], faces) + v_off[ks][:, None, None]
    out["faces"][frows] = placed.reshape(-1, 3)
    out["face_object"][frows] = np.repeat(ks, f)
    fm = np.empty((len(ks), f), np.int32)
    for j, k in enumerate(ks):  # a material id per placement, or the mesh's per-face ids
        fm[j] = face_ids[k]
    out["face_material"][frows] = fm.reshape(-1)


def _shape_table(records, face_ids, f_off):
    """The analytic-shape arrays of RenderScene: one row per analytic shape, and per face the
    shape it tessellates (or -1)."""
    face_shape = np.full(f_off[-1], -1, np.int32)
    ks = [k for k, r in enumerate(records) if isinstance(r[0].geometry, str)]
    for s, k in enumerate(ks):
        face_shape[f_off[k]:f_off[k + 1]] = s
    return dict(face_shape=face_shape,
                shape_type=np.array([SHAPE_KINDS[records[k][0].geometry] for k in ks], np.int32),
                shape_world_from_object=np.array([records[k][1] for k in ks], np.float64).reshape(-1, 4, 4),
                shape_material=np.array([face_ids[k] for k in ks], np.int32),
                shape_object=np.array(ks, np.int32))

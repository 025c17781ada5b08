"""The one assembler of RenderScene arrays: placements in, world-space arrays and tables out.

A :class:`Placement` is a mesh, points, segments or an analytic shape with its world matrix and
material. :func:`assemble` puts a list of them into one set of vertex arrays, one face list and
the material, object and shape tables; ``RenderScene.from_instances`` and ``flatten`` are front
ends that make the placements. The placements of one mesh are transformed together, as batched
matrix products. Materials are numbered in first-use order; a mirrored placement (negative
determinant) has its faces' winding swapped so that the front stays counter-clockwise.
"""

from __future__ import annotations

import warnings
from collections import defaultdict
from typing import NamedTuple

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import DurerWarning, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet
from durer.geometry.shapes import tessellate
from durer.scene.material import DEFAULT_MATERIAL, Material

__all__ = ["MAX_COORDINATE", "Placement", "assemble", "check_vertices", "unlit_color"]

#: Coordinates durer renders: its buffers are float32, and products of larger ones overflow.
MAX_COORDINATE = 1e30


class Placement(NamedTuple):
    """One thing drawn: its geometry in object space, placed in the world.

    geometry : TriangleMesh, PointCloud, LineSet, or an analytic shape's name (SHAPE_KINDS).
    world_from_object : (4, 4) float64. material : overrides a mesh's file materials; None keeps
    them (or DEFAULT_MATERIAL). name : the object's name (None: the shape kind or mesh name).
    extent : the half-size of the square that stands for a plane.
    """

    geometry: object
    world_from_object: np.ndarray
    material: Material | None = None
    name: str | None = None
    extent: float = 100.0


def check_vertices(vertices, who) -> None:
    """SceneError naming ``who`` when a vertex is not finite or beyond +-MAX_COORDINATE."""
    ok = np.abs(vertices) < MAX_COORDINATE  # False for NaN and infinity too
    if not ok.all():
        i = int(np.flatnonzero(~ok.all(axis=1))[0])
        raise SceneError(
            f"mesh {who}: vertex {i} {vertices[i].tolist()} is not finite or beyond "
            f"+-{MAX_COORDINATE:g} (durer renders in float32; rescale the model)"
        )


def unlit_color(material: Material | None) -> np.ndarray:
    """(3,) float64 linear RGB of points and lines that carry no colours of their own.

    VRML's rule: they are unlit, drawn in the material's emissive colour; a material that does
    not emit gives its base colour (so ``Material(color=c)`` draws in c); none gives white.
    """
    if material is None:
        return np.ones(3)
    emissive = np.asarray(material.emissive, np.float64)
    return emissive if emissive.any() else np.asarray(material.color, np.float64)


class _Materials:
    """The material table: ids in first-use order, one durer material per mesh-file material."""

    def __init__(self):
        self.table, self._index, self._converted, self._file_ids = [], {}, {}, {}

    def id(self, m) -> int:
        if id(m) not in self._index:
            self._index[id(m)] = len(self.table)
            self.table.append(m)
        return self._index[id(m)]

    def of_faces(self, mesh, material):
        """The id of every face of ``mesh`` drawn with ``material``: an int (one for all) or
        (m,) int32 from the mesh's file materials and face groups."""
        if material is not None:
            return self.id(material)
        if not (mesh.materials and mesh.face_groups is not None):
            return self.id(DEFAULT_MATERIAL)
        if id(mesh) not in self._file_ids:
            ids = []
            for mm in mesh.materials:
                if mm is not None and id(mm) not in self._converted:
                    self._converted[id(mm)] = Material.from_mesh_material(mm)
                ids.append(self.id(DEFAULT_MATERIAL if mm is None else self._converted[id(mm)]))
            ids = np.array(ids, np.int32)
            self._file_ids[id(mesh)] = ids[np.clip(mesh.face_groups, 0, len(ids) - 1)]
        return self._file_ids[id(mesh)]


def assemble(placements, who) -> dict:
    """The RenderScene fields (all but ``lights``) of ``placements``, in their order.

    who : who(k) -> str names placement k in error messages (a node path, "instance 3").
    """
    meshes = [
        p.geometry
        if isinstance(p.geometry, TriangleMesh)
        else tessellate(p.geometry, p.extent)
        if isinstance(p.geometry, str)
        else None
        for p in placements
    ]  # None for points and lines, which have no faces
    worlds = (
        np.stack([p.world_from_object for p in placements]).astype(np.float64, copy=False)
        if placements
        else np.zeros((0, 4, 4))
    )
    if not np.all(np.isfinite(worlds)):
        raise SceneError(
            f"{who(int(np.flatnonzero(~np.isfinite(worlds).all(axis=(1, 2)))[0]))}: its world matrix is not finite"
        )
    mats = _Materials()
    face_ids = [None if mesh is None else mats.of_faces(mesh, p.material) for p, mesh in zip(placements, meshes)]
    nv = np.array([0 if m is None else m.n_vertices for m in meshes], np.int64)
    nf = np.array([0 if m is None else m.n_faces for m in meshes], np.int64)
    v_off, f_off = np.concatenate([[0], np.cumsum(nv)]), np.concatenate([[0], np.cumsum(nf)])
    if v_off[-1] >= 2**31:
        raise SceneError("more than 2**31 vertices in one scene")
    out = {
        "positions": np.zeros((v_off[-1], 3)),
        "normals": np.zeros((v_off[-1], 3)),
        "uvs": np.zeros((v_off[-1], 2)),
        "colors": np.ones((v_off[-1], 3)),
        "faces": np.zeros((f_off[-1], 3), np.int32),
        "face_material": np.zeros(f_off[-1], np.int32),
        "face_object": np.zeros(f_off[-1], np.int32),
    }
    groups = defaultdict(list)
    for k, mesh in enumerate(meshes):
        if mesh is not None:
            groups[id(mesh)].append(k)
    for ks in groups.values():
        _place_group(meshes[ks[0]], np.array(ks), worlds, (v_off, f_off), face_ids, who, out)
    names = tuple(
        p.name or (p.geometry if isinstance(p.geometry, str) else p.geometry.name) or f"object{k}"
        for k, p in enumerate(placements)
    )
    unlit = [(k, p.geometry, worlds[k], p.material) for k, (p, m) in enumerate(zip(placements, meshes)) if m is None]
    return dict(
        **out,
        materials=tuple(mats.table),
        object_names=names,
        has_uvs=any(m is not None and m.uvs is not None for m in meshes),
        **_shape_table(placements, worlds, face_ids, f_off),
        **_unlit_arrays(unlit),
    )


def _rows(off, ks, count):
    """Destination rows of the blocks of ``count`` rows of placements ``ks`` (ascending): a slice
    when the placements are consecutive (the usual case, and a plain copy), else an index array."""
    if ks[-1] - ks[0] == len(ks) - 1:
        return slice(int(off[ks[0]]), int(off[ks[0]]) + len(ks) * count)
    return (off[ks][:, None] + np.arange(count)).reshape(-1)


def _place_group(mesh, ks, worlds, offsets, face_ids, who, out):
    """Write the placements ``ks`` of one mesh into the output arrays, as batched products."""
    v_off, f_off = offsets
    check_vertices(mesh.vertices, mesh.name or who(int(ks[0])))
    lin = worlds[ks, :3, :3]
    det = np.linalg.det(lin)
    if np.any(np.abs(det) < 1e-300):
        raise SceneError(f"{who(int(ks[np.argmax(np.abs(det) < 1e-300)]))}: its world matrix is singular")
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


def _shape_table(placements, worlds, face_ids, f_off):
    """The analytic-shape arrays: one row per analytic shape, and per face the shape it
    tessellates (or -1)."""
    face_shape = np.full(f_off[-1], -1, np.int32)
    ks = [k for k, p in enumerate(placements) if isinstance(p.geometry, str)]
    for s, k in enumerate(ks):
        face_shape[f_off[k] : f_off[k + 1]] = s
    return {
        "face_shape": face_shape,
        "shape_type": np.array([SHAPE_KINDS[placements[k].geometry] for k in ks], np.int32),
        "shape_world_from_object": worlds[ks].reshape(-1, 4, 4),
        "shape_material": np.array([face_ids[k] for k in ks], np.int32),
        "shape_object": np.array(ks, np.int32),
    }


def _unlit_arrays(items) -> dict:
    """The line and point arrays of a RenderScene.

    items : (object index, LineSet or PointCloud, world_from_object (4, 4), Material or None), in
    order. Colours: per point, per segment, else ``unlit_color(material)``.
    """
    lines, points = [], []
    faded = 0
    for k, g, m, material in items:
        p = g.points @ m[:3, :3].T + m[:3, 3]
        if isinstance(g, LineSet):
            if g.colors is not None:
                c = g.colors[g.segments]
            elif g.segment_colors is not None:
                c = np.repeat(g.segment_colors[:, None], 2, axis=1)
            else:
                c = np.broadcast_to(unlit_color(material), (g.n_segments, 2, 3))
            lines.append((p[g.segments], c, np.full(g.n_segments, k, np.int32)))
            continue
        c = np.broadcast_to(unlit_color(material), p.shape) if g.colors is None else g.colors[:, :3]
        if g.colors is not None and g.colors.shape[1] == 4:
            faded += int(np.count_nonzero(g.colors[:, 3] < 1.0))
        points.append((p, c, np.full(len(p), k, np.int32)))
    if faded:
        warnings.warn(f"{faded} points have alpha < 1: points are drawn opaque", DurerWarning, stacklevel=5)

    def cat(parts, j, shape, dtype):
        return np.concatenate([q[j] for q in parts]).astype(dtype) if parts else np.zeros(shape, dtype)

    return {
        "line_positions": cat(lines, 0, (0, 2, 3), np.float64),
        "line_colors": cat(lines, 1, (0, 2, 3), np.float32),
        "line_object": cat(lines, 2, (0,), np.int32),
        "point_positions": cat(points, 0, (0, 3), np.float64),
        "point_colors": cat(points, 1, (0, 3), np.float32),
        "point_object": cat(points, 2, (0,), np.int32),
    }

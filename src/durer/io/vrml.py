"""VRML 2.0 meshes: every IndexedFaceSet of a file, placed by its Transforms, as one mesh.

Walks Transform (translation, rotation, scale, scaleOrientation, center), Group, Anchor,
Billboard, Collision, Switch (the chosen child) and LOD (the first level) down to Shape nodes.
Each Shape with an IndexedFaceSet becomes one face group, its Appearance's Material (and
ImageTexture) one MeshMaterial. Other geometry (Box, Sphere, ...) is skipped with a warning.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.io._corners import rows_at, split_corners
from durer.io._polygon import triangulate_polygons
from durer.io._text import read_bytes, resolve
from durer.io.mtl import load_texture
from durer.io.vrml_parse import VrmlNode, parse_vrml
from durer.math import MathError
from durer.math.transform import normal_matrix, rotate, scale, translate

__all__ = ["read_vrml", "transform_matrix", "vrml_material"]

_GROUPS = ("Group", "Anchor", "Billboard", "Collision")


@dataclass
class _Part:
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    uvs: np.ndarray | None
    colors: np.ndarray | None
    material: MeshMaterial
    name: str


class _Context:
    def __init__(self, path, textures: bool):
        self.path, self.textures = path, textures
        self.folder = os.path.dirname(os.path.abspath(path))
        self.parts: list[_Part] = []
        self.skipped: dict[str, int] = {}
        self.cache: dict = {}

    def error(self, node: VrmlNode, message: str):
        return MeshFormatError(f"{node.type}: {message}", self.path, line=node.line)


def _vec(node: VrmlNode, key: str, default, n: int, ctx: _Context) -> np.ndarray:
    v = node.floats(key, default)
    if len(v) != n or not np.all(np.isfinite(v)):
        raise ctx.error(node, f"{key} needs {n} finite numbers, got {len(v)}")
    return v


def _rotation(r: np.ndarray) -> np.ndarray:
    """(4, 4) rotation of a VRML SFRotation (axis x y z, angle in radians)."""
    if r[3] == 0.0 or not np.any(r[:3]):
        return np.eye(4)
    return rotate(r[:3], r[3])


def transform_matrix(node: VrmlNode, ctx: _Context | None = None) -> np.ndarray:
    """(4, 4) parent_from_local of a Transform: T * C * R * SR * S * SR^-1 * C^-1 (VRML97)."""
    ctx = ctx or _Context("<vrml>", False)
    t = _vec(node, "translation", (0, 0, 0), 3, ctx)
    c = _vec(node, "center", (0, 0, 0), 3, ctx)
    r = _rotation(_vec(node, "rotation", (0, 0, 1, 0), 4, ctx))
    s = _vec(node, "scale", (1, 1, 1), 3, ctx)
    sr = _rotation(_vec(node, "scaleOrientation", (0, 0, 1, 0), 4, ctx))
    return translate(t) @ translate(c) @ r @ sr @ scale(s) @ sr.T @ translate(-c)


def vrml_material(appearance: VrmlNode | None, ctx: _Context) -> MeshMaterial:
    """MeshMaterial of an Appearance; no Material means unlit white, as VRML97 says."""
    mat_node = appearance.node("material") if appearance is not None else None
    if mat_node is None:
        mat = MeshMaterial(name="unlit", kd=(1.0, 1.0, 1.0), illum=0)
    else:
        kd = _vec(mat_node, "diffuseColor", (0.8, 0.8, 0.8), 3, ctx)
        ambient = float(_vec(mat_node, "ambientIntensity", (0.2,), 1, ctx)[0])
        mat = MeshMaterial(
            name=mat_node.name or (appearance.name if appearance else None) or "material",
            ka=tuple((ambient * kd).tolist()), kd=tuple(kd.tolist()),
            ks=tuple(_vec(mat_node, "specularColor", (0, 0, 0), 3, ctx).tolist()),
            ke=tuple(_vec(mat_node, "emissiveColor", (0, 0, 0), 3, ctx).tolist()),
            ns=128.0 * float(_vec(mat_node, "shininess", (0.2,), 1, ctx)[0]),
            opacity=1.0 - float(_vec(mat_node, "transparency", (0.0,), 1, ctx)[0]))
    tex = appearance.node("texture") if appearance is not None else None
    if tex is not None and tex.type == "ImageTexture":
        urls = [resolve(ctx.folder, u) for u in tex.strings("url")]
        found = [u for u in urls if os.path.isfile(u)]
        if urls:
            mat.diffuse_map = (found or urls)[0]
        if found and ctx.textures:
            mat.diffuse_image = load_texture(found[0], ctx.cache)
        elif urls and not found:
            warnings.warn(f"{ctx.path}: texture {urls[0]!r} not found", DurerWarning,
                          stacklevel=4)
    return mat


def _table(node: VrmlNode | None, key: str, width: int, ctx: _Context) -> np.ndarray | None:
    """(n, width) values of a Coordinate / Normal / Color / TextureCoordinate node."""
    if node is None:
        return None
    v = node.floats(key, ())
    if len(v) % width:
        raise ctx.error(node, f"{key} holds {len(v)} numbers, not a multiple of {width}")
    return v.reshape(-1, width)


def _indices(geom: VrmlNode, key: str, ctx: _Context) -> np.ndarray:
    v = geom.floats(key, ())
    if np.any(v != np.round(v)):
        raise ctx.error(geom, f"{key} holds a non-integer")
    return v.astype(np.int64)


def _per_corner(geom, key, per_vertex, n_values, ci, sizes, ctx, what):
    """(c,) index of an attribute at each corner, following VRML's four indexing rules."""
    idx = _indices(geom, key, ctx)
    if per_vertex:
        corners = idx[idx >= 0] if len(idx) else ci[ci >= 0]
        if len(corners) != int(sizes.sum()):
            raise ctx.error(geom, f"{key} has {len(corners)} entries for {int(sizes.sum())} "
                            "face corners")
    else:
        faces = idx[idx >= 0] if len(idx) else np.arange(len(sizes))
        if len(faces) < len(sizes):
            raise ctx.error(geom, f"{key} has {len(faces)} entries for {len(sizes)} faces")
        corners = np.repeat(faces[:len(sizes)], sizes)
    if len(corners) and corners.max() >= n_values:
        raise ctx.error(geom, f"{key} refers to {what} {int(corners.max())}, but there are "
                        f"{n_values}")
    return corners


def _polygons(ci: np.ndarray) -> np.ndarray:
    """(f,) corner count of each face of a coordIndex list (-1 ends a face)."""
    if len(ci) == 0:
        return np.zeros(0, np.int64)
    sep = ci < 0
    face = np.cumsum(sep) - sep  # face of every entry; a -1 belongs to the face it ends
    return np.bincount(face[~sep], minlength=int(face[-1]) + 1)


def _face_set(geom: VrmlNode, ctx: _Context):
    """(points (n, 3), sizes (f,), corners (c,), corner_vertex (c,), vertex_point (v,),
    [uv, normal, colour] per vertex or None) of an IndexedFaceSet, in its own space."""
    points = _table(geom.node("coord"), "point", 3, ctx)
    if not np.all(np.isfinite(points)):
        raise ctx.error(geom.node("coord"), "a point is not finite")
    ci = _indices(geom, "coordIndex", ctx)
    if len(ci) and ci.max() >= len(points):
        raise ctx.error(geom, f"coordIndex refers to point {int(ci.max())}, but there are "
                        f"{len(points)}")
    sizes, pos = _polygons(ci), ci[ci >= 0]
    sources = []  # (table, per-corner indices, or None where the attribute follows coordIndex)
    for node, key, width, field, per_vertex in (
            ("texCoord", "point", 2, "texCoordIndex", True),
            ("normal", "vector", 3, "normalIndex", geom.flag("normalPerVertex", True)),
            ("color", "color", 3, "colorIndex", geom.flag("colorPerVertex", True))):
        table = _table(geom.node(node), key, width, ctx)
        if table is None:
            sources.append((None, None))
        elif per_vertex and len(geom.floats(field, ())) == 0:
            if len(pos) and pos.max() >= len(table):
                raise ctx.error(geom, f"{node} has {len(table)} values for point "
                                f"{int(pos.max())}")
            sources.append((table, None))
        else:
            sources.append((table, _per_corner(geom, field, per_vertex, len(table), ci, sizes,
                                               ctx, field[:-5])))
    keep = np.repeat(sizes >= 3, sizes)  # faces of fewer than 3 corners have no area
    sizes, pos = sizes[sizes >= 3], pos[keep]
    indexed = [i[keep] for _, i in sources if i is not None]
    corner_v, vpos, vattr = split_corners(len(points), pos, indexed)
    got, values = iter(vattr), []
    for table, idx in sources:
        values.append(None if table is None else
                      rows_at(table, vpos if idx is None else next(got)))
    return points, sizes, pos, corner_v, vpos, values


def _shape_part(shape: VrmlNode, world_from_local: np.ndarray, ctx: _Context):
    geom = shape.node("geometry")
    if geom is None:
        return
    if geom.type != "IndexedFaceSet":
        ctx.skipped[geom.type] = ctx.skipped.get(geom.type, 0) + 1
        return
    if geom.node("coord") is None:
        return
    points, sizes, pos, corner_v, vpos, (uvs, normals, colours) = _face_set(geom, ctx)
    tris, _ = triangulate_polygons(sizes, points[pos])
    faces = corner_v[tris]
    linear = world_from_local[:3, :3]
    if (np.linalg.det(linear) < 0) != (not geom.flag("ccw", True)):
        faces = faces[:, [0, 2, 1]]  # a mirror, or clockwise faces: keep them facing out
    verts = points[vpos] @ linear.T + world_from_local[:3, 3]
    if normals is not None and not np.array_equal(linear, np.eye(3)):
        try:
            n = normals @ normal_matrix(world_from_local).T
        except MathError as e:
            raise ctx.error(shape, f"cannot transform normals ({e})") from None
        length = np.linalg.norm(n, axis=1, keepdims=True)
        normals = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    mat = vrml_material(shape.node("appearance"), ctx)
    name = shape.name or geom.name or f"shape{len(ctx.parts)}"
    ctx.parts.append(_Part(verts, faces, normals, uvs, colours, mat, name))


def _walk(nodes, world_from_local: np.ndarray, ctx: _Context, depth: int = 0):
    if depth > 256:
        raise MeshFormatError("nodes nested more than 256 deep (a node inside itself?)",
                              ctx.path)
    for node in nodes:
        if not isinstance(node, VrmlNode):
            continue
        kind = node.type
        if kind == "Transform":
            _walk(node.nodes("children"), world_from_local @ transform_matrix(node, ctx), ctx,
                  depth + 1)
        elif kind in _GROUPS:
            _walk(node.nodes("children"), world_from_local, ctx, depth + 1)
        elif kind == "Switch":
            which = int(node.floats("whichChoice", (-1,))[0])
            choice = node.nodes("choice")
            if 0 <= which < len(choice):
                _walk([choice[which]], world_from_local, ctx, depth + 1)
        elif kind == "LOD":
            _walk(node.nodes("level")[:1], world_from_local, ctx, depth + 1)
        elif kind == "Shape":
            _shape_part(node, world_from_local, ctx)
        elif kind == "Inline":
            ctx.skipped["Inline"] = ctx.skipped.get("Inline", 0) + 1


def _merge(parts: list[_Part], name: str) -> TriangleMesh:
    offsets = np.cumsum([0] + [len(p.vertices) for p in parts])
    n = int(offsets[-1])

    def stack(get, width, fill):
        if all(get(p) is None for p in parts):
            return None
        return np.concatenate([get(p) if get(p) is not None else
                               np.broadcast_to(fill(p), (len(p.vertices), width)) for p in parts])

    normals = None
    if all(p.normals is not None for p in parts):
        normals = np.concatenate([p.normals for p in parts])
    uvs = stack(lambda p: p.uvs, 2, lambda p: np.zeros(2))
    colors = stack(lambda p: p.colors, 3, lambda p: np.asarray(p.material.kd, np.float64))
    faces = np.concatenate([p.faces + o for p, o in zip(parts, offsets)])
    groups = np.concatenate([np.full(len(p.faces), i) for i, p in enumerate(parts)])
    vertices = np.concatenate([p.vertices for p in parts]) if n else np.zeros((0, 3))
    return TriangleMesh(vertices, faces, normals=normals, uvs=uvs, colors=colors,
                        face_groups=groups, group_names=[p.name for p in parts],
                        materials=[p.material for p in parts], name=name)


def read_vrml(path, *, textures: bool = True) -> TriangleMesh:
    """Read the IndexedFaceSets of the VRML 2.0 file at ``path`` as one TriangleMesh.

    Raises MeshFormatError (naming the line) on bad syntax or bad indices, and when the file
    holds no IndexedFaceSet at all.
    """
    doc = parse_vrml(read_bytes(path), path)
    ctx = _Context(path, textures)
    _walk(doc.nodes, np.eye(4), ctx)
    if ctx.skipped:
        what = ", ".join(f"{k} x{v}" for k, v in sorted(ctx.skipped.items()))
        if not ctx.parts:
            raise MeshFormatError(f"no IndexedFaceSet geometry (only {what})", path)
        warnings.warn(f"{path}: skipped geometry that is not an IndexedFaceSet: {what}",
                      DurerWarning, stacklevel=2)
    if not ctx.parts:
        raise MeshFormatError("no IndexedFaceSet geometry in the file", path)
    return _merge(ctx.parts, os.path.splitext(os.path.basename(os.fspath(path)))[0])

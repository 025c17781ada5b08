"""Wavefront OBJ writer (with its MTL file and textures when the mesh has materials).

Floats are written with Python's shortest round-trip repr, so reading the file back gives the
same float64 values bit for bit. Faces keep their order; a ``g`` / ``usemtl`` pair is written
wherever the group changes.
"""

from __future__ import annotations

import os

import numpy as np

from durer.geometry.mesh import TriangleMesh
from durer.io.atomic import atomic_write
from durer.io.mtl import token_name as _safe
from durer.io.mtl import write_mtl

__all__ = ["write_obj"]


def _block(prefix: str, rows: np.ndarray) -> str:
    """Lines ``prefix a b c`` for each row of a float table, repr precision."""
    if rows.size == 0:
        return ""
    line = prefix + " %r" * rows.shape[1] + "\n"
    return (line * len(rows)) % tuple(rows.ravel().tolist())


def _corner_format(has_uv: bool, has_normal: bool) -> str:
    if has_uv and has_normal:
        return "%d/%d/%d"
    if has_uv:
        return "%d/%d"
    if has_normal:
        return "%d//%d"
    return "%d"


def _faces(faces: np.ndarray, has_uv: bool, has_normal: bool) -> str:
    """``f`` lines for (m, 3) 0-based faces; uv and normal indices equal the vertex index."""
    if len(faces) == 0:
        return ""
    per = 1 + has_uv + has_normal
    corner = _corner_format(has_uv, has_normal)
    line = "f " + " ".join([corner] * 3) + "\n"
    values = np.repeat(faces.astype(np.int64) + 1, per, axis=1)
    return (line * len(faces)) % tuple(values.ravel().tolist())


def _texture_files(mesh: TriangleMesh, path: str) -> dict:
    """Write decoded textures that have no existing file beside the OBJ; {material: file}."""
    from durer.io.image import write_png

    stem = os.path.splitext(os.path.basename(path))[0]
    folder = os.path.dirname(os.path.abspath(path))
    names = {}
    for i, m in enumerate(mesh.materials):
        if m.diffuse_image is not None and not (m.diffuse_map and os.path.isfile(m.diffuse_map)):
            fname = f"{stem}_{i}_{_safe(m.name)}.png"
            write_png(os.path.join(folder, fname), m.diffuse_image)
            names[m.name] = fname
    return names


def _grouped_faces(mesh, has_uv, has_normal) -> list[str]:
    """Face lines with ``g`` / ``usemtl`` wherever the group changes."""
    groups = mesh.face_groups
    out = []
    change = np.flatnonzero(np.diff(groups)) + 1
    starts = np.concatenate(([0], change)).tolist()
    ends = np.concatenate((change, [len(groups)])).tolist()
    for a, b in zip(starts, ends):
        g = int(groups[a])
        gname = mesh.group_names[g] if g < len(mesh.group_names) else f"group{g}"
        out.append(f"g {_safe(gname)}\n")
        if g < len(mesh.materials):
            out.append(f"usemtl {_safe(mesh.materials[g].name)}\n")
        out.append(_faces(mesh.faces[a:b], has_uv, has_normal))
    return out


def write_obj(
    mesh: TriangleMesh, path, *, normals: bool = True, uvs: bool = True, colors: bool = True, materials: bool = True
) -> None:
    """Write ``mesh`` as an OBJ file at ``path``, atomically.

    normals, uvs, colors : write the mesh's per-vertex normals (``vn``), texture coordinates
        (``vt``) and colours (``v x y z r g b``) where it has them.
    materials : with groups or materials, also write ``<stem>.mtl`` beside the file (and PNG
        files for decoded textures that have no file of their own).
    """
    path = os.fspath(path)
    has_uv = uvs and mesh.uvs is not None
    has_normal = normals and mesh.normals is not None
    out = ["# written by durer\n"]
    mats = materials and len(mesh.materials) > 0
    if mats:
        mtl_name = os.path.splitext(os.path.basename(path))[0] + ".mtl"
        tex = _texture_files(mesh, path)
        seen, unique = set(), []
        for m in mesh.materials:
            if _safe(m.name) not in seen:
                seen.add(_safe(m.name))
                unique.append(m)
        write_mtl(os.path.join(os.path.dirname(os.path.abspath(path)), mtl_name), unique, texture_names=tex)
        out.append(f"mtllib {mtl_name}\n")
    if mesh.name:
        out.append(f"o {_safe(mesh.name)}\n")
    cols = mesh.colors if colors and mesh.colors is not None else None
    out.append(_block("v", mesh.vertices if cols is None else np.hstack((mesh.vertices, cols))))
    if has_uv:
        out.append(_block("vt", mesh.uvs))
    if has_normal:
        out.append(_block("vn", mesh.normals))
    if mesh.face_groups is not None and len(mesh.faces):
        out.extend(_grouped_faces(mesh, has_uv, has_normal))
    else:
        out.append(_faces(mesh.faces, has_uv, has_normal))
    with atomic_write(path, "w", newline="\n") as f:
        f.write("".join(out))

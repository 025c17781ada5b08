"""VRML 2.0 writer: one Shape (Material + IndexedFaceSet) per face group of a mesh.

Each Shape carries its group's name as its DEF name and only the vertices its faces use.
Floats are written at repr precision, so reading the file back gives the same float64 values.
"""

from __future__ import annotations

import os
import re

import numpy as np

from durer.geometry.mesh import MeshMaterial, TriangleMesh
from durer.io.atomic import atomic_write
from durer.math.color import srgb_from_linear

__all__ = ["write_vrml"]

_BAD_ID = re.compile(r"[\x00-\x20\"#',.\[\\\]{}]")


def _identifier(name: str, used: set) -> str:
    """A valid, unused VRML identifier made from ``name``."""
    ident = _BAD_ID.sub("_", str(name)) or "shape"
    if ident[0].isdigit() or ident[0] in "+-":
        ident = "_" + ident
    base, k = ident, 1
    while ident in used or ident in ("DEF", "USE", "NULL", "TRUE", "FALSE", "ROUTE", "TO"):
        ident, k = f"{base}_{k}", k + 1
    used.add(ident)
    return ident


def _relative(path: str, folder: str) -> str:
    try:
        return os.path.relpath(path, folder).replace(os.sep, "/")
    except ValueError:  # another drive (Windows)
        return path.replace("\\", "/")


def _numbers(rows: np.ndarray) -> str:
    """``a b c, d e f, ...`` of a float table, one row a line, repr precision."""
    if rows.size == 0:
        return ""
    line = " ".join(["%r"] * rows.shape[1]) + ",\n"
    return (line * len(rows)) % tuple(np.asarray(rows, np.float64).ravel().tolist())


def _material(m: MeshMaterial) -> str:
    kd = np.asarray(m.kd, np.float64)
    ka = np.asarray(m.ka, np.float64)
    mean_kd = float(kd.mean())
    ambient = float(np.clip(ka.mean() / mean_kd, 0.0, 1.0)) if mean_kd > 0 else 0.0
    fields = [
        (k, srgb_from_linear(np.clip(np.asarray(v, np.float64), 0.0, 1.0)))  # display values
        for k, v in (("diffuseColor", kd), ("specularColor", m.ks), ("emissiveColor", m.ke))
    ]
    text = "".join(f"      {k} {' '.join(repr(float(x)) for x in v)}\n" for k, v in fields)
    text += (
        f"      shininess {float(np.clip(m.ns / 128.0, 0.0, 1.0))!r}\n"
        f"      transparency {float(np.clip(1.0 - m.opacity, 0.0, 1.0))!r}\n"
        f"      ambientIntensity {ambient!r}\n"
    )
    return text


def _shape(
    mesh: TriangleMesh, faces: np.ndarray, name: str, mat: MeshMaterial | None, folder: str, compact: bool
) -> str:
    """One Shape; ``compact`` keeps only the vertices ``faces`` use."""
    if compact:
        used, local = np.unique(faces, return_inverse=True)
        local = local.reshape(-1, 3)
    else:
        used, local = np.arange(mesh.n_vertices), faces
    out = [f"DEF {name} Shape {{\n  appearance Appearance {{\n"]
    if mat is not None:
        out.append(f"    material Material {{\n{_material(mat)}    }}\n")
        if mat.diffuse_map:
            url = _relative(str(mat.diffuse_map), folder).replace('"', '\\"')
            out.append(f'    texture ImageTexture {{ url "{url}" }}\n')
    out.append("  }\n  geometry IndexedFaceSet {\n    solid FALSE\n    ccw TRUE\n")
    out.append(f"    coord Coordinate {{ point [\n{_numbers(mesh.vertices[used])}    ] }}\n")
    if mesh.normals is not None:
        out.append(f"    normal Normal {{ vector [\n{_numbers(mesh.normals[used])}    ] }}\n    normalPerVertex TRUE\n")
    if mesh.uvs is not None:
        out.append(f"    texCoord TextureCoordinate {{ point [\n{_numbers(mesh.uvs[used])}    ] }}\n")
    if mesh.colors is not None:
        out.append(
            f"    color Color {{ color [\n{_numbers(srgb_from_linear(np.clip(mesh.colors[used][:, :3], 0.0, 1.0)))}    ] }}\n"
            "    colorPerVertex TRUE\n"
        )
    index = ("%d %d %d -1,\n" * len(local)) % tuple(local.ravel().tolist()) if len(local) else ""
    out.append(f"    coordIndex [\n{index}    ]\n  }}\n}}\n")
    return "".join(out)


def write_vrml(mesh: TriangleMesh, path) -> None:
    """Write ``mesh`` as a VRML 2.0 file, atomically: one Shape per face group (the whole mesh
    if it has none), with its material, normals, texture coordinates and colours (RGB)."""
    used: set = set()
    folder = os.path.dirname(os.path.abspath(os.fspath(path)))
    parts = ["#VRML V2.0 utf8\n# written by durer\n\n"]
    if mesh.face_groups is None or len(mesh.faces) == 0:
        mat = mesh.materials[0] if mesh.materials else MeshMaterial()
        parts.append(_shape(mesh, mesh.faces, _identifier(mesh.name or "mesh", used), mat, folder, compact=False))
    else:
        for g in np.unique(mesh.face_groups).tolist():
            name = mesh.group_names[g] if g < len(mesh.group_names) else f"group{g}"
            mat = mesh.materials[g] if g < len(mesh.materials) else MeshMaterial()
            faces = mesh.faces[mesh.face_groups == g]
            parts.append(_shape(mesh, faces, _identifier(name, used), mat, folder, compact=True))
    with atomic_write(path, "w", newline="\n") as f:
        f.write("".join(parts))

"""Orientation of a whole mesh: turning an inside-out closed surface the right way out.

Faces are counter-clockwise seen from outside (durer's convention), so a closed, consistently
wound surface encloses a positive signed volume (:func:`durer.geometry.measure.signed_volume`).
Some files (OFF exports, mirrored scans) wind every face the other way; such a mesh has a
negative volume and renders inside out. The test is on the whole mesh, not piece by piece: a
hollow shell's inner surface faces inwards on purpose, and only the total tells it apart.
"""

from __future__ import annotations

import numpy as np

from durer.geometry import measure
from durer.geometry.mesh import TriangleMesh

__all__ = ["is_inside_out", "orient_outward"]


def is_inside_out(mesh: TriangleMesh) -> bool:
    """True when ``mesh`` is closed and consistently wound (welded) and encloses a negative
    volume, i.e. every face is wound clockwise seen from outside.

    The volume is compared with ``1e-12 diagonal^3`` so a flat, two-sided sheet (volume 0 up
    to rounding) is not called inside out. Open or inconsistently wound meshes give False.
    """
    if mesh.n_faces == 0:
        return False
    with np.errstate(over="ignore", invalid="ignore"):  # huge coordinates: not this test's to refuse
        volume = measure.signed_volume(mesh.vertices, mesh.faces)  # cheap: asked before topology
        if not volume < -1e-12 * mesh.diagonal**3:
            return False
    return bool(mesh.is_closed and mesh.topology.is_consistently_oriented)


def orient_outward(mesh: TriangleMesh) -> TriangleMesh:
    """``mesh`` with every face's winding reversed if it is inside out (:func:`is_inside_out`),
    else ``mesh`` itself.

    Stored normals are negated as well when they agreed with the old winding (pointed
    inwards); normals that already point outwards are kept. Everything else (UVs, colours,
    groups, materials, name) is kept.
    """
    if not is_inside_out(mesh):
        return mesh
    normals = mesh.normals
    if normals is not None:
        corner = np.asarray(mesh.normals)[mesh.faces]  # (m, 3, 3) stored normal at each corner
        agree = np.einsum("mj,mkj->", mesh.face_normals, corner)
        normals = -normals if agree > 0 else normals
    return TriangleMesh(
        mesh.vertices,
        mesh.faces[:, [0, 2, 1]],
        normals=normals,
        uvs=mesh.uvs,
        colors=mesh.colors,
        face_groups=mesh.face_groups,
        group_names=mesh.group_names,
        materials=mesh.materials,
        name=mesh.name,
    )

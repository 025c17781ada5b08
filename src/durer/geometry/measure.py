"""Sizes of a triangle mesh: face areas, surface area, enclosed volume, bounds, centroids.

All functions take plain arrays: ``vertices : (n, 3) float64`` and ``faces : (m, 3)`` integer
indices, counter-clockwise seen from outside.
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError
from durer.geometry.normals import face_cross

__all__ = ["face_areas", "surface_area", "signed_volume", "bounding_box", "area_centroid"]


def face_areas(vertices, faces):
    """Areas of the triangles: half the norm of their cross products.

    vertices : (n, 3) float64.  faces : (m, 3) int.  Returns (m,) float64.
    """
    return 0.5 * np.linalg.norm(face_cross(vertices, faces), axis=1)


def surface_area(vertices, faces):
    """Total area of the triangles, a float."""
    return float(face_areas(vertices, faces).sum())


def signed_volume(vertices, faces):
    """Volume enclosed by a closed mesh: the sum over faces of ``v0 . (v1 x v2) / 6``.

    Each term is the signed volume of the tetrahedron (origin, v0, v1, v2); for a closed surface
    the parts outside cancel (divergence theorem).  Positive when the faces are counter-clockwise
    seen from outside, negative when the mesh is inside out.  On an open mesh the value depends on
    where the origin is and is not a volume.

    vertices : (n, 3) float64.  faces : (m, 3) int.  Returns a float.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if f.size == 0:
        return 0.0
    v0, v1, v2 = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->", v0, np.cross(v1, v2)) / 6.0)


def bounding_box(points):
    """Axis-aligned bounds of a point set.

    points : (n, 3) float64 with n >= 1.  Returns (2, 3) float64: row 0 the minimum corner,
    row 1 the maximum corner.
    """
    p = np.asarray(points, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise DurerError(f"points must have shape (n, 3), got {p.shape}")
    if len(p) == 0:
        raise DurerError("the bounds of an empty point set are undefined")
    return np.stack([p.min(axis=0), p.max(axis=0)])


def area_centroid(vertices, faces):
    """Centre of mass of the surface (a thin shell of uniform density).

    The mean of the triangle centroids weighted by triangle area.
    vertices : (n, 3) float64.  faces : (m, 3) int.  Returns (3,) float64; for a mesh of zero
    total area, the mean of the vertices the faces use.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if f.size == 0:
        raise DurerError("the centroid of a mesh without faces is undefined")
    centers = v[f].mean(axis=1)
    w = face_areas(v, f)
    total = w.sum()
    if not total > 0.0:
        return v[np.unique(f)].mean(axis=0)
    return (centers * w[:, None]).sum(axis=0) / total

"""Per-face and per-vertex normals of a triangle mesh, and how normals transform.

All functions take plain arrays: ``vertices : (n, 3) float64`` and ``faces : (m, 3)`` integer
indices, counter-clockwise seen from outside (so a face normal points outward).
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError

__all__ = [
    "face_cross",
    "face_normals",
    "vertex_normals_area_weighted",
    "normal_matrix",
    "transform_normals",
    "normalize_rows",
    "VERTEX_NORMAL_FALLBACK",
]

#: Normal given to a vertex whose adjacent faces have no area (or that no face uses): +Y, "up".
VERTEX_NORMAL_FALLBACK = (0.0, 1.0, 0.0)


def face_cross(vertices, faces):
    """Unnormalised face normals: ``(v1 - v0) x (v2 - v0)``, twice the triangle's vector area.

    vertices : (n, 3) float64.  faces : (m, 3) int.
    Returns (m, 3) float64; its row norms are twice the face areas.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if f.size == 0:
        return np.zeros((0, 3))
    v0 = v[f[:, 0]]
    return np.cross(v[f[:, 1]] - v0, v[f[:, 2]] - v0)


def normalize_rows(a, fallback=None):
    """Rows of ``a`` scaled to unit length.

    a : (k, d) float64.  fallback : (d,) used for rows of zero (or non-finite) length; None keeps
    such rows at zero.  Returns a new (k, d) float64 array.
    """
    a = np.array(a, dtype=np.float64)
    norm = np.linalg.norm(a, axis=-1)
    ok = np.isfinite(norm) & (norm > 0.0)
    a[ok] /= norm[ok, None]
    a[~ok] = 0.0 if fallback is None else np.asarray(fallback, dtype=np.float64)
    return a


def face_normals(vertices, faces):
    """Unit outward normals of the faces.

    vertices : (n, 3) float64.  faces : (m, 3) int.
    Returns (m, 3) float64.  A degenerate face (zero area) gets the zero vector: it has no
    direction, and a zero vector makes that visible instead of inventing one.
    """
    return normalize_rows(face_cross(vertices, faces))


def vertex_normals_area_weighted(vertices, faces, fallback=VERTEX_NORMAL_FALLBACK):
    """Vertex normals: the sum of the adjacent faces' unnormalised cross products, normalised.

    Summing ``(v1 - v0) x (v2 - v0)`` weights each face by its area, so a vertex normal is not
    pulled around by many small faces on one side.

    vertices : (n, 3) float64.  faces : (m, 3) int.
    fallback : (3,) normal for vertices where that sum is zero: vertices no face uses, vertices
        whose faces are all degenerate, or whose faces cancel (a sheet folded onto itself).
        Default +Y.
    Returns (n, 3) float64 unit vectors.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    acc = np.zeros((len(v), 3))
    if f.size:
        c = face_cross(v, f)
        # One bincount per axis and corner beats np.add.at by an order of magnitude.
        for k in range(3):
            for axis in range(3):
                acc[:, axis] += np.bincount(f[:, k], weights=c[:, axis], minlength=len(v))
    return normalize_rows(acc, fallback=fallback)


def normal_matrix(matrix):
    """The (3, 3) matrix that maps normals under the point transform ``matrix``.

    matrix : (4, 4) or (3, 3) float64 acting on column vectors.
    Returns the inverse transpose of its linear (3, 3) part, which keeps normals perpendicular to
    transformed tangents under non-uniform scale and shear.
    """
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape not in ((4, 4), (3, 3)):
        raise DurerError(f"transform must have shape (4, 4) or (3, 3), got {m.shape}")
    linear = m[:3, :3]
    if not np.all(np.isfinite(linear)):
        raise DurerError("transform contains non-finite values")
    det = np.linalg.det(linear)
    scale = np.abs(linear).max()
    if scale == 0.0 or abs(det) <= 1e-12 * scale**3:
        raise DurerError("transform is singular: normals cannot be transformed")
    return np.linalg.inv(linear).T


def transform_normals(normals, matrix):
    """Normals mapped by the point transform ``matrix`` and renormalised.

    normals : (k, 3) float64.  matrix : (4, 4) or (3, 3) float64.
    Returns (k, 3) float64 unit vectors (zero rows stay zero).
    """
    n = np.asarray(normals, dtype=np.float64)
    return normalize_rows(n @ normal_matrix(matrix).T)

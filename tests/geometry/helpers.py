"""Mesh builders and slow reference versions shared by the geometry tests."""

import numpy as np

from durer.geometry.normals import VERTEX_NORMAL_FALLBACK
from durer.geometry.primitives import icosphere


def random_closed_mesh(rng, subdivisions=1, jitter=0.3):
    """A star-shaped closed mesh: an icosphere with each vertex pushed along its radius.

    Returns (vertices (n, 3) float64, faces (m, 3) int32); outward-facing because radial
    scaling by a positive factor keeps every face's orientation seen from the origin.
    """
    s = icosphere(1.0, subdivisions)
    scale = 1.0 + jitter * rng.uniform(-1.0, 1.0, size=(s.n_vertices, 1))
    return s.vertices * scale + rng.normal(size=3), np.array(s.faces)


def slow_vertex_normals(vertices, faces):
    """Obviously right oracle: loop over faces, add each area-weighted normal to its corners."""
    acc = [np.zeros(3) for _ in vertices]
    for a, b, c in faces:
        n = np.cross(vertices[b] - vertices[a], vertices[c] - vertices[a])  # |n| = 2 area
        for k in (a, b, c):
            acc[k] = acc[k] + n
    out = []
    for s in acc:
        length = np.sqrt(s @ s)
        out.append(s / length if length > 0 else np.array(VERTEX_NORMAL_FALLBACK))
    return np.array(out)

"""Random points on a mesh's surface, uniform by area and reproducible from a seed."""

from __future__ import annotations

import numbers
from typing import NamedTuple

import numpy as np

from durer.errors import DurerError

__all__ = ["SurfaceSamples", "as_generator", "sample_surface"]


class SurfaceSamples(NamedTuple):
    """Points drawn on a mesh and where they lie on it."""

    points: np.ndarray  # (n, 3) float64 positions
    face_index: np.ndarray  # (n,) int64 face each point lies on
    barycentric: np.ndarray  # (n, 3) float64 weights of that face's corners, summing to 1


def as_generator(seed):
    """A numpy Generator from None (fresh entropy), an int seed, or a Generator (used as is)."""
    if seed is None or isinstance(seed, (numbers.Integral, np.random.SeedSequence)):
        if isinstance(seed, numbers.Integral) and seed < 0:
            raise DurerError(f"seed must be non-negative, got {seed}")
        return np.random.default_rng(seed)
    if isinstance(seed, np.random.Generator):
        return seed
    raise DurerError(f"seed must be None, an int or a numpy Generator, got {type(seed).__name__}")


def sample_surface(mesh, n, seed=None) -> SurfaceSamples:
    """``n`` points uniformly distributed over the surface of ``mesh`` (by area).

    A face is drawn with probability proportional to its area, then a point in it with the
    square-root warp of two uniforms, which is uniform in the triangle (Osada et al. 2002,
    "Shape distributions", eq. 1).  mesh : TriangleMesh.  n : int >= 0.
    seed : None, int or numpy Generator; the same int gives the same points.
    Raises DurerError for a mesh of zero area.
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
        raise DurerError(f"number of samples must be an integer >= 0, got {n!r}")
    rng = as_generator(seed)
    areas = np.asarray(mesh.face_areas, dtype=np.float64)
    total = areas.sum()
    if not (np.isfinite(total) and total > 0.0):
        raise DurerError("cannot sample the surface of a mesh with no area")
    cdf = np.cumsum(areas)
    # searchsorted on the area cdf picks face i with probability area_i / total; side="right"
    # never returns a zero-area face, and the clip guards the last bin against rounding.
    face = np.minimum(np.searchsorted(cdf, rng.random(n) * cdf[-1], side="right"), len(cdf) - 1)
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    bary = np.stack([1.0 - s, s * (1.0 - r2), s * r2], axis=1)
    corners = mesh.vertices[mesh.faces[face]]  # (n, 3 corners, 3)
    points = np.einsum("nk,nkd->nd", bary, corners)
    return SurfaceSamples(points, face.astype(np.int64), bary)

"""A point cloud: positions with optional per-point normals and colours."""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError
from durer.geometry.normals import normal_matrix, normalize_rows
from durer.geometry.sampling import sample_surface

__all__ = ["PointCloud", "sample_point_cloud"]


def _readonly(a):
    a = a.view()
    a.flags.writeable = False
    return a


class PointCloud:
    """Points in space.

    points : (n, 3) float64 positions.
    normals : (n, 3) float64 unit normals, or None.
    colors : (n, 3) or (n, 4) float64 linear RGB(A) in [0, 1], or None.
    Arrays are stored read-only.
    """

    def __init__(self, points, normals=None, colors=None):
        p = np.ascontiguousarray(points, dtype=np.float64)
        if p.size == 0:
            p = p.reshape(0, 3)
        if p.ndim != 2 or p.shape[1] != 3:
            raise DurerError(f"points must have shape (n, 3), got {np.shape(points)}")
        if not np.all(np.isfinite(p)):
            raise DurerError("points must be finite")
        self.points = _readonly(p)
        self.normals = None
        if normals is not None:
            n = np.ascontiguousarray(normals, dtype=np.float64)
            if n.shape != p.shape:
                raise DurerError(f"normals must have shape {p.shape}, got {n.shape}")
            self.normals = _readonly(n)
        self.colors = None
        if colors is not None:
            c = np.ascontiguousarray(colors, dtype=np.float64)
            if c.ndim != 2 or len(c) != len(p) or c.shape[1] not in (3, 4):
                raise DurerError(f"colors must have shape ({len(p)}, 3) or ({len(p)}, 4), "
                                 f"got {c.shape}")
            self.colors = _readonly(c)

    def __len__(self) -> int:
        return len(self.points)

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def bounds(self):
        """(2, 3) float64 [min corner, max corner]; DurerError for an empty cloud."""
        if len(self.points) == 0:
            raise DurerError("the bounds of an empty point cloud are undefined")
        return np.stack([self.points.min(axis=0), self.points.max(axis=0)])

    @property
    def centroid(self):
        """(3,) float64 mean of the points."""
        if len(self.points) == 0:
            raise DurerError("the centroid of an empty point cloud is undefined")
        return self.points.mean(axis=0)

    def transformed(self, matrix) -> "PointCloud":
        """The cloud moved by an affine (4, 4) ``new_from_old``; normals by its normal matrix."""
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.allclose(m[3], (0, 0, 0, 1), rtol=0.0, atol=1e-12):
            raise DurerError("transform must be an affine (4, 4) matrix")
        n = None
        if self.normals is not None:
            n = normalize_rows(self.normals @ normal_matrix(m).T)
        return PointCloud(self.points @ m[:3, :3].T + m[:3, 3], n, self.colors)

    def __repr__(self) -> str:
        return f"<PointCloud: {len(self)} points>"


def sample_point_cloud(mesh, n, seed=None) -> PointCloud:
    """``n`` points uniform over ``mesh``'s surface, with interpolated normals (and colours).

    Normals interpolate the mesh's ``vertex_normals`` by the points' barycentric weights and are
    renormalised (a point where they cancel gets its face's normal).  Colours interpolate the
    mesh's vertex colours where it has them.  seed : None, int or numpy Generator.
    """
    s = sample_surface(mesh, n, seed)
    corners = mesh.faces[s.face_index]
    normals = np.einsum("nk,nkd->nd", s.barycentric, mesh.vertex_normals[corners])
    normals = normalize_rows(normals)
    flat = np.linalg.norm(normals, axis=1) == 0.0
    normals[flat] = mesh.face_normals[s.face_index[flat]]
    colors = None
    if mesh.colors is not None:
        colors = np.einsum("nk,nkd->nd", s.barycentric, mesh.colors[corners])
    return PointCloud(s.points, normals, colors)

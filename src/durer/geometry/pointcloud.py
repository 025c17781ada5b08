"""Point clouds and line sets: positions with optional colours, drawn unlit, one pixel wide.

A :class:`PointCloud` is points with optional normals and colours (a scan, a vertex-only PLY,
VRML's PointSet); a :class:`LineSet` is segments between points (VRML's IndexedLineSet,
polylines, wireframes). Renderers draw both unlit: each point or segment takes its own colour,
else its material's (see ``durer.scene.assemble.unlit_color``).
"""

from __future__ import annotations

import numpy as np

from durer.errors import DurerError
from durer.geometry.normals import normal_matrix, normalize_rows
from durer.geometry.sampling import sample_surface
from durer.math.arrays import readonly

__all__ = ["LineSet", "PointCloud", "sample_point_cloud"]


class PointCloud:
    """Points in space.

    points : (n, 3) float64 positions.
    normals : (n, 3) float64 unit normals, or None.
    colors : (n, 3) or (n, 4) float64 linear RGB(A) in [0, 1], or None.
    name : str or None (the object's name once placed in a scene).
    Arrays are stored read-only.
    """

    def __init__(self, points, normals=None, colors=None, name=None):
        self.name = name
        p = np.ascontiguousarray(points, dtype=np.float64)
        if p.size == 0:
            p = p.reshape(0, 3)
        if p.ndim != 2 or p.shape[1] != 3:
            raise DurerError(f"points must have shape (n, 3), got {np.shape(points)}")
        if not np.all(np.isfinite(p)):
            raise DurerError("points must be finite")
        self.points = readonly(p)
        self.normals = None
        if normals is not None:
            n = np.ascontiguousarray(normals, dtype=np.float64)
            if n.shape != p.shape:
                raise DurerError(f"normals must have shape {p.shape}, got {n.shape}")
            self.normals = readonly(n)
        self.colors = None
        if colors is not None:
            c = np.ascontiguousarray(colors, dtype=np.float64)
            if c.ndim != 2 or len(c) != len(p) or c.shape[1] not in (3, 4):
                raise DurerError(f"colors must have shape ({len(p)}, 3) or ({len(p)}, 4), got {c.shape}")
            self.colors = readonly(c)

    @classmethod
    def from_mesh(cls, mesh) -> PointCloud:
        """The vertices of a TriangleMesh with its stored normals and colours (faces dropped)."""
        return cls(mesh.vertices, mesh.normals, mesh.colors, name=mesh.name)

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

    def transformed(self, matrix) -> PointCloud:
        """The cloud moved by an affine (4, 4) ``new_from_old``; normals by its normal matrix."""
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.allclose(m[3], (0, 0, 0, 1), rtol=0.0, atol=1e-12):
            raise DurerError("transform must be an affine (4, 4) matrix")
        n = None
        if self.normals is not None:
            n = normalize_rows(self.normals @ normal_matrix(m).T)
        return PointCloud(self.points @ m[:3, :3].T + m[:3, 3], n, self.colors, self.name)

    def __repr__(self) -> str:
        return f"<PointCloud: {len(self)} points>"


def _points(points, what):
    p = np.ascontiguousarray(points, dtype=np.float64)
    if p.size == 0:
        p = p.reshape(0, 3)
    if p.ndim != 2 or p.shape[1] != 3:
        raise DurerError(f"{what} points must have shape (n, 3), got {np.shape(points)}")
    if not np.all(np.isfinite(p)):
        raise DurerError(f"{what} points must be finite")
    return p


def _rgb(colors, n, what):
    c = np.ascontiguousarray(colors, dtype=np.float64)
    if c.shape != (n, 3) or not np.all(np.isfinite(c)):
        raise DurerError(f"{what} must be finite with shape ({n}, 3), got {np.shape(colors)}")
    return readonly(c)


class LineSet:
    """Straight segments between points.

    points : (n, 3) float64 positions.
    segments : (e, 2) int64 indices into ``points`` of each segment's two ends.
    colors : (n, 3) float64 linear RGB per point, interpolated along each segment, or None.
    segment_colors : (e, 3) float64 linear RGB per segment, or None (not with ``colors``).
    name : str or None.
    Arrays are stored read-only. Use :meth:`from_polylines` for connected runs of points.
    """

    def __init__(self, points, segments, colors=None, segment_colors=None, name=None):
        p = _points(points, "line set")
        e = np.asarray(segments)
        if e.size == 0:
            e = np.zeros((0, 2), np.int64)
        if e.ndim != 2 or e.shape[1] != 2 or not np.issubdtype(e.dtype, np.integer):
            raise DurerError(f"line set segments must be an (e, 2) integer array, got {e.shape} {e.dtype}")
        if e.size and (e.min() < 0 or e.max() >= len(p)):
            bad = int(np.argmax((e < 0).any(axis=1) | (e >= len(p)).any(axis=1)))
            raise DurerError(
                f"line set segment {bad} refers to point {e[bad].tolist()}, out of range ({len(p)} points)"
            )
        if colors is not None and segment_colors is not None:
            raise DurerError("a line set has colours per point or per segment, not both")
        self.points = readonly(p)
        self.segments = readonly(np.ascontiguousarray(e, dtype=np.int64))
        self.colors = None if colors is None else _rgb(colors, len(p), "line set colors")
        self.segment_colors = (
            None if segment_colors is None else _rgb(segment_colors, len(e), "line set segment_colors")
        )
        self.name = name

    @classmethod
    def from_polylines(cls, points, polylines, colors=None, polyline_colors=None, name=None):
        """Segments joining consecutive indices of each polyline (a sequence of point indices;
        a polyline of one index draws nothing). polyline_colors : (k, 3) one colour per polyline."""
        runs = [np.asarray(r, dtype=np.int64).reshape(-1) for r in polylines]
        segs = [np.stack([r[:-1], r[1:]], axis=1) for r in runs]
        seg = np.concatenate(segs) if segs else np.zeros((0, 2), np.int64)
        per_segment = None
        if polyline_colors is not None:
            pc = _rgb(polyline_colors, len(runs), "line set polyline_colors")
            per_segment = np.repeat(pc, [len(s) for s in segs], axis=0)
        return cls(points, seg, colors, per_segment, name)

    @property
    def n_points(self) -> int:
        return len(self.points)

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def bounds(self):
        """(2, 3) float64 [min corner, max corner] of the points; DurerError when there are none."""
        if len(self.points) == 0:
            raise DurerError("the bounds of an empty line set are undefined")
        return np.stack([self.points.min(axis=0), self.points.max(axis=0)])

    def transformed(self, matrix) -> LineSet:
        """The line set moved by a (4, 4) ``new_from_old`` (affine)."""
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4) or not np.allclose(m[3], (0, 0, 0, 1), rtol=0.0, atol=1e-12):
            raise DurerError("transform must be an affine (4, 4) matrix")
        return LineSet(self.points @ m[:3, :3].T + m[:3, 3], self.segments, self.colors, self.segment_colors, self.name)

    def __repr__(self) -> str:
        return f"<LineSet: {self.n_segments} segments, {self.n_points} points>"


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

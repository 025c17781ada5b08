"""Bounding volume hierarchies over triangle meshes, and ray queries against them.

``build_bvh(positions, faces)`` returns a :class:`BVH` of plain arrays (the layout is
documented in :mod:`durer.kernels.bvh`); ``intersect_first`` gives each ray's closest hit and
``intersect_any`` whether anything lies on it (shadow rays). Degenerate triangles (zero area)
are left out of the tree: no ray can hit them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from durer.errors import RenderError
from durer.kernels import bvh as kb
from durer.kernels import intersect as ki

__all__ = ["BVH", "Hits", "build_bvh", "intersect_any", "intersect_first"]


@dataclass(frozen=True)
class BVH:
    """A flattened binned-SAH tree over triangles.

    boxes (k, 12) float64 and links (k, 4) int32: the pair records (durer.kernels.bvh);
    triangles (m, 9) float64: v0, e1, e2 of each kept triangle in leaf order; prim (m,) int32:
    the id reported for each of them (its row of ``faces``, or the ``ids`` given); sphere (4,)
    float64: centre and radius of a sphere around every triangle; depth: the number of levels
    (the traversal stack needs this many entries); n_faces: how many faces were given.
    """

    boxes: np.ndarray
    links: np.ndarray
    triangles: np.ndarray
    prim: np.ndarray
    sphere: np.ndarray
    depth: int
    n_faces: int

    @property
    def n_triangles(self) -> int:
        return len(self.prim)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64 corners of the whole tree (empty box when no triangle was kept)."""
        b = self.boxes[0].reshape(2, 2, 3)  # (child, lo/hi, xyz)
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])


@dataclass(frozen=True)
class Hits:
    """Closest hits of a batch of rays.

    t (r,) float64: the ray parameter of the hit (a distance for unit directions), inf where
    the ray hits nothing; face (r,) int32: the id of the hit triangle, -1 where none; uv (r, 2)
    float64: barycentric weights of the triangle's second and third corners.
    """

    t: np.ndarray
    face: np.ndarray
    uv: np.ndarray

    @property
    def hit(self) -> np.ndarray:
        return self.face >= 0


def _aligned_empty(shape, dtype, align=64):
    """An uninitialised array whose data starts on an ``align``-byte boundary (cache lines)."""
    dtype = np.dtype(dtype)
    n = int(np.prod(shape)) * dtype.itemsize
    raw = np.empty(n + align, np.uint8)
    start = (-raw.ctypes.data) % align
    return raw[start : start + n].view(dtype).reshape(shape)


def _check_mesh(positions, faces):
    try:
        p = np.ascontiguousarray(positions, dtype=np.float64)
        f = np.asarray(faces)
    except (TypeError, ValueError) as exc:
        raise RenderError(f"positions and faces must be numeric arrays: {exc}") from None
    if p.ndim != 2 or p.shape[1] != 3:
        raise RenderError(f"positions must have shape (n, 3), got {p.shape}")
    if f.size == 0:
        f = f.reshape(0, 3)
    if f.ndim != 2 or f.shape[1] != 3:
        raise RenderError(f"faces must have shape (m, 3), got {f.shape}")
    if f.size and not np.issubdtype(f.dtype, np.integer):
        raise RenderError(f"faces must hold integers, got dtype {f.dtype}")
    if f.size and (f.min() < 0 or f.max() >= len(p)):
        raise RenderError(f"faces index vertices {f.min()}..{f.max()}, but there are {len(p)}")
    if not np.isfinite(p).all():
        raise RenderError("positions hold NaN or infinite values")
    return p, np.ascontiguousarray(f, dtype=np.int32)


def build_bvh(positions, faces, ids=None, max_leaf: int = kb.MAX_LEAF) -> BVH:
    """A BVH over the triangles ``faces`` of ``positions``.

    positions (n, 3) float64; faces (m, 3) int; ids (m,) int: what a hit on each face reports
    (default: its row number); max_leaf: the largest leaf the SAH may choose (1..16).
    """
    p, f = _check_mesh(positions, faces)
    if not 1 <= int(max_leaf) <= 16:
        raise RenderError(f"max_leaf must be between 1 and 16, got {max_leaf}")
    rec = np.empty((len(f), 6), np.float32)
    keep = np.empty(len(f), np.int32)
    n = kb.triangle_records(p, f, rec, keep)
    prim = keep[:n].copy()
    size = max(2 * n - 1, 1)
    bounds = np.empty((size, 6), np.float32)
    index = np.zeros(size, np.int32)
    count = np.zeros(size, np.int32)
    used, depth = kb.build_kernel(rec[:n], prim, int(max_leaf), bounds, index, count) if n else (1, 1)
    if n == 0:
        bounds[0, :3], bounds[0, 3:] = np.inf, -np.inf
    size = max(1, (used - 1) // 2)
    boxes, links = _aligned_empty((size, 12), np.float64), np.empty((size, 4), np.int32)
    k = kb.flatten_pairs(bounds, index, count, used, boxes, links)
    triangles = np.empty((n, 9), np.float64)
    kb.pack_triangles(p, f, prim, triangles)
    if ids is not None:
        ids = np.asarray(ids)
        if ids.shape != (len(f),) or (ids.size and not np.issubdtype(ids.dtype, np.integer)):
            raise RenderError(f"ids must be ({len(f)},) integers, got {ids.shape} {ids.dtype}")
        prim = np.ascontiguousarray(ids[prim], dtype=np.int32)
    out = BVH(boxes[:k], links[:k], triangles, prim, _sphere(bounds[0], n), int(depth), len(f))
    for a in (out.boxes, out.links, out.triangles, out.prim, out.sphere):
        a.flags.writeable = False
    return out


def _sphere(root, n):
    """(4,) float64 centre and radius of the root box's circumsphere, a little enlarged."""
    if n == 0:
        return np.array([0.0, 0.0, 0.0, -1.0])
    lo, hi = root[:3].astype(np.float64), root[3:].astype(np.float64)
    c = 0.5 * (lo + hi)
    r = 0.5 * float(np.linalg.norm(hi - lo))
    return np.array([*c, r * (1.0 + 1e-9) + 1e-12 * float(np.abs(c).max() + r)])


def _rays(bvh, origins, directions, t_min, t_max):
    if not isinstance(bvh, BVH):
        raise RenderError(f"expected a BVH from build_bvh, got {type(bvh).__name__}")
    o = np.ascontiguousarray(origins, dtype=np.float64)
    d = np.ascontiguousarray(directions, dtype=np.float64)
    if o.ndim != 2 or o.shape[1] != 3 or d.shape != o.shape:
        raise RenderError(f"origins and directions must both be (r, 3), got {o.shape} and {d.shape}")
    lo = np.ascontiguousarray(np.atleast_1d(np.asarray(t_min, np.float64)))
    hi = np.atleast_1d(np.asarray(t_max, np.float64))
    hi = np.ascontiguousarray(np.where(hi < ki.MISS, hi, ki.MISS))
    for name, a in (("t_min", lo), ("t_max", hi)):
        if a.ndim != 1 or len(a) not in (1, len(o)) or np.isnan(a).any():
            raise RenderError(f"{name} must be a number or one per ray, got shape {a.shape}")
    return o, d, lo, hi


def _reuse(out, n, want):
    """The caller's output arrays when they fit (fresh memory costs page faults: about a third
    of a 2-million-ray cast), else None."""
    if out is None:
        return None
    arrays = out if isinstance(out, tuple) else (out,)
    if len(arrays) != len(want) or any(
        not isinstance(a, np.ndarray)
        or a.shape != (n, *tail)
        or a.dtype != dt
        or not a.flags.c_contiguous
        or not a.flags.writeable
        for a, (tail, dt) in zip(arrays, want)
    ):
        raise RenderError(
            "out does not fit: expected " + ", ".join(f"{(n, *tail)} {np.dtype(dt).name}" for tail, dt in want)
        )
    return arrays


def intersect_first(bvh: BVH, origins, directions, t_min=0.0, t_max=np.inf, out=None) -> Hits:
    """Closest hit of each ray o + t d with t in (t_min, t_max).

    origins, directions (r, 3) float64 (directions need not be unit length; a ray with a NaN
    or infinite component hits nothing); t_min, t_max scalars or (r,); out: a previous
    :class:`Hits` of r rays to fill instead of new arrays. Returns :class:`Hits`.
    """
    o, d, lo, hi = _rays(bvh, origins, directions, t_min, t_max)
    n = len(o)
    given = _reuse(
        None if out is None else (out.t, out.face, out.uv), n, (((), np.float64), ((), np.int32), ((2,), np.float64))
    )
    t, face, uv = given or (np.empty(n), np.empty(n, np.int32), np.empty((n, 2)))
    if n:
        ki.intersect_first_kernel(
            o,
            d,
            lo,
            hi,
            bvh.boxes.reshape(-1),
            bvh.links.reshape(-1),
            bvh.triangles,
            bvh.sphere,
            bvh.prim,
            bvh.depth,
            t,
            face,
            uv,
        )
    return out if given else Hits(t, face, uv)


def intersect_any(bvh: BVH, origins, directions, t_min=0.0, t_max=np.inf, out=None) -> np.ndarray:
    """(r,) bool: whether any triangle lies on each ray o + t d with t in (t_min, t_max);
    out: an (r,) bool array to fill instead of a new one."""
    o, d, lo, hi = _rays(bvh, origins, directions, t_min, t_max)
    given = _reuse(out, len(o), (((), np.bool_),))
    result = given[0] if given else np.empty(len(o), np.bool_)
    if len(o):
        ki.intersect_any_kernel(
            o, d, lo, hi, bvh.boxes.reshape(-1), bvh.links.reshape(-1), bvh.triangles, bvh.sphere, bvh.depth, result
        )
    return result

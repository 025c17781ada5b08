"""Connectivity of a triangle mesh: welding, edges, components, closedness, manifoldness, genus.

Functions take ``faces : (m, 3)`` integer indices (and ``vertices : (n, 3) float64`` where
positions matter).  Topology is about how faces share vertices, so a mesh whose vertices were
split along a seam (a UV or normal discontinuity) must be welded first: see
:func:`weld_vertices`, which :class:`~durer.geometry.mesh.TriangleMesh` applies for you.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from durer.errors import DurerError

__all__ = [
    "MeshTopology",
    "weld_vertices",
    "directed_edges",
    "unique_edges",
    "boundary_edges",
    "euler_characteristic",
    "vertex_components",
    "connected_components",
    "is_closed",
    "is_edge_manifold",
    "is_consistently_oriented",
    "is_vertex_manifold",
    "is_manifold",
    "boundary_loop_count",
    "genus",
]


def _faces(faces):
    f = np.asarray(faces)
    if f.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    if f.ndim != 2 or f.shape[1] != 3 or not np.issubdtype(f.dtype, np.integer):
        raise DurerError(f"faces must be an (m, 3) integer array, got {f.dtype} {f.shape}")
    if f.min() < 0:
        raise DurerError("faces hold a negative vertex index")
    return f.astype(np.int64, copy=False)


def weld_vertices(vertices):
    """Merge vertices that have exactly the same position.

    vertices : (n, 3) float64.
    Returns ``(keep, inverse)``: ``keep`` (k,) int64 indices of the first vertex at each distinct
    position, in order of first appearance, and ``inverse`` (n,) int64 mapping every vertex to its
    welded index, so ``vertices[keep][inverse]`` equals ``vertices`` and the welded faces are
    ``inverse[faces]``.  -0.0 and 0.0 count as the same coordinate.
    """
    v = np.asarray(vertices, dtype=np.float64)
    if v.ndim != 2 or v.shape[1] != 3:
        raise DurerError(f"vertices must have shape (n, 3), got {v.shape}")
    if len(v) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    if not np.all(np.isfinite(v)):
        raise DurerError("cannot weld vertices with non-finite coordinates")
    _, first, inverse = np.unique(v + 0.0, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # number welded vertices by first appearance
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return first[order].astype(np.int64), rank[inverse.reshape(-1)].astype(np.int64)


def vertex_components(n, a, b):
    """Connected components of a graph on vertices 0..n-1 with edges (a[i], b[i]).

    n : int.  a, b : (k,) int.  Returns (n,) int64: each vertex's component, named by the
    smallest vertex index in it.  Union by hooking roots to the smaller root, then pointer
    jumping until every vertex points at its root (vectorised union-find).
    """
    parent = np.arange(n, dtype=np.int64)
    a = np.asarray(a, dtype=np.int64)
    b = np.asarray(b, dtype=np.int64)
    while len(a):
        ra, rb = parent[a], parent[b]  # parent is fully compressed: these are roots
        cross = ra != rb
        a, b, ra, rb = a[cross], b[cross], ra[cross], rb[cross]
        if not len(a):
            break
        np.minimum.at(parent, np.maximum(ra, rb), np.minimum(ra, rb))
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped
    return parent


def _dense(labels):
    """Relabel (k,) ints as 0.. in order of first appearance."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.empty(len(first), dtype=np.int64)
    rank[np.argsort(first, kind="stable")] = np.arange(len(first))
    return rank[inverse.reshape(-1)]


class MeshTopology:
    """The connectivity of a set of faces, each quantity computed once when first asked for.

    faces : (m, 3) int vertex indices.  The module's functions each build one of these; a mesh
    keeps one, so that asking for the genus after ``is_closed`` reuses the edge table.
    """

    def __init__(self, faces):
        self.faces = _faces(faces)
        self.n = int(self.faces.max()) + 1 if len(self.faces) else 0  # vertex index bound

    @cached_property
    def directed(self):
        """(3m, 2) int64 face edges as traversed; rows 3i..3i+2 belong to face i."""
        f = self.faces
        return np.stack([f, np.roll(f, -1, axis=1)], axis=2).reshape(-1, 2)

    @cached_property
    def _table(self):
        d = self.directed
        if len(d) == 0:
            z = np.zeros(0, dtype=np.int64)
            return np.zeros((0, 2), dtype=np.int64), z, z
        lo, hi = d.min(axis=1), d.max(axis=1)
        keys, inverse = np.unique(lo * self.n + hi, return_inverse=True)
        inverse = inverse.reshape(-1)
        counts = np.bincount(inverse, minlength=len(keys))
        return np.stack([keys // self.n, keys % self.n], axis=1), inverse, counts

    @property
    def edges(self):
        """(e, 2) int64 undirected edges (a < b), sorted."""
        return self._table[0]

    @property
    def edge_of_directed(self):
        """(3m,) int64 row of :attr:`edges` for each directed edge."""
        return self._table[1]

    @property
    def edge_face_counts(self):
        """(e,) int64 number of faces using each edge."""
        return self._table[2]

    @cached_property
    def used_vertices(self):
        """(k,) int64 sorted indices of the vertices some face uses."""
        return np.flatnonzero(np.bincount(self.faces.reshape(-1), minlength=self.n))

    @cached_property
    def boundary(self):
        """(b, 2) int64 edges of one face only, as that face traverses them."""
        return self.directed[self.edge_face_counts[self.edge_of_directed] == 1]

    @cached_property
    def vertex_root(self):
        """(n,) int64 connected piece of each vertex, named by its smallest vertex index."""
        return vertex_components(self.n, self.edges[:, 0], self.edges[:, 1])

    @cached_property
    def euler_characteristic(self):
        return int(len(self.used_vertices) - len(self.edges) + len(self.faces))

    @cached_property
    def is_closed(self):
        return bool(len(self.faces) and np.all(self.edge_face_counts == 2))

    @cached_property
    def is_edge_manifold(self):
        f = self.faces
        if len(f) == 0:
            return True
        degenerate = (f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])
        return bool(not degenerate.any() and self.edge_face_counts.max() <= 2)

    @cached_property
    def is_consistently_oriented(self):
        if len(self.faces) == 0:
            return True
        forward = self.directed[:, 0] < self.directed[:, 1]
        e, k = self.edge_of_directed, len(self.edges)
        n_forward = np.bincount(e, weights=forward, minlength=k)
        return bool(n_forward.max() <= 1 and (self.edge_face_counts - n_forward).max() <= 1)

    @cached_property
    def is_vertex_manifold(self):
        if len(self.faces) == 0:
            return True
        # Node 2e + s is edge e seen from its endpoint s (0: edges[e, 0], 1: edges[e, 1]).
        # The corner of face i at f[k] joins the nodes of its two edges seen from f[k]:
        # directed edge 3i + k leaves f[k], directed edge 3i + (k + 2) % 3 enters it.
        e = self.edge_of_directed.reshape(-1, 3)
        v = self.faces
        out_edge, in_edge = e, np.roll(e, 1, axis=1)
        node_out = 2 * out_edge + (self.edges[out_edge, 0] != v)
        node_in = 2 * in_edge + (self.edges[in_edge, 0] != v)
        root = vertex_components(2 * len(self.edges), node_out.reshape(-1), node_in.reshape(-1))
        fans = np.count_nonzero(root == np.arange(len(root)))  # one root per piece
        return bool(fans == len(self.used_vertices))

    @cached_property
    def is_manifold(self):
        return self.is_edge_manifold and self.is_consistently_oriented and self.is_vertex_manifold

    @cached_property
    def components(self):
        if len(self.faces) == 0:
            return np.zeros(0, dtype=np.int64)
        return _dense(self.vertex_root[self.faces[:, 0]])

    @cached_property
    def boundary_loop_count(self):
        b = self.boundary
        if len(b) == 0:
            return 0
        root = vertex_components(self.n, b[:, 0], b[:, 1])
        return int(len(np.unique(root[b[:, 0]])))

    @cached_property
    def genus(self):
        if len(self.faces) == 0:
            return 0
        if not self.is_manifold:
            raise DurerError("genus is defined only for an oriented manifold mesh; this one is not")
        n, root, used, b = self.n, self.vertex_root, self.used_vertices, self.boundary
        chi = (
            np.bincount(root[used], minlength=n)  # V - E + F per piece
            - np.bincount(root[self.edges[:, 0]], minlength=n)
            + np.bincount(root[self.faces[:, 0]], minlength=n)
        )
        loops = np.zeros(n, dtype=np.int64)
        if len(b):
            loop_root = vertex_components(n, b[:, 0], b[:, 1])
            loops = np.bincount(root[np.unique(loop_root[b[:, 0]])], minlength=n)
        pieces = np.unique(root[used])
        twice = 2 - chi[pieces] - loops[pieces]  # 2 - chi - b = 2 g for each piece
        if np.any(twice % 2) or np.any(twice < 0):
            raise DurerError("the Euler characteristic is inconsistent with an oriented surface")
        return int((twice // 2).sum())


def directed_edges(faces):
    """The three edges of every face as traversed: (v0, v1), (v1, v2), (v2, v0).

    faces : (m, 3) int.  Returns (3m, 2) int64; rows 3i, 3i+1, 3i+2 belong to face i.
    """
    return MeshTopology(faces).directed


def unique_edges(faces):
    """Undirected edges of the faces, each once.

    faces : (m, 3) int.  Returns (e, 2) int64 rows ``(a, b)`` with a < b, sorted by a then b.
    """
    return MeshTopology(faces).edges


def boundary_edges(faces):
    """Edges used by exactly one face, in the direction that face traverses them.

    faces : (m, 3) int.  Returns (b, 2) int64.  Walking them head to tail follows the holes'
    rims, with the surface on the left when seen from outside.
    """
    return MeshTopology(faces).boundary


def euler_characteristic(faces):
    """V - E + F, with V the number of distinct vertices the faces use.

    Unused vertices are not counted (each would add 1).  faces : (m, 3) int.  Returns an int:
    2 for a sphere, 0 for a torus, 1 for a disc.
    """
    return MeshTopology(faces).euler_characteristic


def connected_components(faces):
    """Which connected piece each face belongs to (faces sharing a vertex are connected).

    faces : (m, 3) int.  Returns (m,) int64 labels 0..k-1, numbered by first face; the number of
    pieces is ``labels.max() + 1``.
    """
    return MeshTopology(faces).components


def is_closed(faces):
    """True when every edge is shared by exactly two faces (a watertight surface).

    faces : (m, 3) int.  A mesh without faces is not closed.
    """
    return MeshTopology(faces).is_closed


def is_edge_manifold(faces):
    """True when no edge is used by more than two faces and no face repeats a vertex."""
    return MeshTopology(faces).is_edge_manifold


def is_consistently_oriented(faces):
    """True when no directed edge occurs twice, so two faces on an edge traverse it oppositely."""
    return MeshTopology(faces).is_consistently_oriented


def is_vertex_manifold(faces):
    """True when the faces around every vertex form one fan (one disc or half-disc).

    Two cones touching at their apex fail this although every edge has two faces.  Each vertex's
    incident edges are graph nodes, each face corner links the corner's two edges; the vertex is
    manifold when its nodes form one connected piece.  faces : (m, 3) int.
    """
    return MeshTopology(faces).is_vertex_manifold


def is_manifold(faces):
    """True for an oriented 2-manifold (with or without boundary).

    Edge-manifold (every edge in one or two faces, no face repeating a vertex), consistently
    oriented (two faces sharing an edge traverse it in opposite directions), and vertex-manifold
    (the faces around each vertex form a single fan).  faces : (m, 3) int.
    """
    return MeshTopology(faces).is_manifold


def boundary_loop_count(faces):
    """Number of holes: connected loops of boundary edges (for a manifold mesh).

    faces : (m, 3) int.  Returns an int, 0 for a closed mesh.
    """
    return MeshTopology(faces).boundary_loop_count


def genus(faces):
    """Number of handles of an oriented manifold surface, summed over its connected pieces.

    For one connected piece with Euler characteristic chi and b boundary loops,
    g = (2 - chi - b) / 2: 0 for a sphere or a disc, 1 for a torus or a torus with a hole.  For a
    mesh of several pieces the pieces' genera are added (two spheres: 0; sphere + torus: 1).
    faces : (m, 3) int.  Returns an int.
    Raises DurerError if the mesh is not an oriented manifold (see :func:`is_manifold`), where
    genus is not defined.
    """
    return MeshTopology(faces).genus

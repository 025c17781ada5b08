"""The triangle mesh: plain arrays, a triangle is a row of indices into them.

Derived quantities (normals, areas, topology) are cached properties that call pure functions;
cached arrays are read-only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from durer.errors import DurerError
from durer.geometry import measure
from durer.geometry import normals as _normals
from durer.geometry import topology as _topology
from durer.math.arrays import readonly

__all__ = ["TriangleMesh", "MeshMaterial", "concatenate"]


@dataclass
class MeshMaterial:
    """A material as mesh files describe it (the fields of Wavefront MTL).

    Colours are linear RGB in [0, 1]. Texture maps are paths as written in the file, resolved
    against the file's folder, plus the decoded image where it could be read.
    """

    name: str = "default"
    ka: tuple = (0.0, 0.0, 0.0)  # ambient colour (Ka)
    kd: tuple = (0.8, 0.8, 0.8)  # diffuse colour (Kd)
    ks: tuple = (0.0, 0.0, 0.0)  # specular colour (Ks)
    ke: tuple = (0.0, 0.0, 0.0)  # emissive colour (Ke)
    ns: float = 0.0  # specular exponent (Ns)
    opacity: float = 1.0  # d, or 1 - Tr
    illum: int = 2  # illumination model number
    diffuse_map: str | None = None  # map_Kd path
    bump_map: str | None = None  # map_bump / bump path
    diffuse_image: np.ndarray | None = field(default=None, repr=False)  # (h, w, c) uint8, row 0 top
    bump_image: np.ndarray | None = field(default=None, repr=False)


class TriangleMesh:
    """A triangle mesh.

    vertices : (n, 3) float64 positions.
    faces : (m, 3) int32 (int64 above 2**31 vertices) indices, counter-clockwise seen from
        outside.
    normals : (n, 3) float64 per-vertex normals, or None (then derived, area-weighted).
    uvs : (n, 2) float64 texture coordinates (u right, v up), or None.
    colors : (n, 3) or (n, 4) float64 linear RGB(A) in [0, 1], or None.
    face_groups : (m,) int32 index of each face's group (``group_names``, ``materials``), or None.

    Attributes are per vertex; file readers split a vertex where its attributes differ between
    faces (an OBJ seam), and topology (edges, genus, closedness) is computed on vertices welded
    by exact position, so such seams do not open the surface.

    The arrays are read-only and derived quantities are computed once, on first use; the mesh
    keeps views of the arrays it was given, so do not modify those afterwards.
    """

    def __init__(
        self,
        vertices,
        faces,
        *,
        normals=None,
        uvs=None,
        colors=None,
        face_groups=None,
        group_names=None,
        materials=None,
        name=None,
        _faces_in_range=False,
    ):
        # _faces_in_range: private, for file readers that have just checked every index of
        # integer ``faces`` against len(vertices); it skips only the min / max scan.
        v = np.ascontiguousarray(vertices, dtype=np.float64)
        if v.ndim != 2 or v.shape[1] != 3:
            v = v.reshape(-1, 3) if v.size == 0 else v
            if v.ndim != 2 or v.shape[1] != 3:
                raise DurerError(f"vertices must have shape (n, 3), got {np.shape(vertices)}")
        f = np.asarray(faces)
        if f.size == 0:
            f = f.reshape(0, 3)
        if f.ndim != 2 or f.shape[1] != 3:
            raise DurerError(f"faces must have shape (m, 3), got {np.shape(faces)}")
        if f.size and not np.issubdtype(f.dtype, np.integer):
            if not np.all(np.equal(np.mod(f, 1), 0)):
                raise DurerError("faces must hold integer vertex indices")
        itype = np.int32 if len(v) < 2**31 else np.int64
        checked = _faces_in_range and f.dtype.kind in "iu"  # integers: the cast keeps them
        f = np.ascontiguousarray(f, dtype=itype)
        if f.size and not checked and (f.min() < 0 or f.max() >= len(v)):
            raise DurerError(
                f"face index out of range: indices span [{f.min()}, {f.max()}] but there are {len(v)} vertices"
            )
        self.vertices = readonly(v)
        self.faces = readonly(f)
        self.normals = self._per_vertex(normals, 3, "normals")
        self.uvs = self._per_vertex(uvs, 2, "uvs")
        self.colors = None
        if colors is not None:
            c = np.ascontiguousarray(colors, dtype=np.float64)
            if c.ndim != 2 or c.shape != (len(v), c.shape[1]) or c.shape[1] not in (3, 4):
                raise DurerError(f"colors must have shape (n, 3) or (n, 4), got {c.shape}")
            self.colors = readonly(c)
        self.face_groups = None
        if face_groups is not None:
            g = np.ascontiguousarray(face_groups, dtype=np.int32)
            if g.shape != (len(f),):
                raise DurerError(f"face_groups must have shape ({len(f)},), got {g.shape}")
            self.face_groups = readonly(g)
        self.group_names = list(group_names) if group_names is not None else []
        self.materials = list(materials) if materials is not None else []
        self.name = name

    def _per_vertex(self, a, k, what):
        if a is None:
            return None
        a = np.ascontiguousarray(a, dtype=np.float64)
        if a.shape != (len(self.vertices), k):
            raise DurerError(f"{what} must have shape ({len(self.vertices)}, {k}), got {a.shape}")
        return readonly(a)

    @property
    def n_vertices(self) -> int:
        return len(self.vertices)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    def __repr__(self) -> str:
        name = f" {self.name!r}" if self.name else ""
        return f"<TriangleMesh{name}: {self.n_vertices} vertices, {self.n_faces} faces>"

    # --- shape: normals, sizes, bounds -------------------------------------------------------

    @cached_property
    def face_normals(self):
        """(m, 3) float64 unit outward face normals; zero for degenerate faces."""
        return readonly(_normals.face_normals(self.vertices, self.faces))

    @cached_property
    def vertex_normals(self):
        """(n, 3) float64 unit vertex normals: the stored ``normals``, else derived.

        Derived normals are area weighted (:func:`~durer.geometry.normals.
        vertex_normals_area_weighted`) over the welded mesh, so vertices split along a UV seam
        get the same smooth normal; vertices without area around them get +Y.
        """
        if self.normals is not None:
            return self.normals
        w = self.welded
        n = _normals.vertex_normals_area_weighted(w.vertices, w.faces)
        return readonly(n[self.weld_map] if w is not self else n)

    @cached_property
    def face_areas(self):
        """(m,) float64 triangle areas."""
        return readonly(measure.face_areas(self.vertices, self.faces))

    @cached_property
    def area(self) -> float:
        """Total surface area."""
        return float(self.face_areas.sum())

    @cached_property
    def volume(self) -> float:
        """Enclosed volume, positive for a closed outward-facing mesh (meaningless when open)."""
        return measure.signed_volume(self.vertices, self.faces)

    @cached_property
    def bounds(self):
        """(2, 3) float64 axis-aligned box: [min corner, max corner] of all vertices."""
        return readonly(measure.bounding_box(self.vertices))

    @property
    def extents(self):
        """(3,) float64 size of the bounding box along x, y, z."""
        return self.bounds[1] - self.bounds[0]

    @property
    def center(self):
        """(3,) float64 centre of the bounding box."""
        return 0.5 * (self.bounds[0] + self.bounds[1])

    @property
    def diagonal(self) -> float:
        """Length of the bounding box's diagonal."""
        return float(np.linalg.norm(self.extents))

    @cached_property
    def centroid(self):
        """(3,) float64 area-weighted centre of the surface."""
        return readonly(measure.area_centroid(self.vertices, self.faces))

    # --- topology, on vertices welded by position ---------------------------------------------

    @cached_property
    def _weld(self):
        return _topology.weld_vertices(self.vertices)

    @property
    def weld_map(self):
        """(n,) int64 index of each vertex in :attr:`welded`."""
        return self._weld[1]

    @cached_property
    def welded(self) -> TriangleMesh:
        """This mesh with vertices of equal position merged (faces, groups and materials kept).

        Per-vertex attributes (normals, UVs, colours) are dropped, as merged vertices may
        disagree.  The mesh itself when no two vertices share a position.
        """
        keep, inverse = self._weld
        if len(keep) == self.n_vertices:
            return self
        return TriangleMesh(
            self.vertices[keep],
            inverse[self.faces],
            face_groups=self.face_groups,
            group_names=self.group_names,
            materials=self.materials,
            name=self.name,
        )

    @cached_property
    def topology(self) -> _topology.MeshTopology:
        """Connectivity of the welded faces (edges, pieces, manifoldness), computed lazily."""
        return _topology.MeshTopology(self.welded.faces)

    def _original_index(self, welded_index):
        return welded_index if self.welded is self else self._weld[0][welded_index]

    @cached_property
    def edges(self):
        """(e, 2) int64 undirected edges of the welded mesh, each once, as indices into
        ``vertices`` (the first vertex at each welded position)."""
        return readonly(self._original_index(self.topology.edges))

    @cached_property
    def boundary_edges(self):
        """(b, 2) int64 edges used by one face only (welded), in that face's direction."""
        return readonly(self._original_index(self.topology.boundary))

    @cached_property
    def euler_characteristic(self) -> int:
        """V - E + F of the welded mesh, counting only vertices that faces use."""
        return self.topology.euler_characteristic

    @cached_property
    def is_closed(self) -> bool:
        """True when every welded edge is shared by exactly two faces (watertight)."""
        return self.topology.is_closed

    @cached_property
    def is_manifold(self) -> bool:
        """True for an oriented 2-manifold: edge- and vertex-manifold, consistently wound."""
        return self.topology.is_manifold

    @cached_property
    def genus(self) -> int:
        """Handles of the welded surface, summed over its pieces.

        See :func:`durer.geometry.topology.genus`; raises DurerError when the mesh is not an
        oriented manifold.
        """
        return self.topology.genus

    @cached_property
    def components(self):
        """(m,) int64 label of each face's connected piece (welded), numbered from 0."""
        return readonly(self.topology.components)

    @property
    def n_components(self) -> int:
        """Number of connected pieces."""
        return int(self.components.max()) + 1 if self.n_faces else 0

    # --- new meshes -------------------------------------------------------------------------

    def _replace(self, **changes) -> TriangleMesh:
        args = dict(
            vertices=self.vertices,
            faces=self.faces,
            normals=self.normals,
            uvs=self.uvs,
            colors=self.colors,
            face_groups=self.face_groups,
            group_names=self.group_names,
            materials=self.materials,
            name=self.name,
        )
        args.update(changes)
        return TriangleMesh(args.pop("vertices"), args.pop("faces"), **args)

    def copy(self) -> TriangleMesh:
        """A mesh with copies of every array (materials are shared)."""

        def dup(a):
            return None if a is None else a.copy()

        return self._replace(
            vertices=self.vertices.copy(),
            faces=self.faces.copy(),
            normals=dup(self.normals),
            uvs=dup(self.uvs),
            colors=dup(self.colors),
            face_groups=dup(self.face_groups),
        )

    def transformed(self, matrix) -> TriangleMesh:
        """This mesh moved by an affine transform.

        matrix : (4, 4) float64 ``new_from_old`` acting on column vectors, bottom row
        (0, 0, 0, 1).  Stored normals are mapped by the normal matrix (inverse transpose) and
        renormalised.  A mirroring transform (negative determinant) also reverses each face's
        winding, so faces stay counter-clockwise seen from outside.
        """
        m = np.asarray(matrix, dtype=np.float64)
        if m.shape != (4, 4):
            raise DurerError(f"transform must have shape (4, 4), got {m.shape}")
        if not np.allclose(m[3], (0.0, 0.0, 0.0, 1.0), rtol=0.0, atol=1e-12):
            raise DurerError(f"transform is not affine: bottom row is {m[3].tolist()}")
        normal_from_old = _normals.normal_matrix(m)  # validates: finite, not singular
        faces = self.faces[:, ::-1] if np.linalg.det(m[:3, :3]) < 0 else self.faces
        n = None if self.normals is None else _normals.normalize_rows(self.normals @ normal_from_old.T)
        return self._replace(vertices=self.vertices @ m[:3, :3].T + m[:3, 3], faces=faces, normals=n)

    def triangle_soup(self, flat_normals: bool = False) -> TriangleMesh:
        """A mesh where every face has its own three vertices (3m vertices, faces 0..3m-1).

        Attributes are copied to the corners.  Normals are this mesh's ``vertex_normals`` at
        the corners (the shading does not change), or each face's normal if ``flat_normals``.
        """
        corners = self.faces.reshape(-1)
        if flat_normals:
            n = np.repeat(self.face_normals, 3, axis=0)
        else:
            n = self.vertex_normals[corners]

        def pick(a):
            return None if a is None else a[corners]

        return self._replace(
            vertices=self.vertices[corners],
            faces=np.arange(len(corners)).reshape(-1, 3),
            normals=n,
            uvs=pick(self.uvs),
            colors=pick(self.colors),
        )


def _groups_of(mesh):
    """(face group (m,), names, materials) of a mesh, one default group if it has none."""
    n = max(len(mesh.group_names), len(mesh.materials))
    if mesh.face_groups is not None and mesh.n_faces:
        n = max(n, int(mesh.face_groups.max()) + 1)
    n = max(n, 1)
    names = list(mesh.group_names) + [mesh.name or "default"] * (n - len(mesh.group_names))
    materials = list(mesh.materials) + [MeshMaterial()] * (n - len(mesh.materials))
    groups = mesh.face_groups if mesh.face_groups is not None else np.zeros(mesh.n_faces, int)
    return groups, names, materials


def concatenate(meshes, name=None) -> TriangleMesh:
    """One mesh holding all the given meshes' vertices and faces.

    meshes : sequence of TriangleMesh.  Faces are re-indexed; each mesh's groups and materials
    are appended (a mesh without groups contributes one group named after it with a default
    material), so every face keeps its material.  Normals are kept if any mesh has them (the
    others contribute their derived ``vertex_normals``); UVs if any mesh has them (zeros for
    the others); colours if any has them (opaque white for the others, RGBA if any is RGBA).
    Groups are kept if any mesh has groups or materials.
    """
    meshes = list(meshes)
    if not meshes or not all(isinstance(m, TriangleMesh) for m in meshes):
        raise DurerError("concatenate needs a non-empty sequence of TriangleMesh")
    offsets = np.cumsum([0] + [m.n_vertices for m in meshes])
    faces = np.concatenate([m.faces.astype(np.int64) + o for m, o in zip(meshes, offsets)])
    normals = uvs = colors = None
    if any(m.normals is not None for m in meshes):
        normals = np.concatenate([m.vertex_normals for m in meshes])
    if any(m.uvs is not None for m in meshes):
        uvs = np.concatenate([m.uvs if m.uvs is not None else np.zeros((m.n_vertices, 2)) for m in meshes])
    if any(m.colors is not None for m in meshes):
        k = max(m.colors.shape[1] for m in meshes if m.colors is not None)
        parts = []
        for m in meshes:
            c = np.ones((m.n_vertices, k))
            if m.colors is not None:
                c[:, : m.colors.shape[1]] = m.colors
            parts.append(c)
        colors = np.concatenate(parts)
    face_groups, names, materials = None, [], []
    if any(m.face_groups is not None or m.materials for m in meshes):
        parts = []
        for m in meshes:
            g, n, mat = _groups_of(m)
            parts.append(np.asarray(g, dtype=np.int64) + len(names))
            names += n
            materials += mat
        face_groups = np.concatenate(parts)
    return TriangleMesh(
        np.concatenate([m.vertices for m in meshes]),
        faces,
        normals=normals,
        uvs=uvs,
        colors=colors,
        face_groups=face_groups,
        group_names=names,
        materials=materials,
        name=name,
    )

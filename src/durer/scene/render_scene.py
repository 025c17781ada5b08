"""The flattened scene that renderers read: world-space arrays and small tables.

A :class:`RenderScene` is what a scene description becomes after every mesh has been placed in
the world: one set of vertex arrays, one face list, a material id and an object id per face,
the lights in world coordinates, and the unlit line segments and points (their colours
resolved, see :func:`unlit_color`). Renderers read nothing else.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from durer.errors import DurerWarning, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.scene.light import Light
from durer.scene.material import Material

__all__ = ["Instance", "ShapeInstance", "RenderScene", "SHAPE_KINDS", "unlit_color", "primitive_arrays"]

#: Analytic shapes, in object space: a unit sphere at the origin, the plane y = 0 facing +Y
#: (texture coordinates (x, -z)), the box [-1, 1]^3. The ids match durer.kernels.layout.SHAPE_*.
SHAPE_KINDS = {"sphere": 0, "plane": 1, "box": 2}


@dataclass
class Instance:
    """One placement of a mesh (or a PointCloud or LineSet, drawn unlit) in the world.

    material : overrides the mesh's own materials (from its file) for every face; None keeps them
        (or the default material where the mesh has none).
    world_from_object : (4, 4) float64 model matrix; identity when None.
    """

    mesh: TriangleMesh
    material: Material | None = None
    world_from_object: np.ndarray | None = None
    name: str | None = None


@dataclass
class ShapeInstance:
    """An analytic shape placed in the world: exact for the ray tracer, tessellated for rasterizing.

    kind : "sphere", "plane" or "box" (see SHAPE_KINDS); world_from_object : (4, 4) or None.
    extent : half-size of the square that stands for the infinite plane when rasterized.
    """

    kind: str
    material: Material | None = None
    world_from_object: np.ndarray | None = None
    name: str | None = None
    extent: float = 100.0

    def __post_init__(self):
        if self.kind not in SHAPE_KINDS:
            raise SceneError(f"shape kind must be one of {', '.join(SHAPE_KINDS)}, got {self.kind!r}")
        if not float(self.extent) > 0:
            raise SceneError(f"shape extent must be > 0, got {self.extent}")

    def tessellate(self) -> TriangleMesh:
        """The triangle mesh that stands for the shape in object space."""
        from durer.geometry import primitives as prim

        if self.kind == "sphere":
            return prim.uv_sphere(1.0, 96, 48, uvs=True)
        if self.kind == "box":
            return prim.box(2.0)
        e = float(self.extent)
        mesh = prim.plane_grid(2 * e, 2 * e, 1, 1)
        return TriangleMesh(mesh.vertices, mesh.faces, normals=mesh.normals,
                            uvs=np.c_[mesh.vertices[:, 0], -mesh.vertices[:, 2]])


def _readonly(*arrays):
    for a in arrays:
        a.flags.writeable = False


@dataclass(frozen=True)
class RenderScene:
    """World-space geometry and tables, the renderers' only input.

    positions : (n, 3) float64; normals : (n, 3) float64 unit; uvs : (n, 2) float64 (zeros where
    a mesh has none); colors : (n, 3) float64 vertex colours (ones where none);
    faces : (m, 3) int32, counter-clockwise seen from the front; face_material : (m,) int32 row
    of ``materials``; face_object : (m,) int32 row of ``object_names``.
    line_positions : (L, 2, 3) float64 world end points of each segment; line_colors : (L, 2, 3)
    float32 linear RGB at each end; line_object : (L,) int32. point_positions : (P, 3) float64;
    point_colors : (P, 3) float32; point_object : (P,) int32. All empty by default.
    """

    positions: np.ndarray
    normals: np.ndarray
    uvs: np.ndarray
    colors: np.ndarray
    faces: np.ndarray
    face_material: np.ndarray
    face_object: np.ndarray
    materials: tuple = ()
    lights: tuple = ()
    object_names: tuple = ()
    has_uvs: bool = False
    face_shape: np.ndarray | None = None  # (m,) int32: the analytic shape a face stands for, or -1
    shape_type: np.ndarray | None = None  # (s,) int32 SHAPE_KINDS id
    shape_world_from_object: np.ndarray | None = None  # (s, 4, 4) float64
    shape_material: np.ndarray | None = None  # (s,) int32
    shape_object: np.ndarray | None = None  # (s,) int32
    line_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3)))
    line_colors: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 3), np.float32))
    line_object: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    point_positions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    point_colors: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    point_object: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    outside_view: int = 0  # shapes flatten left out as outside the camera's view
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_lines(self) -> int:
        return len(self.line_positions)

    @property
    def n_points(self) -> int:
        return len(self.point_positions)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64 [min, max] corner of the positions that faces use, the segments' ends
        and the points."""
        if "bounds" not in self._cache:
            if len(self.faces) == 0 and self.n_lines == 0 and self.n_points == 0:
                raise SceneError("the scene has no geometry")
            parts = [self.line_positions.reshape(-1, 3), self.point_positions]
            if len(self.faces):
                parts.append(self.positions[np.unique(self.faces)]
                             if len(self.faces) * 3 < len(self.positions) else self.positions)
            used = np.concatenate(parts) if self.n_lines or self.n_points else parts[2]
            self._cache["bounds"] = np.stack([used.min(axis=0), used.max(axis=0)])
        return self._cache["bounds"]

    @classmethod
    def from_instances(cls, instances, lights=()) -> "RenderScene":
        """Place meshes and shapes in the world (``Instance``, ``ShapeInstance``, or bare meshes)."""
        given = [i if isinstance(i, (Instance, ShapeInstance)) else Instance(i) for i in instances]
        shapes = [(k, i) for k, i in enumerate(given) if isinstance(i, ShapeInstance)]
        instances = [Instance(i.tessellate(), i.material, i.world_from_object, i.name or i.kind)
                     if isinstance(i, ShapeInstance) else i for i in given]
        for i in instances:
            if not isinstance(i.mesh, (TriangleMesh, PointCloud, LineSet)):
                raise SceneError(f"an instance needs a TriangleMesh, PointCloud or LineSet, got "
                                 f"{type(i.mesh).__name__}")
        for light in lights:
            if not isinstance(light, Light):
                raise SceneError(f"lights must be durer lights, got {type(light).__name__}")
        materials: list[Material] = []
        index: dict[int, int] = {}

        def material_id(m: Material) -> int:
            if id(m) not in index:
                index[id(m)] = len(materials)
                materials.append(m)
            return index[id(m)]

        converted: dict[int, Material] = {}

        def from_file(mm) -> int:  # one durer material per mesh-file material, per scene
            if mm is None:
                return material_id(_DEFAULT)
            if id(mm) not in converted:
                converted[id(mm)] = Material.from_mesh_material(mm)
            return material_id(converted[id(mm)])

        prims = [(k, i.mesh, i.world_from_object, i.material) for k, i in enumerate(instances)
                 if not isinstance(i.mesh, TriangleMesh)]
        parts = [_place(inst, k, material_id, from_file) if isinstance(inst.mesh, TriangleMesh)
                 else _NO_PART for k, inst in enumerate(instances)]
        offsets = np.cumsum([0] + [len(p[0]) for p in parts])
        if offsets[-1] >= 2**31:
            raise SceneError("more than 2**31 vertices in one scene")
        cat = (lambda j, shape, dt: np.concatenate([p[j] for p in parts]).astype(dt)
               if parts else np.zeros(shape, dt))
        faces = (np.concatenate([p[4] + o for p, o in zip(parts, offsets)]).astype(np.int32)
                 if parts else np.zeros((0, 3), np.int32))
        scene = cls(positions=cat(0, (0, 3), np.float64), normals=cat(1, (0, 3), np.float64),
                    uvs=cat(2, (0, 2), np.float64), colors=cat(3, (0, 3), np.float64), faces=faces,
                    face_material=cat(5, (0,), np.int32), face_object=cat(6, (0,), np.int32),
                    materials=tuple(materials), lights=tuple(lights),
                    object_names=tuple(i.name or i.mesh.name or f"object{k}" for k, i in enumerate(instances)),
                    has_uvs=any(getattr(i.mesh, "uvs", None) is not None for i in instances),
                    **_shape_arrays(shapes, parts, material_id), **primitive_arrays(prims))
        _readonly(*(getattr(scene, name) for name in ARRAY_FIELDS))
        return scene


#: The RenderScene fields that are arrays (stored read-only).
ARRAY_FIELDS = ("positions", "normals", "uvs", "colors", "faces", "face_material", "face_object",
                "face_shape", "shape_type", "shape_world_from_object", "shape_material",
                "shape_object", "line_positions", "line_colors", "line_object", "point_positions",
                "point_colors", "point_object")


def unlit_color(material: Material | None) -> np.ndarray:
    """(3,) float64 linear RGB of points and lines that carry no colours of their own.

    VRML's rule: they are unlit, drawn in the material's emissive colour; a material that does
    not emit gives its base colour (so ``Material(color=c)`` draws in c); none gives white.
    """
    if material is None:
        return np.ones(3)
    emissive = np.asarray(material.emissive, np.float64)
    return emissive if emissive.any() else np.asarray(material.color, np.float64)


def primitive_arrays(items) -> dict:
    """The line and point arrays of a RenderScene (keyword arguments of its constructor).

    items : (object index, LineSet or PointCloud, world_from_object (4, 4) or None, Material or
    None), in order. Colours: per point, per segment, else ``unlit_color(material)``.
    """
    lines, points = [], []
    faded = 0
    for k, g, m, material in items:
        m = np.eye(4) if m is None else np.asarray(m, np.float64)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise SceneError(f"object {k}: world_from_object must be a finite 4x4 matrix")
        p = g.points @ m[:3, :3].T + m[:3, 3]
        if isinstance(g, LineSet):
            if g.colors is not None:
                c = g.colors[g.segments]
            elif g.segment_colors is not None:
                c = np.repeat(g.segment_colors[:, None], 2, axis=1)
            else:
                c = np.broadcast_to(unlit_color(material), (g.n_segments, 2, 3))
            lines.append((p[g.segments], c, np.full(g.n_segments, k, np.int32)))
            continue
        c = np.broadcast_to(unlit_color(material), p.shape) if g.colors is None else g.colors[:, :3]
        if g.colors is not None and g.colors.shape[1] == 4:
            faded += int(np.count_nonzero(g.colors[:, 3] < 1.0))
        points.append((p, c, np.full(len(p), k, np.int32)))
    if faded:
        warnings.warn(f"{faded} points have alpha < 1: points are drawn opaque", DurerWarning,
                      stacklevel=3)

    def cat(parts, j, shape, dtype):
        return np.concatenate([q[j] for q in parts]).astype(dtype) if parts else np.zeros(shape, dtype)

    return {"line_positions": cat(lines, 0, (0, 2, 3), np.float64),
            "line_colors": cat(lines, 1, (0, 2, 3), np.float32),
            "line_object": cat(lines, 2, (0,), np.int32),
            "point_positions": cat(points, 0, (0, 3), np.float64),
            "point_colors": cat(points, 1, (0, 3), np.float32),
            "point_object": cat(points, 2, (0,), np.int32)}


_NO_PART = (np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 2)), np.zeros((0, 3)),
            np.zeros((0, 3), np.int64), np.zeros(0, np.int32), np.zeros(0, np.int32))


def _shape_arrays(shapes, parts, material_id):
    """The analytic-shape table, and for every face the shape it tessellates (or -1)."""
    counts = [len(p[4]) for p in parts]
    face_shape = np.full(sum(counts), -1, np.int32)
    starts = np.cumsum([0] + counts)
    mats, xforms = [], []
    for s, (k, inst) in enumerate(shapes):
        face_shape[starts[k]:starts[k + 1]] = s
        mats.append(parts[k][5][0] if counts[k] else material_id(inst.material or _DEFAULT))
        xforms.append(np.eye(4) if inst.world_from_object is None else np.asarray(inst.world_from_object, np.float64))
    return dict(face_shape=face_shape,
                shape_type=np.array([SHAPE_KINDS[i.kind] for _, i in shapes], np.int32),
                shape_world_from_object=np.array(xforms, np.float64).reshape(-1, 4, 4),
                shape_material=np.array(mats, np.int32),
                shape_object=np.array([k for k, _ in shapes], np.int32))


#: Coordinates durer renders: its buffers are float32, and products of larger ones overflow.
MAX_COORDINATE = 1e30


def check_vertices(vertices, who) -> None:
    """SceneError naming ``who`` when a vertex is not finite or beyond +-MAX_COORDINATE."""
    ok = np.abs(vertices) < MAX_COORDINATE  # False for NaN and infinity too
    if not ok.all():
        i = int(np.flatnonzero(~ok.all(axis=1))[0])
        raise SceneError(f"mesh {who}: vertex {i} {vertices[i].tolist()} is not finite or beyond "
                         f"+-{MAX_COORDINATE:g} (durer renders in float32; rescale the model)")


def _place(inst: Instance, k: int, material_id, from_file):
    """One instance's arrays in world space: positions, normals, uvs, colours, faces, ids."""
    mesh = inst.mesh
    m = np.eye(4) if inst.world_from_object is None else np.asarray(inst.world_from_object, np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise SceneError(f"instance {inst.name or k}: world_from_object must be a finite 4x4 matrix")
    check_vertices(mesh.vertices, mesh.name or k)
    lin = m[:3, :3]
    det = np.linalg.det(lin)
    if abs(det) < 1e-300:
        raise SceneError(f"instance {inst.name or k}: world_from_object is singular")
    pos = mesh.vertices @ lin.T + m[:3, 3]
    nrm = np.asarray(mesh.vertex_normals, dtype=np.float64) @ np.linalg.inv(lin)  # inverse transpose
    length = np.linalg.norm(nrm, axis=1, keepdims=True)
    nrm = np.divide(nrm, length, out=np.zeros_like(nrm), where=length > 0)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if det < 0:  # a mirror flips the winding; swap two corners to keep the front counter-clockwise
        faces = faces[:, [0, 2, 1]]
    n = len(pos)
    uvs = mesh.uvs if mesh.uvs is not None else np.zeros((n, 2))
    colors = mesh.colors[:, :3] if mesh.colors is not None else np.ones((n, 3))
    fmat = np.empty(len(faces), np.int32)
    if inst.material is not None:
        fmat[:] = material_id(inst.material)
    elif mesh.materials and mesh.face_groups is not None:
        ids = np.array([from_file(mm) for mm in mesh.materials], dtype=np.int32)
        groups = np.clip(mesh.face_groups, 0, len(ids) - 1)
        fmat[:] = ids[groups]
    else:
        fmat[:] = material_id(_DEFAULT)
    return pos, nrm, uvs, colors, faces, fmat, np.full(len(faces), k, np.int32)


_DEFAULT = Material(name="default")

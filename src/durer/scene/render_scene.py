"""The flattened scene that renderers read: world-space arrays and small tables.

A :class:`RenderScene` is what a scene description becomes after every mesh has been placed in
the world: one set of vertex arrays, one face list, a material id and an object id per face,
and the lights in world coordinates. Renderers read nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.scene.light import Light
from durer.scene.material import Material

__all__ = ["Instance", "ShapeInstance", "RenderScene", "SHAPE_KINDS"]

#: Analytic shapes, in object space: a unit sphere at the origin, the plane y = 0 facing +Y
#: (texture coordinates (x, -z)), the box [-1, 1]^3. The ids match durer.kernels.layout.SHAPE_*.
SHAPE_KINDS = {"sphere": 0, "plane": 1, "box": 2}


@dataclass
class Instance:
    """One placement of a mesh in the world.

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
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def bounds(self) -> np.ndarray:
        """(2, 3) float64 [min, max] corner of the positions that faces use."""
        if "bounds" not in self._cache:
            if len(self.faces) == 0:
                raise SceneError("the scene has no geometry")
            used = self.positions[np.unique(self.faces)] if len(self.faces) * 3 < len(self.positions) else self.positions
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
            if not isinstance(i.mesh, TriangleMesh):
                raise SceneError(f"an instance needs a TriangleMesh, got {type(i.mesh).__name__}")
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

        parts = [_place(inst, k, material_id, from_file) for k, inst in enumerate(instances)]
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
                    has_uvs=any(i.mesh.uvs is not None for i in instances),
                    **_shape_arrays(shapes, parts, material_id))
        _readonly(scene.positions, scene.normals, scene.uvs, scene.colors, scene.faces,
                  scene.face_material, scene.face_object, scene.face_shape, scene.shape_type,
                  scene.shape_world_from_object, scene.shape_material, scene.shape_object)
        return scene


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


def _place(inst: Instance, k: int, material_id, from_file):
    """One instance's arrays in world space: positions, normals, uvs, colours, faces, ids."""
    mesh = inst.mesh
    m = np.eye(4) if inst.world_from_object is None else np.asarray(inst.world_from_object, np.float64)
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise SceneError(f"instance {inst.name or k}: world_from_object must be a finite 4x4 matrix")
    if not np.all(np.isfinite(mesh.vertices)):
        raise SceneError(f"mesh {mesh.name or k}: vertices contain NaN or infinity")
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

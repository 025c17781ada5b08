"""The flattened scene that renderers read: world-space arrays and small tables.

A :class:`RenderScene` is what a scene description becomes after every mesh has been placed in
the world: one set of vertex arrays, one face list, a material id and an object id per face,
the lights in world coordinates, and the unlit line segments and points (their colours
resolved, see :func:`durer.scene.assemble.unlit_color`). Renderers read nothing else.
:func:`durer.scene.assemble.assemble` builds it; ``from_instances`` and
:func:`durer.scene.flatten.flatten` are its front ends.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.geometry.shapes import tessellate
from durer.scene.assemble import Placement, assemble
from durer.scene.light import Light
from durer.scene.material import Material

__all__ = ["ARRAY_FIELDS", "Instance", "RenderScene", "ShapeInstance"]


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

    kind : "sphere", "plane" or "box" (durer.config.SHAPE_KINDS); world_from_object : (4, 4) or None.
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
        """The triangle mesh that stands for the shape in object space (shared, read-only)."""
        return tessellate(self.kind, self.extent)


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
                parts.append(
                    self.positions[np.unique(self.faces)]
                    if len(self.faces) * 3 < len(self.positions)
                    else self.positions
                )
            used = np.concatenate(parts) if self.n_lines or self.n_points else parts[2]
            self._cache["bounds"] = np.stack([used.min(axis=0), used.max(axis=0)])
        return self._cache["bounds"]

    @classmethod
    def from_placements(cls, placements, lights=(), who=None) -> RenderScene:
        """The RenderScene of ``placements`` (durer.scene.assemble.Placement) lit by ``lights``;
        who(k) names placement k in error messages (default "object k")."""
        for light in lights:
            if not isinstance(light, Light):
                raise SceneError(f"lights must be durer lights, got {type(light).__name__}")
        scene = cls(**assemble(placements, who or (lambda k: f"object {k}")), lights=tuple(lights))
        for name in ARRAY_FIELDS:
            getattr(scene, name).flags.writeable = False
        return scene

    @classmethod
    def from_instances(cls, instances, lights=()) -> RenderScene:
        """Place meshes and shapes in the world (``Instance``, ``ShapeInstance``, or bare meshes)."""
        given = [i if isinstance(i, (Instance, ShapeInstance)) else Instance(i) for i in instances]
        placements = []
        for k, i in enumerate(given):
            m = np.eye(4) if i.world_from_object is None else np.asarray(i.world_from_object, np.float64)
            if m.shape != (4, 4) or not np.all(np.isfinite(m)):
                raise SceneError(f"instance {i.name or k}: world_from_object must be a finite 4x4 matrix")
            if isinstance(i, ShapeInstance):
                placements.append(Placement(i.kind, m, i.material, i.name, i.extent))
            elif isinstance(i.mesh, (TriangleMesh, PointCloud, LineSet)):
                placements.append(Placement(i.mesh, m, i.material, i.name))
            else:
                raise SceneError(
                    f"an instance needs a TriangleMesh, PointCloud or LineSet, got {type(i.mesh).__name__}"
                )
        return cls.from_placements(placements, lights, lambda k: f"instance {given[k].name or k}")


#: The RenderScene fields that are arrays (stored read-only).
ARRAY_FIELDS = (
    "positions",
    "normals",
    "uvs",
    "colors",
    "faces",
    "face_material",
    "face_object",
    "face_shape",
    "shape_type",
    "shape_world_from_object",
    "shape_material",
    "shape_object",
    "line_positions",
    "line_colors",
    "line_object",
    "point_positions",
    "point_colors",
    "point_object",
)

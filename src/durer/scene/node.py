"""Scene-graph nodes: objects modelled in their own frames, placed by the transforms above them.

A scene is a tree. Every node has a ``local_matrix`` (the identity except for a
:class:`~durer.scene.transform.Transform`), and its frame in the world is the product of the
local matrices from the root down to it, left to right: ``world_from_node = L_root @ ... @
L_node``. A mesh may be used by any number of :class:`Shape` nodes without copying: that is
instancing; a node itself has one parent.

Traversal (flatten, bounds, lights) runs top to bottom, left to right, carrying a state.
Property nodes (:class:`MaterialNode`, :class:`TextureNode`) use Open Inventor's semantics: a
property affects the siblings that follow it, and their subtrees, until another property node of
the same kind overrides it. Every :class:`Group` (so every Transform, Switch and LOD) is a
separator: what changes inside it does not leak to the nodes after it.

Life cycle (driven by :meth:`durer.scene.graph.Scene.advance`): ``start()`` once before the
node's first frame, then each frame ``update(t, dt)`` and, after every node has updated,
``late_update(t, dt)``. Subclass and override them, or attach callables: ``node.on_start =
f(node)``, ``node.on_update = f(node, t, dt)``, ``node.on_late_update = f(node, t, dt)``.
"""

from __future__ import annotations

import math

import numpy as np

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.scene.camera import Camera, fit_clip_planes
from durer.scene.light import Light
from durer.scene.material import Material
from durer.scene.transform import Transform
from durer.scene.tree import IDENTITY, Group, Node

__all__ = [
    "Node",
    "Group",
    "Transform",
    "Switch",
    "Shape",
    "MaterialNode",
    "TextureNode",
    "LightNode",
    "CameraNode",
    "IDENTITY",
]


class Switch(Group):
    """A group that draws one of its children, or none.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | children | iterable of Node | () | the choices |
    | which | int | -1 | index of the child drawn; -1 draws none |
    | name | str or None | None | |
    """

    type_name = "switch"

    def __init__(self, children=(), *, which=-1, name=None):
        super().__init__(children, name=name)
        self.which = which

    @property
    def which(self) -> int:
        return self._which

    @which.setter
    def which(self, value):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < -1:
            raise SceneError(f"switch which must be -1 (none) or a child index, got {value!r}")
        self._which = int(value)

    @property
    def active(self):
        """The child drawn, or None (also when ``which`` is past the last child)."""
        return self._children[self._which] if 0 <= self._which < len(self._children) else None

    def params(self) -> dict:
        return {"which": self._which, **super().params()}


class Shape(Node):
    """Geometry to draw: a mesh (shared, never copied), an analytic shape, or points or lines.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | geometry | TriangleMesh, PointCloud, LineSet or "sphere", "plane", "box" | required | a mesh, points or segments in the node's frame, or a unit sphere, the plane y = 0, the box [-1, 1]^3 |
    | material | Material or None | None | this shape's own material; None inherits one (or keeps the mesh's own). Points and lines are unlit: without colours of their own they take ``unlit_color`` of it (durer.scene.assemble) |
    | extent | float > 0 | 100 | half-size of the square that stands for the infinite plane |
    | name | str or None | None | also the object's name in the RenderScene |
    """

    type_name = "shape"

    def __init__(self, geometry, material=None, *, extent=100.0, name=None):
        super().__init__(name=name)
        self.extent = extent
        self.geometry = geometry
        self.material = material

    @property
    def extent(self) -> float:
        return self._extent

    @extent.setter
    def extent(self, value):
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float, np.integer, np.floating))
            or not math.isfinite(value)
            or value <= 0
        ):
            raise SceneError(f"shape extent must be a finite number > 0, got {value!r}")
        self._extent = float(value)
        self._invalidate()

    @property
    def geometry(self):
        return self._geometry

    @geometry.setter
    def geometry(self, g):
        if not isinstance(g, (TriangleMesh, PointCloud, LineSet)) and not (isinstance(g, str) and g in SHAPE_KINDS):
            raise SceneError(
                f"shape geometry must be a TriangleMesh, PointCloud, LineSet or one "
                f"of {', '.join(SHAPE_KINDS)}, got {g!r}"
            )
        self._geometry = g
        self._invalidate()

    @property
    def material(self):
        return self._material

    @material.setter
    def material(self, m):
        if m is not None and not isinstance(m, Material):
            raise SceneError(f"shape material must be a Material or None, got {type(m).__name__}")
        self._material = m

    def local_bounds(self):
        """(2, 3) float64 box of the geometry in the node's frame, or None when it is empty."""
        g = self._geometry
        if isinstance(g, TriangleMesh):
            return None if g.n_vertices == 0 else g.bounds
        if isinstance(g, (PointCloud, LineSet)):
            return None if len(g.points) == 0 else g.bounds
        if g == "plane":
            return np.array([[-self.extent, 0.0, -self.extent], [self.extent, 0.0, self.extent]])
        return np.array([[-1.0] * 3, [1.0] * 3])

    def _own_summary(self):
        return self.local_bounds(), 1, False

    def _parameter_owner(self, attribute):
        return self if hasattr(self, attribute) or self._material is None else self._material

    def params(self) -> dict:
        return {"geometry": self._geometry, "material": self._material, "extent": self.extent, **super().params()}


class MaterialNode(Node):
    """A property: the material of the shapes after it in its group (and below them) that have
    none of their own.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | material | Material | required | |
    | name | str or None | None | |
    """

    type_name = "material"

    def __init__(self, material, *, name=None):
        super().__init__(name=name)
        if not isinstance(material, Material):
            raise SceneError(f"a material node needs a Material, got {type(material).__name__}")
        self.material = material

    def _parameter_owner(self, attribute):
        return self if hasattr(self, attribute) else self.material

    def params(self) -> dict:
        return {"material": self.material, **super().params()}


class TextureNode(Node):
    """A property: sets the diffuse texture of the inherited material (white where none is
    inherited) for the shapes after it in its group that have no material of their own.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | texture | (h, w) or (h, w, c<=4) image, or None | required | None removes the texture |
    | filter | "nearest", "bilinear", "trilinear" or None | None | None keeps the material's |
    | wrap | "repeat", "clamp" or None | None | None keeps the material's |
    | name | str or None | None | |
    """

    type_name = "texture"

    def __init__(self, texture, *, filter=None, wrap=None, name=None):
        super().__init__(name=name)
        checked = Material(texture=texture, filter=filter or "trilinear", wrap=wrap or "repeat")
        self.texture, self.filter, self.wrap = checked.texture, filter, wrap

    def apply(self, material: Material | None) -> Material:
        """The inherited material (or a white one) with this node's texture."""
        base = material or _WHITE
        return base.replace(texture=self.texture, filter=self.filter or base.filter, wrap=self.wrap or base.wrap)

    def params(self) -> dict:
        return {"texture": self.texture, "filter": self.filter, "wrap": self.wrap, **super().params()}


_WHITE = Material(color=(1.0, 1.0, 1.0), name="textured")


class LightNode(Node):
    """A light, placed by the transforms above it (positions as points, directions as vectors).

    | parameter | type | default | meaning |
    |---|---|---|---|
    | light | durer.scene.light.Light | required | in the node's frame |
    | name | str or None | the light's name | |
    """

    type_name = "light"

    def __init__(self, light, *, name=None):
        if not isinstance(light, Light):
            raise SceneError(f"a light node needs a durer light, got {type(light).__name__}")
        super().__init__(name=name if name is not None else light.name)
        self.light = light

    def world_light(self, world_from_node) -> Light:
        """The light in world space."""
        return self.light.transformed(world_from_node)

    def _own_summary(self):
        return None, 0, True

    def _parameter_owner(self, attribute):
        return self if hasattr(self, attribute) else self.light

    def params(self) -> dict:
        return {"light": self.light, **super().params()}


def _clip_defaults(values: dict) -> dict:
    """Camera arguments with near / far left None at the defaults 0.1 and 100."""
    out = dict(values)
    if out["near"] is None:
        out["near"] = 0.1 if out["far"] is None or out["far"] > 0.1 else out["far"] * 1e-3
    if out["far"] is None:
        out["far"] = max(100.0, out["near"] * 100.0)
    return out


class CameraNode(Node):
    """A camera, placed by the transforms above it: it looks down the node's -Z with +Y up.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | kind | "perspective", "frustum", "orthographic" | "perspective" | projection |
    | fov_y_deg | float in (0, 180) | 45 | vertical field of view (perspective) |
    | aspect | float or None | None | width / height; None takes the image's |
    | near, far | float or None | None | clipping distances; None fits them to the scene (see :func:`durer.scene.camera.fit_clip_planes`), 0.1 and 100 where there is nothing to fit |
    | left, right, bottom, top | float or None | None | the near-plane box (frustum, orthographic) |
    | name | str or None | None | |

    Scale in the transforms above is ignored: the view keeps only their rotation and position.
    """

    type_name = "camera"
    _KEYS = ("kind", "fov_y_deg", "aspect", "near", "far", "left", "right", "bottom", "top")

    def __init__(
        self,
        *,
        kind="perspective",
        fov_y_deg=45.0,
        aspect=None,
        near=None,
        far=None,
        left=None,
        right=None,
        bottom=None,
        top=None,
        name=None,
    ):
        super().__init__(name=name)
        values = dict(
            kind=kind,
            fov_y_deg=fov_y_deg,
            aspect=aspect,
            near=near,
            far=far,
            left=left,
            right=right,
            bottom=bottom,
            top=top,
        )
        Camera(**_clip_defaults(values))  # validates every parameter with the camera's own messages
        for k, v in values.items():
            setattr(self, k, v)

    @classmethod
    def from_camera(cls, camera: Camera, name=None) -> CameraNode:
        """A node with ``camera``'s projection (place it with ``camera.world_from_view``)."""
        return cls(name=name or camera.name, **{k: getattr(camera, k) for k in cls._KEYS})

    def camera(self, world_from_node, bounds=None) -> Camera:
        """The durer Camera this node is, at ``world_from_node`` (4, 4); a near or far left
        None is fitted to ``bounds`` (2, 3), the world box of the scene, when given."""
        m = np.asarray(world_from_node, dtype=np.float64)
        u, _, vt = np.linalg.svd(m[:3, :3])
        rot = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt  # nearest rotation
        view = np.eye(4)
        view[:3, :3] = rot.T
        view[:3, 3] = -(rot.T @ m[:3, 3])
        values = {k: getattr(self, k) for k in self._KEYS}
        if bounds is not None and (self.near is None or self.far is None):
            near, far = fit_clip_planes(view, bounds, self.kind)
            near = near if self.near is None else self.near
            far = far if self.far is None else self.far
            if far <= near:  # one plane given, the other fitted past it: keep the given one's side
                far, near = (near * 100.0, near) if self.far is None else (far, far * 1e-3)
            values.update(near=near, far=far)
        return Camera(view, name=self.name, **_clip_defaults(values))

    def _own_summary(self):
        return None, 0, True

    def params(self) -> dict:
        return {**{k: getattr(self, k) for k in self._KEYS}, **super().params()}

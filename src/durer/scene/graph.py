"""The Scene: a root node and the questions asked of the whole tree.

Lookup by name (``find("mirror")``) or by path (``find("root/car/mirror")``), the world matrix
of any node (the product of the local matrices from the root down, left to right), world
bounding boxes, the cameras and lights in world space, the active camera, and the frame clock
that drives the nodes' life cycle and the keyframe animations.

Queries that need a choice follow what a renderer would draw by default: a Switch's active child
and an LOD's finest level (the choice per camera is :func:`durer.scene.flatten.flatten`'s).

Plain descriptions: every node converts to a dict with a ``"type"`` key (``Node.to_dict``) and
back (:func:`node_from_dict`); materials and lights become dicts of their fields
(durer.scene.serialize); meshes and images stay the objects they are.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.math.bounds import box_corners
from durer.scene.light import DirectionalLight
from durer.scene.lod import LOD
from durer.scene.node import CameraNode, Group, LightNode, MaterialNode, Node, Shape, Switch, TextureNode, Transform
from durer.scene.serialize import call_checked, light_from_dict, material_from_dict

__all__ = ["Scene", "node_from_dict", "NODE_TYPES"]

NODE_TYPES = {
    c.type_name: c for c in (Group, Transform, Switch, Shape, MaterialNode, TextureNode, LightNode, CameraNode, LOD)
}


def _shown(node):
    """The children a default traversal draws."""
    if isinstance(node, Switch):
        return () if node.active is None else (node.active,)
    if isinstance(node, LOD):
        return node.children[:1]
    return node.children


def _walk(node, parent_world):
    """(node, world_from_node) over the drawn subtree, depth first, left to right."""
    stack = [(node, parent_world)]
    while stack:
        n, m = stack.pop()
        world = m @ n.local_matrix
        yield n, world
        stack.extend((c, world) for c in reversed(_shown(n)))


class Scene:
    """A scene graph with a clock.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | root | Node or None | None | the tree; None starts an empty Group named "root" |
    | active_camera | str, CameraNode or None | None | the camera to render; None: the first one |
    | animations | iterable of Animation | () | applied at every :meth:`advance` |
    | name | str or None | None | |
    | headlight | DirectionalLight or None | None | a light that moves with the camera, its direction in view space (down -Z: along the view) |
    | render_settings | dict or None | None | a scene file's ``render`` block (width, height, background, ssaa): the settings ``durer.render`` starts from; None: {} |
    """

    def __init__(
        self, root=None, *, active_camera=None, animations=(), name=None, headlight=None, render_settings=None
    ):
        self.root = Group(name="root") if root is None else root
        if not isinstance(self.root, Node):
            raise SceneError(f"a scene's root must be a node, got {type(self.root).__name__}")
        self.animations = list(animations)
        self.name = name
        self.time = None  # the time of the last advance, in seconds
        self.hmd = None  # a head-mounted display (durer.scene.hmd.HMD) the scene is meant for
        if headlight is not None and not isinstance(headlight, DirectionalLight):
            raise SceneError(f"a headlight is a DirectionalLight, got {type(headlight).__name__}")
        self.headlight = headlight
        self.render_settings = dict(render_settings or {})
        self._active = None
        self.active_camera = active_camera

    def add(self, node: Node) -> Node:
        """Add ``node`` under the root (which must be a group); returns it."""
        if not isinstance(self.root, Group):
            raise SceneError("the scene's root is not a group; add to a group inside it")
        return self.root.add(node)

    def traverse(self):
        return self.root.traverse()

    # --- lookup ---------------------------------------------------------------------------
    def find(self, key) -> Node:
        """The node named ``key`` (the first, depth first), or at the path ``key`` when it holds
        a '/'; a Node is returned as it is after checking that it is in this scene."""
        if isinstance(key, Node):
            if key.root is not self.root:
                raise SceneError(f"{key!r} is not in this scene")
            return key
        if not isinstance(key, str):
            raise SceneError(f"look nodes up by name or path, got {type(key).__name__}")
        if "/" in key:
            return self._at(key)
        for node in self.root.traverse():
            if node.name == key:
                return node
        raise SceneError(f"no node named {key!r} in the scene")

    def find_all(self, name: str) -> list:
        """Every node named ``name``, depth first."""
        return [n for n in self.root.traverse() if n.name == name]

    def _at(self, path: str) -> Node:
        parts = [p for p in path.split("/") if p]
        own = self.root.name or "#0"
        node = self.root
        if parts and parts[0] == own:
            parts = parts[1:]
        for part in parts:
            kids = node.children
            if part.startswith("#") and part[1:].isdigit() and int(part[1:]) < len(kids):
                node = kids[int(part[1:])]
                continue
            match = [c for c in kids if c.name == part]
            if not match:
                raise SceneError(f"no node {part!r} under {node.path!r} (looking up {path!r})")
            node = match[0]
        return node

    # --- placement ------------------------------------------------------------------------
    def world_matrix(self, node) -> np.ndarray:
        """(4, 4) float64 world_from_node of a node (or its name or path)."""
        return self.find(node).world_matrix()

    def world_position(self, node) -> np.ndarray:
        """(3,) float64 world position of a node's origin."""
        return self.world_matrix(node)[:3, 3].copy()

    def bounds(self, node=None) -> np.ndarray:
        """(2, 3) float64 world box of the drawn geometry under ``node`` (default the root),
        exact: mesh vertices and analytic shapes' exact extents, each in its world frame."""
        start = self.root if node is None else self.find(node)
        parent = np.eye(4) if start.parent is None else start.parent.world_matrix()
        boxes = [_shape_box(n, m) for n, m in _walk(start, parent) if isinstance(n, Shape)]
        boxes = [b for b in boxes if b is not None]
        if not boxes:
            raise SceneError(f"{start!r} holds no geometry, so it has no bounds")
        b = np.stack(boxes)
        return np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])

    def lights(self) -> list:
        """The lights of the drawn tree in world space, in traversal order."""
        return [n.world_light(m) for n, m in _walk(self.root, np.eye(4)) if isinstance(n, LightNode)]

    def cameras(self) -> list:
        """(CameraNode, Camera placed in the world) for every camera node in the tree."""
        return [(n, n.camera(n.world_matrix())) for n in self.root.traverse() if isinstance(n, CameraNode)]

    @property
    def active_camera(self):
        """The CameraNode rendered: the one chosen, else the first in the tree (or None)."""
        if self._active is not None:
            return self.find(self._active)
        return next((n for n in self.root.traverse() if isinstance(n, CameraNode)), None)

    @active_camera.setter
    def active_camera(self, value):
        if value is not None:
            node = self.find(value)
            if not isinstance(node, CameraNode):
                raise SceneError(f"the active camera must be a camera node, got {node!r}")
        self._active = value

    def camera(self):
        """The active camera as a durer Camera placed in the world, a near or far it leaves
        unset fitted to the scene's bounds."""
        node = self.active_camera
        if node is None:
            raise SceneError("the scene has no camera node; add one or pass a camera")
        bounds = None
        if node.near is None or node.far is None:
            try:
                bounds = self.bounds()
            except SceneError:
                bounds = None  # nothing drawn: the defaults
        return node.camera(node.world_matrix(), bounds)

    # --- time -----------------------------------------------------------------------------
    def advance(self, t: float):
        """Move the scene to time ``t`` seconds: ``start()`` for nodes new to the clock, then the
        animations at t, then ``update(t, dt)`` and ``late_update(t, dt)`` on every node, depth
        first (dt is 0 at the first frame)."""
        t = float(t)
        if not np.isfinite(t):
            raise SceneError(f"scene time must be finite, got {t}")
        dt = 0.0 if self.time is None else t - self.time
        nodes = list(self.root.traverse())  # a snapshot: nodes added now join the next frame
        for n in nodes:
            if not n._started:
                n._started = True
                n.start()
        for a in self.animations:
            a.apply(self, t)
        for n in nodes:
            n.update(t, dt)
        for n in nodes:
            n.late_update(t, dt)
        self.time = t

    def frames(self, n: int, fps: float, start: float = 0.0):
        """Advance through ``n`` frames at ``fps``, yielding (frame index, time) after each."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise SceneError(f"frame count must be a non-negative integer, got {n!r}")
        if not (float(fps) > 0 and np.isfinite(float(fps))):
            raise SceneError(f"fps must be a positive number, got {fps!r}")
        for i in range(int(n)):
            t = float(start) + i / float(fps)
            self.advance(t)
            yield i, t

    # --- description ----------------------------------------------------------------------
    @classmethod
    def from_dict(cls, d: dict) -> Scene:
        """From ``{"root": node dict, "active_camera": name, "name": ...}``."""
        if not isinstance(d, dict) or "root" not in d:
            raise SceneError("a scene description needs a 'root' node")
        unknown = set(d) - {"root", "active_camera", "name", "type"}
        if unknown:
            raise SceneError(f"unknown scene keys: {', '.join(sorted(unknown))}")
        return cls(node_from_dict(d["root"]), active_camera=d.get("active_camera"), name=d.get("name"))

    def to_dict(self) -> dict:
        cam = self._active.name if isinstance(self._active, Node) else self._active
        return {"type": "scene", "name": self.name, "active_camera": cam, "root": self.root.to_dict()}


def _shape_box(shape, m):
    """World box (2, 3) of one shape at ``m`` (4, 4), or None when it has no geometry."""
    g = shape.geometry
    lin, t = m[:3, :3], m[:3, 3]
    if not isinstance(g, str):  # a mesh, a point cloud or a line set: the box of its points
        p = g.vertices if isinstance(g, TriangleMesh) else g.points
        if len(p) == 0:
            return None
        p = p @ lin.T + t
        return np.stack([p.min(axis=0), p.max(axis=0)])
    if g == "sphere":  # the image of the unit sphere is an ellipsoid: half extents = row norms
        h = np.linalg.norm(lin, axis=1)
        return np.stack([t - h, t + h])
    p = box_corners(shape.local_bounds()) @ lin.T + t
    return np.stack([p.min(axis=0), p.max(axis=0)])


# --- plain descriptions -----------------------------------------------------------------------
def node_from_dict(d) -> Node:
    """A node (and its subtree) from a dict with a ``"type"`` key among :data:`NODE_TYPES`."""
    if isinstance(d, Node):
        return d
    if not isinstance(d, dict) or "type" not in d:
        raise SceneError(f"a node description is a dict with a 'type' key, got {d!r}")
    kind = d["type"]
    cls = NODE_TYPES.get(kind)
    if cls is None:
        raise SceneError(f"unknown node type {kind!r}: choose from {', '.join(NODE_TYPES)}")
    args = {k: v for k, v in d.items() if k != "type"}
    if "material" in args and args["material"] is not None:
        args["material"] = material_from_dict(args["material"])
    if "light" in args:
        args["light"] = light_from_dict(args["light"])
    if "children" in args:
        if not issubclass(cls, Group):
            raise SceneError(f"a {kind} node has no children")
        args["children"] = [node_from_dict(c) for c in args["children"]]
    return call_checked(cls, f"a {kind} node", args)

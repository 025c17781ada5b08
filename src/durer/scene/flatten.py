"""Flatten a scene graph into the RenderScene the renderers read.

One pass over the tree, top down and left to right, carrying the world matrix and the inherited
properties (material, texture). Switch and LOD nodes are resolved for the camera, and subtrees
whose world bounding box lies outside the view frustum are skipped: the 8 corners of the box,
in clip space, all beyond one of the 6 planes (x < -w, x > w, y < -w, y > w, z < -w, z > w).
That test is conservative: a box it keeps may still be invisible, one it drops never is.
Groups holding lights or cameras are never culled, so lights outside the view still shine.

The drawn shapes, in traversal order, become placements (durer.scene.assemble) of the one
assembler that ``RenderScene.from_instances`` also uses.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.scene.assemble import Placement
from durer.scene.camera import Camera
from durer.scene.graph import Scene
from durer.scene.lod import LOD
from durer.scene.node import (
    IDENTITY,
    Group,
    LightNode,
    MaterialNode,
    Node,
    Shape,
    Switch,
    TextureNode,
)
from durer.scene.render_scene import RenderScene

__all__ = ["flatten", "outside_frustum"]

_CORNER_BITS = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)])


def outside_frustum(clip_from_object, boxes) -> np.ndarray:
    """Which boxes lie wholly outside the view frustum.

    clip_from_object : (4, 4) or (k, 4, 4) float64; boxes : (2, 3) or (k, 2, 3) float64 [min, max]
    in object space. Returns (k,) bool (or a bool): True where all 8 corners are beyond one plane.
    """
    m = np.asarray(clip_from_object, dtype=np.float64)
    b = np.asarray(boxes, dtype=np.float64)
    single = b.ndim == 2
    m, b = m.reshape(-1, 4, 4), b.reshape(-1, 2, 3)
    corners = b[:, _CORNER_BITS, np.arange(3)]  # (k, 8, 3)
    h = np.matmul(corners, np.transpose(m[:, :, :3], (0, 2, 1))) + m[:, None, :, 3]  # (k, 8, 4)
    w = h[..., 3]
    out = np.zeros(len(b), bool)
    for axis in range(3):
        out |= np.all(h[..., axis] < -w, axis=1) | np.all(h[..., axis] > w, axis=1)
    return bool(out[0]) if single else out


def flatten(
    scene, camera: Camera | None = None, width: int = 800, height: int = 600, *, cull: bool = True
) -> RenderScene:
    """The RenderScene of ``scene`` (a Scene or a root Node) as ``camera`` sees it.

    camera : None takes the scene's active camera; with no camera at all nothing is culled and
        every LOD draws its finest level. width, height : the image, in pixels (the aspect ratio
        of the frustum and the screen sizes of LOD). cull : skip what lies outside the frustum.
    """
    root = scene.root if isinstance(scene, Scene) else scene
    if not isinstance(root, Node):
        raise SceneError(f"flatten needs a Scene or a Node, got {type(scene).__name__}")
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise SceneError(f"{name} must be a positive integer, got {v!r}")
    if camera is None and isinstance(scene, Scene) and scene.active_camera is not None:
        camera = scene.camera()
    if camera is not None and not isinstance(camera, Camera):
        raise SceneError(f"flatten needs a durer Camera, got {type(camera).__name__}")
    walker = _Walker(camera, int(width), int(height), cull)
    walker.visit(root, np.eye(4), (None, None))
    records = walker.records
    shapes = len(records)
    if walker.clip is not None and records:
        keep = ~outside_frustum(
            walker.clip @ np.stack([r[1] for r in records]), np.stack([_box(r[0]) for r in records])
        )
        records = [r for r, k in zip(records, keep) if k]
    lights = walker.lights
    headlight = getattr(scene, "headlight", None)
    if headlight is not None and camera is not None:  # it rides with the camera (VRML's headlight)
        lights = lights + [headlight.transformed(camera.world_from_view)]
    placements = [
        Placement(shape.geometry, world, material, shape.name, shape.extent) for shape, world, material in records
    ]
    out = RenderScene.from_placements(placements, lights, lambda k: records[k][0].path)
    outside = walker.culled + shapes - len(records)
    if outside:
        object.__setattr__(out, "outside_view", outside)
    return out


def _box(shape):
    b = shape.summary()[0]
    return b if b is not None else np.array([[-np.inf] * 3, [np.inf] * 3])  # kept: nothing to draw


class _Walker:
    """The state of one traversal: what has been collected, and how to choose and cull."""

    def __init__(self, camera, width, height, cull):
        self.camera, self.height = camera, height
        self.clip = camera.clip_from_world(width / height) if (camera is not None and cull) else None
        self.records = []  # (shape, world_from_shape, material or None), in traversal order
        self.culled = 0  # shapes of the groups culled whole
        self.lights = []
        self._textured = {}  # (id(material), id(texture node)) -> the textured material

    def visit(self, node, world, state):
        """Visit ``node`` under ``world`` (its parent's world matrix) with the inherited state
        (material, texture node); returns the state its following siblings inherit."""
        m = node.local_matrix
        if m is not IDENTITY:
            world = world @ m
        if isinstance(node, Group):
            if self.clip is not None:
                b, n, emits = node.summary()
                # one shape is culled with the leaves, all at once; a group is tested here
                if n >= 2 and not emits and b is not None and outside_frustum(self.clip @ world, b):
                    self.culled += n
                    return state
            inner = state
            for child in self._shown(node, world):
                inner = self.visit(child, world, inner)
            return state  # a group is a separator: nothing inside leaks out
        if isinstance(node, Shape):
            self.records.append((node, world, self._material(node, state)))
        elif isinstance(node, MaterialNode):
            return node.material, state[1]
        elif isinstance(node, TextureNode):
            return state[0], node
        elif isinstance(node, LightNode):
            self.lights.append(node.world_light(world))
        return state

    def _shown(self, node, world):
        if isinstance(node, Switch):
            return () if node.active is None else (node.active,)
        if isinstance(node, LOD):
            kids = node.children
            return kids[node.select(world, self.camera, self.height) :][:1] if kids else ()
        return node._children

    def _material(self, shape, state):
        if shape.material is not None:
            return shape.material
        material, texture = state
        if texture is None:
            return material
        key = (id(material), id(texture))
        if key not in self._textured:  # one material per combination, so shapes share it
            self._textured[key] = texture.apply(material)
        return self._textured[key]

"""durer: a 3D rendering engine, the classic graphics pipeline on the CPU.

    import durer
    mesh = durer.load("bunny.obj")
    fb = durer.render(mesh, width=640, height=480)
    durer.save_image(fb, "bunny.png")

A scene is built as a scene graph: a :class:`Scene` of nodes (:class:`Group`,
:class:`Transform`, :class:`Shape`, :class:`LightNode`, :class:`CameraNode`, ...), made in
code or read by :func:`load_scene` and written by :func:`save_scene`. The renderers read its
flat form, a :class:`RenderScene` (world-space arrays and tables): :func:`prepare` makes one
for a camera, :func:`render` does that and renders it with either renderer,
:func:`render_raster` (:class:`RasterSettings`) or :func:`render_raytrace`
(:class:`RaytraceSettings`).
"""

from durer.api import load, load_scene, prepare, render, save, save_image, save_scene
from durer.errors import (
    DurerError,
    DurerWarning,
    MeshFormatError,
    RenderError,
    SceneError,
)
from durer.geometry.mesh import TriangleMesh
from durer.math.camera import look_at, perspective
from durer.math.quat import Quaternion
from durer.math.transform import rotate, rotate_x, rotate_y, rotate_z, scale, translate
from durer.render.framebuffer import Framebuffer
from durer.render.raster import render_raster
from durer.render.settings import RasterSettings, RaytraceSettings
from durer.scene.camera import Camera
from durer.scene.graph import Scene
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.lod import LOD
from durer.scene.material import Material
from durer.scene.node import (
    CameraNode,
    Group,
    LightNode,
    MaterialNode,
    Node,
    Shape,
    Switch,
    TextureNode,
    Transform,
)
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

__version__ = "0.1.0"

_LAZY = {
    "render_stereo": "durer.stereo",
    "HMD": "durer.stereo",
    "StereoFrame": "durer.stereo",
    "render_raytrace": "durer.render.raytrace",
}


def __getattr__(name):
    """The stereo names and the ray tracer, imported when first used (``import durer`` stays
    light)."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'durer' has no attribute {name!r}")


__all__ = [  # noqa: RUF022 (grouped by purpose, as the reference page lists them)
    # files and the short way in
    "load",
    "save",
    "load_scene",
    "save_scene",
    "render",
    "prepare",
    "save_image",
    # the scene graph: how a scene is built
    "Scene",
    "Node",
    "Group",
    "Transform",
    "Switch",
    "LOD",
    "Shape",
    "MaterialNode",
    "TextureNode",
    "LightNode",
    "CameraNode",
    # data
    "TriangleMesh",
    "Camera",
    "Material",
    "AmbientLight",
    "DirectionalLight",
    "PointLight",
    "SpotLight",
    # the renderers' input: the flat scene
    "RenderScene",
    "Instance",
    "ShapeInstance",
    # rendering
    "render_raster",
    "RasterSettings",
    "render_raytrace",
    "RaytraceSettings",
    "Framebuffer",
    # stereo for head-mounted displays (more in durer.stereo)
    "render_stereo",
    "HMD",
    "StereoFrame",
    # mathematics
    "Quaternion",
    "look_at",
    "perspective",
    "translate",
    "scale",
    "rotate",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    # errors
    "DurerError",
    "DurerWarning",
    "MeshFormatError",
    "SceneError",
    "RenderError",
]

"""durer: a 3D rendering engine, the classic graphics pipeline on the CPU.

    import durer
    mesh = durer.load("bunny.obj")
    fb = durer.render(mesh, width=640, height=480)
    durer.save_image(fb, "bunny.png")
"""

from durer.api import load, load_scene, prepare, render, save, save_image
from durer.errors import DurerError, DurerWarning, MeshFormatError, RenderError, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.math.camera import look_at, perspective
from durer.math.quat import Quaternion
from durer.math.transform import rotate, rotate_x, rotate_y, rotate_z, scale, translate
from durer.render.framebuffer import Framebuffer
from durer.render.raster import render_raster
from durer.render.settings import RasterSettings
from durer.scene.camera import Camera
from durer.scene.graph import Scene
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

__version__ = "0.1.0"

_LAZY = {"render_stereo": "durer.stereo", "HMD": "durer.stereo", "StereoFrame": "durer.stereo"}


def __getattr__(name):
    """The stereo names, imported when first used (``import durer`` stays light)."""
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'durer' has no attribute {name!r}")

__all__ = [
    # files and the short way in
    "load", "save", "load_scene", "render", "prepare", "save_image",
    # data
    "TriangleMesh", "Scene", "RenderScene", "Instance", "ShapeInstance",
    "Camera", "Material", "AmbientLight", "DirectionalLight", "PointLight", "SpotLight",
    # rendering
    "render_raster", "RasterSettings", "Framebuffer",
    # stereo for head-mounted displays (more in durer.stereo)
    "render_stereo", "HMD", "StereoFrame",
    # mathematics
    "Quaternion", "look_at", "perspective", "translate", "scale", "rotate", "rotate_x", "rotate_y",
    "rotate_z",
    # errors
    "DurerError", "DurerWarning", "MeshFormatError", "SceneError", "RenderError",
]

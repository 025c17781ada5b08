"""The short way in: load a mesh, render it, save the pictures.

    import durer
    fb = durer.render("bunny.obj", width=640, height=480)   # framed automatically
    durer.save_image(fb, "bunny.png")                        # sRGB 8-bit PNG
    durer.save_image(fb, "bunny_depth.npy", "depth")         # metric depth, float32
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from durer.errors import DurerError, RenderError, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.io import load, save, write_image, write_npy
from durer.io.image import IMAGE_SUFFIXES, write_exr
from durer.render.framebuffer import Framebuffer
from durer.render.raster import render_raster
from durer.scene.camera import Camera, frame_bounds
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

__all__ = ["load", "save", "load_scene", "render", "prepare", "save_image", "default_lights", "SCENE_SUFFIXES"]

_CHANNELS = ("color", "depth", "normal", "alpha", "object_id")


def default_lights():
    """An ambient light and a white key light from the upper left, in front (the benchmarks' light)."""
    return [AmbientLight(intensity=1.0), DirectionalLight(direction=(-1.0, -1.0, -1.0), intensity=1.0)]


#: File extensions read as whole scenes (nodes, lights, cameras) rather than as one mesh.
SCENE_SUFFIXES = (".yaml", ".yml", ".gltf", ".glb", ".wrl")


def load_scene(path):
    """A scene graph (``durer.scene.graph.Scene``) from a YAML, glTF or VRML file."""
    from durer.scene.build import load_scene as _load

    return _load(path)


def _as_scene(what, material, lights):
    """A RenderScene or a scene graph from whatever ``render`` was given."""
    if isinstance(what, (RenderScene, Scene)):
        return what
    if isinstance(what, (str, os.PathLike)):
        if Path(what).suffix.lower() in SCENE_SUFFIXES:
            return load_scene(what)
        what = load(what)
    if isinstance(what, (TriangleMesh, PointCloud, LineSet, Instance, ShapeInstance)):
        what = [what]
    if not isinstance(what, (list, tuple)):
        raise DurerError(f"cannot render a {type(what).__name__}: give a path, a mesh, a point "
                         "cloud, a line set, a Scene or a RenderScene")
    items = [Instance(_points_of(w), material) if isinstance(w, (TriangleMesh, PointCloud, LineSet))
             else w for w in what]
    return RenderScene.from_instances(items, lights=default_lights() if lights is None else lights)


def _points_of(mesh):
    """A mesh of vertices only (a scan, a PLY point cloud) is drawn as its points."""
    if isinstance(mesh, TriangleMesh) and mesh.n_faces == 0 and mesh.n_vertices:
        return PointCloud.from_mesh(mesh)
    return mesh


def prepare(what, *, camera=None, material=None, lights=None, width=800, height=600, fov_y_deg=40.0):
    """(RenderScene, Camera) for ``what``: a path (mesh or scene file), a mesh, a PointCloud or
    LineSet, a list of these or of Instances, a scene graph or a RenderScene; None is the
    showcase scene. A mesh (or mesh file) of vertices only is drawn as a point cloud.

    The camera is, in order: the one given, the scene's own (files with a camera), or one that
    frames the scene's bounding box (see ``frame_bounds``). Scene graphs are flattened for that
    camera and image size (LOD choice, frustum culling).
    """
    if what is None:
        from durer.scene.showcase import showcase

        scene, own = showcase()
        return scene, camera or own
    scene = _as_scene(what, material, lights)
    if isinstance(scene, Scene):
        if camera is None:
            camera = scene.camera() if scene.active_camera is not None else frame_bounds(
                _bounds(scene.bounds, what), fov_y_deg=fov_y_deg)
        return flatten(scene, camera, width, height), camera
    return scene, camera or frame_bounds(_bounds(lambda: scene.bounds, what), fov_y_deg=fov_y_deg)


def _bounds(get, what):
    """The world box to frame, or the error a user understands when there is nothing to draw."""
    try:
        return get()
    except SceneError:
        where = f"{os.fspath(what)}: " if isinstance(what, (str, os.PathLike)) else ""
        raise RenderError(f"{where}nothing to render: the scene has no faces, lines or points") from None


def render(what=None, *, camera: Camera | None = None, material: Material | None = None,
           lights=None, renderer: str = "raster", settings=None, **options) -> Framebuffer:
    """Render a mesh, a file, a list of meshes, a scene graph or a RenderScene.

    None renders the showcase scene. Without a camera the scene's own is used, else one framing
    its bounding box. A scene file's ``render`` settings (size, background, ssaa) apply unless
    ``settings`` or an option says otherwise. renderer : "raster" (options are RasterSettings fields: width, height,
    shading, cull, wireframe, ssaa, ...) or "raytrace" (RaytraceSettings fields).
    """
    if renderer not in ("raster", "raytrace"):
        raise DurerError(f"renderer must be 'raster' or 'raytrace', got {renderer!r}")
    if isinstance(what, (str, os.PathLike)) and Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what)
    if settings is None and isinstance(what, Scene):  # the file's render block, under the options
        for key, value in (getattr(what, "render_settings", None) or {}).items():
            key = "samples" if key == "ssaa" and renderer == "raytrace" else key
            options.setdefault(key, tuple(value) if isinstance(value, list) else value)
    size = dict(width=options.get("width", getattr(settings, "width", 800)),
                height=options.get("height", getattr(settings, "height", 600)))
    scene, camera = prepare(what, camera=camera, material=material, lights=lights, **size)
    if renderer == "raytrace":
        from durer.render.raytrace import render_raytrace

        return render_raytrace(scene, camera, settings, **options)
    return render_raster(scene, camera, settings, **options)


def save_image(fb: Framebuffer, path, channel: str = "color", *, bits: int = 8, srgb: bool = True) -> Path:
    """Write one channel of a framebuffer, in the format the extension names.

    .png: 8 or 16 bits; .jpg, .tif, .webp, .bmp: 8 bits (Pillow); .npy: the float array itself;
    .exr: 32-bit float channels, linear (the ``exr`` extra). color: sRGB (unless srgb=False;
    .exr is always linear), RGBA when the background is transparent; depth: PNG scaled between
    the nearest and farthest covered depths (65535 where nothing), metric float32 in .npy and
    .exr (inf where nothing); normal: 0.5 (n + 1) as colour (the vectors in .npy / .exr);
    alpha; object_id: id + 1 (0 where nothing), as a 16-bit PNG or uint32 in .exr.
    """
    if channel not in _CHANNELS:
        raise DurerError(f"unknown channel {channel!r}: choose from {', '.join(_CHANNELS)}")
    path = Path(path)
    check_image_path(path, channel)
    ext = path.suffix.lower()
    if not fb.has(channel):  # only the channel written is computed (the others may be lazy)
        raise RenderError(f"this framebuffer has no {channel} buffer (see RasterSettings.aovs)")
    if ext == ".npy":
        write_npy(path, getattr(fb, channel))
        return path
    if ext == ".exr":
        write_exr(path, _exr_channels(fb, channel))
        return path
    if bits not in (8, 16) or (bits == 16 and ext != ".png"):
        raise DurerError(f"{path}: PNG images have 8 or 16 bits per channel, {ext} images 8, not {bits}")
    if channel == "color":
        img = fb.to_uint8(srgb) if bits == 8 else fb.to_uint16(srgb)
    elif channel == "depth":
        img = fb.depth_uint16() if bits == 16 else (fb.depth_uint16() >> 8).astype(np.uint8)
    elif channel == "normal":
        img = fb.normal_uint8()
    elif channel == "alpha":
        img = np.rint(np.clip(fb.alpha, 0, 1) * (255 if bits == 8 else 65535)).astype(
            np.uint8 if bits == 8 else np.uint16)
    else:
        ids = fb.object_id
        top = int(ids.max(initial=-1)) + 1
        if top > 65535:
            raise DurerError(f"{path}: object ids reach {top - 1}, more than a 16-bit PNG holds: "
                             "write .npy or .exr")
        img = np.where(ids < 0, 0, ids + 1).astype(np.uint16)  # 16 bits whatever ``bits`` says: never a wrap
    write_image(path, img)
    return path


def check_image_path(path, channel: str = "color") -> None:
    """DurerError naming ``path`` when a render cannot be written there: an image format durer
    does not write, or a channel the format cannot hold (object ids in 8-bit formats)."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in IMAGE_SUFFIXES:
        raise DurerError(f"{path}: images are written as {', '.join(IMAGE_SUFFIXES)}, not "
                         f"{ext or 'a file without an extension'}")
    if channel == "object_id" and ext not in (".png", ".npy", ".exr"):
        raise DurerError(f"{path}: object ids need 16 bits or more: write .png, .npy or .exr")
    if ext == ".exr":
        try:
            import OpenEXR  # noqa: F401
        except ImportError:
            raise DurerError(f"{path}: writing .exr needs OpenEXR: pip install 'durer[exr]'") from None


def _exr_channels(fb: Framebuffer, channel: str) -> dict:
    if channel == "color":
        rgb = {"RGB": fb.color}
        return {**rgb, "A": fb.alpha} if fb.transparent_background else rgb
    if channel == "normal":
        return {"XYZ": fb.normal}
    if channel == "object_id":  # id + 1, 0 where nothing: as in PNG, no negative in uint32
        return {"id": np.where(fb.object_id < 0, 0, fb.object_id.astype(np.int64) + 1).astype(np.uint32)}
    return {{"depth": "Z", "alpha": "A"}[channel]: getattr(fb, channel)}

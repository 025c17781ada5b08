"""The short way in: load a mesh or a scene, render it, save the pictures.

    import durer
    fb = durer.render("bunny.obj", width=640, height=480)   # framed automatically
    durer.save_image(fb, "bunny.png")                        # sRGB 8-bit PNG
    durer.save_image(fb, "bunny_depth.npy", "depth")         # metric depth, float32

Scenes are built as scene graphs (:class:`durer.scene.graph.Scene` and its nodes), in code or
from files (:func:`load_scene`, :func:`save_scene`). The renderers read a flat
:class:`durer.scene.render_scene.RenderScene`: :func:`prepare` makes one (flattened for a
camera and lit), :func:`render` makes one and renders it, as ``durer render`` does.
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from pathlib import Path

import numpy as np

from durer.errors import DurerError, DurerWarning, RenderError, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.io import load, save, write_image, write_npy
from durer.io.image import IMAGE_SUFFIXES, write_exr
from durer.io.registry import SCENE_SUFFIXES
from durer.math.camera import look_at
from durer.render.framebuffer import Framebuffer
from durer.render.raster import render_raster
from durer.render.settings import RasterSettings, RaytraceSettings
from durer.render.shading import stretch_depth_grey
from durer.scene.camera import Camera, frame_bounds
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.light import AmbientLight, DirectionalLight, Light
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

__all__ = [
    "RENDERERS",
    "check_image_path",
    "default_lights",
    "load",
    "load_scene",
    "prepare",
    "render",
    "save",
    "save_image",
    "save_scene",
    "scene_options",
]

_CHANNELS = ("color", "depth", "normal", "alpha", "object_id")


# The key light's direction in view space: (-1, -1, -1) as the default framing
# (frame_bounds' direction (0, 0.2, 1.5), +Y up) sees it, so that view is lit as before.
_KEY_IN_VIEW = look_at(np.array([0.0, 0.2, 1.5]), np.zeros(3))[:3, :3] @ (-np.ones(3) / np.sqrt(3.0))


def default_lights(camera: Camera | None = None):
    """An ambient light and a white key light (the benchmarks' light): without a camera along
    (-1, -1, -1) in the world; with one, fixed to the camera (above, right, in front of the
    model as the default framing sees it), so every view of a model is lit."""
    if camera is None:
        direction = (-1.0, -1.0, -1.0)
    else:
        direction = camera.world_from_view[:3, :3] @ _KEY_IN_VIEW
    return [AmbientLight(intensity=1.0), DirectionalLight(direction=tuple(direction), intensity=1.0)]


def load_scene(path) -> Scene:
    """A scene graph (``durer.scene.graph.Scene``) from a YAML (.yaml, .yml), glTF (.gltf,
    .glb) or VRML (.wrl) file; the files it names are read relative to it. The file's
    ``render`` block (width, height, background, ssaa) is the scene's ``render_settings``."""
    from durer.scene.build import load_scene as _load

    return _load(path)


def save_scene(scene: Scene, path, **options) -> Path:
    """Write a scene graph as YAML (.yaml, .yml; meshes and textures as files beside it) or
    glTF (.gltf, .glb), atomically; returns the path. ``options`` go to the writer
    (``embed`` for .gltf, ``assets`` for YAML). VRML is read, not written."""
    from durer.scene.build import save_scene as _save

    if not isinstance(scene, Scene):
        raise SceneError(f"{os.fspath(path)}: save_scene writes a Scene (a scene graph), got {type(scene).__name__}")
    _save(scene, path, **options)
    return Path(path)


def _as_scene(what, material):
    """(RenderScene or scene graph, whether durer built it from meshes) from whatever
    ``render`` was given; a RenderScene built from meshes has no lights yet."""
    if isinstance(what, (RenderScene, Scene)):
        return what, False
    if isinstance(what, (str, os.PathLike)):
        if Path(what).suffix.lower() in SCENE_SUFFIXES:
            return load_scene(what), False
        what = load(what)
    if isinstance(what, (TriangleMesh, PointCloud, LineSet, Instance, ShapeInstance)):
        what = [what]
    if not isinstance(what, (list, tuple)):
        raise DurerError(
            f"cannot render a {type(what).__name__}: give a path, a mesh, a point "
            "cloud, a line set, a Scene or a RenderScene"
        )
    items = [
        Instance(_points_of(w), material) if isinstance(w, (TriangleMesh, PointCloud, LineSet)) else w for w in what
    ]
    return RenderScene.from_instances(items), True


def _points_of(mesh):
    """A mesh of vertices only (a scan, a PLY point cloud) is drawn as its points."""
    if isinstance(mesh, TriangleMesh) and mesh.n_faces == 0 and mesh.n_vertices:
        return PointCloud.from_mesh(mesh)
    return mesh


def prepare(what, *, camera=None, material=None, lights=None, width=800, height=600, fov_y_deg=40.0):
    """(RenderScene, Camera) for ``what``: a path (mesh or scene file), a mesh, a PointCloud or
    LineSet, a list of these or of Instances, a scene graph or a RenderScene; None is the
    showcase scene. A mesh (or mesh file) of vertices only is drawn as a point cloud.

    camera : a Camera; or a function of (bounds (2, 3) float64, aspect = width / height)
        giving one (a framing, e.g. ``lambda b, a: frame_bounds(b, 30, a, ortho=True)``); or
        None: the scene's own (files with a camera), else one that frames the scene's bounding
        box (see ``frame_bounds``). Scene graphs are flattened for that camera and image size
        (LOD choice, frustum culling).
    lights : a list of lights, or a function of the camera giving one (``default_lights`` is
        one); given, they replace a scene's own lights (a VRML headlight included). None:
        meshes get ``default_lights(camera)``; a scene graph keeps its lights, and one without
        any gets the default lights too, with a DurerWarning; a RenderScene is left as it is.
    """
    aspect = width / height
    if what is None:
        from durer.scene.showcase import showcase_scene

        what = showcase_scene()
    scene, built = _as_scene(what, material)
    if isinstance(scene, Scene):
        if camera is None and scene.active_camera is not None:
            camera = scene.camera()
        camera = _framed(camera, scene.bounds, what, aspect, fov_y_deg)
        flat = flatten(scene, camera, width, height)
        if lights is None and not flat.lights:
            warnings.warn(
                "the scene has no lights: using the default lights (pass lights=[] to keep it dark)",
                DurerWarning,
                stacklevel=2,
            )
            lights = default_lights
        return _lit(flat, lights, camera, False), camera
    camera = _framed(camera, lambda: scene.bounds, what, aspect, fov_y_deg)
    return _lit(scene, lights, camera, built), camera


def _framed(camera, get_bounds, what, aspect, fov_y_deg=40.0):
    """The camera ``prepare`` was given, or made: a framing function called with the bounds,
    or None: the default framing."""
    if isinstance(camera, Camera):
        return camera
    if camera is not None and not callable(camera):
        raise DurerError(f"camera must be a Camera or a function of (bounds, aspect), got {type(camera).__name__}")
    bounds = _bounds(get_bounds, what)
    made = frame_bounds(bounds, fov_y_deg, aspect) if camera is None else camera(bounds, aspect)
    if not isinstance(made, Camera):
        raise DurerError(f"the camera function gave a {type(made).__name__}, not a Camera")
    return made


def _lit(scene, lights, camera, built):
    """``scene`` with the lights asked for (see ``prepare``); meshes durer placed get the
    default lights when none are given."""
    if lights is None and built:
        lights = default_lights
    if lights is None:
        return scene
    lights = tuple(lights(camera) if callable(lights) else lights)
    bad = [x for x in lights if not isinstance(x, Light)]
    if bad:
        raise SceneError(f"lights must be durer lights, got {type(bad[0]).__name__}")
    kept = {k: v for k, v in scene._cache.items() if k == "bounds"}  # the tables hold the lights
    return dataclasses.replace(scene, lights=lights, _cache=kept)


def _bounds(get, what):
    """The world box to frame, or the error a user understands when there is nothing to draw."""
    try:
        return get()
    except SceneError:
        where = f"{os.fspath(what)}: " if isinstance(what, (str, os.PathLike)) else ""
        raise RenderError(f"{where}nothing to render: the scene has no faces, lines or points") from None


def _render_raytrace(*args, **kwargs):
    """durer.render.raytrace.render_raytrace, imported when first used: the ray tracer's
    modules stay out of ``import durer`` (a tenth of a second)."""
    from durer.render.raytrace import render_raytrace

    return render_raytrace(*args, **kwargs)


#: The renderers ``render`` drives: name -> (render function, its settings class).
RENDERERS = {"raster": (render_raster, RasterSettings), "raytrace": (_render_raytrace, RaytraceSettings)}


def render(
    what=None,
    *,
    camera: Camera | None = None,
    material: Material | None = None,
    lights=None,
    renderer: str = "raster",
    settings=None,
    **options,
) -> Framebuffer:
    """Render a mesh, a file, a list of meshes, a scene graph or a RenderScene.

    None renders the showcase scene. camera and lights as :func:`prepare` takes them: without
    a camera the scene's own is used, else one framing its bounding box; lights given replace
    a scene file's. renderer : "raster" (``settings`` a RasterSettings, options its fields:
    width, height, shading, cull, wireframe, ssaa, ...) or "raytrace" (a RaytraceSettings and
    its fields: samples, max_depth, adaptive, ...); an option the renderer lacks is refused
    (RenderError naming it). A scene graph's ``render_settings`` (a scene file's ``render``
    block: width, height, background, ssaa, which is ``samples`` to the ray tracer) apply
    unless ``settings`` is given or an option says otherwise, as in ``durer render FILE``.
    Depth shading (``shading="depth"``) spans the visible depths: the nearest covered point is
    white, the farthest black. Warns (DurerWarning) when every covered pixel comes out black,
    and when a wireframe's edges are so short on screen that they hide the surface.
    """
    if renderer not in RENDERERS:
        raise DurerError(f"renderer must be 'raster' or 'raytrace', got {renderer!r}")
    draw, kind = RENDERERS[renderer]
    if settings is not None and not isinstance(settings, kind):
        raise DurerError(f"the {renderer!r} renderer takes {kind.__name__}, got {type(settings).__name__}")
    if isinstance(what, (str, os.PathLike)) and Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what)
    elif what is None:  # the showcase, with its render settings
        from durer.scene.showcase import showcase_scene

        what = showcase_scene()
    if settings is None and isinstance(what, Scene):  # the file's render block, under the options
        options = {**scene_options(what, renderer), **options}
    st = settings or kind()
    st = st.replace(**options) if options else st
    scene, camera = prepare(what, camera=camera, material=material, lights=lights, width=st.width, height=st.height)
    if st.wireframe != "none":
        _warn_dense_wireframe(scene, camera, st.width, st.height)
    fb = draw(scene, camera, st)
    if st.shading == "depth" and fb.has("depth"):
        fb.color = stretch_depth_grey(fb.color, fb.alpha, fb.depth, camera.near, camera.far, st.background)
    if st.wireframe not in ("only", "hidden-line"):  # black lines on a light background are meant
        _warn_black(fb, st.background)
    return fb


def scene_options(scene: Scene, renderer: str = "raster") -> dict:
    """A scene graph's ``render_settings`` as options of ``renderer``'s settings: lists as
    tuples, ``ssaa`` as the ray tracer's ``samples``."""
    out = {}
    for key, value in scene.render_settings.items():
        key = "samples" if key == "ssaa" and renderer == "raytrace" else key
        out[key] = tuple(value) if isinstance(value, list) else value
    return out


# an sRGB-encoded 8-bit pixel is 0 below this linear value (half a step, over the 12.92 slope)
_BLACK = 0.5 / 255.0 / 12.92
_DENSE_EDGE_PX = 4.0  # mean edge length on screen under which 1-pixel lines cover most of a surface


def _warn_black(fb, background):
    color = fb.color
    if max(background) < _BLACK:  # over black, any pixel brighter is a covered one: one max
        black = float(color.max()) < _BLACK and bool(fb.alpha.any())
    else:
        covered = fb.alpha > 0
        black = covered.any() and float(np.max(color, where=covered[..., None], initial=0.0)) < _BLACK
    if black:
        warnings.warn("every covered pixel is black: check the lights and materials", DurerWarning, stacklevel=3)


def _warn_dense_wireframe(scene, camera, width, height):
    """Warn when the faces in view have edges under _DENSE_EDGE_PX pixels on average: one
    pixel wide lines then cover most of the surface (a larger image or a coarser mesh helps)."""
    length = _mean_edge_pixels(scene.positions, scene.faces, camera.clip_from_world(width / height), width, height)
    if length < _DENSE_EDGE_PX:
        warnings.warn(
            f"the edges in view average {length:.1f} pixels on screen: the wireframe "
            "will cover the surface (render larger, or a coarser mesh)",
            DurerWarning,
            stacklevel=3,
        )


def _mean_edge_pixels(positions, faces, clip_from_world, width, height) -> float:
    """Mean on-screen length in pixels of the edges of the faces in view (every corner in front
    of the eye, the centroid inside the image); inf when none is. positions : (n, 3) float64,
    faces : (m, 3) int, clip_from_world : (4, 4)."""
    if len(faces) == 0:
        return math.inf
    h = np.asarray(positions, np.float64) @ clip_from_world[:, :3].T + clip_from_world[:, 3]
    w = h[:, 3]
    xy = h[:, :2] / np.where(w > 0, w, 1.0)[:, None] * (0.5 * width, 0.5 * height)
    f = np.asarray(faces)
    centre = xy[f].mean(axis=1)
    inside = (w[f] > 0).all(axis=1) & (np.abs(centre[:, 0]) <= 0.5 * width) & (np.abs(centre[:, 1]) <= 0.5 * height)
    if not inside.any():
        return math.inf
    p = xy[f[inside]]
    return float(np.linalg.norm(p - np.roll(p, 1, axis=1), axis=2).mean())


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
            np.uint8 if bits == 8 else np.uint16
        )
    else:
        ids = fb.object_id
        top = int(ids.max(initial=-1)) + 1
        if top > 65535:
            raise DurerError(f"{path}: object ids reach {top - 1}, more than a 16-bit PNG holds: write .npy or .exr")
        img = np.where(ids < 0, 0, ids + 1).astype(np.uint16)  # 16 bits whatever ``bits`` says: never a wrap
    write_image(path, img)
    return path


def check_image_path(path, channel: str = "color") -> None:
    """DurerError naming ``path`` when a render cannot be written there: an image format durer
    does not write, or a channel the format cannot hold (object ids in 8-bit formats)."""
    path = Path(path)
    ext = path.suffix.lower()
    if ext not in IMAGE_SUFFIXES:
        raise DurerError(
            f"{path}: images are written as {', '.join(IMAGE_SUFFIXES)}, not {ext or 'a file without an extension'}"
        )
    if channel == "object_id" and ext not in (".png", ".npy", ".exr"):
        raise DurerError(f"{path}: object ids need 16 bits or more: write .png, .npy or .exr")
    if ext == ".exr":
        try:
            import OpenEXR  # noqa: F401 (only whether it is there)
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

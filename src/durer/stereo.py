"""Stereo rendering for head-mounted displays, the short way in.

    import durer
    from durer.stereo import HMD
    hmd = HMD.preset("viewmaster")                     # View-Master VR / Cardboard v1
    frame = durer.render_stereo("bunny.obj", hmd)       # side by side, pre-distorted
    durer.save_image(frame, "sbs.png")
    frame.left.depth, frame.right.mask                  # each eye's own buffers

The pieces, each usable on its own: :class:`HMD` (optics -> per-eye frusta, view matrices,
viewports and lens centres), :mod:`durer.render.distortion` (the lens mapping, its inverse,
per-fragment and per-vertex correction, the through-the-lens preview) and
:mod:`durer.render.stereo` (rendering both eyes, toe-in, vertical parallax, anaglyphs).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

from durer.errors import DurerWarning, SceneError
from durer.render.distortion import (
    distort,
    distortion_mesh,
    eye_buffer_region,
    predistort,
    predistort_mesh,
    preview_lens,
    undistort,
)
from durer.render.stereo import (
    StereoFrame,
    anaglyph,
    free_viewing,
    project_pixels,
    stereo_cameras,
    vertical_parallax,
)
from durer.scene.camera import Camera
from durer.scene.hmd import HMD, HMD_PRESETS, dispersion_scales

__all__ = [
    "HMD",
    "HMD_PRESETS",
    "StereoFrame",
    "anaglyph",
    "as_hmd",
    "dispersion_scales",
    "distort",
    "distortion_mesh",
    "eye_buffer_region",
    "free_viewing",
    "load_hmd",
    "predistort",
    "predistort_mesh",
    "preview_lens",
    "project_pixels",
    "render_stereo",
    "stereo_cameras",
    "undistort",
    "vertical_parallax",
]


def load_hmd(path) -> HMD:
    """An HMD from a YAML file of its parameters (see HMD; ``preset: NAME`` starts from one)."""
    import yaml

    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as e:
        raise SceneError(f"{path}: cannot read the HMD file: {e.strerror or e}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{path}: not a text (UTF-8) file") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        raise SceneError(f"{path}{where}: not valid YAML: {getattr(e, 'problem', None) or e}") from None
    if isinstance(doc, dict) and isinstance(doc.get("hmd"), (dict, str)):
        doc = doc["hmd"]
    return as_hmd(doc, who=str(path))


def as_hmd(value, who: str = "hmd") -> HMD:
    """An HMD from an HMD, a preset name, a path to a YAML file or a dict of parameters."""
    if isinstance(value, HMD):
        return value
    if isinstance(value, str) and value in HMD_PRESETS:
        return HMD_PRESETS[value]
    if isinstance(value, (str, os.PathLike)):
        if Path(value).suffix.lower() in (".yaml", ".yml"):
            return load_hmd(value)
        raise SceneError(
            f"unknown hmd {str(value)!r}: give a preset ({', '.join(HMD_PRESETS)}) or a .yaml file of parameters"
        )
    if isinstance(value, dict):
        return HMD.from_dict(value, who=who)
    raise SceneError(f"{who}: an hmd is a preset name, a YAML file or a mapping, got {type(value).__name__}")


def render_stereo(
    what=None,
    hmd=None,
    renderer: str = "raster",
    head=None,
    *,
    material=None,
    lights=None,
    fov_y_deg: float = 40.0,
    **options,
) -> StereoFrame:
    """Render ``what`` (as :func:`durer.render` takes it: a path, a mesh, a scene graph, a
    RenderScene, None for the showcase) for a head-mounted display.

    hmd : an HMD, a preset name, a YAML file or a dict; None: the scene file's ``hmd`` block,
        else "viewmaster". head : where the head is (a Camera or a (4, 4) head_from_world);
        None: the scene's camera, or one framing its bounds. Other keywords go to
        :func:`durer.render.stereo.render_stereo` (mode, distortion, chromatic, method,
        eye_buffer_scale, near, far, border, settings, and the renderer's own settings). A
        scene graph's ``render_settings`` apply as in :func:`durer.render` (its size excepted:
        a stereo frame has the HMD's), unless ``settings`` or an option says otherwise.
    """
    from durer.api import (
        default_lights,
        load_scene,
        prepare,
        scene_options,
    )
    from durer.io.registry import SCENE_SUFFIXES
    from durer.render.stereo import render_stereo as _render
    from durer.scene.camera import frame_bounds
    from durer.scene.graph import Scene

    if isinstance(what, (str, os.PathLike)) and Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what)
    elif what is None:  # the showcase, with its render settings
        from durer.scene.showcase import showcase_scene

        what = showcase_scene()
    if isinstance(what, Scene) and options.get("settings") is None:
        size = ("width", "height")
        options = {**{k: v for k, v in scene_options(what, renderer).items() if k not in size}, **options}
    if isinstance(what, Scene):
        scene = what
        if head is None:
            head = (
                scene.camera() if scene.active_camera is not None else frame_bounds(scene.bounds(), fov_y_deg=fov_y_deg)
            )
        if hmd is None:
            hmd = getattr(scene, "hmd", None)
        if lights is None and not scene.lights() and scene.headlight is None:
            warnings.warn(
                "the scene has no lights: using the default lights (pass lights=[] to keep it dark)",
                DurerWarning,
                stacklevel=2,
            )
            lights = default_lights(head)
        if lights is not None:
            options["lights"] = lights(head) if callable(lights) else lights
    else:
        scene, camera = prepare(
            what,
            camera=head if isinstance(head, Camera) else None,
            material=material,
            lights=lights,
            fov_y_deg=fov_y_deg,
        )
        if head is None:
            head = camera
    hmd = as_hmd("viewmaster" if hmd is None else hmd)
    return _render(scene, hmd, renderer, head, **options)

"""Rendering an animation (``durer animate``): the frame loop that renders a scene over time,
frame after frame, to PNGs, a GIF or a video. What moves is the scene's: its keyframe tracks
and behaviours live in :mod:`durer.scene`; this module only advances the clock and renders.

Every frame is first written as a PNG (atomically), so an interrupted run keeps what it
finished and a second run with ``resume=True`` renders only the frames still missing. A GIF or
a video is encoded from those PNGs at the end; their frames wait in a hidden folder beside the
output (``out.mp4`` -> ``.out.mp4.frames/``), removed once the encoding succeeds unless
``keep_frames``. GIFs are written with Pillow; MP4 and other videos with the ffmpeg binary that
the ``imageio-ffmpeg`` package ships.

Resuming reuses a frame only when it was made from the same inputs: beside the frames a small
JSON manifest (``.NAME.json``, NAME the frames' pattern, written atomically after every frame)
keeps a SHA-256 digest of the files the frames are made from (the scene file and its assets,
see :func:`load_animation`; :mod:`durer.resume` keeps it) and of every option that changes a pixel, with the frames made
from it. A scene without a camera is framed as ``durer render`` frames one (``frame_bounds``),
once, from the bounds of the whole animation. A run that fails removes what it created (frames,
folders, its manifest entries) and leaves frames of earlier runs alone; an interrupted run
(KeyboardInterrupt) keeps its finished frames for the next one.
"""

from __future__ import annotations

import contextlib
import functools
import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from durer.api import prepare, render
from durer.errors import DurerError, RenderError, SceneError
from durer.io.atomic import atomic_write
from durer.resume import Frames, gltf_files, named_files, plain, sha256, vrml_files
from durer.scene.camera import Camera, frame_bounds
from durer.scene.graph import Scene
from durer.scene.node import CameraNode
from durer.scene.render_scene import RenderScene

__all__ = ["VIDEO_SUFFIXES", "AnimationResult", "animate", "check_output", "load_animation"]

VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".avi")
_FIELD = re.compile(r"%(?:%|[-+ #0]*\d*(?:\.\d*)?[a-zA-Z]?)")  # printf conversions and %%


@dataclass
class AnimationResult:
    """What a run did: the file (or the PNG pattern) written, how many frames it rendered and
    how many it found already done, and why frames found were not reused (or None)."""

    output: Path
    frame_paths: list
    rendered: int
    reused: int
    note: str | None = None


# --- where the frames go ----------------------------------------------------------------------
class _Plan(NamedTuple):
    folder: Path  # where the frames are written
    name: str  # their file name, one integer field (%04d)
    kind: str | None  # ".gif", a video suffix, or None for PNG frames
    hidden: Path | None  # the frames folder of a GIF or video, removed after encoding


def _plan(output: Path, mkdir: bool) -> _Plan:
    """Where the frames of ``output`` go, checked before anything is written: a pattern with
    exactly one integer field, in a folder that exists (or ``mkdir``)."""
    suffix = output.suffix.lower()
    if suffix == ".gif" or suffix in VIDEO_SUFFIXES:
        hidden = output.parent / f".{output.name}.frames"
        plan = _Plan(hidden, "%04d.png", suffix, hidden)
    elif suffix == ".png":
        name = output.name if "%" in output.name else f"{output.stem}_%04d.png"
        found = [f for f in _FIELD.findall(name) if f != "%%"]
        if len(found) != 1 or not re.fullmatch(r"%0?\d*d", found[0]):
            raise DurerError(
                f"{output}: a frame pattern holds exactly one integer field such as "
                f"%d or %04d, found {', '.join(found) if found else 'none'}"
            )
        plan = _Plan(output.parent, name, None, None)
    elif suffix == "":
        plan = _Plan(output, "%04d.png", None, None)
    else:
        raise DurerError(
            f"{output}: animate writes .png frames, .gif or a video "
            f"({', '.join(VIDEO_SUFFIXES)}), not {output.suffix!r}"
        )
    if not mkdir and not output.parent.is_dir():  # the rule durer render follows too
        what = "is not a folder" if output.parent.exists() else "does not exist"
        raise DurerError(f"{output}: the folder {output.parent} {what} (--mkdir / mkdir=True creates it)")
    return plan


def check_output(output, *, mkdir: bool = False) -> None:
    """Raise DurerError if ``animate`` cannot write ``output`` (see :func:`animate`)."""
    _plan(Path(output), mkdir)


# --- what the frames are made from ------------------------------------------------------------
def load_animation(path):
    """(Scene, files) of a scene file: the Scene, and the absolute paths of the files its frames
    are made from: the scene file, the mesh and texture files it names, an OBJ's material
    libraries and their texture maps, a VRML file's Inlines, EXTERNPROTO files and urls, a
    glTF file's external buffers and images (files missing now included: adding one counts)."""
    from durer.scene.build import build_scene, read_description

    path = os.fspath(path)
    files = {os.path.abspath(path)}
    if path.lower().endswith(".wrl"):
        from durer.io.vrml.parse import load_vrml
        from durer.io.vrml.scene import describe

        doc = load_vrml(path)
        desc = describe(doc, path)
        files |= vrml_files(doc.nodes)
    else:
        desc = read_description(path)
        if path.lower().endswith((".gltf", ".glb")):
            files |= gltf_files(path)
    files |= named_files(desc)
    scene = build_scene(desc)
    for node in scene.traverse():  # texture maps an OBJ's material libraries name
        for m in getattr(getattr(node, "geometry", None), "materials", None) or ():
            files |= {os.path.abspath(p) for p in (m.diffuse_map, m.bump_map) if p}
    return scene, sorted(files)


def _camera_node(scene: Scene, name: str, where: str = "") -> CameraNode:
    """The camera node called ``name`` (or at that path); the error lists the cameras."""
    nodes = [n for n in scene.traverse() if isinstance(n, CameraNode)]
    for n in nodes:
        if name in (n.name, n.path):
            return n
    names = ", ".join(repr(n.name or n.path) for n in nodes)
    raise SceneError(
        f"{where}no camera named {name!r}: "
        + (f"the scene's cameras are {names}" if nodes else "the scene has no camera")
    )


def _framing(source, times, fov_y_deg: float, aspect: float, where: str = "") -> Camera:
    """durer render's framing camera (``frame_bounds``) for the union of the scene's bounds at
    every frame time (keyframe animations applied; update callbacks run once a frame, in the
    loop, not here)."""
    boxes = []
    for t in times:
        scene = source if isinstance(source, Scene) else source(t)
        if not isinstance(scene, Scene):
            continue
        for a in scene.animations:
            a.apply(scene, t)
        with contextlib.suppress(SceneError):
            boxes.append(scene.bounds())
    if not boxes:
        raise RenderError(f"{where}nothing to render: the scene has no faces, lines or points")
    b = np.stack(boxes)
    union = np.stack([b[:, 0].min(axis=0), b[:, 1].max(axis=0)])
    return frame_bounds(union, fov_y_deg=fov_y_deg, aspect=aspect)


# --- the loop ---------------------------------------------------------------------------------
def animate(
    scene_or_builder,
    frames: int,
    fps: float = 24.0,
    output="out.gif",
    width: int = 320,
    height: int = 240,
    renderer=None,
    progress: bool = True,
    resume: bool = True,
    *,
    camera=None,
    settings=None,
    start: float = 0.0,
    keep_frames: bool = False,
    stereo=None,
    inputs=(),
    mkdir: bool = False,
    fov_y_deg: float = 40.0,
    log=None,
) -> AnimationResult:
    """Render ``frames`` frames at ``fps`` and write them to ``output``.

    scene_or_builder : a scene file's path (read by :func:`load_animation`, its files the
        inputs); a Scene, advanced to t = start + i / fps before frame i (every frame, also
        those already done, so behaviours run in order); or a function t -> Scene (posed for
        t) or t -> (RenderScene, Camera).
    output : ``.gif``, a video (``.mp4``...), ``name_%04d.png`` (a pattern, one integer
        field), ``name.png`` (then ``name_0000.png``, ...) or a folder (``folder/0000.png``,
        ...), in a folder that exists unless ``mkdir``.
    renderer : f(render_scene, camera, settings) -> Framebuffer (or an (h, w, 3|4) uint8 image);
        default :func:`durer.render` (the rasterizer). settings : RasterSettings whose size is
        replaced by width x height.
    camera : a Camera, a function t -> Camera (e.g. a camera path's ``camera``) or a camera
        node's name (made the scene's active camera); default the scene's active camera, else
        one framing the bounds of the whole animation (``fov_y_deg``, as ``durer render``).
    resume : reuse the frames already written from the same inputs and options. inputs : more
        files the frames are made from, the scene file first (a Scene built in code is
        compared by the options alone).
    stereo : a dict of durer.render.stereo.render_stereo's arguments, ``hmd`` among them: each
        frame is the side-by-side stereo image of the posed scene with the head at the camera
        (width x height must then be the HMD's resolution).
    log : f(message) for what the run has to say (why frames are rendered again); default
        stderr when ``progress``.
    """
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise DurerError(f"frames must be a positive integer, got {frames!r}")
    fps = float(fps)
    if not (fps > 0 and np.isfinite(fps)):
        raise DurerError(f"fps must be a positive number, got {fps!r}")
    output = Path(output)
    plan = _plan(output, mkdir)
    if plan.kind in VIDEO_SUFFIXES:
        _ffmpeg(output)  # before any frame: a missing encoder is no reason to lose a render
    inputs = [os.path.abspath(p) for p in inputs]
    if isinstance(scene_or_builder, (str, os.PathLike)):
        scene_or_builder, files = load_animation(scene_or_builder)
        inputs = files + inputs
    settings = _settings(settings, width, height)
    options = _options(frames, fps, start, settings, renderer, camera, stereo, fov_y_deg)
    if stereo is not None:
        renderer = _stereo_renderer(dict(stereo), width, height, renderer)
    if renderer is None:
        renderer = _render
    times = [float(start) + i / fps for i in range(frames)]
    where = f"{inputs[0]}: " if inputs else ""
    framed = functools.cache(lambda: _framing(scene_or_builder, times, fov_y_deg, width / height, where))
    camera = _scene_camera(scene_or_builder, camera, framed, where)
    out = Frames(plan, frames, {p: sha256(p) for p in inputs}, options)
    done = out.reusable(width, height) if resume else [False] * frames
    note = out.why_not_reused() if resume and not any(done) else None
    if note:
        (log or (_stderr if progress else _quiet))(note)
    frame = functools.partial(_frame_scene, scene_or_builder, camera, framed, settings, stereo is None, where)
    encode = functools.partial(_encode, plan.kind, out.paths, output, fps, width, height)
    _render_frames(
        out,
        done,
        times,
        scene_or_builder,
        frame,
        renderer,
        settings,
        _Progress(frames, sum(done), output.name, progress),
        encode,
    )
    result = output if plan.kind else plan.folder / plan.name
    return AnimationResult(result, out.finish(keep_frames), frames - sum(done), sum(done), note)


def _render_frames(out: Frames, done, times, source, frame, renderer, settings, bar, encode):
    """Render the frames not ``done`` (``frame(t)``: the RenderScene and camera at t), then
    ``encode()``; a failure undoes what this run made, a ^C after a frame keeps them."""
    try:
        out.start(done)
        for i, t in enumerate(times):
            if isinstance(source, Scene):
                source.advance(t)
            if not done[i]:
                began = time.perf_counter()
                rs, cam = frame(t)
                out.write(i, _image(renderer(rs, cam, settings), settings.width, settings.height))
                bar.step(time.perf_counter() - began)
        bar.close()
        encode()
    except BaseException as e:
        bar.close()
        if not (isinstance(e, KeyboardInterrupt) and out.written):  # ^C: the next run resumes
            out.undo()
        raise


def _options(frames, fps, start, settings, renderer, camera, stereo, fov_y_deg) -> dict:
    """Every option that can change a frame's pixels, as JSON: what the digest covers."""
    drawn = {k: v for k, v in plain(settings).items() if k != "threads"}  # threads: same pixels
    return {
        **drawn,
        "frames": int(frames),
        "fps": fps,
        "start": float(start),
        "renderer": plain(renderer),
        "camera": plain(camera),
        "stereo": plain(stereo),
        "fov_y_deg": float(fov_y_deg),
    }


def _scene_camera(source, camera, framed, where):
    """A Scene's camera chosen by name (checked) or framed now, before a file is written."""
    if isinstance(source, Scene) and isinstance(camera, str):
        source.active_camera = _camera_node(source, camera, where)
        return None
    if isinstance(source, Scene) and camera is None and source.active_camera is None:
        return framed()
    return camera


def _encode(kind, paths, output, fps, width, height):
    if kind == ".gif":
        _encode_gif(paths, output, fps)
    elif kind is not None:
        _encode_video(paths, output, fps, width, height)


def _stderr(message: str):
    print(f"durer: {message}", file=sys.stderr, flush=True)


def _quiet(message: str):
    pass


def _frame_scene(source, camera, framed, settings, flat, where, t):
    """(RenderScene, Camera) of the frame at time ``t``; the posed Scene itself unless ``flat``
    (a stereo frame flattens it for each eye). ``framed()``: the camera of a scene without one."""
    cam = camera(t) if callable(camera) and not isinstance(camera, Camera) else camera
    scene = source if isinstance(source, Scene) else source(t)
    if isinstance(scene, tuple) and len(scene) == 2 and isinstance(scene[0], RenderScene):
        if isinstance(cam, str):
            raise DurerError(f"camera {cam!r}: cameras are chosen by name in scene graphs, not in a RenderScene")
        return scene[0], cam if cam is not None else scene[1]
    if not isinstance(scene, Scene):
        raise DurerError(f"a frame builder returns a Scene or (RenderScene, Camera), got {type(scene).__name__}")
    if isinstance(cam, str):
        scene.active_camera, cam = _camera_node(scene, cam, where), None
    if scene is not source and scene.time != t:
        scene.advance(t)
    if cam is None:
        cam = scene.camera() if scene.active_camera is not None else framed()
    if not flat:
        return scene, cam
    flat_scene, _ = prepare(scene, camera=cam, width=settings.width, height=settings.height)
    return flat_scene, cam  # flattened and lit as durer render does (default lights for none)


def _render(scene, camera, settings):
    """A frame as ``durer render`` renders one: :func:`durer.render` of the posed, lit scene."""
    return render(scene, camera=camera, settings=settings)


def _settings(settings, width, height):
    from durer.render.settings import RasterSettings

    if settings is None:
        return RasterSettings(width=width, height=height)
    return settings.replace(width=width, height=height)


def _stereo_renderer(options, width, height, renderer):
    from durer.render.stereo import render_stereo

    hmd = options.pop("hmd", None)
    if hmd is None or tuple(hmd.resolution) != (width, height):
        raise DurerError(f"stereo frames need an hmd whose resolution is the frame size {width}x{height}")
    if renderer is not None:
        raise DurerError("stereo frames are rendered by durer's own renderers: give no renderer")
    return lambda scene, cam, settings: render_stereo(scene, hmd, head=cam, settings=settings, **options)


def _image(result, width, height) -> np.ndarray:
    img = result.to_uint8() if hasattr(result, "to_uint8") else np.asarray(result)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[:2] != (height, width) or img.shape[2] not in (3, 4):
        raise RenderError(
            f"the renderer gave an image of shape {img.shape} ({img.dtype}); a frame "
            f"is ({height}, {width}, 3 or 4) uint8"
        )
    return img


def _encode_gif(paths, output: Path, fps: float):
    from PIL import Image

    images = []
    for p in paths:
        with Image.open(p) as im:
            images.append(im.convert("RGB"))
    with atomic_write(output, "wb") as f:  # GIF delays are in 1/100 s: Pillow rounds
        images[0].save(f, format="GIF", save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0)


def _ffmpeg(output: Path):
    try:
        import imageio_ffmpeg
    except ImportError:
        raise DurerError(
            f"writing {output.suffix} needs the imageio-ffmpeg package: pip install "
            f"imageio-ffmpeg (or write .gif or .png frames)"
        ) from None
    return imageio_ffmpeg


def _encode_video(paths, output: Path, fps: float, width: int, height: int):
    from PIL import Image

    w, h = width + width % 2, height + height % 2  # yuv420p needs even sides: repeat an edge
    tmp = output.with_name(f".{output.stem}.partial{output.suffix}")
    writer = _ffmpeg(output).write_frames(str(tmp), (w, h), fps=fps, macro_block_size=1, ffmpeg_log_level="error")
    try:
        writer.send(None)
        for p in paths:
            with Image.open(p) as im:
                a = np.asarray(im.convert("RGB"))
            a = np.pad(a, ((0, h - height), (0, w - width), (0, 0)), mode="edge")
            writer.send(np.ascontiguousarray(a))
        writer.close()
        os.replace(tmp, output)
    except BaseException:
        writer.close()
        if tmp.exists():
            tmp.unlink()
        raise


class _Progress:
    """A progress bar (tqdm where installed, else one line per frame on stderr): frames done,
    seconds per frame, time left."""

    def __init__(self, total, done, label, enabled):
        self.total, self.done, self.enabled, self.times = total, done, enabled, []
        self.bar = None
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:
                return
            self.bar = tqdm(total=total, initial=done, desc=label, unit="frame", file=sys.stderr, dynamic_ncols=True)

    def step(self, seconds):
        self.done += 1
        self.times.append(seconds)
        per = float(np.mean(self.times))
        if self.bar is not None:
            self.bar.set_postfix_str(f"{per:.2f} s/frame", refresh=False)
            self.bar.update(1)
        elif self.enabled:
            left = per * (self.total - self.done)
            print(f"frame {self.done}/{self.total}  {per:.2f} s/frame  {left:.0f} s left", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()
            self.bar = None

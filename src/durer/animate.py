"""The frame loop: a scene over time, rendered frame after frame to PNGs, a GIF or a video.

Every frame is first written as a PNG (atomically), so an interrupted run keeps what it
finished and a second run with ``resume=True`` renders only the frames still missing. A GIF or
a video is encoded from those PNGs at the end; their frames wait in a hidden folder beside the
output (``out.mp4`` -> ``.out.mp4.frames/``), removed once the encoding succeeds unless
``keep_frames``. GIFs are written with Pillow; MP4 and other videos with the ffmpeg binary that
the ``imageio-ffmpeg`` package ships.
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from durer.errors import DurerError, RenderError
from durer.io.atomic import atomic_write
from durer.io.image import write_png
from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.render_scene import RenderScene

__all__ = ["animate", "AnimationResult", "VIDEO_SUFFIXES"]

VIDEO_SUFFIXES = (".mp4", ".mov", ".mkv", ".webm", ".avi")


@dataclass
class AnimationResult:
    """What a run did: the file (or the PNG pattern) written, and how many frames it rendered
    and how many it found already done."""

    output: Path
    frame_paths: list
    rendered: int
    reused: int


def _frame_pattern(output: Path):
    """(pattern with %d, the encoder's kind or None, the hidden frames folder or None)."""
    suffix = output.suffix.lower()
    if suffix == ".gif" or suffix in VIDEO_SUFFIXES:
        folder = output.parent / f".{output.name}.frames"
        return str(folder / "%04d.png"), suffix, folder
    if suffix == ".png":
        pattern = str(output) if "%" in output.name else str(output.with_name(output.stem + "_%04d.png"))
        return pattern, None, None
    if suffix == "":
        return str(output / "%04d.png"), None, None
    raise DurerError(f"animate writes .png frames, .gif or a video ({', '.join(VIDEO_SUFFIXES)}), "
                     f"not {output.suffix!r}")


def _done(path: str, width: int, height: int) -> bool:
    """Whether a finished frame of the right size is there (writes are atomic: no half frames)."""
    if not os.path.isfile(path):
        return False
    from PIL import Image

    try:
        with Image.open(path) as im:
            return im.size == (width, height)
    except OSError:
        return False


def animate(scene_or_builder, frames: int, fps: float = 24.0, output="out.gif", width: int = 320,
            height: int = 240, renderer=None, progress: bool = True, resume: bool = True, *,
            camera=None, settings=None, start: float = 0.0, keep_frames: bool = False,
            stereo=None) -> AnimationResult:
    """Render ``frames`` frames at ``fps`` and write them to ``output``.

    scene_or_builder : a Scene, advanced to t = start + i / fps before frame i (every frame,
        also those already done, so behaviours run in order); or a function t -> Scene (posed
        for t) or t -> (RenderScene, Camera).
    output : ``.gif``, a video (``.mp4``...), ``name_%04d.png`` (a pattern), ``name.png`` (then
        ``name_0000.png``, ...) or a folder (``folder/0000.png``, ...).
    renderer : f(render_scene, camera, settings) -> Framebuffer (or an (h, w, 3|4) uint8 image);
        default durer.render.raster.render_raster. settings : RasterSettings whose size is
        replaced by width x height.
    camera : a Camera, or a function t -> Camera (e.g. a camera path's ``camera``); default the
        scene's active camera.
    resume : keep the frames already written (of the right size) instead of rendering them again.
    stereo : a dict of durer.render.stereo.render_stereo's arguments, ``hmd`` among them: each
        frame is the side-by-side stereo image of the posed scene with the head at the camera
        (width x height must then be the HMD's resolution).
    """
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise DurerError(f"frames must be a positive integer, got {frames!r}")
    fps = float(fps)
    if not (fps > 0 and np.isfinite(fps)):
        raise DurerError(f"fps must be a positive number, got {fps!r}")
    output = Path(output)
    pattern, kind, folder = _frame_pattern(output)
    Path(pattern).parent.mkdir(parents=True, exist_ok=True)
    settings = _settings(settings, width, height)
    if stereo is not None:
        renderer = _stereo_renderer(dict(stereo), width, height, renderer)
    if renderer is None:
        from durer.render.raster import render_raster as renderer
    paths = [pattern % i for i in range(frames)]
    done = [resume and _done(p, width, height) for p in paths]
    bar = _Progress(frames, sum(done), output.name, progress)
    try:
        for i, path in enumerate(paths):
            t = float(start) + i / fps
            if isinstance(scene_or_builder, Scene):
                scene_or_builder.advance(t)
            if done[i]:
                continue
            began = time.perf_counter()
            rs, cam = _frame_scene(scene_or_builder, t, camera, width, height, flat=stereo is None)
            write_png(path, _image(renderer(rs, cam, settings), width, height))
            bar.step(time.perf_counter() - began)
    finally:
        bar.close()
    if kind == ".gif":
        _encode_gif(paths, output, fps)
    elif kind is not None:
        _encode_video(paths, output, fps, width, height)
    if folder is not None and not keep_frames:
        shutil.rmtree(folder, ignore_errors=True)
        paths = []
    return AnimationResult(output if kind else Path(pattern), paths, frames - sum(done), sum(done))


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


def _frame_scene(source, t, camera, width, height, flat=True):
    """(RenderScene, Camera) of the frame at time ``t``; the posed Scene itself unless ``flat``
    (a stereo frame flattens it for each eye)."""
    cam = camera(t) if callable(camera) and not isinstance(camera, Camera) else camera
    scene = source if isinstance(source, Scene) else source(t)
    if isinstance(scene, tuple) and len(scene) == 2 and isinstance(scene[0], RenderScene):
        return scene[0], cam if cam is not None else scene[1]
    if not isinstance(scene, Scene):
        raise DurerError(f"a frame builder returns a Scene or (RenderScene, Camera), got "
                         f"{type(scene).__name__}")
    if scene is not source and scene.time != t:
        scene.advance(t)
    cam = cam if cam is not None else scene.camera()
    return (flatten(scene, cam, width, height) if flat else scene), cam


def _image(result, width, height) -> np.ndarray:
    img = result.to_uint8() if hasattr(result, "to_uint8") else np.asarray(result)
    if img.dtype != np.uint8 or img.ndim != 3 or img.shape[:2] != (height, width) \
            or img.shape[2] not in (3, 4):
        raise RenderError(f"the renderer gave an image of shape {img.shape} ({img.dtype}); a frame "
                          f"is ({height}, {width}, 3 or 4) uint8")
    return img


def _encode_gif(paths, output: Path, fps: float):
    from PIL import Image

    images = []
    for p in paths:
        with Image.open(p) as im:
            images.append(im.convert("RGB"))
    with atomic_write(output, "wb") as f:  # GIF delays are in 1/100 s: Pillow rounds
        images[0].save(f, format="GIF", save_all=True, append_images=images[1:],
                       duration=int(round(1000.0 / fps)), loop=0)


def _encode_video(paths, output: Path, fps: float, width: int, height: int):
    try:
        import imageio_ffmpeg
    except ImportError:
        raise DurerError(f"writing {output.suffix} needs the imageio-ffmpeg package: pip install "
                         f"imageio-ffmpeg (or write .gif or .png frames)") from None
    from PIL import Image

    w, h = width + width % 2, height + height % 2  # yuv420p needs even sides: repeat an edge
    tmp = output.with_name(f".{output.stem}.partial{output.suffix}")
    writer = imageio_ffmpeg.write_frames(str(tmp), (w, h), fps=fps, macro_block_size=1,
                                         ffmpeg_log_level="error")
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
            self.bar = tqdm(total=total, initial=done, desc=label, unit="frame", file=sys.stderr,
                            dynamic_ncols=True)

    def step(self, seconds):
        self.done += 1
        self.times.append(seconds)
        per = float(np.mean(self.times))
        if self.bar is not None:
            self.bar.set_postfix_str(f"{per:.2f} s/frame", refresh=False)
            self.bar.update(1)
        elif self.enabled:
            left = per * (self.total - self.done)
            print(f"frame {self.done}/{self.total}  {per:.2f} s/frame  {left:.0f} s left",
                  file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()

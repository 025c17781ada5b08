"""The ``durer`` command: render, info, convert.

A user error prints one line, ``durer: error: ...``, to stderr and exits with status 1
(2 for a malformed command line); no traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import shutil
import sys
import threading
import time
import warnings
from pathlib import Path

__all__ = ["main"]

_SIZE_HELP = "image size WIDTHxHEIGHT in pixels (default 800x600)"


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 800x600, got {text!r}") from None
    return w, h


def _rgb(text):
    """'#rrggbb', 'r,g,b' in [0, 1] (sRGB, as colours are written by people), or a name."""
    names = {"black": "0,0,0", "white": "1,1,1", "grey": "0.5,0.5,0.5", "gray": "0.5,0.5,0.5"}
    text = names.get(text.lower(), text)
    try:
        if text.startswith("#") and len(text) == 7:
            vals = [int(text[i : i + 2], 16) / 255.0 for i in (1, 3, 5)]
        else:
            vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(0.0 <= v <= 1.0 for v in vals):
        raise argparse.ArgumentTypeError(f"colour must be #rrggbb or r,g,b in [0, 1], got {text!r}")
    from durer.math.color import linear_from_srgb

    return tuple(float(v) for v in linear_from_srgb(vals))


def _xyz(text):
    """'x,y,z': three finite numbers."""
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError(f"a point or direction is X,Y,Z (three numbers), got {text!r}")
    return tuple(vals)


class _ArgumentParser(argparse.ArgumentParser):
    """argparse with its errors as one line (the usage is a --help away), exit status 2."""

    def error(self, message):
        self.exit(2, f"durer: error: {message} (see {self.prog} --help)\n")


def _parser():
    from durer.scene.camera import UP_AXES, VIEWS

    p = _ArgumentParser(prog="durer", description="durer: a 3D renderer for the CPU.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_ArgumentParser)

    r = sub.add_parser(
        "render",
        help="render a mesh file (or the built-in showcase scene) to an image",
        description="Render a mesh file, framed automatically, or with no input the built-in showcase scene.",
    )
    r.add_argument(
        "input",
        nargs="?",
        help="mesh file (OBJ, OFF, STL, PLY) or scene file (YAML, glTF, GLB, VRML .wrl); none: the showcase",
    )
    r.add_argument(
        "--renderer",
        choices=["raster", "raytrace"],
        default="raster",
        help="rasterizer (default) or the recursive ray tracer",
    )
    r.add_argument(
        "-o",
        "--output",
        default="durer.png",
        help="output image: .png, .jpg, .tif, .webp, .exr "
        "(linear float, the exr extra) or .npy (linear float32) (default durer.png)",
    )
    r.add_argument("--mkdir", action="store_true", help="create the output folders when missing")
    r.add_argument("--size", type=_size, help=_SIZE_HELP + "; a scene file's render settings otherwise")
    r.add_argument(
        "--shading",
        choices=["flat", "gouraud", "phong", "unlit", "normals", "depth"],
        help="override the materials' shading; depth: grey by distance, the nearest "
        "covered point white and the farthest black",
    )
    r.add_argument("--cull", choices=["back", "front", "none"], help="face culling (default back)")
    r.add_argument(
        "--wireframe",
        choices=["none", "over", "visible", "only", "hidden-line"],
        help="draw edges: over the image, only visible ones, alone, or as hidden-line "
        "drawing (a warning when the mesh is too dense on screen for its edges)",
    )
    r.add_argument(
        "--line-color",
        type=_rgb,
        metavar="COLOUR",
        help="colour of the wireframe's edges (default white over a dark background, black over a light one)",
    )
    r.add_argument("--hidden-surface", choices=["zbuffer", "painter"], help="hidden-surface removal (default zbuffer)")
    r.add_argument(
        "--ssaa",
        type=int,
        metavar="N",
        help="anti-aliasing: N x N samples per pixel (default: the scene file's, else 1)",
    )
    r.add_argument("--filter", choices=["box", "tent"], help="anti-aliasing filter (default box)")
    r.add_argument(
        "--background", type=_rgb, help="background colour, #rrggbb or r,g,b (default: the scene file's, else black)"
    )
    r.add_argument("--transparent", action="store_true", help="transparent background (RGBA PNG)")
    r.add_argument(
        "--no-default-lights",
        action="store_true",
        help="a scene file without lights (or a mesh) stays dark instead of getting the default lights",
    )
    r.add_argument(
        "--texture",
        metavar="IMAGE",
        help="draw a mesh that has texture coordinates with "
        "this image as its diffuse texture (replacing its materials)",
    )
    cam = r.add_argument_group(
        "camera",
        "A mesh is framed automatically: the whole model in view, "
        "from slightly above in front. A scene file's own camera is used "
        "unless one of --view, --azimuth, --elevation, --eye, --ortho or "
        "--up-axis frames the model instead.",
    )
    cam.add_argument(
        "--view",
        choices=list(VIEWS),
        help="look from the front (+Z; -Y with --up-axis z), "
        "back, left, right (+X), top, bottom or iso (front, right and above)",
    )
    cam.add_argument(
        "--azimuth",
        type=float,
        metavar="DEG",
        help="turn the eye about the up axis, counter-clockwise seen from above (0 front, 90 right)",
    )
    cam.add_argument(
        "--elevation", type=float, metavar="DEG", help="raise the eye above the target (90: straight above)"
    )
    cam.add_argument("--eye", type=_xyz, metavar="X,Y,Z", help="put the camera here (world units)")
    cam.add_argument(
        "--target", type=_xyz, metavar="X,Y,Z", help="with --eye: the point looked at (default the model's centre)"
    )
    cam.add_argument(
        "--up", type=_xyz, metavar="X,Y,Z", help="with --eye: the image's up direction (default the up axis)"
    )
    cam.add_argument(
        "--up-axis", choices=list(UP_AXES), help="the model's up: y (default) or z (Z-up scans and CAD models)"
    )
    cam.add_argument("--ortho", action="store_true", help="an orthographic camera framing the same box")
    cam.add_argument(
        "--fov",
        type=float,
        metavar="DEG",
        help="vertical field of view in degrees (default 40; also replaces a scene camera's)",
    )
    cam.add_argument("--camera", metavar="NAME", help="render this one of the scene file's cameras")
    r.add_argument(
        "--depth",
        metavar="PATH",
        help="also write depth: .npy or .exr (metric, float32) or .png "
        "(16-bit, between the nearest and farthest covered depths)",
    )
    r.add_argument("--normals", metavar="PATH", help="also write world normals as a .png or .npy")
    r.add_argument("--threads", type=int, help="threads for the kernels (default: all cores)")
    r.add_argument(
        "--adaptive",
        action="store_true",
        help="ray tracer: adaptive anti-aliasing (3 x 3 jittered samples where neighbours differ)",
    )
    r.add_argument("--max-depth", type=int, help="ray tracer: recursion depth (default 5)")

    an = sub.add_parser(
        "animate",
        help="render an animated scene to a video, a GIF or PNG frames",
        description="Render frames of an animated scene file (YAML, glTF or VRML) to "
        "out.mp4, out.gif or frames/%04d.png, with the scene's camera or "
        "framed as durer render frames it (the whole animation in view). An "
        "interrupted run keeps its finished frames; running it again resumes, "
        "reusing them only while the scene, its files and the options are "
        "unchanged.",
    )
    an.add_argument("scene", help="scene file (YAML, glTF, GLB, VRML .wrl)")
    an.add_argument("--frames", type=int, default=48, help="number of frames (default 48)")
    an.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    an.add_argument(
        "-o",
        "--output",
        default="out.gif",
        help="out.mp4, out.gif or frames/%%04d.png (one integer field), in a folder that exists",
    )
    an.add_argument("--mkdir", action="store_true", help="create the output's folder if it is missing")
    an.add_argument("--size", type=_size, help="frame size WIDTHxHEIGHT (default 320x240)")
    an.add_argument("--camera", metavar="NAME", help="render this one of the scene file's cameras")
    an.add_argument(
        "--fov",
        type=float,
        default=40.0,
        metavar="DEG",
        help="vertical field of view in degrees when framing a scene without a camera (default 40)",
    )
    an.add_argument(
        "--ssaa",
        type=int,
        metavar="N",
        help="anti-aliasing: N x N samples per pixel (default: the scene file's, else 1)",
    )
    an.add_argument(
        "--background", type=_rgb, help="background colour, #rrggbb or r,g,b (default: the scene file's, else black)"
    )
    an.add_argument("--no-resume", action="store_true", help="render every frame again")
    an.add_argument("--no-progress", action="store_true", help="no progress bar")
    an.add_argument(
        "--stereo",
        action="store_true",
        help="side-by-side stereo frames for a head-mounted display, at its resolution (see durer stereo)",
    )
    an.add_argument(
        "--hmd", help="with --stereo: an HMD preset or YAML file (default: the scene's hmd block, else viewmaster)"
    )
    an.add_argument("--no-distortion", action="store_true", help="with --stereo: no lens pre-distortion")

    st = sub.add_parser(
        "stereo",
        help="render a side-by-side stereo image for a head-mounted display",
        description="Render both eyes of a head-mounted display (a phone in a "
        "magnifier headset) side by side at the display's resolution, "
        "pre-distorted for its lenses; or an anaglyph or a free-viewing "
        "pair for an ordinary screen.",
    )
    st.add_argument("input", nargs="?", help="mesh or scene file; none: the showcase")
    st.add_argument("--mkdir", action="store_true", help="create the output folders when missing")
    st.add_argument(
        "-o", "--output", default="stereo.png", help="output image, .png, .jpg, .exr or .npy (default stereo.png)"
    )
    st.add_argument(
        "--hmd",
        help="an HMD preset (viewmaster, viewmaster-ideal) or a YAML file of its "
        "parameters; default: the scene file's hmd block, else viewmaster",
    )
    st.add_argument("--ipd", type=float, metavar="MM", help="inter-pupillary distance in mm")
    st.add_argument("--k1", type=float, metavar="K", help="radial distortion coefficient k1")
    st.add_argument("--k2", type=float, metavar="K", help="radial distortion coefficient k2")
    st.add_argument(
        "--meters-per-unit", type=float, metavar="M", help="metres per scene unit (default 1: the scene is in metres)"
    )
    st.add_argument("--no-distortion", action="store_true", help="no lens pre-distortion")
    st.add_argument("--no-chromatic", action="store_true", help="no chromatic aberration correction")
    st.add_argument(
        "--method",
        choices=["fragment", "vertex"],
        help="distortion correction per fragment (default) or by a distortion mesh",
    )
    st.add_argument(
        "--mesh-size",
        type=int,
        metavar="N",
        help="with --method vertex: vertices a side of the distortion mesh (default 40)",
    )
    st.add_argument(
        "--eye-buffer-scale",
        type=float,
        metavar="S",
        help="render each eye's image S times its half-screen (default: just large enough for the distortion)",
    )
    st.add_argument(
        "--toe-in",
        action="store_true",
        help="converging (toe-in) cameras instead of the correct off-axis frusta, to see why they are wrong",
    )
    st.add_argument("--anaglyph", action="store_true", help="write a red/cyan anaglyph instead (Dubois)")
    st.add_argument("--free-viewing", choices=["parallel", "cross"], help="write a free-viewing pair instead")
    st.add_argument(
        "--preview-lens", metavar="PATH", help="also write what the eyes see through the lenses (.png or .npy)"
    )
    st.add_argument(
        "--renderer",
        choices=["raster", "raytrace"],
        default="raster",
        help="rasterizer (default) or the recursive ray tracer",
    )
    st.add_argument(
        "--ssaa",
        type=int,
        metavar="N",
        help="anti-aliasing: N x N samples per pixel (default: the scene file's, else 1)",
    )
    st.add_argument(
        "--background", type=_rgb, help="background colour, #rrggbb or r,g,b (default: the scene file's, else black)"
    )
    st.add_argument("--border", type=_rgb, help="colour outside the lenses (default black)")
    st.add_argument(
        "--fov",
        type=float,
        default=40.0,
        help="vertical field of view in degrees of the framing camera that places the head (bare meshes)",
    )
    st.add_argument("--threads", type=int, help="threads for the kernels (default: all cores)")

    i = sub.add_parser(
        "info",
        help="print a mesh's or a scene's statistics",
        description="Print a mesh's counts, "
        "topology (Euler characteristic, genus, closed, manifold), area, volume and bounds. "
        "Topology is of the welded mesh (vertices at the same position merged): the "
        "welded vertex count V gives V - E + F = the Euler characteristic. A scene file "
        "(.yaml, .gltf, .glb, .wrl) first lists its nodes, shapes, lights, cameras, "
        "animation and bounds, then its faces as one mesh.",
    )
    i.add_argument("mesh", help="mesh or scene file")

    c = sub.add_parser(
        "convert",
        help="convert a mesh between formats",
        description="Convert a mesh between OBJ, OFF, STL, PLY and VRML, or a scene "
        "between YAML, glTF and GLB (VRML scenes convert to those), by extension.",
    )
    c.add_argument("input")
    c.add_argument("output")
    return p


class _CompileNotice:
    """Says so on stderr whenever numba compiles a kernel (its "numba:compile" events: a cached
    kernel raises none), once per command, with the seconds counting on a terminal."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.began = self.last = None
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.stop = threading.Event()
        self.thread = None

    def __enter__(self):
        from numba.core import event

        class Listener(event.Listener):
            def on_start(inner, ev):
                self.started()

            def on_end(inner, ev):
                self.last = time.perf_counter()

        self.listener = Listener()
        event.register("numba:compile", self.listener)
        return self

    def started(self):
        self.last = time.perf_counter()
        if self.began is not None:
            return
        self.began = self.last
        if not self.tty:
            print("durer: compiling kernels (first run only)...", file=self.stream, flush=True)
            return
        self.thread = threading.Thread(target=self.spin, daemon=True)
        self.thread.start()

    def spin(self):
        marks = "|/-\\"
        k = 0
        while not self.stop.wait(0.25):
            if time.perf_counter() - self.last < 1.0:  # still compiling
                print(
                    f"\rdurer: compiling kernels (first run only)... {marks[k % 4]} "
                    f"{time.perf_counter() - self.began:.0f} s",
                    end="",
                    file=self.stream,
                    flush=True,
                )
                k += 1

    def __exit__(self, *exc):
        from numba.core import event

        event.unregister("numba:compile", self.listener)
        self.stop.set()
        if self.thread is not None:
            self.thread.join()
            print(
                f"\rdurer: compiled kernels in {self.last - self.began:.0f} s (cached for the next runs)",
                file=self.stream,
                flush=True,
            )
        return False


def _cmd_render(a):
    from durer.api import load_scene, render, save_image
    from durer.io.registry import SCENE_SUFFIXES
    from durer.scene.showcase import showcase_scene

    out = Path(a.output)
    outputs = [(out, "color")] + [(Path(p), c) for p, c in ((a.depth, "depth"), (a.normals, "normal")) if p]
    _check_outputs(outputs, a.mkdir)
    what = a.input
    if what is None or Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what) if what is not None else showcase_scene()
    # a flag given wins over the scene file's render settings (durer.render applies those),
    # which win over the defaults
    options = _renderer_options(a)
    camera = _render_camera(a, what)
    material, what = _texture(a, what)
    lights = _render_lights(a, what)
    t0 = time.perf_counter()
    fb = render(what, camera=camera, material=material, lights=lights, renderer=a.renderer, **options)
    _write_all(
        outputs,
        a.mkdir,
        lambda path, channel: save_image(
            fb, path, channel, bits=16 if channel == "depth" and path.suffix.lower() == ".png" else 8
        ),
    )
    print(f"wrote {out} ({fb.width}x{fb.height}, {time.perf_counter() - t0:.2f} s)")


def _check_outputs(outputs, mkdir: bool) -> None:
    """Refuse, before anything is rendered, an output durer cannot write: its format, or a
    folder that does not exist (unless --mkdir), the rule ``durer animate`` follows too."""
    from durer.api import check_image_path

    for path, channel in outputs:
        check_image_path(path, channel)
        if not mkdir and not path.parent.is_dir():
            what = "is not a folder" if path.parent.exists() else "does not exist"
            raise _UserError(f"{path}: the folder {path.parent} {what} (--mkdir creates it)")
    if len({p.resolve() for p, _ in outputs}) < len(outputs):
        raise _UserError("two outputs name the same file: " + ", ".join(str(p) for p, _ in outputs))


def _write_all(outputs, mkdir: bool, write) -> None:
    """Write every output, or none: a failure removes the files and folders this run made."""
    made, folders = [], []
    try:
        for path, channel in outputs:
            if mkdir and not path.parent.exists():
                top = path.parent
                while not top.parent.exists():
                    top = top.parent
                path.parent.mkdir(parents=True)
                folders.append(top)
            existed = path.exists()
            write(path, channel)
            if not existed:
                made.append(path)
    except BaseException:
        for path in made:
            with contextlib.suppress(OSError):
                path.unlink()
        for top in folders:
            shutil.rmtree(top, ignore_errors=True)
        raise


# command-line flag -> (settings field, what the renderer would lack); a flag given goes to the
# renderer whose settings have that field, and is refused by one that has not
_RENDER_FLAGS = (
    ("--shading", "shading", "shading overrides"),
    ("--cull", "cull", "face culling"),
    ("--wireframe", "wireframe", "wireframe drawing"),
    ("--line-color", "line_color", "line colours"),
    ("--hidden-surface", "hidden_surface", "painter's algorithm"),
    ("--filter", "ssaa_filter", "anti-aliasing filter choice"),
    ("--transparent", "transparent_background", "transparent background"),
    ("--adaptive", "adaptive", "adaptive anti-aliasing"),
    ("--max-depth", "max_depth", "recursion depth"),
)
_RENDERER_NAMES = {"raster": "the rasterizer (--renderer raster)", "raytrace": "the ray tracer (--renderer raytrace)"}


def _renderer_options(a) -> dict:
    """The render options the command line gives, as fields of a.renderer's settings (--ssaa
    is the ray tracer's samples); a flag whose setting that renderer lacks is refused, naming
    it. Options not given are left to the scene file's render settings and the defaults."""
    from dataclasses import fields

    from durer.api import RENDERERS

    have = {f.name for f in fields(RENDERERS[a.renderer][1])}
    options = {"threads": a.threads}
    if a.size is not None:
        options["width"], options["height"] = a.size
    if a.ssaa is not None:
        options["samples" if a.renderer == "raytrace" else "ssaa"] = a.ssaa
    if a.background is not None:
        options["background"] = a.background
    for flag, name, what in _RENDER_FLAGS:
        value = getattr(a, flag[2:].replace("-", "_"))
        if value is None or value is False or (flag == "--wireframe" and value == "none"):
            continue
        if name not in have:
            raise _UserError(f"{flag}: {_RENDERER_NAMES[a.renderer]} has no {what}")
        options[name] = value
    return options


def _render_camera(a, what):
    """None (the scene's camera, else the default framing) or a camera function for prepare:
    the command line only reads the options; the framing is durer.scene.camera's."""
    from durer.scene.camera import frame_bounds, look_at_bounds, view_direction
    from durer.scene.graph import Scene

    framing = [
        f
        for f, v in (
            ("--view", a.view),
            ("--azimuth", a.azimuth),
            ("--elevation", a.elevation),
            ("--eye", a.eye),
            ("--ortho", a.ortho or None),
            ("--up-axis", a.up_axis),
        )
        if v is not None
    ]
    aimed = [f for f, v in (("--target", a.target), ("--up", a.up)) if v is not None]
    if aimed and a.eye is None:
        raise _UserError(f"{' and '.join(aimed)} need{'s' if len(aimed) == 1 else ''} --eye")
    if a.eye is not None and {"--view", "--azimuth", "--elevation"} & set(framing):
        raise _UserError("--eye places the camera itself: it does not go with --view, --azimuth or --elevation")
    fov = 40.0 if a.fov is None else a.fov
    if not 0.0 < fov < 180.0:
        raise _UserError(f"--fov must be between 0 and 180 degrees, got {a.fov:g}")
    scene = what if isinstance(what, Scene) else None
    if a.camera is not None:
        if framing:
            raise _UserError(
                f"--camera renders the file's camera; {', '.join(framing)} "
                f"frame{'s' if len(framing) == 1 else ''} the model instead: choose one"
            )
        _choose_camera(scene, a.camera, a.input)
    if not framing:
        if scene is not None and scene.active_camera is not None:
            return None if a.fov is None else _with_fov(scene, a.fov)
        return None if a.fov is None else (lambda b, aspect: frame_bounds(b, fov, aspect))
    up_axis = a.up_axis or "y"
    if a.eye is not None:
        up = a.up if a.up is not None else ((0.0, 0.0, 1.0) if up_axis == "z" else (0.0, 1.0, 0.0))
        return lambda b, aspect: look_at_bounds(a.eye, a.target, up, b, fov, aspect, ortho=a.ortho)
    direction, up = view_direction(a.view, a.azimuth, a.elevation, up_axis)
    return lambda b, aspect: frame_bounds(b, fov, aspect, direction, up, ortho=a.ortho)


def _choose_camera(scene, name, path):
    """Make the scene file's camera ``name`` the active one, or say which cameras there are."""
    if scene is None:
        raise _UserError(f"--camera picks one of a scene file's cameras; {path or 'the showcase'} is not a scene file")
    names = [node.name for node, _ in scene.cameras()]
    if name not in names:
        listed = ", ".join(repr(n) for n in names if n) or "none with a name"
        raise _UserError(
            f"--camera {name}: no such camera in {path}; its cameras: {listed}"
            if names
            else f"--camera {name}: {path} has no cameras"
        )
    scene.active_camera = name


def _with_fov(scene, fov):
    """The scene's active camera with another vertical field of view."""
    from durer.scene.camera import Camera

    cam = scene.camera()
    if cam.kind != "perspective":
        raise _UserError(f"--fov: the scene's camera {cam.name or '(unnamed)'} is {cam.kind}, not perspective")
    return Camera(cam.view_from_world, fov_y_deg=fov, aspect=cam.aspect, near=cam.near, far=cam.far, name=cam.name)


def _texture(a, what):
    """(material, what to render) for --texture: the mesh file loaded, drawn with the image."""
    if a.texture is None:
        return None, what
    if what is None or not isinstance(what, (str, os.PathLike)):
        raise _UserError(
            "--texture applies to a mesh file, not to " + ("the showcase" if what is None else "a scene file")
        )
    from durer.io import load, read_image
    from durer.scene.material import Material

    mesh = load(what)
    if mesh.uvs is None:
        raise _UserError(f"{what}: the mesh has no texture coordinates (vt), so --texture cannot place an image on it")
    return Material(color=(1.0, 1.0, 1.0), texture=read_image(a.texture), name=Path(a.texture).stem), mesh


_NO_LIGHTS = "the scene has no lights: using the default lights (--no-default-lights keeps it dark)"


def _render_lights(a, what):
    """Lights for render(): None (the file's, a mesh's defaults), the default lights for a
    scene without any (saying so), or none at all with --no-default-lights."""
    from durer.api import default_lights
    from durer.scene.graph import Scene

    lit = not isinstance(what, Scene) or bool(what.lights()) or what.headlight is not None
    if a.no_default_lights:
        return None if isinstance(what, Scene) and lit else []
    if not lit:
        print(f"durer: note: {_NO_LIGHTS}", file=sys.stderr)
        return default_lights
    return None


def _hmd(a, scene=None):
    """The HMD the command line asks for: --hmd, else the scene's, else viewmaster; then the
    parameters given one by one."""
    from durer.stereo import as_hmd

    hmd = as_hmd(a.hmd if a.hmd else (getattr(scene, "hmd", None) or "viewmaster"))
    changes = {
        k: v
        for k, v in (
            ("ipd", getattr(a, "ipd", None)),
            ("k1", getattr(a, "k1", None)),
            ("k2", getattr(a, "k2", None)),
            ("meters_per_unit", getattr(a, "meters_per_unit", None)),
        )
        if v is not None
    }
    return hmd.replace(**changes) if changes else hmd


def _output_path(path, mkdir=False):
    """Check an output path before anything is rendered (see :func:`_check_outputs`)."""
    p = Path(path)
    _check_outputs([(p, "color")], mkdir)
    return p


def _cmd_stereo(a):
    import numpy as np

    from durer.api import load_scene, save_image
    from durer.io.registry import SCENE_SUFFIXES
    from durer.render.distortion import preview_lens
    from durer.render.framebuffer import Framebuffer
    from durer.scene.showcase import showcase_scene
    from durer.stereo import anaglyph, free_viewing, render_stereo

    out = _output_path(a.output, a.mkdir)
    preview = _output_path(a.preview_lens, a.mkdir) if a.preview_lens else None
    flat = a.anaglyph or a.free_viewing
    if a.anaglyph and a.free_viewing:
        raise _UserError("--anaglyph and --free-viewing are two different outputs: choose one")
    if flat and preview:
        raise _UserError(
            "--preview-lens shows a head-mounted display's image; it does not go with "
            f"--{'anaglyph' if a.anaglyph else 'free-viewing'}"
        )
    if a.ssaa is not None and a.ssaa < 1:
        raise _UserError(f"--ssaa must be a positive integer, got {a.ssaa}")
    what = a.input
    if what is None or Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what) if what is not None else showcase_scene()
    hmd = _hmd(a, what)
    options = {"threads": a.threads}  # flags given; the scene file's render settings otherwise
    if a.background is not None:
        options["background"] = a.background
    if a.ssaa is not None:
        options["samples" if a.renderer == "raytrace" else "ssaa"] = a.ssaa
    t0 = time.perf_counter()
    mode = "toe-in" if a.toe_in else ("screen" if flat else "off-axis")
    distortion = not (a.no_distortion or flat)
    lens = {
        "--no-chromatic": a.no_chromatic or None,
        "--method": a.method,
        "--mesh-size": a.mesh_size,
        "--border": a.border,
    }
    if not distortion and any(v is not None for v in lens.values()):
        why = "--no-distortion" if a.no_distortion else ("--anaglyph" if a.anaglyph else "--free-viewing")
        raise _UserError(f"{', '.join(k for k, v in lens.items() if v is not None)}: no lens correction with {why}")
    frame = render_stereo(
        what,
        hmd,
        a.renderer,
        mode=mode,
        distortion=distortion,
        chromatic=False if a.no_chromatic else None,
        method=a.method,
        mesh_size=a.mesh_size,
        eye_buffer_scale=a.eye_buffer_scale,
        border=a.border,
        fov_y_deg=a.fov,
        **options,
    )
    if flat:
        rgb = anaglyph(frame) if a.anaglyph else free_viewing(frame, cross=a.free_viewing == "cross")
        result = Framebuffer(rgb, np.ones(rgb.shape[:2], np.float32))
    else:
        result = frame
    images = {out: result}
    if preview:
        rgb, alpha = preview_lens(
            frame.color, frame.alpha, hmd, a.border or (0.0, 0.0, 0.0), chromatic=not a.no_chromatic
        )
        images[preview] = Framebuffer(rgb, alpha)
    _write_all([(p, "color") for p in images], a.mkdir, lambda path, channel: save_image(images[path], path))
    kind = (
        ("anaglyph" if a.anaglyph else f"{a.free_viewing} pair")
        if flat
        else ("side by side" + ("" if a.no_distortion else ", pre-distorted"))
    )
    print(
        f"wrote {out} ({result.width}x{result.height}, {kind}, {time.perf_counter() - t0:.2f} s)"
        + (f" and {preview}" if preview else "")
    )


def _counts(items) -> str:
    """``3 (mesh 2, box 1)`` of a list of kind names."""
    seen = {}
    for k in items:
        seen[k] = seen.get(k, 0) + 1
    inner = ", ".join(f"{k} {n}" for k, n in sorted(seen.items(), key=lambda kv: (-kv[1], kv[0])))
    return f"{len(items)} ({inner})" if items else "0"


def _scene_info(path) -> list:
    """Rows describing a scene file: its nodes, shapes, lights, cameras, animation, bounds."""
    from durer.errors import DurerError
    from durer.scene.build import build_scene, read_description
    from durer.scene.node import CameraNode, LightNode, Shape

    desc = read_description(path)
    scene = build_scene(desc)
    nodes = list(scene.root.traverse())
    shapes = [n for n in nodes if isinstance(n, Shape)]
    names = {"TriangleMesh": "mesh", "PointCloud": "points", "LineSet": "lines"}
    kinds = [
        g if isinstance(g, str) else names.get(type(g).__name__, type(g).__name__) for g in (n.geometry for n in shapes)
    ]
    lights = [type(n.light).__name__ for n in nodes if isinstance(n, LightNode)]
    if scene.headlight is not None:
        lights.append("headlight")
    cams = [n.name or "(unnamed)" for n in nodes if isinstance(n, CameraNode)]
    active = scene.active_camera
    rows = [("file", path), ("nodes", _counts([n.type_name for n in nodes])), ("shapes", _counts(kinds))]
    if desc.get("_geometry_counts"):  # what the file wrote, before it became meshes
        rows.append(("file geometry", _counts([k for k, n in desc["_geometry_counts"].items() for _ in range(n)])))
    tracks = [t for an in scene.animations for t in an.tracks]
    rows += [
        ("lights", _counts(lights)),
        (
            "cameras",
            f"{len(cams)}"
            + (f" ({', '.join(cams)}; active: {active.name or '(unnamed)'})" if cams else " (framed automatically)"),
        ),
        (
            "animation",
            f"{len(tracks)} tracks, {max((an.duration for an in scene.animations), default=0):.6g} s"
            if tracks
            else "none",
        ),
    ]
    try:
        lo, hi = scene.bounds()
        rows.append(
            ("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]")
        )
    except DurerError:
        rows.append(("bounding box", "none (nothing drawn)"))
    return rows


def _scene_mesh(path):
    """The scene file's faces as one TriangleMesh in world space (every shape, LOD at its finest,
    nothing culled), or None when it has none."""
    from durer.geometry.mesh import TriangleMesh
    from durer.scene.build import load_scene
    from durer.scene.flatten import flatten

    flat = flatten(load_scene(path), None, cull=False)
    if not flat.n_faces:
        return None
    return TriangleMesh(flat.positions, flat.faces, name=Path(path).stem)


def _print_rows(rows):
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")


def _cmd_info(a):
    from durer.geometry.orient import orient_outward
    from durer.io import load
    from durer.io.registry import SCENE_SUFFIXES

    suffix = Path(a.mesh).suffix.lower()
    if suffix in SCENE_SUFFIXES or a.mesh.lower().endswith(".wrl.gz"):
        _print_rows(_scene_info(a.mesh))
        raw = _scene_mesh(a.mesh)
        if raw is None:
            print("\nas one mesh: none (nothing in the scene has faces)")
            return
        print("\nas one mesh (every shape placed in the world):")
    else:
        raw = load(a.mesh, orient=False)
    m = orient_outward(raw)  # as load() gives it, noting when that turned the faces
    lo, hi = m.bounds
    closed = m.is_closed
    genus = m.genus if closed and m.is_manifold else None
    # topology is of the welded mesh (vertices at one position merged, unused ones not counted)
    nv, ne, nf = len(m.topology.used_vertices), len(m.edges), m.n_faces
    unused = m.welded.n_vertices - nv
    turned = " (wound inward in the file; turned outward on load)" if m is not raw else ""
    rows = [
        ("file", a.mesh),
        ("vertices", f"{m.n_vertices} (as loaded)"),
        ("welded vertices", f"{nv} (equal positions merged" + (f"; {unused} unused, not counted)" if unused else ")")),
        ("edges", f"{ne} (welded)"),
        ("faces", nf),
        ("euler characteristic", f"{m.euler_characteristic} (welded: V - E + F = {nv} - {ne} + {nf})"),
        ("genus", f"{genus} (welded)" if genus is not None else "n/a (not a closed manifold)"),
        ("closed", "yes" + turned if closed else "no"),
        ("manifold", "yes" if m.is_manifold else "no"),
        ("surface area", f"{m.area:.9g}"),
        ("volume", f"{m.volume:.9g}" if closed else f"{m.volume:.9g} (open surface)"),
        ("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]"),
    ]
    _print_rows(rows)


def _cmd_animate(a):
    from durer.render.settings import RasterSettings
    from durer.render_animation import animate, check_output, load_animation

    check_output(a.output, mkdir=a.mkdir)  # before the scene is read: a bad -o fails at once
    if a.ssaa is not None and a.ssaa < 1:
        raise _UserError(f"--ssaa must be a positive integer, got {a.ssaa}")
    if not 0.0 < a.fov < 180.0:
        raise _UserError(f"--fov must be between 0 and 180 degrees, got {a.fov:g}")
    scene, files = load_animation(a.scene)
    stereo = None
    if a.stereo:
        if a.size is not None:
            raise _UserError("--size does not go with --stereo: stereo frames have the HMD's resolution")
        stereo = {"hmd": _hmd(a, scene), "distortion": not a.no_distortion}
    elif a.hmd or a.no_distortion:
        raise _UserError("--hmd and --no-distortion need --stereo")
    width, height = stereo["hmd"].resolution if stereo else (a.size or (320, 240))
    file_settings = scene.render_settings  # a flag given wins over the file's setting
    ssaa = a.ssaa if a.ssaa is not None else int(file_settings.get("ssaa", 1))
    background = a.background if a.background is not None else tuple(file_settings.get("background", (0, 0, 0)))
    result = animate(
        scene,
        a.frames,
        a.fps,
        a.output,
        width,
        height,
        progress=not a.no_progress,
        resume=not a.no_resume,
        settings=RasterSettings(ssaa=ssaa, background=background),
        stereo=stereo,
        camera=a.camera,
        inputs=files,
        mkdir=a.mkdir,
        fov_y_deg=a.fov,
        log=lambda message: print(f"durer: {message}", file=sys.stderr, flush=True),
    )
    print(f"wrote {result.output} ({a.frames} frames, {result.rendered} rendered, {result.reused} reused)")


def _cmd_convert(a):
    from durer.io import load, save
    from durer.io.registry import SCENE_SUFFIXES, SCENE_WRITE_SUFFIXES

    source_is_scene = Path(a.input).suffix.lower() in SCENE_SUFFIXES
    if Path(a.input).suffix.lower() in SCENE_WRITE_SUFFIXES or Path(a.output).suffix.lower() in SCENE_WRITE_SUFFIXES:
        from durer.scene.build import load_scene, save_scene

        if source_is_scene:
            scene = load_scene(a.input)
        else:  # a mesh becomes a scene of one shape (its materials, no camera or lights)
            from durer.scene.graph import Scene
            from durer.scene.node import Shape

            mesh = load(a.input)
            scene = Scene(name=Path(a.input).stem)
            scene.add(Shape(mesh, name=mesh.name or Path(a.input).stem))
        save_scene(scene, a.output)
        print(f"wrote {a.output}")
        return
    mesh = load(a.input)
    save(mesh, a.output)
    print(f"wrote {a.output} ({mesh.n_vertices} vertices, {mesh.n_faces} faces)")


class _UserError(Exception):
    pass


def main(argv=None) -> int:
    from durer.errors import DurerError, DurerWarning

    parser = _parser()
    a = parser.parse_args(argv)
    if a.command is None:
        parser.print_help()
        return 2
    warnings.simplefilter("default", DurerWarning)
    warnings.formatwarning = lambda msg, cat, *rest: f"durer: warning: {msg}\n"
    try:
        command = {
            "render": _cmd_render,
            "info": _cmd_info,
            "convert": _cmd_convert,
            "animate": _cmd_animate,
            "stereo": _cmd_stereo,
        }[a.command]
        with _CompileNotice() if a.command in ("render", "animate", "stereo") else contextlib.nullcontext():
            command(a)
    except BrokenPipeError:  # the reader went away (durer info ... | head): nothing to say
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no error at exit's flush
        except (OSError, ValueError):
            pass
        return 0
    except (DurerError, _UserError, OSError) as exc:
        text = str(exc) if not isinstance(exc, OSError) else f"{exc.filename or ''}: {exc.strerror or exc}"
        print(f"durer: error: {text}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("durer: interrupted", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The ``durer`` command: render, info, convert.

A user error prints one line, ``durer: error: ...``, to stderr and exits with status 1
(2 for a malformed command line); no traceback.
"""

from __future__ import annotations

import argparse
import sys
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
            vals = [int(text[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]
        else:
            vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 3 or not all(0.0 <= v <= 1.0 for v in vals):
        raise argparse.ArgumentTypeError(f"colour must be #rrggbb or r,g,b in [0, 1], got {text!r}")
    from durer.math.color import linear_from_srgb

    return tuple(float(v) for v in linear_from_srgb(vals))


def _parser():
    p = argparse.ArgumentParser(prog="durer", description="durer: a 3D renderer for the CPU.")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    r = sub.add_parser("render", help="render a mesh file (or the built-in showcase scene) to an image",
                       description="Render a mesh file, framed automatically, or with no input the "
                                   "built-in showcase scene.")
    r.add_argument("input", nargs="?", help="mesh file (OBJ, OFF, STL, PLY) or scene file (YAML, glTF, "
                   "GLB, VRML .wrl); none: the showcase")
    r.add_argument("--renderer", choices=["raster", "raytrace"], default="raster",
                   help="rasterizer (default) or the recursive ray tracer")
    r.add_argument("-o", "--output", default="durer.png", help="output image, .png or .npy (default durer.png)")
    r.add_argument("--size", type=_size, help=_SIZE_HELP + "; a scene file's render settings otherwise")
    r.add_argument("--shading", choices=["flat", "gouraud", "phong", "unlit", "normals", "depth"],
                   help="override the materials' shading")
    r.add_argument("--cull", choices=["back", "front", "none"], default="back", help="face culling (default back)")
    r.add_argument("--wireframe", choices=["none", "over", "visible", "only", "hidden-line"], default="none",
                   help="draw edges: over the image, only visible ones, alone, or as hidden-line drawing")
    r.add_argument("--hidden-surface", choices=["zbuffer", "painter"], default="zbuffer",
                   help="hidden-surface removal (default zbuffer)")
    r.add_argument("--ssaa", type=int, default=1, metavar="N", help="anti-aliasing: N x N samples per pixel")
    r.add_argument("--filter", choices=["box", "tent"], default="box", help="anti-aliasing filter")
    r.add_argument("--background", type=_rgb, help="background colour, #rrggbb or r,g,b (default black)")
    r.add_argument("--transparent", action="store_true", help="transparent background (RGBA PNG)")
    r.add_argument("--fov", type=float, default=40.0, help="vertical field of view in degrees for framing")
    r.add_argument("--depth", metavar="PATH", help="also write depth: .npy (metric, float32) or .png (16-bit)")
    r.add_argument("--normals", metavar="PATH", help="also write world normals as a .png or .npy")
    r.add_argument("--threads", type=int, help="threads for the kernels (default: all cores)")
    r.add_argument("--adaptive", action="store_true",
                   help="ray tracer: adaptive anti-aliasing (3 x 3 jittered samples where neighbours differ)")
    r.add_argument("--max-depth", type=int, default=5, help="ray tracer: recursion depth (default 5)")

    an = sub.add_parser("animate", help="render an animated scene to a video, a GIF or PNG frames",
                        description="Render frames of an animated scene file (YAML or glTF) to out.mp4, "
                                    "out.gif or frames/%%04d.png. An interrupted run keeps its finished "
                                    "frames; running it again resumes.")
    an.add_argument("scene", help="scene file (YAML, glTF, GLB)")
    an.add_argument("--frames", type=int, default=48, help="number of frames (default 48)")
    an.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    an.add_argument("-o", "--output", default="out.gif", help="out.mp4, out.gif or frames/%%04d.png")
    an.add_argument("--size", type=_size, default=(320, 240), help="frame size WIDTHxHEIGHT (default 320x240)")
    an.add_argument("--ssaa", type=int, default=1, metavar="N", help="anti-aliasing: N x N samples per pixel")
    an.add_argument("--no-resume", action="store_true", help="render every frame again")
    an.add_argument("--no-progress", action="store_true", help="no progress bar")

    i = sub.add_parser("info", help="print a mesh's statistics", description="Print a mesh's counts, "
                       "topology (Euler characteristic, genus, closed, manifold), area, volume and bounds.")
    i.add_argument("mesh", help="mesh file")

    c = sub.add_parser("convert", help="convert a mesh between formats",
                       description="Convert a mesh between OBJ, OFF, STL, PLY and VRML, or a scene "
                                   "between YAML, glTF and GLB (VRML scenes convert to those), by extension.")
    c.add_argument("input")
    c.add_argument("output")
    return p


def _kernels_compiled() -> bool:
    """Whether the rasterizer's kernels are already in numba's on-disk cache."""
    import numba

    import durer.kernels

    if numba.config.CACHE_DIR:  # numba keeps its cache there instead of beside the sources
        places = [Path(numba.config.CACHE_DIR)]
    else:
        places = [Path(durer.kernels.__file__).parent / "__pycache__"]
    return any(any(p.rglob("raster*.nbi")) for p in places if p.is_dir())


def _cmd_render(a):
    from durer.api import SCENE_SUFFIXES, load_scene, prepare, render, save_image

    out = Path(a.output)
    if out.suffix.lower() not in (".png", ".npy"):
        raise _UserError(f"{out}: the output must be a .png or .npy file")

    what = a.input
    file_settings = {}
    if what is not None and Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what)
        file_settings = dict(getattr(what, "render_settings", None) or {})
    width, height = a.size or (int(file_settings.get("width", 800)), int(file_settings.get("height", 600)))
    ssaa = a.ssaa if a.ssaa != 1 else int(file_settings.get("ssaa", 1))
    background = a.background if a.background is not None else tuple(file_settings.get("background", (0, 0, 0)))
    if not _kernels_compiled():
        print("durer: compiling kernels (first run only)...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    scene, camera = prepare(what, width=width, height=height, fov_y_deg=a.fov)
    if a.renderer == "raytrace":
        from durer.render.raytrace import render_raytrace

        fb = render_raytrace(scene, camera, width=width, height=height, background=background,
                             samples=ssaa, threads=a.threads, adaptive=a.adaptive, max_depth=a.max_depth)
    else:
        fb = render(scene, camera=camera, width=width, height=height, shading=a.shading, cull=a.cull,
                    wireframe=a.wireframe, hidden_surface=a.hidden_surface, ssaa=ssaa,
                    ssaa_filter=a.filter, background=background, transparent_background=a.transparent,
                    threads=a.threads)
    save_image(fb, out)
    if a.depth:
        save_image(fb, a.depth, "depth", bits=16)
    if a.normals:
        save_image(fb, a.normals, "normal")
    print(f"wrote {out} ({fb.width}x{fb.height}, {time.perf_counter() - t0:.2f} s)")


def _cmd_info(a):
    from durer.io import load

    m = load(a.mesh)
    lo, hi = m.bounds
    closed = m.is_closed
    genus = m.genus if closed and m.is_manifold else None
    rows = [
        ("file", a.mesh), ("vertices", m.n_vertices), ("edges", len(m.edges)), ("faces", m.n_faces),
        ("euler characteristic", m.euler_characteristic),
        ("genus", genus if genus is not None else "n/a (not a closed manifold)"),
        ("closed", "yes" if closed else "no"), ("manifold", "yes" if m.is_manifold else "no"),
        ("surface area", f"{m.area:.9g}"), ("volume", f"{m.volume:.9g}" if closed else f"{m.volume:.9g} (open surface)"),
        ("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]"),
    ]
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")


def _cmd_animate(a):
    from durer.animate import animate
    from durer.api import load_scene
    from durer.render.settings import RasterSettings

    scene = load_scene(a.scene)
    result = animate(scene, a.frames, a.fps, a.output, a.size[0], a.size[1], progress=not a.no_progress,
                     resume=not a.no_resume, settings=RasterSettings(ssaa=a.ssaa))
    print(f"wrote {result.output} ({a.frames} frames, {result.rendered} rendered, {result.reused} reused)")


_SCENE_FORMATS = (".yaml", ".yml", ".gltf", ".glb")


def _cmd_convert(a):
    from durer.io import load, save

    if Path(a.input).suffix.lower() in _SCENE_FORMATS or Path(a.output).suffix.lower() in _SCENE_FORMATS:
        from durer.scene.build import load_scene, save_scene

        save_scene(load_scene(a.input), a.output)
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
        {"render": _cmd_render, "info": _cmd_info, "convert": _cmd_convert,
         "animate": _cmd_animate}[a.command](a)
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

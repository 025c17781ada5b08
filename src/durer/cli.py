"""The ``durer`` command: render, info, convert.

A user error prints one line, ``durer: error: ...``, to stderr and exits with status 1
(2 for a malformed command line); no traceback.
"""

from __future__ import annotations

import argparse
import os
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
    an.add_argument("--size", type=_size, help="frame size WIDTHxHEIGHT (default 320x240)")
    an.add_argument("--ssaa", type=int, default=1, metavar="N", help="anti-aliasing: N x N samples per pixel")
    an.add_argument("--no-resume", action="store_true", help="render every frame again")
    an.add_argument("--no-progress", action="store_true", help="no progress bar")
    an.add_argument("--stereo", action="store_true", help="side-by-side stereo frames for a head-mounted "
                    "display, at its resolution (see durer stereo)")
    an.add_argument("--hmd", help="with --stereo: an HMD preset or YAML file (default: the scene's "
                    "hmd block, else viewmaster)")
    an.add_argument("--no-distortion", action="store_true", help="with --stereo: no lens pre-distortion")

    st = sub.add_parser("stereo", help="render a side-by-side stereo image for a head-mounted display",
                        description="Render both eyes of a head-mounted display (a phone in a "
                                    "magnifier headset) side by side at the display's resolution, "
                                    "pre-distorted for its lenses; or an anaglyph or a free-viewing "
                                    "pair for an ordinary screen.")
    st.add_argument("input", nargs="?", help="mesh or scene file; none: the showcase")
    st.add_argument("-o", "--output", default="stereo.png", help="output image, .png or .npy "
                    "(default stereo.png)")
    st.add_argument("--hmd", help="an HMD preset (viewmaster, viewmaster-ideal) or a YAML file of its "
                    "parameters; default: the scene file's hmd block, else viewmaster")
    st.add_argument("--ipd", type=float, metavar="MM", help="inter-pupillary distance in mm")
    st.add_argument("--k1", type=float, metavar="K", help="radial distortion coefficient k1")
    st.add_argument("--k2", type=float, metavar="K", help="radial distortion coefficient k2")
    st.add_argument("--meters-per-unit", type=float, metavar="M", help="metres per scene unit "
                    "(default 1: the scene is in metres)")
    st.add_argument("--no-distortion", action="store_true", help="no lens pre-distortion")
    st.add_argument("--no-chromatic", action="store_true", help="no chromatic aberration correction")
    st.add_argument("--method", choices=["fragment", "vertex"],
                    help="distortion correction per fragment (default) or by a distortion mesh")
    st.add_argument("--mesh-size", type=int, metavar="N", help="with --method vertex: vertices a side of the "
                    "distortion mesh (default 40)")
    st.add_argument("--eye-buffer-scale", type=float, metavar="S", help="render each eye's image S times "
                    "its half-screen (default: just large enough for the distortion)")
    st.add_argument("--toe-in", action="store_true", help="converging (toe-in) cameras instead of the "
                    "correct off-axis frusta, to see why they are wrong")
    st.add_argument("--anaglyph", action="store_true", help="write a red/cyan anaglyph instead (Dubois)")
    st.add_argument("--free-viewing", choices=["parallel", "cross"], help="write a free-viewing pair instead")
    st.add_argument("--preview-lens", metavar="PATH", help="also write what the eyes see through the "
                    "lenses (.png or .npy)")
    st.add_argument("--renderer", choices=["raster", "raytrace"], default="raster",
                    help="rasterizer (default) or the recursive ray tracer")
    st.add_argument("--ssaa", type=int, metavar="N", help="anti-aliasing: N x N samples per pixel (default: "
                    "the scene file's, else 1)")
    st.add_argument("--background", type=_rgb, help="background colour, #rrggbb or r,g,b (default: the scene "
                    "file's, else black)")
    st.add_argument("--border", type=_rgb, help="colour outside the lenses (default black)")
    st.add_argument("--fov", type=float, default=40.0, help="vertical field of view in degrees of the "
                    "framing camera that places the head (bare meshes)")
    st.add_argument("--threads", type=int, help="threads for the kernels (default: all cores)")

    i = sub.add_parser("info", help="print a mesh's or a scene's statistics", description="Print a mesh's counts, "
                       "topology (Euler characteristic, genus, closed, manifold), area, volume and bounds. "
                       "Topology is of the welded mesh (vertices at the same position merged): the "
                       "welded vertex count V gives V - E + F = the Euler characteristic. A scene file "
                       "(.yaml, .gltf, .glb, .wrl) first lists its nodes, shapes, lights, cameras, "
                       "animation and bounds; glTF and VRML scenes then as one mesh.")
    i.add_argument("mesh", help="mesh or scene file")

    c = sub.add_parser("convert", help="convert a mesh between formats",
                       description="Convert a mesh between OBJ, OFF, STL, PLY and VRML, or a scene "
                                   "between YAML, glTF and GLB (VRML scenes convert to those), by extension.")
    c.add_argument("input")
    c.add_argument("output")
    return p


def _kernels_compiled(module: str = "raster") -> bool:
    """Whether a kernel module's machine code (the rasterizer's by default) is already in
    numba's on-disk cache."""
    import numba

    import durer.kernels

    if numba.config.CACHE_DIR:  # numba keeps its cache there instead of beside the sources
        places = [Path(numba.config.CACHE_DIR)]
    else:
        places = [Path(durer.kernels.__file__).parent / "__pycache__"]
    return any(any(p.rglob(f"{module}*.nbi")) for p in places if p.is_dir())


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


def _hmd(a, scene=None):
    """The HMD the command line asks for: --hmd, else the scene's, else viewmaster; then the
    parameters given one by one."""
    from durer.stereo import as_hmd

    hmd = as_hmd(a.hmd if a.hmd else (getattr(scene, "hmd", None) or "viewmaster"))
    changes = {k: v for k, v in (("ipd", getattr(a, "ipd", None)), ("k1", getattr(a, "k1", None)),
                                 ("k2", getattr(a, "k2", None)),
                                 ("meters_per_unit", getattr(a, "meters_per_unit", None))) if v is not None}
    return hmd.replace(**changes) if changes else hmd


def _output_path(path, what="output"):
    """Check an output path before anything is rendered: a .png or .npy in a folder that exists."""
    p = Path(path)
    if p.suffix.lower() not in (".png", ".npy"):
        raise _UserError(f"{p}: the {what} must be a .png or .npy file")
    if not p.parent.is_dir():
        raise _UserError(f"{p}: the folder {p.parent} does not exist")
    return p


def _cmd_stereo(a):
    import numpy as np

    from durer.api import SCENE_SUFFIXES, load_scene, save_image
    from durer.render.distortion import preview_lens
    from durer.render.framebuffer import Framebuffer
    from durer.stereo import anaglyph, free_viewing, render_stereo

    out = _output_path(a.output)
    preview = _output_path(a.preview_lens, "lens preview") if a.preview_lens else None
    flat = a.anaglyph or a.free_viewing
    if a.anaglyph and a.free_viewing:
        raise _UserError("--anaglyph and --free-viewing are two different outputs: choose one")
    if flat and preview:
        raise _UserError("--preview-lens shows a head-mounted display's image; it does not go with "
                         f"--{'anaglyph' if a.anaglyph else 'free-viewing'}")
    if a.ssaa is not None and a.ssaa < 1:
        raise _UserError(f"--ssaa must be a positive integer, got {a.ssaa}")
    what = a.input
    file_settings = {}
    if what is not None and Path(what).suffix.lower() in SCENE_SUFFIXES:
        what = load_scene(what)
        file_settings = dict(what.render_settings or {})
    hmd = _hmd(a, what)
    background = a.background if a.background is not None else tuple(file_settings.get("background", (0, 0, 0)))
    ssaa = a.ssaa if a.ssaa is not None else int(file_settings.get("ssaa", 1))
    options = dict(threads=a.threads, background=background)
    options["samples" if a.renderer == "raytrace" else "ssaa"] = ssaa
    if not _kernels_compiled():
        print("durer: compiling kernels (first run only)...", file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    mode = "toe-in" if a.toe_in else ("screen" if flat else "off-axis")
    distortion = not (a.no_distortion or flat)
    lens = {"--no-chromatic": a.no_chromatic or None, "--method": a.method, "--mesh-size": a.mesh_size,
            "--border": a.border}
    if not distortion and any(v is not None for v in lens.values()):
        why = "--no-distortion" if a.no_distortion else ("--anaglyph" if a.anaglyph else "--free-viewing")
        raise _UserError(f"{', '.join(k for k, v in lens.items() if v is not None)}: no lens correction "
                         f"with {why}")
    frame = render_stereo(what, hmd, a.renderer, mode=mode, distortion=distortion,
                          chromatic=False if a.no_chromatic else None, method=a.method, mesh_size=a.mesh_size,
                          eye_buffer_scale=a.eye_buffer_scale, border=a.border, fov_y_deg=a.fov, **options)
    if flat:
        rgb = anaglyph(frame) if a.anaglyph else free_viewing(frame, cross=a.free_viewing == "cross")
        result = Framebuffer(rgb, np.ones(rgb.shape[:2], np.float32))
    else:
        result = frame
    save_image(result, out)
    if preview:
        rgb, alpha = preview_lens(frame.color, frame.alpha, hmd, a.border or (0.0, 0.0, 0.0),
                                  chromatic=not a.no_chromatic)
        save_image(Framebuffer(rgb, alpha), preview)
    kind = ("anaglyph" if a.anaglyph else f"{a.free_viewing} pair") if flat else (
        "side by side" + ("" if a.no_distortion else ", pre-distorted"))
    print(f"wrote {out} ({result.width}x{result.height}, {kind}, {time.perf_counter() - t0:.2f} s)"
          + (f" and {preview}" if preview else ""))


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
    kinds = [g if isinstance(g, str) else names.get(type(g).__name__, type(g).__name__)
             for g in (n.geometry for n in shapes)]
    lights = [type(n.light).__name__ for n in nodes if isinstance(n, LightNode)]
    if scene.headlight is not None:
        lights.append("headlight")
    cams = [n.name or "(unnamed)" for n in nodes if isinstance(n, CameraNode)]
    active = scene.active_camera
    rows = [("file", path), ("nodes", _counts([n.type_name for n in nodes])), ("shapes", _counts(kinds))]
    if desc.get("_geometry_counts"):  # what the file wrote, before it became meshes
        rows.append(("file geometry", _counts([k for k, n in desc["_geometry_counts"].items() for _ in range(n)])))
    tracks = [t for an in scene.animations for t in an.tracks]
    rows += [("lights", _counts(lights)),
             ("cameras", f"{len(cams)}" + (f" ({', '.join(cams)}; active: {active.name or '(unnamed)'})"
                                          if cams else " (framed automatically)")),
             ("animation", f"{len(tracks)} tracks, {max((an.duration for an in scene.animations), default=0):.6g} s"
              if tracks else "none")]
    try:
        lo, hi = scene.bounds()
        rows.append(("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]"))
    except DurerError:
        rows.append(("bounding box", "none (nothing drawn)"))
    return rows


def _print_rows(rows):
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")


def _cmd_info(a):
    from durer.api import SCENE_SUFFIXES
    from durer.errors import MeshFormatError
    from durer.geometry.orient import orient_outward
    from durer.io import load

    suffix = Path(a.mesh).suffix.lower()
    if suffix in SCENE_SUFFIXES or a.mesh.lower().endswith(".wrl.gz"):
        _print_rows(_scene_info(a.mesh))
        if suffix in (".yaml", ".yml"):
            return
        try:
            raw = load(a.mesh, orient=False)
        except MeshFormatError as e:
            print(f"\nas one mesh: none ({e.reason})")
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
        ("file", a.mesh), ("vertices", f"{m.n_vertices} (as loaded)"),
        ("welded vertices", f"{nv} (equal positions merged"
                            + (f"; {unused} unused, not counted)" if unused else ")")),
        ("edges", f"{ne} (welded)"), ("faces", nf),
        ("euler characteristic", f"{m.euler_characteristic} (welded: V - E + F = {nv} - {ne} + {nf})"),
        ("genus", f"{genus} (welded)" if genus is not None else "n/a (not a closed manifold)"),
        ("closed", "yes" + turned if closed else "no"), ("manifold", "yes" if m.is_manifold else "no"),
        ("surface area", f"{m.area:.9g}"), ("volume", f"{m.volume:.9g}" if closed else f"{m.volume:.9g} (open surface)"),
        ("bounding box", f"[{lo[0]:.6g}, {lo[1]:.6g}, {lo[2]:.6g}] .. [{hi[0]:.6g}, {hi[1]:.6g}, {hi[2]:.6g}]"),
    ]
    _print_rows(rows)


def _cmd_animate(a):
    from durer.animate import animate
    from durer.api import load_scene
    from durer.render.settings import RasterSettings

    scene = load_scene(a.scene)
    stereo = None
    if a.stereo:
        if a.size is not None:
            raise _UserError("--size does not go with --stereo: stereo frames have the HMD's resolution")
        stereo = dict(hmd=_hmd(a, scene), distortion=not a.no_distortion)
    elif a.hmd or a.no_distortion:
        raise _UserError("--hmd and --no-distortion need --stereo")
    width, height = stereo["hmd"].resolution if stereo else (a.size or (320, 240))
    result = animate(scene, a.frames, a.fps, a.output, width, height, progress=not a.no_progress,
                     resume=not a.no_resume, settings=RasterSettings(ssaa=a.ssaa), stereo=stereo)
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
         "animate": _cmd_animate, "stereo": _cmd_stereo}[a.command](a)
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

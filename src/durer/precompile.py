"""Compile durer's kernels ahead of the first render: ``python -m durer.precompile``.

numba compiles a kernel the first time it runs with given argument types, which costs a first
``durer render`` half a minute or more (the ray tracer several minutes). durer's install runs this
module once (setup.py), so that the kernels of the common commands are compiled into the
package's kernel cache (:mod:`durer.kernels._cache`) before a user's first render; run it again
after upgrading numba or moving to another CPU, or to warm a ``DURER_KERNEL_CACHE`` folder.

It runs the commands a user types (``durer render`` of the showcase, of a mesh, of a textured
mesh, with each shading, wireframe, culling and output option, ray traced, and ``durer stereo``),
at a small size, in a temporary folder, split over ``--jobs`` processes (one per core by
default): the kernels compiled are exactly those the commands load later.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import subprocess
import sys
import tempfile
import time

__all__ = ["GROUPS", "main", "precompile"]

SMALL = ["--size", "96x72"]
# each group runs in one process; the groups share few kernels, so they compile side by side
GROUPS = {
    "raster": [
        ["render", *SMALL, "-o", "{tmp}/showcase.png", "--depth", "{tmp}/d.png", "--normals", "{tmp}/n.png"],
        ["render", "{mesh}", *SMALL, "-o", "{tmp}/mesh.png", "--depth", "{tmp}/d.npy"],
        ["render", "{textured}", "--texture", "{bricks}", *SMALL, "-o", "{tmp}/textured.png"],
        *[
            ["render", "{mesh}", *SMALL, "--shading", s, "-o", "{tmp}/s.png"]
            for s in ("flat", "gouraud", "unlit", "normals", "depth")
        ],
        *[
            ["render", "{mesh}", *SMALL, "--wireframe", w, "-o", "{tmp}/w.png"]
            for w in ("over", "visible", "only", "hidden-line")
        ],
        *[["render", "{mesh}", *SMALL, "--cull", c, "-o", "{tmp}/c.png"] for c in ("none", "front")],
        ["render", *SMALL, "--ssaa", "2", "--transparent", "-o", "{tmp}/ssaa.png"],
        ["render", "{primitives}", *SMALL, "-o", "{tmp}/lines.png"],
        ["render", "{mesh}", *SMALL, "--ssaa", "2", "-o", "{tmp}/ssaa.png"],
        ["stereo", "{mesh}", "-o", "{tmp}/stereo.png"],
        ["stereo", "-o", "{tmp}/stereo.png"],
    ],
    "raytrace": [
        [
            "render",
            *SMALL,
            "--renderer",
            "raytrace",
            "-o",
            "{tmp}/rt.png",
            "--depth",
            "{tmp}/d.png",
            "--normals",
            "{tmp}/n.png",
        ],
        ["render", "{mesh}", *SMALL, "--renderer", "raytrace", "-o", "{tmp}/rt.png"],
        ["render", "{textured}", "--texture", "{bricks}", *SMALL, "--renderer", "raytrace", "-o", "{tmp}/rt.png"],
        ["render", *SMALL, "--renderer", "raytrace", "--adaptive", "-o", "{tmp}/rt.png"],
        ["render", "{primitives}", *SMALL, "--renderer", "raytrace", "-o", "{tmp}/rt.png"],
    ],
}


# a scene of a surface, line segments and points (the kernels of lines and points)
PRIMITIVES = """#VRML V2.0 utf8
Shape { geometry Box {} }
Shape { geometry IndexedLineSet { coord Coordinate { point [0 0 0, 2 2 2, 2 0 0] } coordIndex [0 1 2 -1] } }
Shape { geometry PointSet { coord Coordinate { point [0 2 0, 2 2 0, -2 0 1] } } }
"""


def _inputs(tmp: str) -> dict:
    """The files the commands read: a smooth mesh and one with texture coordinates (uv spheres,
    written by durer's own writer), the showcase's brick texture, and a scene of lines and
    points."""
    from durer.api import save
    from durer.geometry.primitives import uv_sphere
    from durer.scene.showcase import SHOWCASE_FILE

    mesh, textured = os.path.join(tmp, "sphere.obj"), os.path.join(tmp, "textured.obj")
    save(uv_sphere(segments=24, rings=12), mesh)
    save(uv_sphere(segments=24, rings=12, uvs=True), textured)
    primitives = os.path.join(tmp, "primitives.wrl")
    with open(primitives, "w", encoding="utf-8") as fh:
        fh.write(PRIMITIVES)
    return {
        "mesh": mesh,
        "textured": textured,
        "primitives": primitives,
        "bricks": str(SHOWCASE_FILE.parent / "textures" / "bricks.png"),
    }


def run_group(name: str) -> float:
    """Run the commands of GROUPS[name] in this process; the seconds it took."""
    from durer.cli import main as durer

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        names = dict(_inputs(tmp), tmp=tmp)
        for command in GROUPS[name]:
            args = [a.format(**names) for a in command]
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()) as err:
                code = durer(args)
            if code not in (0, None):
                raise RuntimeError(f"durer {' '.join(args)} failed: {err.getvalue().strip()}")
    return time.perf_counter() - t0


def precompile(groups=None, jobs: int | None = None, quiet: bool = False) -> float:
    """Compile the kernels of ``groups`` (names of GROUPS, default all), each group in its own
    process, ``jobs`` at a time (default: the CPU count); the wall seconds it took."""
    groups = list(GROUPS) if groups is None else list(groups)
    jobs = max(1, jobs or os.cpu_count() or 1)
    t0 = time.perf_counter()
    pending = list(groups)
    running: list[tuple[str, subprocess.Popen]] = []
    failed = []
    while pending or running:
        while pending and len(running) < jobs:
            name = pending.pop(0)
            running.append(
                (
                    name,
                    subprocess.Popen(
                        [sys.executable, "-m", "durer.precompile", "--group-here", name],
                        stderr=subprocess.PIPE,
                        text=True,
                    ),
                )
            )
        name, proc = running.pop(0)
        _, err = proc.communicate()
        if proc.returncode != 0:
            failed.append(f"{name}: {err.strip().splitlines()[-1] if err.strip() else proc.returncode}")
        elif not quiet:
            print(f"durer: compiled the {name} kernels", file=sys.stderr, flush=True)
    if failed:
        raise RuntimeError("precompiling failed: " + "; ".join(failed))
    return time.perf_counter() - t0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m durer.precompile", description=__doc__.splitlines()[0])
    p.add_argument("groups", nargs="*", help=f"of: {', '.join(GROUPS)} (default all)")
    p.add_argument("--jobs", type=int, default=None, help="processes at a time (default: one per core)")
    p.add_argument("--group-here", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    unknown = [g for g in a.groups if g not in GROUPS]
    if unknown:
        p.error(f"unknown group(s) {', '.join(unknown)}: choose from {', '.join(GROUPS)}")
    if a.group_here:
        run_group(a.group_here)
        return 0
    took = precompile(a.groups or None, a.jobs)
    print(f"durer: kernels compiled in {took:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

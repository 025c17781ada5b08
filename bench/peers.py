"""Peer renderers to measure durer against: Mesa llvmpipe, Embree (embreex), POV-Ray.

Each peer is optional: a missing module or binary gives a ``PeerUnavailable`` carrying the reason
("not installed: ..."), and the benchmark carries on without it. Scenes come from
``bench/scenes.py``; the shading conventions are those of ../shared/bench/SCENES.md.

Run as a script, it times one peer in this fresh process (a library fixes its thread count when
it starts) and prints one JSON object:
    python bench/peers.py llvmpipe --scene bunny --threads 2 --frames 20 [--save-dir DIR]
    python bench/peers.py embree --threads 1 --frames 10
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench import scenes  # noqa: E402
from bench.povray import render_povray, time_povray, whitted_pov  # noqa: E402,F401

__all__ = [
    "PeerUnavailable",
    "LlvmpipeRenderer",
    "render_llvmpipe",
    "time_frames",
    "EmbreeResult",
    "embree_cast",
    "embree_bench",
    "whitted_pov",
    "render_povray",
    "time_povray",
    "run_peer_process",
]


class PeerUnavailable(RuntimeError):
    """A peer cannot run here; ``str(err)`` says why (e.g. ``not installed: moderngl``)."""


def time_frames(frame, frames: int) -> tuple[object, list[float]]:
    """Call ``frame()`` once to warm up, then ``frames`` times; (last result, seconds per call)."""
    result = frame()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        result = frame()
        times.append(time.perf_counter() - t0)
    return result, times


# --- Mesa llvmpipe through moderngl's EGL context ---------------------------------------------

_VERTEX_SHADER = """
#version 330
uniform mat4 clip_from_world;
in vec3 in_position;
in vec3 in_normal;
out vec3 v_position;  // world space: the shading happens there
out vec3 v_normal;
void main() {
    v_position = in_position;
    v_normal = in_normal;
    gl_Position = clip_from_world * vec4(in_position, 1.0);
}
"""

_FRAGMENT_SHADER = """
#version 330
uniform vec3 eye;
uniform vec3 to_light;  // unit, towards the light
uniform vec3 color;
uniform float ka, kd, ks;
in vec3 v_position;
in vec3 v_normal;
out vec4 frag_color;
void main() {
    vec3 n = normalize(v_normal);  // interpolated vertex normal, renormalised per pixel
    vec3 v = normalize(eye - v_position);
    float n_dot_l = dot(n, to_light);
    vec3 r = reflect(-to_light, n);
    float spec = n_dot_l > 0.0 ? pow(max(dot(r, v), 0.0), 32.0) : 0.0;
    vec3 rgb = ka * color + kd * max(n_dot_l, 0.0) * color + ks * spec;
    frag_color = vec4(clamp(rgb, 0.0, 1.0), 1.0);
}
"""


class LlvmpipeRenderer:
    """BUNNY-style Phong rendering on Mesa llvmpipe (an EGL context through moderngl).

    The mesh lives in GPU buffers once built; ``frame()`` draws and reads back one image,
    (height, width, 3) uint8 with row 0 the top. ``threads`` sets LP_NUM_THREADS, which
    llvmpipe reads when the first context of the process is created: choose it per process.
    """

    def __init__(
        self,
        vertices,
        faces,
        normals,
        camera: scenes.BenchCamera,
        *,
        cull=True,
        threads=None,
        material: scenes.PhongMaterial = scenes.MATERIAL,
    ):
        if threads is not None:
            os.environ["LP_NUM_THREADS"] = str(int(threads))  # before the context exists
        try:
            import moderngl
        except ImportError as err:
            raise PeerUnavailable(f"not installed: moderngl ({err})") from None
        try:
            ctx = moderngl.create_standalone_context(backend="egl")
        except Exception as err:  # missing libEGL / Mesa drivers
            raise PeerUnavailable(f"not installed: EGL context failed ({err})") from None
        self.renderer = ctx.info["GL_RENDERER"]
        if "llvmpipe" not in self.renderer:
            raise PeerUnavailable(f"GL_RENDERER is {self.renderer!r}, not llvmpipe")
        self.ctx, self.size = ctx, (camera.width, camera.height)
        self.program = ctx.program(vertex_shader=_VERTEX_SHADER, fragment_shader=_FRAGMENT_SHADER)
        clip_from_world = camera.clip_from_view() @ camera.view_from_world()
        self.program["clip_from_world"].write(clip_from_world.T.astype("f4").tobytes())  # column-major
        self.program["eye"].value = tuple(float(x) for x in camera.eye)
        self.program["to_light"].value = tuple(float(x) for x in scenes.TO_LIGHT)
        self.program["color"].value = tuple(material.color)
        for name in ("ka", "kd", "ks"):
            self.program[name].value = getattr(material, name)
        attrs = np.hstack([np.asarray(vertices, "f4"), np.asarray(normals, "f4")])
        self.vbo = ctx.buffer(np.ascontiguousarray(attrs).tobytes())
        self.ibo = ctx.buffer(np.ascontiguousarray(faces, dtype="u4").tobytes())
        self.vao = ctx.vertex_array(
            self.program, [(self.vbo, "3f 3f", "in_position", "in_normal")], index_buffer=self.ibo, index_element_size=4
        )
        self.fbo = ctx.framebuffer(
            color_attachments=[ctx.renderbuffer(self.size, 4)], depth_attachment=ctx.depth_renderbuffer(self.size)
        )
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.depth_func = "<"
        if cull:
            ctx.enable(moderngl.CULL_FACE)
            ctx.front_face, ctx.cull_face = "ccw", "back"
        else:
            ctx.disable(moderngl.CULL_FACE)
        self._pixels = np.empty((self.size[1], self.size[0], 3), np.uint8)

    def frame(self) -> np.ndarray:
        """Draw and read back: (height, width, 3) uint8, row 0 the top (a view, flipped)."""
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 1.0, depth=1.0)
        self.vao.render()
        self.fbo.read_into(self._pixels, components=3, alignment=1)  # waits for the frame
        return self._pixels[::-1]  # GL's row 0 is the bottom

    def release(self) -> None:
        for obj in (self.vao, self.vbo, self.ibo, self.fbo, self.program, self.ctx):
            obj.release()


def render_llvmpipe(
    vertices, faces, normals, eye, target, up, fov_y_deg, width, height, near, far, cull=True, frames=0, threads=None
):
    """Render a mesh with llvmpipe; returns (image (h, w, 3) uint8 row 0 top, seconds per frame).

    vertices : (n, 3) float64; faces : (m, 3) int; normals : (n, 3) float64 vertex normals.
    ``frames`` timed frames follow one warm-up frame (readback included); raises PeerUnavailable.
    """
    camera = scenes.BenchCamera(
        np.asarray(eye, float), np.asarray(target, float), np.asarray(up, float), fov_y_deg, width, height, near, far
    )
    renderer = LlvmpipeRenderer(vertices, faces, normals, camera, cull=cull, threads=threads)
    try:
        image, times = time_frames(renderer.frame, frames)
        return np.ascontiguousarray(image), times
    finally:
        renderer.release()


# --- Embree 4 through embreex ------------------------------------------------------------------


@dataclass
class EmbreeResult:
    """Hits of one ray cast and, when timed, the medians that make the BUNNY-RT figures.

    t : (n,) float64 hit distance along each unit direction, inf where the ray misses.
    occluded : (k,) bool for the k hits, whether the shadow ray towards the light is blocked.
    """

    t: np.ndarray
    occluded: np.ndarray | None
    build_s: float  # BVH build: Embree's scene commit (median over the builds)
    upload_s: float  # embreex copying the mesh into Embree's buffers (median), apart
    primary_s: list = field(default_factory=list)  # seconds per cast of all primary rays
    shadow_s: list = field(default_factory=list)  # seconds per cast of the k shadow rays
    threads: int = 1

    @property
    def n_primary(self) -> int:
        return len(self.t)

    @property
    def n_shadow(self) -> int:
        return 0 if self.occluded is None else len(self.occluded)

    @property
    def mrays_primary(self) -> float:
        return self.n_primary / np.median(self.primary_s) / 1e6

    @property
    def mrays_primary_shadow(self) -> float:
        """All rays (primary + shadow) over the time of both casts."""
        total = np.median(self.primary_s) + np.median(self.shadow_s)
        return (self.n_primary + self.n_shadow) / total / 1e6


def _embree_build(vertices, faces):
    """(scene, upload seconds, build seconds): an embreex scene holding the mesh, committed."""
    try:
        from embreex import mesh_construction, rtcore_scene
    except ImportError as err:
        raise PeerUnavailable(f"not installed: embreex ({err})") from None
    v32 = np.ascontiguousarray(vertices, dtype=np.float32)
    f32 = np.ascontiguousarray(faces, dtype=np.int32)
    probe = np.zeros((1, 3), np.float32)
    t0 = time.perf_counter()
    scene = rtcore_scene.EmbreeScene()
    mesh_construction.TriangleMesh(scene, v32, f32)
    t1 = time.perf_counter()
    scene.run(probe, probe + np.float32(1.0), query="DISTANCE")  # the first query commits (builds)
    return scene, t1 - t0, time.perf_counter() - t1


def _embree_run(scene, origins, directions, query, pool, chunk=65536):
    """One query over all rays, split in chunks over ``pool`` (embreex releases the GIL)."""
    n = len(origins)
    parts = [slice(i, min(i + chunk, n)) for i in range(0, n, chunk)]
    run = lambda s: scene.run(origins[s], directions[s], query=query)  # noqa: E731
    results = list(pool.map(run, parts)) if pool is not None else [run(s) for s in parts]
    return np.concatenate(results) if results else np.empty(0)


def embree_cast(
    vertices, faces, origins, directions, *, to_light=None, repeats=0, threads=1, builds=3, offset=None
) -> EmbreeResult:
    """Closest hits of rays with a triangle mesh in Embree; optionally shadow rays and timings.

    vertices : (n, 3) float; faces : (m, 3) int; origins, directions : (r, 3) float, directions
    unit length (distances are then in scene units). ``to_light`` (3,) unit vector: cast one
    occlusion ray per hit towards that directional light, from the hit point moved by
    ``offset`` (default 1e-4 of the bounding-box diagonal) towards the light, since embreex
    fixes tnear at 0. ``repeats`` timed casts follow one warm-up cast; ``threads`` > 1 casts
    chunks from that many Python threads. Raises PeerUnavailable without embreex.
    """
    from concurrent.futures import ThreadPoolExecutor

    upload_times, build_times = [], []
    for _ in range(max(1, builds)):
        scene, upload, build = _embree_build(vertices, faces)
        upload_times.append(upload)
        build_times.append(build)
    o32 = np.ascontiguousarray(origins, dtype=np.float32)
    d32 = np.ascontiguousarray(directions, dtype=np.float32)
    pool = ThreadPoolExecutor(threads) if threads > 1 else None
    try:
        cast = lambda: _embree_run(scene, o32, d32, "DISTANCE", pool)  # noqa: E731
        tfar, primary = time_frames(cast, repeats)
        t = np.where(tfar < 1e36, tfar, np.inf).astype(np.float64)  # embreex's miss is 1e37
        occluded, shadow = None, []
        if to_light is not None:
            hit = np.isfinite(t)
            if offset is None:
                offset = 1e-4 * float(np.linalg.norm(np.ptp(np.asarray(vertices), axis=0)))
            light = np.asarray(to_light, np.float64)
            p = origins[hit] + t[hit, None] * directions[hit] + offset * light
            so = np.ascontiguousarray(p, dtype=np.float32)
            sd = np.ascontiguousarray(np.broadcast_to(light, p.shape), dtype=np.float32)
            shadow_cast = lambda: _embree_run(scene, so, sd, "OCCLUDED", pool)  # noqa: E731
            ids, shadow = time_frames(shadow_cast, repeats)
            occluded = ids != -1
    finally:
        if pool is not None:
            pool.shutdown()
    return EmbreeResult(
        t, occluded, float(np.median(build_times)), float(np.median(upload_times)), primary, shadow, threads
    )


def embree_bench(repeats=10, threads=2) -> EmbreeResult:
    """BUNNY-RT in Embree: primary rays of every pixel, then a shadow ray per hit."""
    mesh, _, origins, directions = scenes.bunny_rt()
    return embree_cast(
        mesh.vertices, mesh.faces, origins, directions, to_light=scenes.TO_LIGHT, repeats=repeats, threads=threads
    )


# --- one peer per process: thread counts are fixed when a library starts ---------------------


def _summary(times) -> dict:
    return {"median_ms": 1e3 * float(np.median(times)), "min_ms": 1e3 * float(np.min(times)), "frames": len(times)}


def _child_llvmpipe(args) -> dict:
    mesh, camera = scenes.load_scene(args.scene, args.sphere)
    out = {"peer": "llvmpipe", "scene": args.scene, "threads": args.threads}
    images = {}
    for cull in (True, False):
        r = LlvmpipeRenderer(mesh.vertices, mesh.faces, mesh.normals, camera, cull=cull, threads=args.threads)
        image, times = time_frames(r.frame, args.frames)
        images[cull] = np.ascontiguousarray(image)
        out["renderer"] = r.renderer
        out["cull_on" if cull else "cull_off"] = _summary(times)
        r.release()
    out["cull_changes_pixels"] = int(np.any(images[True] != images[False], axis=-1).sum())
    if args.save_dir:
        from PIL import Image

        path = Path(args.save_dir) / f"{args.scene}_llvmpipe.png"
        Image.fromarray(images[True]).save(path)
        out["image"] = str(path)
    return out


def _child_embree(args) -> dict:
    r = embree_bench(repeats=args.frames, threads=args.threads)
    return {
        "peer": "embree",
        "threads": args.threads,
        "build_ms": 1e3 * r.build_s,
        "upload_ms": 1e3 * r.upload_s,
        "primary": _summary(r.primary_s),
        "shadow": _summary(r.shadow_s),
        "n_primary": r.n_primary,
        "n_shadow": r.n_shadow,
        "mrays_primary": r.mrays_primary,
        "mrays_primary_shadow": r.mrays_primary_shadow,
        "hit_fraction": float(np.isfinite(r.t).mean()),
    }


def run_peer_process(
    peer: str, *, threads: int, frames: int, scene="bunny", save_dir=None, sphere="durer", timeout=900
) -> dict:
    """Time one peer in a fresh Python process; its JSON, or {"error": reason}."""
    cmd = [
        sys.executable,
        str(Path(__file__).resolve()),
        peer,
        "--threads",
        str(threads),
        "--frames",
        str(frames),
        "--scene",
        scene,
        "--sphere",
        sphere,
    ]
    if save_dir:
        cmd += ["--save-dir", str(save_dir)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        return {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1]}
    return json.loads(lines[-1])


def main(argv=None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="Time one peer renderer; prints JSON.")
    parser.add_argument("peer", choices=["llvmpipe", "embree"])
    parser.add_argument("--scene", default="bunny", help="bunny or sphere1m (llvmpipe)")
    parser.add_argument(
        "--sphere", choices=["durer", "bench"], default="durer", help="who builds SPHERE1M's mesh (scenes.sphere1m)"
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--frames", type=int, default=10, help="timed frames / casts / runs")
    parser.add_argument("--save-dir", default=None)
    args = parser.parse_args(argv)
    if args.peer == "embree" and args.threads == 1 and hasattr(os, "sched_setaffinity"):
        # Embree builds with every core TBB sees; one core before it starts makes it serial.
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})
    child = {"llvmpipe": _child_llvmpipe, "embree": _child_embree}
    try:
        result = child[args.peer](args)
    except PeerUnavailable as err:
        result = {"peer": args.peer, "error": str(err)}
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())

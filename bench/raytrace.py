"""BUNNY-RT and WHITTED of ../shared/bench/SCENES.md: durer's ray tracer, and its peers in the same run.

    python bench/raytrace.py [--threads 1,2] [--repeats 10] [--no-peers] [--out bench/out]

BUNNY-RT: the bunny's BVH build (median of --repeats builds), then BUNNY's 2,073,600 primary
rays (bench.scenes.primary_rays: the rays Embree casts) through ``intersect_first`` (closest
hit), then one ``intersect_any`` shadow ray per hit towards the directional light, from the hit
point moved 1e-4 of the bounding-box diagonal towards the light (as bench.peers does for
Embree). Million rays per second: primary rays over the primary cast; primary + shadow = all
rays over both casts. Also timed: the whole BUNNY frame ray traced (Phong, one shadow ray per
pixel), rays made inside the kernel.

WHITTED: ``render_raytrace`` of the scene of SCENES.md at 1280x720, one sample per pixel and
with adaptive anti-aliasing (threshold 0.3, 3 x 3 jittered samples), medians per frame after a
warm-up frame (which compiles or loads the kernels). POV-Ray renders the same scene from a .pov
file (bench.povray) and Embree casts the same rays (bench.peers), each in its own process,
when they are installed; their ratios are printed beside durer's figures.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
from bench import scenes
from durer.kernels._jit import get_num_threads, set_num_threads
from durer.render.bvh import build_bvh, intersect_any, intersect_first
from durer.render.raytrace import render_raytrace
from durer.render.settings import RaytraceSettings
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight, PointLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

try:  # the peers are optional: missing ones are reported and skipped
    from bench import peers
except Exception as err:  # noqa: BLE001
    peers, PEERS_ERROR = None, f"bench.peers unavailable: {err}"
else:
    PEERS_ERROR = None


def medians(fn, repeats, *args, **kwargs):
    """(last result, median seconds) of ``repeats`` calls fn(*args, **kwargs) after a warm-up."""
    out = fn(*args, **kwargs)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        times.append(time.perf_counter() - t0)
    return out, float(np.median(times))


def durer_camera(cam: scenes.BenchCamera) -> Camera:
    return Camera.look_at(cam.eye, cam.target, cam.up, fov_y_deg=cam.fov_y_deg, near=cam.near, far=cam.far)


def bunny_rt(threads, repeats) -> list[dict]:
    """BUNNY-RT per thread count. Each cast writes new result arrays, as Embree's does; the
    "reused" figures fill the previous cast's arrays instead (``out=``), which saves the page
    faults of fresh memory (t, face and barycentrics: 58 MB at 1920x1080)."""
    mesh, cam = scenes.load_scene("bunny")
    origins, dirs = scenes.primary_rays(cam)
    diag = float(np.linalg.norm(np.ptp(mesh.vertices, axis=0)))
    rows = []
    for t in threads:
        set_num_threads(t)
        bvh, build = medians(build_bvh, repeats, mesh.vertices, mesh.faces)
        hits, prim = medians(intersect_first, repeats, bvh, origins, dirs)
        _, prim_reused = medians(intersect_first, repeats, bvh, origins, dirs, out=hits)
        hit = hits.hit
        p = origins[hit] + hits.t[hit, None] * dirs[hit] + 1e-4 * diag * scenes.TO_LIGHT
        light = np.ascontiguousarray(np.broadcast_to(scenes.TO_LIGHT, p.shape))
        occluded, shadow = medians(intersect_any, repeats, bvh, p, light)
        _, shadow_reused = medians(intersect_any, repeats, bvh, p, light, out=occluded)
        n, k = len(origins), len(p)
        rows.append(
            {
                "threads": t,
                "build_ms": 1e3 * build,
                "primary_ms": 1e3 * prim,
                "shadow_ms": 1e3 * shadow,
                "mrays_primary": n / prim / 1e6,
                "mrays_primary_shadow": (n + k) / (prim + shadow) / 1e6,
                "mrays_primary_reused": n / prim_reused / 1e6,
                "mrays_primary_shadow_reused": (n + k) / (prim_reused + shadow_reused) / 1e6,
                "hit_fraction": float(hit.mean()),
                "occluded_fraction": float(occluded.mean()),
                "nodes": 2 * len(bvh.boxes),
                "depth": bvh.depth,
            }
        )
    return rows


def bunny_frame(threads, repeats) -> list[dict]:
    """The BUNNY frame ray traced: Phong shading of SCENES.md, one shadow ray per lit pixel."""
    mesh, cam = scenes.load_scene("bunny")
    m = scenes.MATERIAL
    from durer.geometry.mesh import TriangleMesh

    tm = TriangleMesh(mesh.vertices, mesh.faces, normals=mesh.normals)
    scene = RenderScene.from_instances(
        [Instance(tm, Material(color=m.color, ka=m.ka, kd=m.kd, ks=m.ks, shininess=m.shininess))],
        [
            DirectionalLight(direction=scenes.LIGHT_TRAVEL, intensity=scenes.LIGHT_INTENSITY),
            AmbientLight(intensity=scenes.AMBIENT_INTENSITY),
        ],
    )
    st = RaytraceSettings(cam.width, cam.height, max_depth=1)
    rows = []
    for t in threads:
        fb, sec = medians(render_raytrace, repeats, scene, durer_camera(cam), st, threads=t)
        rows.append(
            {"threads": t, "frame_ms": 1e3 * sec, "rays": fb.stats["rays"], "mrays": fb.stats["rays"] / sec / 1e6}
        )
    return rows


def whitted_scene(w: scenes.WhittedScene = scenes.WHITTED):
    """WHITTED as a RenderScene and a Camera. The plane's uv is (x, -z): where floor(x) +
    floor(z) is even (SCENES.md's light squares), floor(u) + floor(v) is odd (off the lines),
    so the material's colour is the odd squares' and its checker colour the even ones'."""
    pm = w.plane_material
    plane = Material(
        color=w.checker_odd,
        checker_color=w.checker_even,
        checker_scale=1.0,
        ka=pm.ka,
        kd=pm.kd,
        ks=pm.ks,
        shininess=pm.shininess,
    )
    inst = [ShapeInstance("plane", plane)]
    for s in w.spheres:
        m = s.material
        xf = np.diag([s.radius, s.radius, s.radius, 1.0])
        xf[:3, 3] = s.center
        inst.append(
            ShapeInstance(
                "sphere",
                Material(color=m.color, ka=m.ka, kd=m.kd, ks=m.ks, shininess=m.shininess, kr=m.kr, kt=m.kt, ior=m.ior),
                xf,
            )
        )
    lights = [PointLight(position=li.position, intensity=li.intensity) for li in w.lights]
    scene = RenderScene.from_instances(inst, lights + [AmbientLight(intensity=w.ambient)])
    return scene, durer_camera(w.camera)


def whitted(threads, repeats, out_dir) -> list[dict]:
    w = scenes.WHITTED
    scene, cam = whitted_scene(w)
    base = RaytraceSettings(w.camera.width, w.camera.height, max_depth=w.max_depth, cutoff=w.cutoff)
    variants = {
        "1spp": base,
        "aa": base.replace(adaptive=True, adaptive_threshold=w.aa_threshold, adaptive_n=w.aa_depth),
    }
    rows = []
    for t in threads:
        row = {"threads": t}
        for name, st in variants.items():
            fb, sec = medians(render_raytrace, repeats, scene, cam, st, threads=t)
            row[name] = {"frame_ms": 1e3 * sec, **fb.stats}
            if out_dir is not None:
                from PIL import Image

                Image.fromarray(fb.to_uint8(srgb=False)).save(out_dir / f"whitted_durer_{name}.png")
        rows.append(row)
    return rows


def psnr_against(path_a, path_b):
    from PIL import Image

    a = np.asarray(Image.open(path_a).convert("RGB"), float)
    b = np.asarray(Image.open(path_b).convert("RGB"), float)
    if a.shape != b.shape:
        return None
    mse = np.mean((a - b) ** 2)
    return float("inf") if mse == 0 else 10 * math.log10(255.0**2 / mse)


def run_peers(threads, repeats, out_dir) -> dict:
    if peers is None:
        return {"error": PEERS_ERROR}
    report = {}
    try:
        report["embree"] = [peers.run_peer_process("embree", threads=t, frames=repeats) for t in threads]
    except Exception as err:  # noqa: BLE001
        report["embree"] = [{"error": str(err)}]
    try:
        report["povray"] = [peers.time_povray(threads=t, runs=max(1, repeats // 3), out_dir=out_dir) for t in threads]
    except Exception as err:  # noqa: BLE001
        report["povray"] = [{"error": str(err)}]
    return report


def print_report(rt, frame, wh, peer) -> None:
    emb = {r.get("threads"): r for r in peer.get("embree", []) if "error" not in r}
    pov = {r.get("threads"): r for r in peer.get("povray", []) if "error" not in r}
    print(f"BUNNY-RT {scenes.RASTER_SIZE[0]}x{scenes.RASTER_SIZE[1]} (medians)")
    print(
        f"{'thr':>3} {'BVH build':>10} {'primary':>10} {'Mrays/s':>8} {'shadow':>9} "
        f"{'prim+shadow Mrays/s':>20} {'(outputs reused)':>17}   vs Embree (primary, prim+shadow)"
    )
    for r in rt:
        e = emb.get(r["threads"])
        ratio = (
            (
                f"{r['mrays_primary'] / e['mrays_primary']:.2f}x, "
                f"{r['mrays_primary_shadow'] / e['mrays_primary_shadow']:.2f}x"
            )
            if e
            else "n/a"
        )
        print(
            f"{r['threads']:>3} {r['build_ms']:7.1f} ms {r['primary_ms']:7.1f} ms "
            f"{r['mrays_primary']:8.1f} {r['shadow_ms']:6.1f} ms {r['mrays_primary_shadow']:20.1f}"
            f" {r['mrays_primary_reused']:7.1f} / {r['mrays_primary_shadow_reused']:5.1f}   {ratio}"
        )
        if e:
            print(
                f"    Embree {r['threads']} thr: build {e['build_ms']:.1f} ms, primary "
                f"{e['mrays_primary']:.1f} Mrays/s, prim+shadow {e['mrays_primary_shadow']:.1f}"
            )
    print(f"    hits {100 * rt[0]['hit_fraction']:.1f} % of the rays, {rt[0]['nodes']} nodes, depth {rt[0]['depth']}")
    for r in frame:
        print(
            f"    whole frame ray traced (Phong + shadow ray), {r['threads']} thr: "
            f"{r['frame_ms']:.1f} ms, {r['mrays']:.1f} Mrays/s"
        )
    for r in peer.get("embree", []):
        if "error" in r:
            print(f"    Embree: {r['error']}")
    w = scenes.WHITTED.camera
    print(f"\nWHITTED {w.width}x{w.height} (medians per frame)   vs POV-Ray trace time")
    for r in wh:
        p = pov.get(r["threads"])
        for name in ("1spp", "aa"):
            v = r[name]
            extra = f", {v['supersampled_pixels']} pixels supersampled" if name == "aa" else ""
            ratio = (
                f"   POV-Ray {p[name]['trace_s'] * 1e3:.0f} ms: {p[name]['trace_s'] * 1e3 / v['frame_ms']:.1f}x faster"
                if p
                else ""
            )
            print(f"{r['threads']:>3} {name:>5} {v['frame_ms']:8.1f} ms  {v['rays']} rays{extra}{ratio}")
    for r in peer.get("povray", []):
        if "error" in r:
            print(f"    POV-Ray: {r['error']}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    p.add_argument("--repeats", type=int, default=10, help="timed runs after a warm-up")
    p.add_argument("--no-peers", action="store_true")
    p.add_argument("--out", default=str(scenes.REPO_ROOT / "bench" / "out"))
    args = p.parse_args(argv)
    threads = [int(t) for t in args.threads.split(",")]
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    previous = get_num_threads()
    try:
        rt = bunny_rt(threads, args.repeats)
        frame = bunny_frame(threads, max(3, args.repeats // 2))
        wh = whitted(threads, args.repeats, out_dir)
    finally:
        set_num_threads(previous)
    peer = {} if args.no_peers else run_peers(threads, args.repeats, out_dir)
    print_report(rt, frame, wh, peer)
    pov_png = out_dir / "whitted_povray_1spp.png"
    if pov_png.exists():
        print(f"    PSNR durer vs POV-Ray at 1 spp: {psnr_against(out_dir / 'whitted_durer_1spp.png', pov_png):.1f} dB")
    (out_dir / "raytrace.json").write_text(
        json.dumps({"bunny_rt": rt, "bunny_frame": frame, "whitted": wh, "peers": peer}, indent=2)
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

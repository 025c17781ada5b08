"""BUNNY and SPHERE1M: durer's rasterizer against Mesa llvmpipe, in the same run.

    PYTHONPATH=src python bench/raster.py [--frames 10] [--scenes bunny,sphere1m] [--threads 1,2]
                                          [--no-peers] [--no-process] [--out bench/out]

For each scene and thread count: durer's median time per frame (``render_raster`` + ``to_uint8``,
the scene already built, after one warm-up frame), llvmpipe's median with culling on and off
(each thread count in a fresh process: LP_NUM_THREADS is read once per process) and the ratio
durer / llvmpipe (culling on). durer's image is compared with llvmpipe's and with
../shared/bench/ref/, and saved under --out with a difference image. Then the whole-process time
of ``durer render bunny.obj -o x.png`` with a cold numba cache and with a warm one (median of
three runs), and the peak memory of a process that renders each scene once. Everything
printed also goes to <out>/raster.json.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench import peers, scenes  # noqa: E402

SRC = scenes.REPO_ROOT / "src"
if __package__ in (None, "") and SRC.is_dir() and str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))  # run as a script: durer from this checkout
REF_DIR = scenes.REPO_ROOT.parent / "shared" / "bench" / "ref"
_API_NAMES = {  # public name -> the module that defines it, for a durer that does not export it
    "TriangleMesh": "durer.geometry.mesh",
    "Material": "durer.scene.material",
    "RenderScene": "durer.scene.render_scene",
    "Instance": "durer.scene.render_scene",
    "AmbientLight": "durer.scene.light",
    "DirectionalLight": "durer.scene.light",
    "Camera": "durer.scene.camera",
    "RasterSettings": "durer.render.settings",
    "render_raster": "durer.render.raster",
}


class DurerUnavailable(RuntimeError):
    """durer's rasterizer cannot be imported (yet); the message says what is missing."""


def durer_api() -> SimpleNamespace:
    """The names the benchmark needs, from ``durer`` or else from the modules defining them."""
    import importlib

    try:
        import durer
    except Exception as err:
        raise DurerUnavailable(f"import durer failed: {err}") from None
    api = {}
    for name, module in _API_NAMES.items():
        try:
            api[name] = getattr(durer, name, None) or getattr(importlib.import_module(module), name)
        except Exception as err:
            raise DurerUnavailable(f"durer.{name} unavailable ({err})") from None
    return SimpleNamespace(**api)


def durer_scene(api, mesh: scenes.BenchMesh, cam: scenes.BenchCamera, cull="back"):
    """(RenderScene, Camera, RasterSettings) of a benchmark scene, as SCENES.md defines it."""
    m = scenes.MATERIAL
    material = api.Material(color=m.color, ka=m.ka, kd=m.kd, ks=m.ks, shininess=m.shininess, shading="phong")
    tri = api.TriangleMesh(mesh.vertices, mesh.faces, normals=mesh.normals, name=mesh.name)
    lights = [
        api.AmbientLight(intensity=scenes.AMBIENT_INTENSITY),
        api.DirectionalLight(direction=tuple(scenes.LIGHT_TRAVEL), intensity=scenes.LIGHT_INTENSITY),
    ]
    scene = api.RenderScene.from_instances([api.Instance(tri, material)], lights=lights)
    camera = api.Camera.look_at(
        cam.eye, cam.target, up=tuple(cam.up), fov_y_deg=cam.fov_y_deg, near=cam.near, far=cam.far
    )
    settings = api.RasterSettings(width=cam.width, height=cam.height, cull=cull)
    return scene, camera, settings


def time_durer(api, scene, camera, settings, threads: int, frames: int):
    """(image (h, w, 3) uint8, seconds per frame) with numba limited to ``threads``."""
    import numba

    numba.set_num_threads(threads)
    frame = lambda: api.render_raster(scene, camera, settings).to_uint8(srgb=False)  # noqa: E731
    return peers.time_frames(frame, frames)


def compare_images(a: np.ndarray, b: np.ndarray) -> dict:
    """Pixels that differ (any channel), max abs difference and PSNR (dB) of two uint8 images."""
    if a.shape != b.shape:
        return {"error": f"shapes differ: {a.shape} vs {b.shape}"}
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    mse = float(np.mean(d.astype(np.float64) ** 2))
    return {
        "differing": int(np.any(d > 0, axis=-1).sum()),
        "max_diff": int(d.max()),
        "psnr_db": float("inf") if mse == 0 else 10.0 * np.log10(255.0**2 / mse),
    }


def _read_png(path) -> np.ndarray | None:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")) if Path(path).is_file() else None


def _save_png(image: np.ndarray, path) -> None:
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(image)).save(path)


def _durer_env(cache_dir=None) -> dict:
    """The environment of a durer subprocess: the checkout's src first, maybe a kernel cache
    (durer's kernels and numba's own, so that a new folder compiles everything)."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = env["DURER_KERNEL_CACHE"] = str(cache_dir)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC)] + [p for p in [env.get("PYTHONPATH")] if p])
    return env


def cli_process_times(model: Path, warm_runs: int = 3) -> dict:
    """Whole-process seconds of ``durer render model -o x.png``: one run with a cold numba
    cache, then the median of ``warm_runs`` runs with the cache it left (a single run of a
    second is at the mercy of whatever else the machine does)."""
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        env = _durer_env(Path(tmp) / "numba-cache")
        for run in range(1 + warm_runs):
            cmd = [sys.executable, "-m", "durer", "render", str(model), "-o", f"{tmp}/{run}.png"]
            t0 = time.perf_counter()
            proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=tmp)
            times.append(time.perf_counter() - t0)
            if proc.returncode != 0:
                return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    return {"cold_s": times[0], "warm_s": float(np.median(times[1:])), "warm_runs_s": times[1:]}


def _rss_mib(field: str) -> float:
    """A memory figure of this process from /proc/self/status (VmRSS, VmHWM), in MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def _memory_child(name: str, sphere: str) -> None:
    """Build scene ``name``, render it once, print this process's memory as JSON (MiB).

    The high-water mark is reset after the scene is built (Linux clear_refs 5), so that
    ``render_peak_mib`` is the peak while rendering, apart from building the mesh.
    """
    import gc

    api = durer_api()
    mesh, cam = scenes.load_scene(name, sphere)
    scene, camera, settings = durer_scene(api, mesh, cam)
    del mesh
    gc.collect()
    # VmHWM, not ru_maxrss: across fork + exec, ru_maxrss keeps the parent's peak
    build_peak, before = _rss_mib("VmHWM"), _rss_mib("VmRSS")
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        pass  # then VmHWM still holds the build's peak
    api.render_raster(scene, camera, settings).to_uint8(srgb=False)
    render_peak = _rss_mib("VmHWM")
    print(
        json.dumps(
            {
                "build_peak_mib": build_peak,
                "rss_before_render_mib": before,
                "render_peak_mib": render_peak,
                "process_peak_mib": max(build_peak, render_peak),
            }
        )
    )


def peak_memory(name: str, sphere: str = "durer") -> dict:
    """Peak RSS of a fresh process that builds scene ``name`` and renders it once."""
    cmd = [sys.executable, str(Path(__file__).resolve()), "--memory-child", name, "--sphere", sphere]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_durer_env())
    lines = proc.stdout.strip().splitlines()
    if proc.returncode != 0 or not lines:
        return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    return json.loads(lines[-1])


def _durer_figures(api, mesh, cam, args, out_dir: Path) -> tuple[np.ndarray | None, dict]:
    """durer's image (None if it failed) and {threads: summary} or {"error": why}."""
    import numba

    image, figures = None, {}
    try:
        scene, camera, settings = durer_scene(api, mesh, cam)
        for t in args.threads:
            if t > numba.config.NUMBA_NUM_THREADS:
                figures[t] = {"error": f"numba has {numba.config.NUMBA_NUM_THREADS} threads"}
                continue
            image, times = time_durer(api, scene, camera, settings, t, args.frames)
            figures[t] = peers._summary(times)
    except Exception as err:  # durer is young: report it and still measure the peers
        return None, {"error": f"durer failed: {type(err).__name__}: {err}"}
    if image is not None:
        _save_png(image, out_dir / f"{mesh.name}_durer.png")
    return image, figures


def bench_scene(name, args, api, out_dir: Path) -> dict:
    """Every figure of one scene: durer per thread count, llvmpipe per thread count, pixels."""
    mesh, cam = scenes.load_scene(name, args.sphere)
    result = {"scene": name, "vertices": len(mesh.vertices), "triangles": len(mesh.faces), "durer": {}, "llvmpipe": {}}
    image, figures = (None, {"error": api}) if isinstance(api, str) else _durer_figures(api, mesh, cam, args, out_dir)
    if "error" in figures:
        result["durer_error"] = figures.pop("error")
    result["durer"] = figures
    if not args.no_peers:
        for t in args.threads:
            result["llvmpipe"][t] = peers.run_peer_process(
                "llvmpipe", threads=t, frames=args.frames, scene=name, save_dir=out_dir, sphere=args.sphere
            )
    runs = [r for r in result["llvmpipe"].values() if "image" in r]
    images = {
        "durer": image,
        "llvmpipe": _read_png(runs[-1]["image"]) if runs else None,
        "ref": _read_png(REF_DIR / f"{name}_llvmpipe.png"),
    }
    result["pixels"] = {
        f"{a} vs {b}": compare_images(images[a], images[b])
        for a, b in (("durer", "llvmpipe"), ("durer", "ref"), ("llvmpipe", "ref"))
        if images[a] is not None and images[b] is not None
    }
    if image is not None and images["llvmpipe"] is not None:
        _save_png(difference_image(image, images["llvmpipe"]), out_dir / f"{name}_diff.png")
    return result


def difference_image(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(h, w, 3) uint8 showing where ``a`` differs from ``b``: red where brighter, cyan where
    darker, from 112 for one level to 255 for four or more (even one level stays visible)."""
    d = a.astype(np.int16).sum(axis=-1) - b.astype(np.int16).sum(axis=-1)
    level = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=-1)
    v = np.where(level > 0, np.minimum(64 + 48 * level, 255), 0).astype(np.uint8)
    out = np.zeros(a.shape[:2] + (3,), np.uint8)
    out[..., 0] = np.where(d >= 0, v, 0)
    out[..., 1] = out[..., 2] = np.where(d < 0, v, 0)
    return out


def _fmt(x, unit="ms"):
    return "-" if x is None else f"{x:8.1f} {unit}"


def print_report(report: dict) -> None:
    print(f"\n{'scene':9} {'thr':>3} {'durer':>11} {'llvmpipe':>11} {'llvm nocull':>11} {'ratio':>6}")
    for r in report["scenes"]:
        for t in report["threads"]:
            d = r["durer"].get(t, {}).get("median_ms")
            lp = r["llvmpipe"].get(t, {})
            on, off = lp.get("cull_on", {}).get("median_ms"), lp.get("cull_off", {}).get("median_ms")
            ratio = f"{d / on:6.2f}" if d and on else "     -"
            print(f"{r['scene']:9} {t:>3} {_fmt(d):>11} {_fmt(on):>11} {_fmt(off):>11} {ratio}")
            for who, fig in (("durer", r["durer"].get(t, {})), ("llvmpipe", lp)):
                if "error" in fig:
                    print(f"          {who}: {fig['error']}")
        if "durer_error" in r:
            print(f"          durer: {r['durer_error']}")
    print(f"\n{'scene':9} {'images':18} {'differing px':>12} {'max diff':>8} {'PSNR dB':>8}")
    for r in report["scenes"]:
        for label, c in r.get("pixels", {}).items():
            if "error" in c:
                print(f"{r['scene']:9} {label:18} {c['error']}")
            else:
                print(f"{r['scene']:9} {label:18} {c['differing']:12d} {c['max_diff']:8d} {c['psnr_db']:8.2f}")
    for key, value in report.get("process", {}).items():
        print(f"{key}: {value}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--frames", type=int, default=10, help="timed frames after the warm-up frame")
    p.add_argument("--scenes", default="bunny,sphere1m")
    p.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    p.add_argument("--no-peers", action="store_true", help="skip llvmpipe")
    p.add_argument(
        "--sphere",
        choices=["durer", "bench"],
        default="durer",
        help="SPHERE1M's mesh: durer's uv_sphere, or bench/scenes.py's (ref's layout)",
    )
    p.add_argument("--no-process", action="store_true", help="skip the CLI and memory processes")
    p.add_argument("--out", default=str(scenes.REPO_ROOT / "bench" / "out"))
    p.add_argument("--memory-child", help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.memory_child:
        _memory_child(args.memory_child, args.sphere)
        return 0
    args.threads = [int(t) for t in args.threads.split(",")]
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    try:
        api = durer_api()
    except DurerUnavailable as err:
        api = str(err)
    report = {"threads": args.threads, "frames": args.frames, "scenes": [], "process": {}}
    for name in args.scenes.split(","):
        report["scenes"].append(bench_scene(name, args, api, out_dir))
    if not args.no_process and not isinstance(api, str):
        report["process"]["durer render bunny.obj (s)"] = cli_process_times(scenes.find_model("stanford-bunny.obj"))
        for name in args.scenes.split(","):
            report["process"][f"peak memory {name} (MiB)"] = peak_memory(name, args.sphere)
    print_report(report)
    (out_dir / "raster.json").write_text(json.dumps(report, indent=1, default=str))
    return 0


if __name__ == "__main__":
    sys.exit(main())

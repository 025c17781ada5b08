"""STEREO: a side-by-side BUNNY frame for the View-Master / Cardboard v1 HMD, in the same run as
a mono BUNNY frame.

    PYTHONPATH=src python bench/stereo.py [--frames 10] [--threads 2] [--out bench/out]

The scene is ../shared/bench/SCENES.md's STEREO: BUNNY's mesh, light and material, the bunny
scaled (about its box centre) so that its bounding-box diagonal is 0.25 m, the head at BUNNY's
camera (framed for that size); the viewmaster HMD at 1920 x 1080. Medians of N frames after one
warm-up frame, each frame read back as 8-bit (``to_uint8(srgb=False)``, as bench/raster.py times
BUNNY):

- mono BUNNY: the BUNNY scene (unscaled) at 1920 x 1080, ``render_raster`` + readback, each frame
  taken in turn with a corrected stereo frame (the ratio is the median of the pairs' ratios);
- stereo: both eyes + composition + readback, with no distortion, with per-fragment distortion
  and chromatic aberration correction (the goal: under 2x mono), and with the per-vertex
  distortion mesh (40 x 40);
- the per-fragment distortion pass alone (goal: under 8 ms), and the per-vertex one alone;
- the largest difference (8-bit levels) between the per-fragment and per-vertex images over the
  lens area, more than two pixels inside the lens border, for the bunny and for a smooth test image
  (and for the bunny with a 160 x 160 mesh: the 40 x 40 mesh's linear pieces move samples by up to
  a quarter pixel, which shows at sharp edges).

With ``--process``, also the first-run cost: whole-process seconds of ``durer stereo bunny.obj``
with a fresh numba cache that ``durer render bunny.obj`` has filled first (what stereo adds to a
user's first runs), and warm (median of three).

Images go to <out>/stereo_*.png; the figures to <out>/stereo.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench import peers, scenes  # noqa: E402

SRC = scenes.REPO_ROOT / "src"
if __package__ in (None, "") and SRC.is_dir() and str(SRC) not in sys.path:  # run as a script
    sys.path.insert(0, str(SRC))

DIAGONAL_M = 0.25  # the STEREO bunny's bounding-box diagonal, metres


def stereo_scene():
    """(RenderScene, head Camera) of STEREO, and (RenderScene, Camera) of the mono BUNNY."""
    import durer

    mesh = scenes.bunny()
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    c, d = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    m = scenes.MATERIAL
    material = durer.Material(color=m.color, ka=m.ka, kd=m.kd, ks=m.ks, shininess=m.shininess)
    lights = [
        durer.AmbientLight(intensity=scenes.AMBIENT_INTENSITY),
        durer.DirectionalLight(direction=tuple(scenes.LIGHT_TRAVEL), intensity=scenes.LIGHT_INTENSITY),
    ]

    def build(vertices):
        tri = durer.TriangleMesh(vertices, mesh.faces, normals=mesh.normals)
        cam = scenes.frame(vertices)
        camera = durer.Camera.look_at(
            cam.eye, cam.target, up=tuple(cam.up), fov_y_deg=cam.fov_y_deg, near=cam.near, far=cam.far
        )
        return durer.RenderScene.from_instances([durer.Instance(tri, material)], lights=lights), camera

    stereo = build(c + (mesh.vertices - c) * (DIAGONAL_M / d))
    return stereo, build(mesh.vertices)


def _median_ms(times):
    return 1e3 * statistics.median(times)


def lens_interior(hmd, margin_px=2.0):
    """(H, W) bool: screen pixels more than ``margin_px`` inside either lens circle."""
    W, H = hmd.resolution
    y, x = np.mgrid[0:H, 0:W] + 0.5
    px, py = hmd.pixels_per_mm
    inside = np.zeros((H, W), bool)
    for eye in ("left", "right"):
        cx, cy = hmd.lens_center(eye)
        vx, _, vw, _ = hmd.viewport(eye)
        r = np.hypot((x - cx) / px, (y - cy) / py) * px  # in x pixels
        inside |= (r < hmd.lens_radius_screen * px - margin_px) & (x >= vx) & (x < vx + vw)
    return inside


def smooth_eyes(frame):
    """Eye images of a smooth pattern (a few cycles across the image) in the frame's regions."""
    out = {}
    for eye in ("left", "right"):
        x0, y0, x1, y1 = frame.regions[eye]
        y, x = np.mgrid[y0:y1, x0:x1] + 0.5
        rgb = np.stack(
            [0.5 + 0.4 * np.sin(x / 37.0), 0.5 + 0.4 * np.cos(y / 29.0), 0.5 + 0.4 * np.sin((x + y) / 53.0)], axis=-1
        ).astype(np.float32)
        out[eye] = (rgb, np.ones(rgb.shape[:2], np.float32), frame.regions[eye])
    return out


def process_times(warm_runs: int = 3) -> dict:
    """Seconds of whole ``durer`` processes on the bunny with one fresh numba cache: render
    (cold), then stereo (its own kernels cold), then stereo again (warm, median)."""
    model = scenes.find_model("stanford-bunny.obj")
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(
            os.environ,
            NUMBA_CACHE_DIR=f"{tmp}/cache",
            DURER_KERNEL_CACHE=f"{tmp}/cache",
            PYTHONPATH=os.pathsep.join([str(SRC)] + [p for p in [os.environ.get("PYTHONPATH")] if p]),
        )
        runs = [("render_cold_s", "render"), ("stereo_after_render_s", "stereo")] + [
            (f"stereo_warm_{i}", "stereo") for i in range(warm_runs)
        ]
        for key, command in runs:
            t0 = time.perf_counter()
            proc = subprocess.run(
                [sys.executable, "-m", "durer", command, str(model), "-o", f"{tmp}/x.png"],
                capture_output=True,
                text=True,
                env=env,
                cwd=tmp,
            )
            out[key] = time.perf_counter() - t0
            if proc.returncode != 0:
                return {"error": (proc.stderr.strip().splitlines() or ["failed"])[-1]}
    out["stereo_warm_s"] = statistics.median(out.pop(f"stereo_warm_{i}") for i in range(warm_runs))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=10)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(scenes.REPO_ROOT / "bench" / "out"))
    ap.add_argument("--process", action="store_true", help="also time whole durer processes (first runs)")
    args = ap.parse_args(argv)
    import numba

    import durer
    from durer.render import distortion
    from durer.render.stereo import render_stereo
    from durer.scene.hmd import HMD

    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (scene, head), (mono_scene, mono_cam) = stereo_scene()
    hmd = HMD.preset("viewmaster")
    W, H = hmd.resolution
    print(
        f"STEREO: {hmd!r}, chromatic scales {tuple(round(s, 5) for s in hmd.chromatic)}, "
        f"{args.threads} threads, medians of {args.frames} frames"
    )
    fig = {}

    def timed(name, fn):
        result, times = peers.time_frames(fn, args.frames)
        fig[name] = _median_ms(times)
        return result

    settings = durer.RasterSettings(width=W, height=H)
    mono_frame = lambda: durer.render_raster(mono_scene, mono_cam, settings).to_uint8(srgb=False)  # noqa: E731
    stereo_frame = lambda: render_stereo(scene, hmd, head=head).to_uint8(srgb=False)  # noqa: E731
    # the ratio from frames taken in turn, mono then stereo, so that both see the same moment of
    # a shared machine (its speed drifts by tens of percent within a minute)
    mono_frame(), stereo_frame()
    pairs = []
    for _ in range(args.frames):
        t0 = time.perf_counter()
        mono_frame()
        t1 = time.perf_counter()
        stereo_frame()
        pairs.append((t1 - t0, time.perf_counter() - t1))
    fig["mono_ms"] = 1e3 * statistics.median(m for m, _ in pairs)
    fig["stereo_fragment_paired_ms"] = 1e3 * statistics.median(s for _, s in pairs)
    fig["ratio_fragment_to_mono"] = statistics.median(s / m for m, s in pairs)
    variants = {"plain": dict(distortion=False), "fragment": dict(), "vertex": dict(method="vertex")}
    frames = {}
    for name, kw in variants.items():
        frames[name] = timed(f"stereo_{name}_ms", lambda kw=kw: render_stereo(scene, hmd, head=head, **kw))
        timed(
            f"stereo_{name}_readback_ms", lambda kw=kw: render_stereo(scene, hmd, head=head, **kw).to_uint8(srgb=False)
        )
    f = frames["fragment"]
    eyes = {e: (f.eye(e).color, f.eye(e).alpha, f.regions[e]) for e in ("left", "right")}
    buffers = (np.empty((H, W, 3), np.float32), np.empty((H, W), np.float32))
    # the pass as render_stereo runs it: which squares of the eye images are plain background
    # (from the rasterizer's covered pixels), then the warp of the colour
    timed(
        "pass_fragment_ms",
        lambda: distortion.predistort(
            eyes,
            hmd,
            out=(buffers[0], None),
            alpha=False,
            content={e: distortion.content_blocks(f.eye(e)) for e in ("left", "right")},
        ),
    )
    timed("pass_fragment_full_ms", lambda: distortion.predistort(eyes, hmd, out=(buffers[0], None), alpha=False))
    timed("pass_vertex_ms", lambda: distortion.predistort_mesh(eyes, hmd))

    inside = lens_interior(hmd)
    a, b = (frames[k].to_uint8().astype(np.int16) for k in ("fragment", "vertex"))
    fig["bunny_max_diff_levels"] = int(np.abs(a - b)[inside].max())
    fig["bunny_pixels_over_1_level"] = int((np.abs(a - b).max(-1) > 1)[inside].sum())
    fine = durer.Framebuffer(*distortion.predistort_mesh(eyes, hmd, n=160)).to_uint8().astype(np.int16)
    fig["bunny_mesh160_max_diff_levels"] = int(np.abs(a - fine)[inside].max())
    fig["bunny_mesh160_pixels_over_1_level"] = int((np.abs(a - fine).max(-1) > 1)[inside].sum())
    smooth = smooth_eyes(f)
    sa = durer.Framebuffer(*distortion.predistort(smooth, hmd)).to_uint8().astype(np.int16)
    sb = durer.Framebuffer(*distortion.predistort_mesh(smooth, hmd)).to_uint8().astype(np.int16)
    fig["smooth_max_diff_levels"] = int(np.abs(sa - sb)[inside].max())
    for name, fr in frames.items():
        durer.save_image(fr, out / f"stereo_{name}.png")
    fig["eye_buffer"] = {e: list(f.regions[e]) for e in ("left", "right")}

    print(f"{'what':44s} {'median':>9s}")
    rows = [
        ("mono BUNNY 1920x1080 (+ readback)", "mono_ms"),
        ("stereo, no distortion (+ readback)", "stereo_plain_readback_ms"),
        ("stereo, per-fragment distortion + CA (+ readback)", "stereo_fragment_readback_ms"),
        ("stereo, per-vertex distortion + CA (+ readback)", "stereo_vertex_readback_ms"),
        ("per-fragment distortion pass alone", "pass_fragment_ms"),
        ("  the same, every lens pixel sampled", "pass_fragment_full_ms"),
        ("per-vertex distortion pass alone (3 draws)", "pass_vertex_ms"),
    ]
    for label, key in rows:
        print(f"{label:44s} {fig[key]:7.1f} ms")
    r0, r1 = f.regions["left"], f.regions["right"]
    print(
        f"eye buffers {r0[2] - r0[0]}x{r0[3] - r0[1]} (left), {r1[2] - r1[0]}x{r1[3] - r1[1]} (right) "
        f"for 960x1080 half-screens"
    )
    print(
        f"corrected stereo frame / mono frame (median of {args.frames} pairs taken in turn: "
        f"{fig['stereo_fragment_paired_ms']:.1f} / {fig['mono_ms']:.1f} ms): "
        f"{fig['ratio_fragment_to_mono']:.2f}x (goal < 2); "
        f"per-fragment pass {fig['pass_fragment_ms']:.1f} ms (goal < 8)"
    )
    print(
        f"per-fragment vs per-vertex, inside the lenses (2 px margin): bunny max "
        f"{fig['bunny_max_diff_levels']} levels ({fig['bunny_pixels_over_1_level']} pixels over 1), "
        f"smooth image max {fig['smooth_max_diff_levels']} levels; bunny with a 160 x 160 mesh max "
        f"{fig['bunny_mesh160_max_diff_levels']} levels ({fig['bunny_mesh160_pixels_over_1_level']} pixels over 1)"
    )
    if args.process:
        fig["process"] = pt = process_times()
        if "error" in pt:
            print(f"durer processes: {pt['error']}")
        else:
            print(
                f"durer render bunny.obj, cold cache: {pt['render_cold_s']:.1f} s; then durer stereo bunny.obj: "
                f"{pt['stereo_after_render_s']:.1f} s (its own kernels compiled); warm: {pt['stereo_warm_s']:.2f} s"
            )
    (out / "stereo.json").write_text(json.dumps(fig, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

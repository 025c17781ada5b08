"""The ray-tracing peers alone: Embree on BUNNY-RT, POV-Ray on WHITTED (../shared/bench/SCENES.md).

    python bench/raytrace_peers.py [--threads 1,2] [--repeats 10] [--pov-runs 5] [--out bench/out]

Embree (embreex): BVH build time, primary rays of every pixel at 1920x1080, then one occlusion
ray per hit towards the directional light; million rays per second. POV-Ray: trace time (as
POV-Ray prints it) and whole-process time of WHITTED at 1 sample per pixel and with adaptive
anti-aliasing; its images are saved under --out. Each Embree thread count runs in a fresh
process.
Figures go to <out>/raytrace_peers.json too.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from bench import peers, scenes  # noqa: E402


def embree_rows(threads, repeats) -> list[dict]:
    return [peers.run_peer_process("embree", threads=t, frames=repeats) for t in threads]


def povray_rows(threads, runs, out_dir) -> list[dict]:
    return [peers.time_povray(threads=t, runs=runs, out_dir=out_dir) for t in threads]


def print_embree(rows) -> None:
    print(f"\nEmbree (embreex), BUNNY-RT {scenes.RASTER_SIZE[0]}x{scenes.RASTER_SIZE[1]}")
    print(
        f"{'thr':>3} {'BVH build':>10} {'upload':>9} {'primary':>10} {'Mrays/s':>8} "
        f"{'shadow':>9} {'prim+shadow Mrays/s':>20}"
    )
    for r in rows:
        if "error" in r:
            print(f"    {r['error']}")
            continue
        print(
            f"{r['threads']:>3} {r['build_ms']:7.1f} ms {r['upload_ms']:6.1f} ms "
            f"{r['primary']['median_ms']:7.1f} ms {r['mrays_primary']:8.1f} "
            f"{r['shadow']['median_ms']:6.1f} ms {r['mrays_primary_shadow']:20.1f}"
        )
    ok = [r for r in rows if "error" not in r]
    if ok:
        print(
            f"    {ok[0]['n_primary']} primary rays, {ok[0]['n_shadow']} shadow rays (one per hit,"
            f" {100 * ok[0]['hit_fraction']:.1f} % of pixels); prim+shadow = all rays / both casts"
        )


def print_povray(rows) -> None:
    w, h = scenes.WHITTED.camera.width, scenes.WHITTED.camera.height
    print(f"\nPOV-Ray, WHITTED {w}x{h} (medians)")
    print(f"{'thr':>3} {'1 spp trace':>12} {'1 spp process':>14} {'AA trace':>10} {'AA process':>11}")
    for r in rows:
        if "error" in r:
            print(f"    {r['error']}")
            continue
        a, b = r["1spp"], r["aa"]
        print(
            f"{r['threads']:>3} {a['trace_s']:10.3f} s {a['total_s']:12.3f} s "
            f"{b['trace_s']:8.3f} s {b['total_s']:9.3f} s"
        )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    p.add_argument("--repeats", type=int, default=10, help="timed Embree casts after a warm-up")
    p.add_argument("--pov-runs", type=int, default=5, help="POV-Ray processes per variant")
    p.add_argument("--no-embree", action="store_true")
    p.add_argument("--no-povray", action="store_true")
    p.add_argument("--out", default=str(scenes.REPO_ROOT / "bench" / "out"))
    args = p.parse_args(argv)
    threads = [int(t) for t in args.threads.split(",")]
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    report = {}
    if not args.no_embree:
        report["embree"] = embree_rows(threads, args.repeats)
        print_embree(report["embree"])
    if not args.no_povray:
        report["povray"] = povray_rows(threads, args.pov_runs, out_dir)
        print_povray(report["povray"])
    (out_dir / "raytrace_peers.json").write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())

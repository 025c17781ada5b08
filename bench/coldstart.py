"""First-run time: each kind of first ``durer`` command on a machine with no compiled kernels.

    python bench/coldstart.py [--cases showcase,mesh,...] [--kernels 15] [--warm 3] [--json F]
                              [--python ENV/bin/python] [--installed]

Each case runs as its own process, ``python -m durer ...`` as a user types it, with a new, empty
``NUMBA_CACHE_DIR``; then again ``--warm`` times with the caches it left (the second and later
runs). Two questions, two modes:

- by default, what compiling costs: durer's kernel cache is a new, empty folder too
  (``DURER_KERNEL_CACHE``), so every kernel compiles, as it would with no install-time step;
- with ``--installed``, what a user of a fresh ``pip install .`` sees on a new machine: durer's
  kernels come from the package (compiled by the install, see setup.py); run it with the Python of
  such an environment (``--python``). Printed per case: the cold and the median warm wall
time of the whole process (start, imports, loading, compiling, rendering, writing), and the seconds
numba spent compiling, with the ``--kernels`` kernels that took longest (exclusive time: a kernel's
own compile, without the kernels it calls that compile on the way).

The compile times come from numba's "numba:compile" events, recorded in the child process by
``bench/_compile_log.py`` (set as the process's start-up hook), so the figures are those of the
real command line.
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

ROOT = Path(__file__).resolve().parents[1]
BUNNY = ROOT / "tests" / "data" / "stanford-bunny.obj"
SPOT = ROOT / "tests" / "data" / "spot.obj"
EXAMPLES = ROOT / "examples"

# name -> (arguments of `durer`, what it stands for)
CASES = {
    "showcase": (["render", "-o", "{out}/a.png"], "durer render (the built-in showcase)"),
    "mesh": (["render", str(BUNNY), "-o", "{out}/a.png"], "a bare mesh (the bunny)"),
    "textured": (["render", str(SPOT), "-o", "{out}/a.png"], "a textured OBJ (spot)"),
    "scene": (["render", str(EXAMPLES / "showcase.yaml"), "-o", "{out}/a.png"], "a scene file"),
    "flat": (["render", str(BUNNY), "--shading", "flat", "-o", "{out}/a.png"], "--shading flat"),
    "normals": (["render", str(BUNNY), "--shading", "normals", "-o", "{out}/a.png"], "--shading normals"),
    "wireframe": (["render", str(BUNNY), "--wireframe", "over", "-o", "{out}/a.png"], "--wireframe over"),
    "ssaa": (["render", str(BUNNY), "--ssaa", "2", "-o", "{out}/a.png"], "--ssaa 2"),
    "aovs": (
        ["render", str(BUNNY), "-o", "{out}/a.png", "--depth", "{out}/d.png", "--normals", "{out}/n.png"],
        "with depth and normal outputs",
    ),
    "raytrace": (["render", "--renderer", "raytrace", "-o", "{out}/a.png"], "the ray-traced showcase"),
    "raytrace-mesh": (["render", str(BUNNY), "--renderer", "raytrace", "-o", "{out}/a.png"], "a ray-traced bare mesh"),
}
DEFAULT_CASES = ("showcase", "mesh", "scene", "flat", "normals", "wireframe", "ssaa", "raytrace")


def run(case: str, cache: str, out: str, log: str, python: str, installed: bool) -> float:
    """Wall seconds of one `durer` process for case, with cache as its NUMBA_CACHE_DIR (and,
    unless installed, as durer's kernel cache)."""
    args = [a.format(out=out) for a in CASES[case][0]]
    env = dict(
        os.environ,
        NUMBA_CACHE_DIR=cache,
        DURER_COMPILE_LOG=log,
        PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT / "bench" / "_startup"), os.environ.get("PYTHONPATH")])),
    )
    if installed:
        env.pop("DURER_KERNEL_CACHE", None)
    else:
        env["DURER_KERNEL_CACHE"] = cache
    t0 = time.perf_counter()
    done = subprocess.run([python, "-m", "durer", *args], check=False, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"{case}: durer {' '.join(args)} failed:\n{done.stderr}")
    return wall


def read_log(log: str) -> list[tuple[str, float]]:
    """(kernel, exclusive compile seconds) from a child's compile log, longest first."""
    if not os.path.exists(log):
        return []
    with open(log, encoding="utf-8") as fh:
        rows = [json.loads(line) for line in fh if line.strip()]
    total: dict[str, float] = {}
    for r in rows:
        total[r["kernel"]] = total.get(r["kernel"], 0.0) + r["seconds"]
    return sorted(total.items(), key=lambda kv: -kv[1])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", default=",".join(DEFAULT_CASES), help=f"comma-separated, of: {', '.join(CASES)}")
    p.add_argument("--kernels", type=int, default=12, help="slowest kernels to list per case")
    p.add_argument("--warm", type=int, default=3, help="warm runs per case")
    p.add_argument("--json", help="write the figures here as JSON")
    p.add_argument("--python", default=sys.executable, help="the Python whose durer runs")
    p.add_argument(
        "--installed", action="store_true", help="durer's kernels as the install left them (default: all compiled anew)"
    )
    a = p.parse_args(argv)
    cases = [c for c in a.cases.split(",") if c]
    unknown = [c for c in cases if c not in CASES]
    if unknown:
        p.error(f"unknown case(s): {', '.join(unknown)}")
    results = {}
    print("kernels: " + ("as installed" if a.installed else "all compiled anew") + f", {a.python}")
    print(f"{'case':15s} {'cold s':>8s} {'compile s':>10s} {'kernels':>8s} {'warm s':>8s}   what")
    for case in cases:
        with tempfile.TemporaryDirectory() as tmp:
            cache, out = os.path.join(tmp, "cache"), os.path.join(tmp, "out")
            os.makedirs(out)
            log = os.path.join(tmp, "compile.jsonl")
            cold = run(case, cache, out, log, a.python, a.installed)
            kernels = read_log(log)
            os.remove(log) if os.path.exists(log) else None
            warm = [run(case, cache, out, log, a.python, a.installed) for _ in range(a.warm)]
            recompiled = read_log(log)
        compile_s = sum(s for _, s in kernels)
        warm_s = statistics.median(warm) if warm else float("nan")
        results[case] = {
            "cold_s": cold,
            "compile_s": compile_s,
            "warm_s": warm_s,
            "kernels": dict(kernels),
            "warm_compiles": dict(recompiled),
        }
        print(
            f"{case:15s} {cold:8.2f} {compile_s:10.2f} {len(kernels):8d} {warm_s:8.2f}   {CASES[case][1]}", flush=True
        )
        for name, s in kernels[: a.kernels]:
            print(f"    {s:7.2f} s  {name}")
        if recompiled:
            print(f"    warm runs still compiled: {', '.join(n for n, _ in recompiled)}")
    if a.json:
        Path(a.json).write_text(json.dumps(results, indent=1), encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())

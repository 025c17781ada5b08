"""Mesh loading benchmark: durer against trimesh on the Stanford bunny (OBJ) and Igea (PLY).

    PYTHONPATH=src python bench/io.py [--repeat 15]

Each model is loaded once to warm up, then ``repeat`` times by each library, alternating, in
this one process; the script prints the median of each and their ratio, and the vertex and
face counts each library returned. trimesh loads with ``process=False`` (no merging or
cleaning). It reads igea.ply's vertices but not its triangle strips, so it returns a point
cloud there while durer also decodes the 268,686 strip triangles: that row compares unequal
work, and says so.

Models come from ../shared/models beside the checkout, else from tests/data.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SEARCH = [ROOT.parent / "shared" / "models", ROOT / "tests" / "data"]
MODELS = ["stanford-bunny.obj", "igea.ply"]


def find(name: str) -> Path | None:
    for folder in SEARCH:
        if (folder / name).is_file():
            return folder / name
    return None


def counts(mesh) -> str:
    v = getattr(mesh, "vertices", None)
    f = getattr(mesh, "faces", None)
    return f"{0 if v is None else len(v):,} v / {0 if f is None else len(f):,} f"


def bench(path: Path, repeat: int) -> dict:
    import trimesh

    from durer.io import load

    loaders = {"durer": lambda: load(path), "trimesh": lambda: trimesh.load(str(path), process=False)}
    times = {k: [] for k in loaders}
    result = {k: fn() for k, fn in loaders.items()}  # warm-up (and the meshes, for counts)
    for _ in range(repeat):
        for k, fn in loaders.items():  # alternate, so that load on the box hits both alike
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: (statistics.median(t), result[k]) for k, t in times.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=15, help="timed loads per library")
    args = ap.parse_args(argv)
    print(f"{'model':20} {'durer':>10} {'trimesh':>10} {'ratio':>7}   counts (durer | trimesh)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, path in _paths(Path(tmp)):
            if path is None:
                print(f"{name:20} not found in {', '.join(map(str, SEARCH))}")
                continue
            _row(name, bench(path, args.repeat))
    print("ratio = trimesh time / durer time (above 1: durer is faster)")
    return 0


def _paths(tmp: Path):
    """The models, then igea's triangles as a plain binary face-list PLY, which trimesh decodes
    too (it cannot read igea's tristrips), so that both libraries parse the same triangles."""
    for name in MODELS:
        yield name, find(name)
    igea = find("igea.ply")
    if igea is not None:
        from durer.io import load, save

        faces = tmp / "igea-faces.ply"
        save(load(igea), faces)
        yield "igea as face list", faces


def _row(name, r):
    (td, md), (tt, mt) = r["durer"], r["trimesh"]
    note = "" if getattr(mt, "faces", None) is not None else "  (trimesh: no faces)"
    print(f"{name:20} {td * 1e3:8.1f}ms {tt * 1e3:8.1f}ms {tt / td:6.2f}x   {counts(md)} | {counts(mt)}{note}")


if __name__ == "__main__":
    sys.exit(main())

"""Flatten benchmark: 10,000 placements of one 80-face icosphere in a 100 x 100 grid.

    PYTHONPATH=src python bench/flatten.py [--n 100] [--repeat 7]

Each placement is a Transform (translation, a rotation, a scale) holding a Shape that shares the
one mesh. Prints the median time of flatten with the camera seeing the whole grid, with the
camera seeing about a quarter of it (frustum culling), with no culling, and for comparison
RenderScene.from_instances of the same placements, one instance at a time.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from durer.geometry.primitives import icosphere
from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.node import Shape, Transform
from durer.scene.render_scene import Instance, RenderScene

WIDTH, HEIGHT = 1280, 720


def grid_scene(n: int) -> Scene:
    """n x n spheres of radius 0.4, one metre apart on the plane y = 0."""
    mesh = icosphere(0.4, 1)  # 42 vertices, 80 faces
    scene = Scene()
    rng = np.random.default_rng(0)
    for i in range(n):
        for j in range(n):
            t = Transform(translation=(i - n / 2, 0.0, j - n / 2), scale=rng.uniform(0.7, 1.2))
            t.set_euler(rng.uniform(-np.pi, np.pi, 3))
            t.add(Shape(mesh))
            scene.add(t)
    return scene


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=100, help="grid side (default 100: 10,000 shapes)")
    p.add_argument("--repeat", type=int, default=7)
    a = p.parse_args(argv)
    t0 = time.perf_counter()
    scene = grid_scene(a.n)
    print(f"built {a.n * a.n} shapes in {time.perf_counter() - t0:.3f} s")
    whole = Camera.look_at((0.0, 1.2 * a.n, 0.9 * a.n), (0.0, 0.0, 0.0), fov_y_deg=60.0, near=1.0, far=4.0 * a.n)
    part = Camera.look_at(
        (-a.n / 4, 0.15 * a.n, -a.n / 4 + 0.3 * a.n), (-a.n / 4, 0.0, -a.n / 4), fov_y_deg=60.0, near=0.5, far=4.0 * a.n
    )
    rows = [
        ("flatten, all in view", lambda: flatten(scene, whole, WIDTH, HEIGHT)),
        ("flatten, culled view", lambda: flatten(scene, part, WIDTH, HEIGHT)),
        ("flatten, no culling", lambda: flatten(scene, whole, WIDTH, HEIGHT, cull=False)),
    ]
    for label, fn in rows:
        rs = fn()
        print(
            f"{label:24s} median {median_time(fn, a.repeat) * 1e3:8.1f} ms  "
            f"({len(rs.object_names)} shapes, {rs.n_faces} faces)"
        )
    instances = [Instance(s.geometry, None, s.world_matrix()) for s in scene.traverse() if isinstance(s, Shape)]
    ms = median_time(lambda: RenderScene.from_instances(instances), max(1, a.repeat // 3)) * 1e3
    print(f"{'from_instances':24s} median {ms:8.1f} ms  (one instance at a time)")


if __name__ == "__main__":
    main()

"""The bunny's coverage mask against an independent ray caster (trimesh's)."""

import math
from pathlib import Path

import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")

from durer.io import load  # noqa: E402
from durer.render.raster import render_raster  # noqa: E402
from durer.scene.camera import frame_bounds  # noqa: E402
from durer.scene.render_scene import RenderScene  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"


def primary_rays(camera, width, height):
    """Rays through pixel centres, from the textbook pinhole formula (not durer's matrices)."""
    j, i = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    t = math.tan(math.radians(camera.fov_y_deg) / 2)
    x = (2 * j / width - 1) * t * width / height
    y = (1 - 2 * i / height) * t
    d_view = np.stack([x, y, -np.ones_like(x)], axis=-1).reshape(-1, 3)
    rot = camera.world_from_view[:3, :3]
    d = d_view @ rot.T
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(camera.eye, d.shape).copy(), d


def test_bunny_silhouette_matches_trimesh_ray_casting():
    mesh = load(DATA / "stanford-bunny.obj")
    camera = frame_bounds(mesh.bounds)
    w, h = 240, 135
    fb = render_raster(RenderScene.from_instances([mesh]), camera, width=w, height=h, cull="none")
    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    origins, dirs = primary_rays(camera, w, h)
    hit = trimesh.ray.ray_triangle.RayMeshIntersector(tm).intersects_any(origins, dirs).reshape(h, w)
    mask = fb.mask
    iou = (mask & hit).sum() / (mask | hit).sum()
    assert hit.mean() > 0.05  # the camera sees the bunny at all
    assert iou >= 0.995, f"IoU {iou:.4f}"

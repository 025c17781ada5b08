"""The built-in showcase scene that ``durer render`` draws when given no input.

A scene file shipped with durer (``SHOWCASE_FILE``, copied to examples/showcase.yaml): a
checkered floor (a mipmapped texture), a glossy sphere, a brick-textured box, a Blinn-Phong
torus, a Gouraud-shaded cone and a glass-like translucent cylinder, lit by an ambient, a
directional, a point and a spot light. Its two textures are the images :func:`checker_texture`
and :func:`brick_texture` make.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

__all__ = ["showcase", "showcase_scene", "SHOWCASE_FILE", "checker_texture", "brick_texture"]


def checker_texture(size: int = 256, squares: int = 8, light=230, dark=60) -> np.ndarray:
    """(size, size, 3) uint8 sRGB checkerboard of squares x squares."""
    i = np.arange(size) * squares // size
    board = (i[:, None] + i[None, :]) % 2 == 0
    img = np.where(board, light, dark).astype(np.uint8)
    return np.repeat(img[:, :, None], 3, axis=2)


def brick_texture(size: int = 256, rows: int = 8, cols: int = 4) -> np.ndarray:
    """(size, size, 3) uint8 sRGB brick wall: staggered bricks, light mortar lines."""
    y, x = np.mgrid[0:size, 0:size]
    bh, bw = size // rows, size // cols
    row = y // bh
    shift = np.where(row % 2 == 1, bw // 2, 0)
    mortar = ((y % bh) < 3) | (((x + shift) % bw) < 3)
    rng = np.random.default_rng(7)
    tint = rng.uniform(0.8, 1.1, size=(rows + 1, cols + 2))
    brick_id = (x + shift) // bw
    t = tint[row, brick_id]
    img = np.empty((size, size, 3), np.float64)
    img[..., 0], img[..., 1], img[..., 2] = 168 * t, 74 * t, 52 * t
    img[mortar] = (205, 200, 190)
    return np.clip(img, 0, 255).astype(np.uint8)


#: The showcase as a scene file (its textures beside it, in textures/): examples/showcase.yaml
#: is a copy of it.
SHOWCASE_FILE = Path(__file__).resolve().parents[1] / "data" / "showcase.yaml"


def showcase_scene() -> Scene:
    """The showcase as a scene graph, with its camera and render settings (size, background)."""
    from durer.scene.build import load_scene

    return load_scene(SHOWCASE_FILE)


def showcase(width: int = 800, height: int = 600):
    """The showcase as (RenderScene, Camera), flattened for its camera at ``width`` x ``height``."""
    scene = showcase_scene()
    camera = scene.camera()
    return flatten(scene, camera, width, height), camera


def cyclic_overlap():
    """Three long triangles that overlap cyclically, each over the next at one crossing.

    No back-to-front order of the three faces is right everywhere, so the painter's algorithm
    draws one crossing wrongly while the z-buffer, which decides per pixel, does not.
    Returns (RenderScene, Camera looking down -Z at them).
    """
    from durer.geometry.mesh import TriangleMesh

    colours = ((0.9, 0.2, 0.15), (0.15, 0.7, 0.25), (0.2, 0.35, 0.9))
    objects = []
    for i, colour in enumerate(colours):
        a = 2.0 * math.pi * i / 3.0
        d = np.array([math.cos(a), math.sin(a)])  # the triangle's long axis
        n = np.array([-d[1], d[0]])
        c = 0.45 * n  # the three axes pass 0.45 from the centre, so they cross pairwise
        base, tip = c - 1.6 * d, c + 1.6 * d
        corners = [(*(base + 0.3 * n), -0.8), (*(base - 0.3 * n), -0.8), (*tip, 0.8)]  # rising to the tip
        mesh = TriangleMesh(np.array(corners), [[0, 1, 2]], name=f"triangle{i}")
        objects.append(Instance(mesh, Material(color=colour, shading="unlit"), name=mesh.name))
    scene = RenderScene.from_instances(objects)
    camera = Camera.look_at((0.0, 0.0, 5.0), (0.0, 0.0, 0.0), fov_y_deg=45.0, near=0.1, far=20.0)
    return scene, camera

"""The built-in showcase scene that ``durer render`` draws when given no input.

Made of primitives only, so it needs no files: a checkered floor (a mipmapped texture), a glossy
sphere, a brick-textured box, a Blinn-Phong torus, a Gouraud-shaded cone and a glass-like
translucent cylinder, lit by an ambient, a directional, a point and a spot light.
"""

from __future__ import annotations

import math

import numpy as np

from durer.geometry import primitives as prim
from durer.math.transform import rotate_x, rotate_y, translate
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

__all__ = ["showcase", "checker_texture", "brick_texture"]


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


def showcase(width_hint: float = 4 / 3):
    """The showcase as (RenderScene, Camera)."""
    floor = Material(color=(1.0, 1.0, 1.0), ka=0.35, kd=0.75, ks=0.08, shininess=16,
                     texture=checker_texture(), filter="trilinear", name="floor")
    glossy = Material(color=(0.75, 0.06, 0.05), ka=0.2, kd=0.75, ks=0.6, shininess=80, name="glossy red")
    bricks = Material(color=(1.0, 1.0, 1.0), ka=0.3, kd=0.8, ks=0.05, shininess=8,
                      texture=brick_texture(), name="bricks")
    gold = Material(color=(0.85, 0.6, 0.15), ka=0.2, kd=0.6, ks=0.7, shininess=48, specular="blinn",
                    specular_color=(1.0, 0.85, 0.5), name="gold")
    blue = Material(color=(0.12, 0.3, 0.8), ka=0.2, kd=0.8, ks=0.4, shininess=24, shading="gouraud",
                    name="blue")
    glass = Material(color=(0.55, 0.85, 0.75), ka=0.2, kd=0.5, ks=0.8, shininess=96, opacity=0.45,
                     name="glass")

    tiles = prim.plane_grid(16.0, 16.0, 1, 1)
    tiles = _scaled_uvs(tiles, 4.0)
    objects = [
        Instance(tiles, floor, name="floor"),
        Instance(prim.uv_sphere(0.85, 64, 32), glossy, translate((-1.75, 0.85, 0.2)), name="sphere"),
        Instance(prim.box((1.3, 1.3, 1.3)), bricks, translate((0.15, 0.65, -1.6)) @ rotate_y(math.radians(28)),
                 name="box"),
        Instance(prim.torus(0.62, 0.22, 64, 24), gold,
                 translate((1.75, 0.84, 0.1)) @ rotate_y(math.radians(-35)) @ rotate_x(math.radians(90)),
                 name="torus"),
        Instance(prim.cone(0.5, 1.2, 48), blue, translate((0.25, 0.0, 1.5)), name="cone"),
        Instance(prim.cylinder(0.35, 1.6, 48), glass, translate((-0.55, 0.8, 2.2)), name="glass"),
    ]
    lights = [
        AmbientLight(intensity=0.35, name="ambient"),
        DirectionalLight(direction=(-0.5, -1.0, -0.6), color=(1.0, 0.95, 0.85), intensity=0.8, name="sun"),
        PointLight(position=(3.5, 3.0, 3.5), color=(0.55, 0.65, 1.0), intensity=1.2,
                   attenuation=(1.0, 0.05, 0.02), name="fill"),
        SpotLight(position=(-1.75, 4.5, 0.2), direction=(0.0, -1.0, 0.0), cutoff_deg=25, exponent=6,
                  intensity=0.6, name="spot"),
    ]
    scene = RenderScene.from_instances(objects, lights)
    camera = Camera.look_at((0.4, 3.4, 7.6), (0.0, 0.55, 0.0), fov_y_deg=38.0, near=0.1, far=60.0)
    return scene, camera


def _scaled_uvs(mesh, k):
    """The same mesh with its texture coordinates multiplied by k (a texture repeated k times)."""
    from durer.geometry.mesh import TriangleMesh

    return TriangleMesh(mesh.vertices, mesh.faces, normals=mesh.normals, uvs=mesh.uvs * k, name=mesh.name)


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

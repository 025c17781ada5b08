"""A car driven along a path, carrying a mirror modelled in the car's own frame.

    python examples/car_mirror.py [-o car_mirror.gif] [--frames 48] [--fps 8] [--size 320x240]

The car drives forward, turns left, drives forward again and turns left once more. Its mirror is
a child of the car's Transform, placed in the car's frame (X forward, Y up, Z to the right), so
it follows every move of the car without being told. Each frame the mirror's world position is
asked of the scene graph (the world matrix of the node "root/car/mirror"), a red marker sphere is
put there, and a small dot is left behind: the trail of the mirror through the world.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from durer.geometry.primitives import box, cylinder, icosphere
from durer.scene.graph import Scene
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.node import CameraNode, Group, LightNode, MaterialNode, Shape, Transform

SPEED = 4.0  # metres per second along the path
START = np.array([-7.0, 0.0, 5.0])  # where the car starts, heading along +X
#: The path: ("straight", length) or ("turn", radius) for a quarter turn to the left.
SEGMENTS = (("straight", 8.0), ("turn", 4.0), ("straight", 6.0), ("turn", 4.0))
MIRROR_LOCAL = np.array([0.7, 1.35, -1.1])  # on the car's left side (its -Z), in the car's frame


def _forward(heading):
    return np.array([math.cos(heading), 0.0, -math.sin(heading)])  # R_y(heading) @ +X


def car_pose(s: float):
    """(position (3,), heading in radians) of the car after ``s`` metres (held at the end)."""
    p, heading = START.astype(np.float64), 0.0
    for kind, size in SEGMENTS:
        length = size if kind == "straight" else 0.5 * math.pi * size
        u = min(max(s, 0.0), length)
        if kind == "straight":
            p = p + u * _forward(heading)
        else:  # a left turn about the point `size` metres to the car's left
            left = np.array([-math.sin(heading), 0.0, -math.cos(heading)])
            centre = p + size * left
            heading += u / size
            p = centre - size * np.array([-math.sin(heading), 0.0, -math.cos(heading)])
        s -= length
        if s <= 0:
            break
    return p, heading


def path_length() -> float:
    return sum(v if k == "straight" else 0.5 * math.pi * v for k, v in SEGMENTS)


def _car() -> Transform:
    paint = Material(color=(0.1, 0.3, 0.8), ks=0.5, shininess=60, name="paint")
    rubber = Material(color=(0.05, 0.05, 0.05), ks=0.1, name="rubber")
    glass = Material(color=(0.8, 0.9, 1.0), ks=0.9, shininess=120, name="mirror glass")
    car = Transform(name="car")
    car.add(MaterialNode(paint))  # inherited by the body and the cabin after it
    car.add(Shape(box((4.0, 0.9, 2.0), center=(0.0, 0.85, 0.0)), name="body"))
    car.add(Shape(box((2.0, 0.8, 1.8), center=(-0.4, 1.7, 0.0)), name="cabin"))
    wheel = cylinder(0.4, 0.3, 24)  # one mesh, four placements: instancing
    for x in (-1.3, 1.3):
        for z in (-1.0, 1.0):
            car.add(
                Transform(
                    translation=(x, 0.4, z), euler=(90.0, 0.0, 0.0), degrees=True, children=[Shape(wheel, rubber)]
                )
            )
    mirror = car.add(Transform(name="mirror", translation=MIRROR_LOCAL))
    mirror.add(Shape(box((0.12, 0.3, 0.4)), glass, name="mirror glass"))
    return car


def build_scene() -> Scene:
    """The scene at rest: ground, car (driven by its on_update), marker, trail, camera, lights."""
    scene = Scene(name="car and mirror")
    ground = Material(color=(0.6, 0.65, 0.55), checker_scale=0.5, checker_color=(0.45, 0.5, 0.4), ks=0.0, name="ground")
    scene.add(Shape("plane", ground, extent=20.0, name="ground"))
    car = scene.add(_car())

    def drive(node, t, dt):
        p, heading = car_pose(SPEED * t)
        node.translation = p
        node.set_axis_angle((0.0, 1.0, 0.0), heading)

    car.on_update = drive
    red = Material(color=(0.9, 0.1, 0.1), ka=0.4, name="marker")
    marker = scene.add(Transform(name="marker", children=[Shape(icosphere(0.3, 2), red)]))
    trail = scene.add(Group(name="trail"))
    dot = icosphere(0.12, 1)
    marker.trail = []  # the mirror's world positions, one per frame

    def follow_mirror(node, t, dt):  # after every update: the car has moved this frame
        p = scene.world_position("root/car/mirror")
        node.translation = p
        node.trail.append((t, p))
        trail.add(Transform(translation=p, children=[Shape(dot, red)]))

    marker.on_late_update = follow_mirror
    rig = scene.add(Transform(name="camera rig", translation=(-1.0, 21.0, 8.0)))
    rig.look_at((-1.0, 0.0, -2.0))
    rig.add(CameraNode(name="camera", fov_y_deg=50.0, near=0.5, far=100.0))
    scene.add(LightNode(AmbientLight(intensity=0.5, name="sky")))
    sun = scene.add(Transform(euler=(-60.0, 30.0, 0.0), degrees=True))
    sun.add(LightNode(DirectionalLight(direction=(0.0, 0.0, -1.0), intensity=0.9, name="sun")))
    return scene


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default="car_mirror.gif")
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--fps", type=float, default=8.0)
    p.add_argument("--size", default="320x240")
    a = p.parse_args(argv)
    from durer.render_animation import animate

    w, h = (int(v) for v in a.size.lower().split("x"))
    scene = build_scene()
    result = animate(scene, a.frames, a.fps, a.output, w, h)
    t, pos = scene.find("marker").trail[-1]
    print(
        f"wrote {result.output}: {result.rendered} frames rendered; mirror at t = {t:.2f} s: "
        f"{np.round(pos, 3).tolist()}"
    )


if __name__ == "__main__":
    main()

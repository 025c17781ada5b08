"""A toon (cel) shader written as a numpy fragment shader: three flat tones and dark outlines.

    python examples/toon.py [MESH] [-o toon.png]

The function receives every visible fragment's interpolated varyings at once (world-space
position and normal, uv, colours, the direction towards the eye) and returns their colours.
"""

import argparse

import numpy as np

import durer

LIGHT = np.array([-1.0, 1.0, 1.0]) / np.sqrt(3.0)  # towards the light


def toon(f):
    ndotl = np.clip(f.normal @ LIGHT, 0.0, 1.0)
    tone = np.floor(ndotl * 3.0 + 0.5) / 3.0  # quantise the diffuse term into bands
    rgb = f.base_color * (0.25 + 0.75 * tone)[:, None]
    rim = np.abs(np.einsum("ij,ij->i", f.normal, f.view_dir)) < 0.25  # grazing: an outline
    rgb[rim] = 0.02
    return rgb


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("mesh", nargs="?", help="mesh file (default: a torus)")
    p.add_argument("-o", "--output", default="toon.png")
    a = p.parse_args()
    if a.mesh:
        what = durer.load(a.mesh)
    else:
        from durer.geometry.primitives import torus

        what = torus(1.0, 0.4, 96, 48).transformed(durer.rotate_x(0.9))
    material = durer.Material(color=(0.95, 0.55, 0.2))
    fb = durer.render(
        what, material=material, width=640, height=480, fragment_shader=toon, ssaa=2, background=(0.9, 0.9, 0.85)
    )
    durer.save_image(fb, a.output)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()

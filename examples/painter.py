"""Where the painter's algorithm fails: three cyclically overlapping triangles.

    python examples/painter.py [-o painter.png]

Left: faces sorted by depth and drawn back to front (no depth test); right: the z-buffer.
No order of the three faces draws every crossing right; the z-buffer decides per pixel.
"""

import argparse

import numpy as np

import durer
from durer.scene.showcase import cyclic_overlap


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", default="painter.png")
    a = p.parse_args()
    scene, camera = cyclic_overlap()
    common = dict(width=400, height=400, cull="none", background=(0.95, 0.95, 0.95), ssaa=2)
    painter = durer.render_raster(scene, camera, hidden_surface="painter", **common)
    zbuffer = durer.render_raster(scene, camera, **common)
    wrong = np.any(np.abs(painter.color - zbuffer.color) > 1e-3, axis=2).mean() * 100
    both = durer.Framebuffer(
        np.concatenate([painter.color, zbuffer.color], axis=1),
        np.concatenate([painter.alpha, zbuffer.alpha], axis=1),
        None,
    )
    durer.save_image(both, a.output)
    print(f"wrote {a.output}: the painter's algorithm differs from the z-buffer on {wrong:.1f} % of pixels")


if __name__ == "__main__":
    main()

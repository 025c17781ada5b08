"""How many files of a collection load and render lit: VRML, OFF, OBJ, glTF or YAML scenes.

    python bench/conformance.py FOLDER [FOLDER ...] [--size 160x120] [--renderer raster]
        [--images OUT] [--verbose]

Every scene or mesh file under the folders is rendered at a small size and sorted into:
lit (some covered pixel is not black), black (covered, every pixel black), empty (nothing
covered: the scene lies out of view), refused (a durer error: the message is printed) and
crashed (any other exception: a bug). Warnings are counted by file. ``--images`` writes each
render as a PNG, to look at.
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import time
import warnings

import numpy as np

import durer
from durer.errors import DurerError

SUFFIXES = (".wrl", ".wrz", ".off", ".obj", ".stl", ".ply", ".gltf", ".glb", ".yaml", ".yml")


def classify(path, width, height, renderer):
    """(verdict, detail, framebuffer or None, warnings) of one file."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            fb = durer.render(path, width=width, height=height, renderer=renderer)
        except DurerError as e:
            return "refused", str(e).splitlines()[0], None, caught
        except Exception as e:  # noqa: BLE001 - a crash is a bug: report its type
            return "crashed", f"{type(e).__name__}: {e}", None, caught
    covered = np.isfinite(fb.depth) | (fb.alpha > 0)
    if not covered.any():
        return "empty", "nothing in view", fb, caught
    lum = fb.color[..., :3][covered].max(axis=1)
    if float(lum.max()) < 1e-3:
        return "black", f"{int(covered.sum())} covered pixels, all black", fb, caught
    return "lit", f"{int(covered.sum())} covered pixels", fb, caught


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("folders", nargs="+")
    p.add_argument("--size", default="160x120")
    p.add_argument("--renderer", default="raster", choices=("raster", "raytrace"))
    p.add_argument("--images")
    p.add_argument("--verbose", action="store_true")
    a = p.parse_args(argv)
    w, h = (int(x) for x in a.size.split("x"))
    files = sorted(
        os.path.join(root, f)
        for folder in a.folders
        for root, _, names in os.walk(folder)
        for f in names
        if f.lower().endswith(SUFFIXES) or f.lower().endswith(".wrl.gz")
    )
    counts, warned = collections.Counter(), 0
    start = time.perf_counter()
    for path in files:
        verdict, detail, fb, caught = classify(path, w, h, a.renderer)
        counts[verdict] += 1
        warned += bool(caught)
        if a.images and fb is not None:
            os.makedirs(a.images, exist_ok=True)
            name = os.path.relpath(path, os.path.commonpath(a.folders) if len(a.folders) > 1 else a.folders[0])
            durer.save_image(fb, os.path.join(a.images, name.replace(os.sep, "__") + ".png"))
        if a.verbose or verdict != "lit":
            print(f"{verdict:8s} {path}: {detail}")
            if a.verbose:
                for c in caught:
                    print(f"         warning: {str(c.message).splitlines()[0][:200]}")
    total = sum(counts.values())
    print(
        f"\n{total} files in {time.perf_counter() - start:.1f} s ({a.renderer}, {w}x{h}): "
        + ", ".join(f"{k} {counts[k]}" for k in ("lit", "black", "empty", "refused", "crashed"))
        + f"; {warned} with warnings"
    )
    return 0 if counts["crashed"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())

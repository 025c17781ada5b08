"""Files written by other tools, rendered and compared with regression images.

tests/data/conformance/ holds small real files (see tests/data/README.md for where each comes
from). Each renders at 160 x 120 with the rasterizer and is compared with its image in
tests/data/conformance/ref/, an image checked by eye when it was made. After a change that is
meant to alter an image, look at the new renders and regenerate them:

    DURER_REGENERATE=1 python -m pytest tests/io/test_conformance.py

The ray tracer must agree with the rasterizer on what each file covers.
"""

import os
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import durer

DATA = Path(__file__).resolve().parents[1] / "data" / "conformance"
REF = DATA / "ref"
SIZE = dict(width=160, height=120)
VRML = sorted(p.name for p in DATA.glob("*.wrl"))
OTHER = ["icosphere_inward_trimesh.off", "modelnet_style_cube.off", "colored_faces.off", "suzanne_latin1.obj"]


def render(name, renderer="raster"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # what each file does not model is tested elsewhere
        return durer.render(DATA / name, renderer=renderer, **SIZE)


@pytest.mark.parametrize("name", VRML + OTHER)
def test_render_matches_the_checked_image(name):
    got = render(name).to_uint8(True)
    ref = REF / f"{name}.png"
    if os.environ.get("DURER_REGENERATE"):
        REF.mkdir(exist_ok=True)
        Image.fromarray(got).save(ref)
        pytest.skip("regenerated")
    want = np.asarray(Image.open(ref).convert("RGB"))
    diff = np.abs(got.astype(int) - want).max(axis=-1)
    # float rounding may move a silhouette pixel or a shade by a step, nothing more
    assert (diff > 3).mean() < 0.005, f"{name}: {(diff > 3).sum()} pixels differ"
    assert diff.mean() < 0.5


@pytest.mark.parametrize("name", VRML)
def test_both_renderers_cover_the_same_pixels(name):
    a, b = render(name), render(name, "raytrace")
    ca, cb = np.isfinite(a.depth), np.isfinite(b.depth)
    union = (ca | cb).sum()
    assert union == 0 or (ca & cb).sum() / union > 0.95  # edge rules differ on thin slivers


def test_every_file_is_lit():
    # the headline of the VRML conformance work: none of these renders black
    for name in VRML + OTHER:
        fb = render(name)
        covered = np.isfinite(fb.depth) | (fb.alpha > 0)
        assert covered.any() and fb.color[covered].max() > 0.05, name

"""A scene whose shapes all lie outside the view renders its background with a warning; a scene
with nothing to draw is an error that says so."""

import numpy as np
import pytest

import durer
from durer.errors import DurerWarning, RenderError

AWAY = """render: {background: [0.25, 0.5, 0.75]}
camera: cam
nodes:
  - {type: transform, translation: [0, 0, 5], children: [{type: camera, name: cam, near: 0.1, far: 2}]}
  - {type: shape, geometry: sphere}
"""


@pytest.mark.parametrize("renderer", ["raster", "raytrace"])
def test_beyond_the_far_plane_is_nothing_in_view(tmp_path, renderer):
    path = tmp_path / "away.yaml"
    path.write_text(AWAY)  # the sphere lies 4 to 6 in front, the far plane at 2
    with pytest.warns(DurerWarning, match="nothing in view: the scene's 1 shape lies outside"):
        fb = durer.render(path, width=16, height=12, renderer=renderer)
    np.testing.assert_allclose(fb.color, np.broadcast_to([0.25, 0.5, 0.75], (12, 16, 3)))
    assert not np.isfinite(fb.depth).any()
    path.write_text(AWAY.replace("far: 2", "far: 7"))  # the same scene with the sphere in reach
    assert np.isfinite(durer.render(path, width=16, height=12, renderer=renderer).depth).any()


def test_nothing_to_draw_is_an_error(tmp_path):
    path = tmp_path / "none.yaml"
    path.write_text("nodes: [{type: light, kind: ambient}]\n")
    with pytest.raises(RenderError, match="nothing to render: the scene has no faces, lines or points"):
        durer.render(path, width=16, height=12)

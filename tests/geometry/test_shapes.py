"""The meshes that stand for the analytic shapes."""

import numpy as np
import pytest

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.geometry.shapes import tessellate


def test_each_kind_lies_on_its_exact_surface():
    sphere = tessellate("sphere")
    np.testing.assert_allclose(np.linalg.norm(sphere.vertices, axis=1), 1.0, atol=1e-12)
    box = tessellate("box")
    np.testing.assert_allclose(box.bounds, [[-1, -1, -1], [1, 1, 1]])
    assert np.all(np.isclose(np.abs(box.vertices), 1.0).sum(axis=1) == 3)  # corners only
    plane = tessellate("plane", 3.0)
    np.testing.assert_allclose(plane.bounds, [[-3, 0, -3], [3, 0, 3]])
    np.testing.assert_allclose(plane.uvs, plane.vertices[:, [0, 2]] * [1, -1])  # uv = (x, -z)
    np.testing.assert_allclose(plane.face_normals, np.tile([0, 1, 0], (plane.n_faces, 1)))
    assert sphere.is_closed and box.is_closed


def test_one_shared_read_only_mesh_per_kind_and_extent():
    assert tessellate("sphere") is tessellate("sphere", 7.0)  # only a plane has an extent
    assert tessellate("plane", 2) is tessellate("plane", 2.0)
    assert tessellate("plane", 2.0) is not tessellate("plane", 3.0)
    assert not tessellate("box").vertices.flags.writeable
    assert set(SHAPE_KINDS) == {"sphere", "plane", "box"}


def test_unknown_kinds_are_refused():
    with pytest.raises(SceneError, match="unknown analytic shape 'cone'"):
        tessellate("cone")

"""durer.math.bounds against numpy reductions and trimesh's bounds of transformed boxes."""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from durer.math import (
    MathError,
    affine,
    apply_points,
    bounding_box,
    box_center,
    box_corners,
    box_diagonal,
    box_size,
    perspective,
    rotate2d,
    transform_box,
    translate,
    union_boxes,
)

SEED = 31337


def test_bounding_box_center_size_diagonal():
    rng = np.random.default_rng(SEED)
    p = rng.normal(size=(500, 3)) * [1.0, 5.0, 0.1] + [3.0, -2.0, 7.0]
    b = bounding_box(p)
    assert b.shape == (2, 3) and b.dtype == np.float64
    np.testing.assert_array_equal(b, [p.min(axis=0), p.max(axis=0)])
    assert np.all(p >= b[0]) and np.all(p <= b[1])
    np.testing.assert_allclose(box_center(b), (p.min(0) + p.max(0)) / 2)
    np.testing.assert_allclose(box_size(b), np.ptp(p, axis=0))
    assert box_diagonal(b) == pytest.approx(np.linalg.norm(np.ptp(p, axis=0)))
    np.testing.assert_allclose(trimesh.PointCloud(p).bounds, b)
    np.testing.assert_array_equal(bounding_box([1.0, 2.0, 3.0]), [[1, 2, 3], [1, 2, 3]])
    assert box_diagonal([[0.0, 0.0], [3.0, 4.0]]) == 5.0


def test_corners():
    b = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]])
    c = box_corners(b)
    assert c.shape == (8, 3)
    np.testing.assert_array_equal(c[0], b[0])
    np.testing.assert_array_equal(c[-1], b[1])
    assert len({tuple(x) for x in c}) == 8
    np.testing.assert_allclose(np.sort(c, axis=0), np.sort(trimesh.bounds.corners(b), axis=0))
    assert box_corners([[0.0, 0.0], [1.0, 1.0]]).shape == (4, 2)


def test_transform_box_matches_trimesh_and_holds_every_inner_point():
    rng = np.random.default_rng(SEED)
    b = np.array([[-1.0, 0.0, 2.0], [3.0, 1.0, 5.0]])
    for _ in range(10):
        m = affine(Rotation.random(random_state=rng).as_matrix() * rng.uniform(0.2, 3.0), rng.normal(size=3))
        got = transform_box(m, b)
        box = trimesh.creation.box(bounds=b)
        box.apply_transform(m)
        np.testing.assert_allclose(got, box.bounds, atol=1e-12)
        inner = b[0] + rng.uniform(size=(200, 3)) * (b[1] - b[0])
        q = apply_points(m, inner)
        assert np.all(q >= got[0] - 1e-12) and np.all(q <= got[1] + 1e-12)
    np.testing.assert_allclose(transform_box(translate([1.0, 2.0, 3.0]), b), b + [1.0, 2.0, 3.0])


def test_transform_box_projective_and_2d():
    proj = perspective(1.0, 1.0, 1.0, 10.0)
    b = np.array([[-1.0, -1.0, -5.0], [1.0, 1.0, -2.0]])  # entirely in front of the camera
    got = transform_box(proj, b)
    expected = bounding_box(apply_points(proj, box_corners(b)))
    np.testing.assert_allclose(got, expected)
    sq = np.array([[0.0, 0.0], [1.0, 1.0]])
    r = transform_box(rotate2d(np.pi / 4), sq)
    h = np.sqrt(0.5)
    np.testing.assert_allclose(r, [[-h, 0.0], [h, 2 * h]], atol=1e-15)


def test_union():
    a = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    b = np.array([[-1.0, 0.5, 0.2], [0.5, 3.0, 0.4]])
    np.testing.assert_array_equal(union_boxes(a, b), [[-1.0, 0.0, 0.0], [1.0, 3.0, 1.0]])
    np.testing.assert_array_equal(union_boxes(a), a)
    rng = np.random.default_rng(SEED)
    p, q = rng.normal(size=(2, 40, 3))
    np.testing.assert_array_equal(union_boxes(bounding_box(p), bounding_box(q)), bounding_box(np.vstack([p, q])))


def test_bad_boxes_raise():
    with pytest.raises(MathError, match="nonempty"):
        bounding_box(np.zeros((0, 3)))
    with pytest.raises(MathError, match="min > max"):
        box_center([[1.0, 0.0, 0.0], [0.0, 1.0, 1.0]])
    with pytest.raises(MathError):
        box_size(np.zeros((3, 3)))
    with pytest.raises(MathError):
        union_boxes()
    with pytest.raises(MathError, match="dimension"):
        union_boxes(np.zeros((2, 3)), np.zeros((2, 2)))
    with pytest.raises(MathError):
        transform_box(np.eye(4), np.zeros((2, 2)))
    with pytest.raises(MathError):
        transform_box(np.eye(5), np.zeros((2, 4)))

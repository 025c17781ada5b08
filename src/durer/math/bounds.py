"""Axis-aligned bounding boxes, in any dimension (2D and 3D in practice).

A box is a (2, d) float64 array: row 0 the minimum corner, row 1 the maximum corner. A box
with min > max on some axis is never produced: an empty point set raises instead, because a
centre or a diagonal of nothing has no value.
"""

from __future__ import annotations

import itertools

import numpy as np

from durer.math._validate import MathError, as_finite_array
from durer.math.transform import apply_homogeneous

__all__ = [
    "bounding_box",
    "box_center",
    "box_size",
    "box_diagonal",
    "box_corners",
    "transform_box",
    "union_boxes",
]


def _box(box, name: str = "box") -> np.ndarray:
    b = as_finite_array(box, name)
    if b.ndim != 2 or b.shape[0] != 2 or b.shape[1] < 1:
        raise MathError(f"{name} must have shape (2, d): min and max corners, got {b.shape}")
    if np.any(b[0] > b[1]):
        raise MathError(f"{name} has min > max: {b.tolist()}")
    return b


def bounding_box(points) -> np.ndarray:
    """The smallest box holding ``points`` : (n, d) float64 (n >= 1). Returns (2, d) float64."""
    p = as_finite_array(points, "points")
    if p.ndim == 1 and p.size:
        p = p[None, :]  # a single point
    if p.ndim != 2 or p.shape[0] == 0 or p.shape[1] == 0:
        raise MathError(f"points must be a nonempty (n, d) array, got shape {p.shape}")
    return np.stack([p.min(axis=0), p.max(axis=0)])


def box_center(box) -> np.ndarray:
    """(d,) float64 midpoint of a (2, d) box."""
    b = _box(box)
    return 0.5 * (b[0] + b[1])


def box_size(box) -> np.ndarray:
    """(d,) float64 edge lengths (max - min) of a (2, d) box."""
    b = _box(box)
    return b[1] - b[0]


def box_diagonal(box) -> float:
    """Length of the diagonal of a (2, d) box, from its minimum to its maximum corner."""
    return float(np.linalg.norm(box_size(box)))


def box_corners(box) -> np.ndarray:
    """(2^d, d) float64 corners of a (2, d) box; corner i takes the max on axis k where bit
    (d - 1 - k) of i is set, so corner 0 is the minimum and the last is the maximum."""
    b = _box(box)
    d = b.shape[1]
    pick = np.array(list(itertools.product((0, 1), repeat=d)))  # (2^d, d) of 0 / 1
    return b[pick, np.arange(d)]


def transform_box(m, box) -> np.ndarray:
    """Box of the image of a (2, d) box under ``m`` : (d + 1, d + 1): the bounding box of its
    2^d transformed corners (exact for affine maps, which send the box to a parallelepiped;
    a projective m must keep the whole box on one side of w = 0)."""
    b = _box(box)
    d = b.shape[1]
    if d not in (2, 3):
        raise MathError(f"transform_box supports 2D and 3D boxes, got d = {d}")
    return bounding_box(apply_homogeneous(m, box_corners(b), d))


def union_boxes(*boxes) -> np.ndarray:
    """The smallest box holding all the given (2, d) boxes (at least one)."""
    if not boxes:
        raise MathError("union_boxes needs at least one box")
    bs = [_box(b, f"boxes[{i}]") for i, b in enumerate(boxes)]
    if len({b.shape for b in bs}) != 1:
        raise MathError(f"boxes differ in dimension: {[b.shape[1] for b in bs]}")
    stacked = np.stack(bs)
    return np.stack([stacked[:, 0].min(axis=0), stacked[:, 1].max(axis=0)])

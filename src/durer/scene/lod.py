"""Level of detail: a group that draws one of its children, chosen per camera.

Like VRML's LOD and three.js's LOD, the children are versions of one object from the finest
(child 0) to the coarsest. The choice is made by one of two measures of the object's bounding
sphere (``center``, ``radius`` in the LOD's frame, moved into the world):

- ``ranges`` (d_1 < ... < d_n-1, world units): level i where d_i <= distance < d_i+1, the
  distance from the eye to the sphere's centre (VRML's rule).
- ``pixels`` (p_1 > ... > p_n-1): level i where p_i > size >= p_i+1 (level 0 from size >= p_1),
  with size the diameter in pixels of the sphere's image seen centred in view: for a perspective
  camera ``2 f r / sqrt(d^2 - r^2)`` with ``f = (height / 2) / tan(fov_y / 2)`` (the exact
  image of a sphere on the optical axis; infinite when the eye is inside it).

With fewer children than thresholds + 1 the last child stands for the missing levels, as in
VRML. Levels can be made from one mesh by quadric-error decimation (:func:`decimate`, using the
``fast-simplification`` package).
"""

from __future__ import annotations

import bisect
import math

import numpy as np

from durer.errors import SceneError
from durer.geometry.mesh import TriangleMesh
from durer.math.bounds import box_corners
from durer.scene.node import Shape
from durer.scene.tree import Group

__all__ = ["LOD", "decimate", "projected_diameter"]


def _thresholds(name, values, increasing):
    if values is None:
        return None
    v = [float(x) for x in values]
    pairs = zip(v, v[1:])
    if not all(math.isfinite(x) and x >= 0 for x in v) or not all((a < b) if increasing else (a > b) for a, b in pairs):
        order = "increasing" if increasing else "decreasing"
        raise SceneError(f"LOD {name} must be non-negative and strictly {order}, got {values!r}")
    return tuple(v)


def projected_diameter(camera, center, radius: float, height: int) -> float:
    """Diameter in pixels of a sphere's image (centre (3,) world, ``radius``) seen by ``camera``
    in an image ``height`` pixels tall, as if it were centred in view (see the module notes)."""
    if camera.kind == "orthographic":
        return 2.0 * radius * height / (camera.top - camera.bottom)
    if camera.kind == "perspective":
        f = 0.5 * height / math.tan(math.radians(camera.fov_y_deg) / 2.0)
    else:  # an off-axis frustum: focal length in pixels from the near-plane box
        f = height * camera.near / (camera.top - camera.bottom)
    d = float(np.linalg.norm(np.asarray(center, dtype=np.float64) - camera.eye))
    if d <= radius:
        return math.inf
    return 2.0 * f * radius / math.sqrt(d * d - radius * radius)


class LOD(Group):
    """A group showing one child per camera: finest first, chosen by distance or screen size.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | children | iterable of Node | () | the levels, finest first |
    | ranges | increasing floats or None | None | distance thresholds (world units) |
    | pixels | decreasing floats or None | None | screen-size thresholds (pixels of diameter) |
    | center | 3 floats or None | None | bounding-sphere centre, LOD frame; None: level 0's box centre |
    | radius | float or None | None | bounding-sphere radius, LOD frame; None: level 0's farthest point |
    | name | str or None | None | |

    Give ``ranges`` or ``pixels`` (not both); with neither, level 0 is always drawn.
    """

    type_name = "lod"

    def __init__(self, children=(), *, ranges=None, pixels=None, center=None, radius=None, name=None):
        super().__init__(children, name=name)
        if ranges is not None and pixels is not None:
            raise SceneError("give an LOD ranges or pixels, not both")
        self.ranges = _thresholds("ranges", ranges, True)
        self.pixels = _thresholds("pixels", pixels, False)
        self.center = None if center is None else np.array(center, dtype=np.float64)
        if self.center is not None and (self.center.shape != (3,) or not np.all(np.isfinite(self.center))):
            raise SceneError(f"LOD center must be 3 finite numbers, got {center!r}")
        if radius is not None and not (math.isfinite(float(radius)) and float(radius) > 0):
            raise SceneError(f"LOD radius must be a finite number > 0, got {radius!r}")
        self.radius = None if radius is None else float(radius)
        self._sphere = None

    @classmethod
    def from_mesh(
        cls, mesh: TriangleMesh, ratios=(1.0, 0.5, 0.25, 0.1), *, pixels=None, ranges=None, material=None, name=None
    ) -> LOD:
        """Levels decimated from ``mesh`` to each ratio of its faces (1: the mesh itself).

        Without thresholds, ``pixels`` defaults to ``400 sqrt(r)`` for each ratio r after the
        first: a level keeps about as many faces per pixel of screen as the previous.
        """
        ratios = [float(r) for r in ratios]
        if not ratios or any(b >= a for a, b in zip(ratios, ratios[1:])):
            raise SceneError(f"LOD ratios must be strictly decreasing, got {ratios!r}")
        if pixels is None and ranges is None:
            pixels = tuple(400.0 * math.sqrt(r) for r in ratios[1:])
        base = name or mesh.name or "lod"
        levels = [Shape(decimate(mesh, r), material, name=f"{base}_{i}") for i, r in enumerate(ratios)]
        return cls(levels, pixels=pixels, ranges=ranges, name=name)

    def _own_summary(self):
        self._sphere = None  # the levels changed: recompute the sphere on demand
        return super()._own_summary()

    def sphere(self):
        """(centre (3,), radius) of the bounding sphere in the LOD's frame."""
        self.summary()
        key = (None if self.center is None else tuple(self.center), self.radius)
        if self._sphere is None or self._sphere[0] != key:
            pts = _points(self._children[0], np.eye(4)) if self._children else np.zeros((0, 3))
            pts = pts if len(pts) else np.zeros((1, 3))
            c = self.center if self.center is not None else 0.5 * (pts.min(axis=0) + pts.max(axis=0))
            r = self.radius if self.radius is not None else float(np.max(np.linalg.norm(pts - c, axis=1)))
            self._sphere = (key, c, max(r, 1e-12))  # cached until the levels or the overrides change
        return self._sphere[1], self._sphere[2]

    def select(self, world_from_lod, camera, height: int) -> int:
        """Index of the child to draw for ``camera`` and an image ``height`` pixels tall."""
        n = len(self._children)
        if n <= 1 or camera is None or (self.ranges is None and self.pixels is None):
            return 0
        c, r = self.sphere()
        m = np.asarray(world_from_lod, dtype=np.float64)
        wc = m[:3, :3] @ c + m[:3, 3]
        if self.ranges is not None:
            level = bisect.bisect_right(self.ranges, float(np.linalg.norm(wc - camera.eye)))
        else:
            wr = r * float(np.linalg.norm(m[:3, :3], 2))  # the largest stretch of the frame
            size = projected_diameter(camera, wc, wr, height)
            level = sum(1 for p in self.pixels if p > size)
        return min(level, n - 1)

    def params(self) -> dict:
        return {
            "ranges": self.ranges,
            "pixels": self.pixels,
            "center": None if self.center is None else self.center.tolist(),
            "radius": self.radius,
            **super().params(),
        }


def _points(node, m):
    """(k, 3) float64 points of a subtree's geometry in the frame ``m`` maps from."""
    m = m @ node.local_matrix
    if isinstance(node, Shape):
        g = node.geometry
        b = node.local_bounds()
        if b is None:
            return np.zeros((0, 3))
        p = g.vertices if isinstance(g, TriangleMesh) else box_corners(b)
        return p @ m[:3, :3].T + m[:3, 3]
    kids = node.children[:1] if isinstance(node, LOD) else node.children
    parts = [_points(c, m) for c in kids]
    parts = [p for p in parts if len(p)]
    return np.concatenate(parts) if parts else np.zeros((0, 3))


def decimate(mesh: TriangleMesh, ratio: float, *, aggressiveness: float = 7.0) -> TriangleMesh:
    """``mesh`` simplified to about ``ratio`` (0, 1] of its faces by quadric-error edge collapse.

    Works on the welded mesh (so UV seams do not tear); each material group is simplified on
    its own with its border kept, so the groups still meet. The result has derived normals and
    no UVs or vertex colours. ``ratio`` 1 returns ``mesh`` itself.
    """
    ratio = float(ratio)
    if not (0.0 < ratio <= 1.0):
        raise SceneError(f"decimation ratio must be in (0, 1], got {ratio}")
    if not isinstance(mesh, TriangleMesh):
        raise SceneError(f"decimate needs a TriangleMesh, got {type(mesh).__name__}")
    if ratio == 1.0 or mesh.n_faces < 4:
        return mesh
    try:
        import fast_simplification
    except ImportError:
        raise SceneError("decimation needs the fast-simplification package: pip install fast-simplification") from None
    w = mesh.welded
    groups = np.zeros(w.n_faces, np.int32) if w.face_groups is None else w.face_groups
    verts, faces, labels = [], [], []
    base = 0
    for g in np.unique(groups):
        sub = w.faces[groups == g]
        used, local = np.unique(sub, return_inverse=True)
        p, f = fast_simplification.simplify(
            w.vertices[used],
            local.reshape(-1, 3).astype(np.int32),
            target_reduction=1.0 - ratio,
            agg=aggressiveness,
            preserve_border=len(np.unique(groups)) > 1,
        )
        verts.append(p)
        faces.append(np.asarray(f, np.int64) + base)
        labels.append(np.full(len(f), g, np.int32))
        base += len(p)
    return TriangleMesh(
        np.concatenate(verts),
        np.concatenate(faces),
        face_groups=None if w.face_groups is None else np.concatenate(labels),
        group_names=mesh.group_names,
        materials=mesh.materials,
        name=mesh.name,
    )

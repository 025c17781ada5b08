"""Meshes of simple solids, built directly: box, spheres, cylinder, cone, torus, plane grid.

Every builder returns a :class:`TriangleMesh` centred on the origin, faces counter-clockwise
seen from outside, with exact normals and, where a surface unrolls naturally, UVs (u right,
v up).  Where UVs need it a seam column is duplicated; topology welds it back, so the closed
solids still report ``is_closed`` and their genus.  The round solids turn about +Y, angle 0 on
+X, increasing from +X towards -Z (a positive rotation about +Y).
"""

from __future__ import annotations

import numbers

import numpy as np

from durer.errors import DurerError
from durer.geometry.mesh import TriangleMesh

__all__ = ["box", "uv_sphere", "icosphere", "cylinder", "cone", "torus", "plane_grid"]


def check_positive(name, value):
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not np.isfinite(value) or value <= 0:
        raise DurerError(f"{name} must be a positive finite number, got {value!r}")
    return float(value)


def check_count(name, value, least):
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < least:
        raise DurerError(f"{name} must be an integer >= {least}, got {value!r}")
    return int(value)


def _circle(k):
    """(cos, sin) of 2 pi j / k for j = 0..k, exact at quarter turns and equal at j = 0 and k."""
    j = np.arange(k + 1) % k
    t = 2.0 * np.pi * j / k
    c, s = np.cos(t), np.sin(t)
    quarter = (4 * j) % k == 0  # cos and sin of multiples of pi/2 are exactly 0 or +-1
    q = (4 * j[quarter]) // k
    c[quarter] = np.array([1.0, 0.0, -1.0, 0.0])[q]
    s[quarter] = np.array([0.0, 1.0, 0.0, -1.0])[q]
    return c, s


def _grid_faces(rows, cols, start=0):
    """Two triangles per cell of a (rows + 1) x (cols + 1) vertex grid numbered row-major.

    Row r + 1 is counter-clockwise after row r when the columns run to the right, i.e. the quad
    (r, c), (r + 1, c), (r + 1, c + 1), (r, c + 1) is counter-clockwise from the front.
    """
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    v00 = start + r * (cols + 1) + c
    v10, v01 = v00 + cols + 1, v00 + 1
    v11 = v10 + 1
    quads = np.stack([v00, v10, v11, v01], axis=-1).reshape(-1, 4)
    return np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]], axis=1).reshape(-1, 3)


#: Each side of a box: (outward normal, u direction, v direction), with u x v = normal so the
#: corner square is counter-clockwise from outside; the sides' images stand upright (v up, or
#: v towards -Z on the top, as a map seen from above).
_BOX_SIDES = [
    ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
    ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
    ((0, 1, 0), (1, 0, 0), (0, 0, -1)),
    ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
    ((0, 0, 1), (1, 0, 0), (0, 1, 0)),
    ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
]


def box(size=1.0, center=(0.0, 0.0, 0.0)):
    """An axis-aligned box: 24 vertices (4 per side, for flat normals), 12 triangles.

    size : float or (3,) edge lengths along x, y, z.  center : (3,) float64.
    Each side's UVs span [0, 1]^2.
    """
    try:
        s = np.broadcast_to(np.asarray(size, dtype=np.float64), (3,))
        c = np.broadcast_to(np.asarray(center, dtype=np.float64), (3,))
    except (TypeError, ValueError) as e:
        raise DurerError(f"box size and center must be a number or 3 numbers: {e}") from None
    for k in s:
        check_positive("box size", float(k))
    if not np.all(np.isfinite(c)):
        raise DurerError(f"box center must be finite, got {c.tolist()}")
    square = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]], dtype=np.float64)  # (u, v)
    sides = np.array(_BOX_SIDES, dtype=np.float64)  # (6, 3 vectors, 3)
    n, u, v = sides[:, None, 0], sides[:, None, 1], sides[:, None, 2]
    unit = n + square[None, :, :1] * u + square[None, :, 1:] * v  # (6, 4, 3) in [-1, 1]^3
    faces = np.array([[0, 1, 2], [0, 2, 3]]) + 4 * np.arange(6)[:, None, None]
    return TriangleMesh(
        unit.reshape(-1, 3) * (s / 2.0) + c,
        faces.reshape(-1, 3),
        normals=np.repeat(sides[:, 0], 4, axis=0),
        uvs=np.tile((square + 1.0) / 2.0, (6, 1)),
        name="box",
    )


def uv_sphere(radius=1.0, segments=32, rings=16, uvs=False):
    """A latitude-longitude sphere.

    segments : >= 3 meridians; rings : >= 2 bands from pole to pole, so rings - 1 parallels,
    parallel i at polar angle pi i / rings (an even ``rings`` has the equator).
    Without UVs the poles are single vertices and nothing is duplicated:
    2 + segments (rings - 1) vertices, 2 segments (rings - 1) triangles.  With UVs the seam
    meridian is duplicated (u = 0 and u = 1) and each pole has one vertex per segment (u at the
    segment's middle): (segments + 1)(rings - 1) + 2 segments vertices, same triangles.
    """
    r = check_positive("radius", radius)
    seg = check_count("segments", segments, 3)
    rings = check_count("rings", rings, 2)
    cols = seg + 1 if uvs else seg
    c, s = _circle(seg)
    theta = np.pi * np.arange(1, rings) / rings
    sin_t, cos_t = np.sin(theta), np.cos(theta)
    if rings % 2 == 0:
        sin_t[rings // 2 - 1], cos_t[rings // 2 - 1] = 1.0, 0.0  # the equator exactly
    ring = np.stack(
        np.broadcast_arrays(sin_t[:, None] * c[None, :cols], cos_t[:, None], -sin_t[:, None] * s[None, :cols]), axis=-1
    ).reshape(-1, 3)
    n_poles = seg if uvs else 1
    unit = np.concatenate([np.tile([0.0, 1.0, 0.0], (n_poles, 1)), ring, np.tile([0.0, -1.0, 0.0], (n_poles, 1))])
    first, last = n_poles, n_poles + (rings - 2) * cols  # first vertex of the top / bottom ring
    j = np.arange(seg)
    jn = j + 1 if uvs else (j + 1) % seg
    top_pole = j if uvs else np.zeros(seg, int)
    bottom_pole = last + cols + (j if uvs else np.zeros(seg, int))
    faces = [np.stack([top_pole, first + j, first + jn], axis=1)]
    for i in range(rings - 2):  # quads between parallel i and i + 1
        a, b = first + i * cols, first + (i + 1) * cols
        faces.append(np.stack([a + j, b + j, b + jn], axis=1))
        faces.append(np.stack([a + j, b + jn, a + jn], axis=1))
    faces.append(np.stack([last + j, bottom_pole, last + jn], axis=1))
    faces = np.concatenate(faces)
    uv = None
    if uvs:
        u = np.arange(cols) / seg
        grid = np.stack(np.broadcast_arrays(u[None, :], 1.0 - theta[:, None] / np.pi), -1)
        pole_u = (j + 0.5) / seg
        uv = np.concatenate(
            [np.stack([pole_u, np.ones(seg)], 1), grid.reshape(-1, 2), np.stack([pole_u, np.zeros(seg)], 1)]
        )
    return TriangleMesh(unit * r, faces, normals=unit, uvs=uv, name="uv_sphere")


_ICOSAHEDRON_FACES = np.array(
    [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ]
)


def _icosahedron():
    t = (1.0 + 5.0**0.5) / 2.0  # golden ratio: vertices on three orthogonal golden rectangles
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    return v / np.linalg.norm(v, axis=1, keepdims=True), _ICOSAHEDRON_FACES.copy()


def _subdivide(v, f):
    """Split each triangle into four at its edge midpoints (shared midpoints made once)."""
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    key = np.minimum(e[:, 0], e[:, 1]) * len(v) + np.maximum(e[:, 0], e[:, 1])
    uniq, inv = np.unique(key, return_inverse=True)
    a, b = uniq // len(v), uniq % len(v)
    mid = 0.5 * (v[a] + v[b])
    m = len(v) + inv.reshape(3, -1).T  # midpoint vertex of edges (0,1), (1,2), (2,0) per face
    f2 = np.concatenate(
        [
            np.stack([f[:, 0], m[:, 0], m[:, 2]], 1),
            np.stack([m[:, 0], f[:, 1], m[:, 1]], 1),
            np.stack([m[:, 2], m[:, 1], f[:, 2]], 1),
            m,
        ]
    )
    return np.concatenate([v, mid]), f2


def icosphere(radius=1.0, subdivisions=2):
    """A geodesic sphere: an icosahedron whose faces are split in four ``subdivisions`` times.

    10 * 4**s + 2 vertices, 20 * 4**s triangles, all vertices on the sphere; no UVs (they would
    need a seam).  subdivisions : 0 to 9.
    """
    r = check_positive("radius", radius)
    k = check_count("subdivisions", subdivisions, 0)
    if k > 9:
        raise DurerError(f"subdivisions must be <= 9 (about 5 M triangles), got {k}")
    v, f = _icosahedron()
    for _ in range(k):
        v, f = _subdivide(v, f)
        v = v / np.linalg.norm(v, axis=1, keepdims=True)
    return TriangleMesh(v * r, f, normals=v, name="icosphere")


def _cap(ring, y, up, start):
    """A disc closing a ring of k points at height y: centre vertex then the ring, a fan.

    Returns (vertices (k + 1, 3), normals, uvs, faces (k, 3)), faces facing +Y if ``up``.
    """
    k = len(ring)
    j = np.arange(k)
    v = np.concatenate([[[0.0, y, 0.0]], ring])
    scale = np.abs(ring[:, [0, 2]]).max()
    uv = 0.5 + 0.5 * np.concatenate([[[0.0, 0.0]], ring[:, [0, 2]] / scale])
    uv[:, 1] = 1.0 - uv[:, 1] if up else uv[:, 1]  # seen from outside, v points to -Z on top
    nxt = 1 + (j + 1) % k
    f = np.stack([np.zeros(k, int), 1 + j, nxt] if up else [np.zeros(k, int), nxt, 1 + j], 1)
    n = np.tile([0.0, 1.0 if up else -1.0, 0.0], (k + 1, 1))
    return v, n, uv, f + start


def _assemble(parts, name):
    """One mesh from (vertices, normals, uvs, faces) parts whose faces index their own part."""
    vs, ns, uvs, fs, start = [], [], [], [], 0
    for v, n, uv, f in parts:
        vs.append(v), ns.append(n), uvs.append(uv), fs.append(f + start)
        start += len(v)
    return TriangleMesh(
        np.concatenate(vs), np.concatenate(fs), normals=np.concatenate(ns), uvs=np.concatenate(uvs), name=name
    )


def cylinder(radius=1.0, height=2.0, segments=32, capped=True):
    """A cylinder about the Y axis from y = -height/2 to +height/2.

    The side is a band of 2 (segments + 1) vertices (seam duplicated for UVs, u round from +X,
    v up) with radial normals; each cap, if ``capped``, a centre and a ring of its own with
    axial normals, so the rim is a sharp edge.
    """
    r, h = check_positive("radius", radius), check_positive("height", height)
    seg = check_count("segments", segments, 3)
    c, s = _circle(seg)
    radial = np.stack([c, np.zeros_like(c), -s], axis=1)  # (seg + 1, 3), last = first
    top, bottom = radial * r + [0, h / 2, 0], radial * r - [0, h / 2, 0]
    u = np.arange(seg + 1) / seg
    side = (
        np.concatenate([top, bottom]),
        np.concatenate([radial, radial]),
        np.concatenate([np.stack([u, np.ones_like(u)], 1), np.stack([u, 0 * u], 1)]),
        _grid_faces(1, seg),
    )
    parts = [side]
    if capped:
        parts += [_cap(top[:seg], h / 2, True, 0), _cap(bottom[:seg], -h / 2, False, 0)]
    return _assemble(parts, "cylinder")


def cone(radius=1.0, height=2.0, segments=32, capped=True):
    """A cone about the Y axis: apex at y = +height/2, base circle at y = -height/2.

    The apex has one vertex per segment, with the smooth side normal at the segment's middle
    angle, so shading does not pinch there; the base, if ``capped``, is a disc facing -Y.
    """
    r, h = check_positive("radius", radius), check_positive("height", height)
    seg = check_count("segments", segments, 3)
    c, s = _circle(seg)
    mid = 2.0 * np.pi * (np.arange(seg) + 0.5) / seg
    slope = np.hypot(h, r)  # the side normal is (h cos, r, -h sin) / slope
    n_ring = np.stack([h * c, np.full_like(c, r), -h * s], axis=1) / slope
    n_apex = np.stack([h * np.cos(mid), np.full(seg, r), -h * np.sin(mid)], axis=1) / slope
    ring = np.stack([r * c, np.full_like(c, -h / 2), -r * s], axis=1)
    apex = np.tile([0.0, h / 2, 0.0], (seg, 1))
    j = np.arange(seg)
    u = np.arange(seg + 1) / seg
    side = (
        np.concatenate([apex, ring]),
        np.concatenate([n_apex, n_ring]),
        np.concatenate([np.stack([(j + 0.5) / seg, np.ones(seg)], 1), np.stack([u, 0 * u], 1)]),
        np.stack([j, seg + j, seg + j + 1], axis=1),
    )
    parts = [side] + ([_cap(ring[:seg], -h / 2, False, 0)] if capped else [])
    return _assemble(parts, "cone")


def torus(major_radius=1.0, minor_radius=0.25, major_segments=48, minor_segments=24):
    """A ring torus about the Y axis: a tube of radius ``minor_radius`` round a circle of radius
    ``major_radius`` in the XZ plane.

    (major_segments + 1)(minor_segments + 1) vertices (both seams duplicated for UVs: u round
    the Y axis from +X, v round the tube), 2 major_segments minor_segments triangles.
    Requires minor_radius < major_radius, else the surface would cross itself.
    """
    big, small = check_positive("major_radius", major_radius), check_positive("minor_radius", minor_radius)
    if small >= big:
        raise DurerError(f"minor_radius ({small}) must be smaller than major_radius ({big})")
    mseg = check_count("major_segments", major_segments, 3)
    nseg = check_count("minor_segments", minor_segments, 3)
    cp, sp = _circle(mseg)
    ct, st = _circle(nseg)
    st = -st  # rows run down the outside of the tube, so rows then columns are counter-clockwise
    cp, sp, ct, st = cp[None, :], sp[None, :], ct[:, None], st[:, None]
    normal = np.stack(np.broadcast_arrays(ct * cp, st, -ct * sp), axis=-1).reshape(-1, 3)
    ring = np.stack(np.broadcast_arrays(big * cp, 0.0 * st, -big * sp), axis=-1).reshape(-1, 3)
    u, v = np.meshgrid(np.arange(mseg + 1) / mseg, 1.0 - np.arange(nseg + 1) / nseg)
    return TriangleMesh(
        ring + small * normal,
        _grid_faces(nseg, mseg),
        normals=normal,
        uvs=np.stack([u.reshape(-1), v.reshape(-1)], axis=1),
        name="torus",
    )


def plane_grid(width=1.0, depth=1.0, nx=1, nz=1):
    """A flat grid in the XZ plane facing +Y: ``width`` along X, ``depth`` along Z, centred.

    (nx + 1)(nz + 1) vertices, 2 nx nz triangles; UVs span [0, 1]^2 with u along +X and v
    along -Z (upright seen from above).
    """
    w, d = check_positive("width", width), check_positive("depth", depth)
    nx, nz = check_count("nx", nx, 1), check_count("nz", nz, 1)
    u, v = np.meshgrid(np.arange(nx + 1) / nx, 1.0 - np.arange(nz + 1) / nz)  # row 0 at -Z
    u, v = u.reshape(-1), v.reshape(-1)
    vertices = np.stack([(u - 0.5) * w, np.zeros_like(u), (0.5 - v) * d], axis=1)
    normals = np.tile([0.0, 1.0, 0.0], (len(u), 1))
    return TriangleMesh(vertices, _grid_faces(nz, nx), normals=normals, uvs=np.stack([u, v], axis=1), name="plane_grid")

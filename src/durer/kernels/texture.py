"""Texture sampling in a texture pack (nearest, bilinear, trilinear) and normal / bump maps.

The pack is the one of :mod:`durer.kernels.layout`: ``texels (T, 4) float32`` linear RGBA,
``levels (nl, 3) int64`` rows of (offset, width, height), ``textures (nt, 2) int64`` rows of
(first level, level count). Conventions:

- u runs to the right, v up: (0, 0) is the bottom-left corner of the image, whose array row 0
  is the top. Texel (i, j) (column i, row j from the top) has its centre at
  u = (i + 0.5) / w, v = 1 - (j + 0.5) / h.
- WRAP_REPEAT tiles the image (u and u + 1 sample alike); WRAP_CLAMP holds the border texels
  beyond [0, 1].
- FILTER_NEAREST and FILTER_BILINEAR read level 0 only. FILTER_TRILINEAR picks the level of
  detail lambda = log2(rho), rho the longer of the two screen-space uv derivatives measured in
  level-0 texels, clamped to [0, count - 1]; it blends bilinear samples of levels floor(lambda)
  and floor(lambda) + 1 by the fraction of lambda.
- Non-finite coordinates sample the texel at (0, 0) rather than reading out of bounds.

A ray tracer has no screen-space derivatives; it has a ray footprint instead (ray
differentials, Igehy 1999): the offsets a, b across the ray of a one-pixel step in x and in y
at the hit's distance. Carried along the ray onto the surface's plane and through the texture
coordinates' gradients there, they give the same uv derivatives (:func:`footprint_duv`), so
the same level of detail, as the rasterizer has for that pixel.
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels import layout as L
from durer.kernels._jit import njit, pjit, prange
from durer.kernels.layout import (
    FILTER_NEAREST,
    FILTER_TRILINEAR,
    TEX_HEIGHT,
    TEX_OFFSET,
    TEX_WIDTH,
    WRAP_CLAMP,
)
from durer.kernels.scalar import unit3

__all__ = [
    "footprint_duv",
    "height_map",
    "lod_kernel",
    "lod_lambda",
    "material_normal",
    "material_texture",
    "normal_map",
    "sample",
    "sample_kernel",
    "sample_level",
]


@njit
def _unit(s, wrap):
    """Fold a coordinate into [0, 1) (repeat) or [0, 1] (clamp); NaN and inf give 0."""
    if wrap == WRAP_CLAMP:
        if not s >= 0.0:  # also catches NaN
            return 0.0
        return min(s, 1.0)
    if not abs(s) < 1e300:  # NaN or inf
        return 0.0
    f = s - np.floor(s)
    return f if f < 1.0 else 0.0  # rounding can give exactly 1.0 for a tiny negative s


@njit
def _index(i, n, wrap):
    """Texel index i brought into [0, n): modulo for repeat, clipped for clamp."""
    if wrap == WRAP_CLAMP:
        return min(max(i, 0), n - 1)
    return i % n  # numba keeps Python's sign rule: the result is in [0, n)


@njit
def _texel(texels, off, w, i, j_bottom, h):
    """One texel's RGBA; j_bottom counts rows from the bottom (v up), storage from the top."""
    k = off + (h - 1 - j_bottom) * w + i
    return texels[k, 0], texels[k, 1], texels[k, 2], texels[k, 3]


@njit
def sample_level(texels, off, w, h, u, v, bilinear, wrap):
    """Sample one mip level at (u, v). Returns four floats (r, g, b, a)."""
    su = _unit(u, wrap) * w  # texel units, 0 at the left edge
    sv = _unit(v, wrap) * h  # texel units, 0 at the bottom edge
    if not bilinear:
        i = _index(int(np.floor(su)), w, wrap)
        j = _index(int(np.floor(sv)), h, wrap)
        return _texel(texels, off, w, i, j, h)
    x = su - 0.5  # texel centres sit at integer + 0.5
    y = sv - 0.5
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = x - x0
    fy = y - y0
    i0 = _index(int(x0), w, wrap)
    i1 = _index(int(x0) + 1, w, wrap)
    j0 = _index(int(y0), h, wrap)
    j1 = _index(int(y0) + 1, h, wrap)
    a = _texel(texels, off, w, i0, j0, h)
    b = _texel(texels, off, w, i1, j0, h)
    c = _texel(texels, off, w, i0, j1, h)
    d = _texel(texels, off, w, i1, j1, h)
    w00 = (1.0 - fx) * (1.0 - fy)
    w10 = fx * (1.0 - fy)
    w01 = (1.0 - fx) * fy
    w11 = fx * fy
    return (w00 * a[0] + w10 * b[0] + w01 * c[0] + w11 * d[0],
            w00 * a[1] + w10 * b[1] + w01 * c[1] + w11 * d[1],
            w00 * a[2] + w10 * b[2] + w01 * c[2] + w11 * d[2],
            w00 * a[3] + w10 * b[3] + w01 * c[3] + w11 * d[3])


@njit
def lod_lambda(dudx, dvdx, dudy, dvdy, w, h):
    """Level of detail log2(rho) from uv derivatives per pixel step; w, h the level-0 size.

    rho = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|) in level-0 texels. Returns a large negative
    value (level 0) where rho is zero or not finite.
    """
    ax = dudx * w
    ay = dvdx * h
    bx = dudy * w
    by = dvdy * h
    rho2 = max(ax * ax + ay * ay, bx * bx + by * by)
    if not (rho2 > 0.0 and rho2 < 1e300):
        return -1e30
    return 0.5 * math.log2(rho2)  # log2(sqrt(r)) = 0.5 log2(r): one sqrt saved


@njit
def sample(texels, levels, textures, tex, u, v, lam, filt, wrap):
    """Sample texture ``tex`` at (u, v) with a FILTER_* and WRAP_* id. Returns (r, g, b, a).

    lam is the level of detail (used by FILTER_TRILINEAR only).
    """
    first = textures[tex, 0]
    count = textures[tex, 1]
    if filt != FILTER_TRILINEAR or count == 1:
        off = levels[first, TEX_OFFSET]
        return sample_level(texels, off, levels[first, TEX_WIDTH], levels[first, TEX_HEIGHT],
                            u, v, filt != FILTER_NEAREST, wrap)
    top = count - 1
    if not lam > 0.0:  # also NaN
        lam = 0.0
    elif lam > top:
        lam = float(top)
    l0 = int(np.floor(lam))
    t = lam - l0
    if l0 >= top:
        l0 = top
        t = 0.0
    k = first + l0
    a = sample_level(texels, levels[k, TEX_OFFSET], levels[k, TEX_WIDTH],
                     levels[k, TEX_HEIGHT], u, v, True, wrap)
    if t == 0.0:
        return a
    k += 1
    b = sample_level(texels, levels[k, TEX_OFFSET], levels[k, TEX_WIDTH],
                     levels[k, TEX_HEIGHT], u, v, True, wrap)
    s = 1.0 - t
    return s * a[0] + t * b[0], s * a[1] + t * b[1], s * a[2] + t * b[2], s * a[3] + t * b[3]


@pjit
def sample_kernel(texels, levels, textures, tex, uv, lam, filt, wrap, out):
    """Sample texture ``tex`` at many points.

    uv : (F, 2) float64; lam : (F,) float64 levels of detail; out : (F, 4) float32, filled.
    """
    for i in prange(uv.shape[0]):
        r, g, b, a = sample(texels, levels, textures, tex, uv[i, 0], uv[i, 1], lam[i], filt, wrap)
        out[i, 0] = r
        out[i, 1] = g
        out[i, 2] = b
        out[i, 3] = a


_GRAZING = 1e-12  # |cos| of the incidence below which a footprint counts as this grazing


@njit
def footprint_duv(foot, g, tu, tv):
    """(du/dx, dv/dx, du/dy, dv/dy) of a ray footprint on a plane.

    foot (9-tuple): a (3), b (3) the footprint's offsets across the ray per pixel step in x and
    y, d (3) the unit ray direction; g (3) the plane's normal; tu, tv (3) the world gradients
    of u and v on the plane. Each offset moves along d onto the plane (dP = a - (a.g)/(d.g) d,
    Igehy's transfer) and changes uv by (dP.tu, dP.tv). A grazing ray (|d.g| below 1e-12 |g|)
    is taken at that angle: the coarsest level, rather than a division by zero.
    """
    ax, ay, az, bx, by, bz, dx, dy, dz = foot
    gx, gy, gz = g
    dn = dx * gx + dy * gy + dz * gz
    lim = _GRAZING * math.sqrt(gx * gx + gy * gy + gz * gz)
    if abs(dn) < lim:
        dn = lim if dn >= 0.0 else -lim
    ka = (ax * gx + ay * gy + az * gz) / dn
    kb = (bx * gx + by * gy + bz * gz) / dn
    pax, pay, paz = ax - ka * dx, ay - ka * dy, az - ka * dz
    pbx, pby, pbz = bx - kb * dx, by - kb * dy, bz - kb * dz
    return (pax * tu[0] + pay * tu[1] + paz * tu[2], pax * tv[0] + pay * tv[1] + paz * tv[2],
            pbx * tu[0] + pby * tu[1] + pbz * tu[2], pbx * tv[0] + pby * tv[1] + pbz * tv[2])


@pjit
def lod_kernel(duv_dx, duv_dy, w, h, out):
    """lambda per point from duv_dx, duv_dy : (F, 2) float64; out : (F,) float64, filled."""
    for i in prange(duv_dx.shape[0]):
        out[i] = lod_lambda(duv_dx[i, 0], duv_dx[i, 1], duv_dy[i, 0], duv_dy[i, 1], w, h)


@njit
def _perpendicular(a, n):
    """a minus its component along the unit vector n (3-tuples)."""
    d = a[0] * n[0] + a[1] * n[1] + a[2] * n[2]
    return a[0] - d * n[0], a[1] - d * n[1], a[2] - d * n[2]


@njit
def normal_map(n, t, b, texels, levels, textures, tex, scale, u, v, lam, filt, wrap):
    """Unit normal n (3-tuple) bent by a tangent-space normal map.

    t, b: the face's dP/du and dP/dv (zero where it has no uv frame: n is returned). The map's
    RGB in [0, 1] -> [-1, 1] is read in the orthonormal frame (T, B, N): T is dP/du made
    perpendicular to N, B = N x T, reversed where the uv mapping is mirrored; x and y are
    scaled by ``scale``. The flat colour (0.5, 0.5, 1) leaves n unchanged.
    """
    tx, ty, tz = _perpendicular(t, n)
    tl = tx * tx + ty * ty + tz * tz
    if not tl > 1e-20 * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]):
        return n
    tl = 1.0 / math.sqrt(tl)
    tx, ty, tz = tx * tl, ty * tl, tz * tl
    nx, ny, nz = n
    cx, cy, cz = ny * tz - nz * ty, nz * tx - nx * tz, nx * ty - ny * tx  # N x T, unit
    if cx * b[0] + cy * b[1] + cz * b[2] < 0.0:  # mirrored uv: B points the other way
        cx, cy, cz = -cx, -cy, -cz
    r, g, bl, _ = sample(texels, levels, textures, tex, u, v, lam, filt, wrap)
    x = scale * (2.0 * r - 1.0)
    y = scale * (2.0 * g - 1.0)
    z = 2.0 * bl - 1.0
    return unit3(x * tx + y * cx + z * nx, x * ty + y * cy + z * ny, x * tz + y * cz + z * nz,
                 n[0], n[1], n[2])


@njit
def height_map(n, t, b, texels, levels, textures, tex, scale, u, v, wrap):
    """Unit normal n (3-tuple) bent by a height (bump) map (Blinn 1978).

    The red channel times ``scale`` displaces the surface along n, in world units; the result
    is the normal of the displaced surface, cross(T + s h_u N, B + s h_v N), oriented like n,
    with T, B the face's dP/du, dP/dv made perpendicular to n and h_u, h_v central differences
    one level-0 texel apart (bilinear). A face without uv frame returns n.
    """
    tx, ty, tz = _perpendicular(t, n)
    bx, by, bz = _perpendicular(b, n)
    nx, ny, nz = n
    det = (ty * bz - tz * by) * nx + (tz * bx - tx * bz) * ny + (tx * by - ty * bx) * nz
    if not abs(det) > 1e-10 * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]
                               + b[0] * b[0] + b[1] * b[1] + b[2] * b[2]):
        return n  # no uv frame, or one edge-on to N
    k = textures[tex, 0]
    off, w, h = levels[k, TEX_OFFSET], levels[k, TEX_WIDTH], levels[k, TEX_HEIGHT]
    du = 1.0 / w
    dv = 1.0 / h
    hu = (sample_level(texels, off, w, h, u + du, v, True, wrap)[0]
          - sample_level(texels, off, w, h, u - du, v, True, wrap)[0]) / (2.0 * du)
    hv = (sample_level(texels, off, w, h, u, v + dv, True, wrap)[0]
          - sample_level(texels, off, w, h, u, v - dv, True, wrap)[0]) / (2.0 * dv)
    hu *= scale / det
    hv *= scale / det
    # cross(T + s hu N, B + s hv N) / det = N + s (hv (T x N) + hu (N x B)) / det
    return unit3(nx + hv * (ty * nz - tz * ny) + hu * (ny * bz - nz * by),
                 ny + hv * (tz * nx - tx * nz) + hu * (nz * bx - nx * bz),
                 nz + hv * (tx * ny - ty * nx) + hu * (nx * by - ny * bx), n[0], n[1], n[2])


# --- a material row's textures (columns of kernels.layout) ------------------------------------


@njit
def _lod(materials, m, tex, levels, textures, duv):
    """Level of detail of texture tex for the uv derivatives duv (4-tuple)."""
    if int(materials[m, L.M_FILTER]) != FILTER_TRILINEAR:
        return 0.0
    k = textures[tex, 0]
    return lod_lambda(duv[0], duv[1], duv[2], duv[3], levels[k, TEX_WIDTH],
                      levels[k, TEX_HEIGHT])


@njit
def material_texture(materials, m, u, v, duv, texels, levels, textures):
    """RGBA of the material's diffuse texture at (u, v)."""
    tex = int(materials[m, L.M_DIFFUSE_TEX])
    lam = _lod(materials, m, tex, levels, textures, duv)
    return sample(texels, levels, textures, tex, u, v, lam, int(materials[m, L.M_FILTER]),
                  int(materials[m, L.M_WRAP]))


@njit
def material_normal(n, f, materials, m, u, v, duv, texels, levels, textures, tangents, bitangents):
    """Unit normal n bent by the material's normal or height map."""
    tex = int(materials[m, L.M_NORMAL_TEX])
    t = (tangents[f, 0], tangents[f, 1], tangents[f, 2])
    b = (bitangents[f, 0], bitangents[f, 1], bitangents[f, 2])
    scale = materials[m, L.M_BUMP_SCALE]
    wrap = int(materials[m, L.M_WRAP])
    if int(materials[m, L.M_NORMAL_KIND]) == 1:
        return height_map(n, t, b, texels, levels, textures, tex, scale, u, v, wrap)
    lam = _lod(materials, m, tex, levels, textures, duv)
    return normal_map(n, t, b, texels, levels, textures, tex, scale, u, v, lam,
                      int(materials[m, L.M_FILTER]), wrap)

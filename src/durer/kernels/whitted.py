"""The recursive (Whitted 1980) ray tracer, iterative: an explicit stack of rays per sample.

GetColor(ray) = 0 if the ray is too deep or its weight w is below the cutoff; the background
where it hits nothing; else, at the hit,

    alpha (Ie + ka C Ia + sum_L S_L att_L (kd (N.L) C + ks (R.V)^n Sc) I_L)      local, as shade.py
    + alpha kr GetColor(reflected) + alpha kt GetColor(refracted) + (1 - alpha) GetColor(through)

with S_L the shadow ray's verdict (1 lit, 0 blocked; with transparent shadows the product of
the occluders' transmittances), alpha the opacity (times the texture's alpha). Because every
term is a weight times a colour, the recursion is a sum over a tree of rays: each stack entry
carries its accumulated weight and adds weight x local colour to the sample, and a child whose
weight falls below the cutoff is never pushed. The primary ray has depth 1 (POV-Ray's
max_trace_level counts the same way).

Reflection R = D - 2 (N.D) N. Refraction by Snell's law n1 sin t1 = n2 sin t2 with
eta = n1 / n2: T = eta D + (eta cos_i - sqrt(k)) N, k = 1 - eta^2 (1 - cos_i^2); k < 0 is total
internal reflection, whose energy joins the reflected ray. A ray carries the index of the
medium it travels in: entering a surface (D.Ng < 0, Ng the outward geometric normal) goes from
that index to the material's, leaving goes back to 1 (air). With Fresnel on, Schlick's
F = R0 + (1 - R0)(1 - cos)^5 (cos of the angle on the optically thinner side) splits kt:
kr + kt F reflects and kt (1 - F) refracts.

Shading normals face the incoming ray (a back face is lit from its own side); new rays start
a small ``eps`` off the surface, on the side they travel to, so they do not hit it again.
Shading models (M_SHADING): PHONG and GOURAUD light every hit with its interpolated normal,
FLAT with the face's geometric normal (at the hit, not at the face's centroid), UNLIT, NORMALS
and DEPTH give what the rasterizer gives. Textures are read at their finest level.
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels._jit import njit, pjit, prange
from durer.kernels.intersect import (
    MISS,
    borrow,
    bvh_any,
    bvh_first,
    outside_sphere,
    ray_shape,
    ray_sphere,
    scheduled,
    shape_normal_uv,
)
from durer.kernels.layout import (
    L_COLOR,
    L_COS_CUTOFF,
    L_DIRECTION,
    L_KC,
    L_KL,
    L_KQ,
    L_POSITION,
    L_SHADOWS,
    L_SPOT_EXPONENT,
    L_TYPE,
    LIGHT_DIRECTIONAL,
    LIGHT_SPOT,
    M_CHECKER_COLOR,
    M_CHECKER_SCALE,
    M_COLOR,
    M_DIFFUSE_TEX,
    M_EMISSIVE,
    M_IOR,
    M_KA,
    M_KD,
    M_KR,
    M_KS,
    M_KT,
    M_NORMAL_TEX,
    M_OPACITY,
    M_SHADING,
    M_SHININESS,
    M_SPECULAR_COLOR,
    M_SPECULAR_MODEL,
    SHADE_DEPTH,
    SHADE_FLAT,
    SHADE_NORMALS,
    SHADE_UNLIT,
    SPEC_BLINN,
)
from durer.kernels.texture import material_normal, material_texture

__all__ = [
    "P_FIELDS",
    "RAY_FIELDS",
    "camera_ray",
    "edge_pixels",
    "hash_uniform",
    "reflect",
    "refract",
    "render_kernel",
    "schlick",
    "trace_sample",
]

# params (P_FIELDS,) float64: the scalar settings of a render, by column
P_MAX_DEPTH, P_CUTOFF, P_SHADOWS, P_TRANSPARENT, P_FRESNEL, P_EPS = 0, 1, 2, 3, 4, 5
P_BACKGROUND = 6  # 6..8
P_NEAR, P_FAR = 9, 10
P_FIELDS = 11
RAY_FIELDS = 11  # a stacked ray: origin (3), direction (3), t_max, weight, depth, medium ior,
#   and the key of the surface it must not hit again (see _closest)
inline = njit(inline="always")  # the per-ray steps: one flat loop, no calls passing arrays


@njit
def _mix32(x):
    """lowbias32 (C. Wellons): a 32-bit integer hash, masked so it runs the same in Python."""
    x = (x ^ (x >> 16)) & 0xFFFFFFFF
    x = (x * 0x7FEB352D) & 0xFFFFFFFF
    x = (x ^ (x >> 15)) & 0xFFFFFFFF
    x = (x * 0x846CA68B) & 0xFFFFFFFF
    return (x ^ (x >> 16)) & 0xFFFFFFFF


@njit
def hash_uniform(seed, pixel, k):
    """A uniform number in [0, 1) from (seed, pixel index, counter): the same on any thread."""
    c = ((pixel >> 32) + 0x9E3779B9 * (k + 1)) & 0xFFFFFFFF  # high bits and counter
    h = _mix32((seed & 0xFFFFFFFF) ^ _mix32((pixel & 0xFFFFFFFF) ^ _mix32(c)))
    return (h >> 8) * (1.0 / 16777216.0)


@inline
def camera_ray(cam, x, y):
    """The primary ray through window point (x, y) (pixels, row 0 at the top), from the near
    plane towards the far one; cam (6, 3): origin = cam[0] + x cam[1] + y cam[2] and far point
    - origin = cam[3] + x cam[4] + y cam[5] (both affine in (x, y) for every durer camera:
    durer.render.rays.camera_table). Returns origin (3), unit direction (3), far distance."""
    ox = cam[0, 0] + x * cam[1, 0] + y * cam[2, 0]
    oy = cam[0, 1] + x * cam[1, 1] + y * cam[2, 1]
    oz = cam[0, 2] + x * cam[1, 2] + y * cam[2, 2]
    dx = cam[3, 0] + x * cam[4, 0] + y * cam[5, 0]
    dy = cam[3, 1] + x * cam[4, 1] + y * cam[5, 1]
    dz = cam[3, 2] + x * cam[4, 2] + y * cam[5, 2]
    far = math.sqrt(dx * dx + dy * dy + dz * dz)
    k = 1.0 / far
    return ox, oy, oz, dx * k, dy * k, dz * k, far


@njit
def reflect(dx, dy, dz, nx, ny, nz):
    """R = D - 2 (N.D) N."""
    k = 2.0 * (nx * dx + ny * dy + nz * dz)
    return dx - k * nx, dy - k * ny, dz - k * nz


@njit
def refract(dx, dy, dz, nx, ny, nz, eta):
    """Snell: unit D through a surface with unit N facing it (N.D < 0), eta = n1 / n2.

    Returns (tx, ty, tz, cos_t, ok); ok is False on total internal reflection."""
    cos_i = -(nx * dx + ny * dy + nz * dz)
    k = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    if k < 0.0:
        return 0.0, 0.0, 0.0, 0.0, False
    cos_t = math.sqrt(k)
    a = eta * cos_i - cos_t
    return eta * dx + a * nx, eta * dy + a * ny, eta * dz + a * nz, cos_t, True


@njit
def schlick(cos_i, cos_t, n1, n2):
    """Schlick's Fresnel reflectance; the cosine is taken on the thinner side."""
    r0 = (n1 - n2) / (n1 + n2)
    r0 *= r0
    c = 1.0 - (cos_i if n1 <= n2 else cos_t)
    return r0 + (1.0 - r0) * c * c * c * c * c


# Shapes placed by a similarity (a round sphere) or planes are intersected in world space from
# shape_fast (s, 6) rows: mode 1 (centre, radius^2, 1 / radius), mode 2 (unit normal, offset
# n.p), mode 0 none: the general path maps the ray into object space, behind a bounding-ball
# test.
FAST_GENERAL, FAST_SPHERE, FAST_PLANE = 0.0, 1.0, 2.0


@inline
def _shape_t(shp, s, ox, oy, oz, dx, dy, dz, t_max):
    """t of the ray's hit with shape s before t_max, or MISS."""
    fast, bound = shp[5], shp[4]
    mode = fast[s, 0]
    t = MISS
    if mode == FAST_SPHERE:
        t = ray_sphere(ox - fast[s, 1], oy - fast[s, 2], oz - fast[s, 3], dx, dy, dz, 0.0, t_max,
                       fast[s, 4])
    elif mode == FAST_PLANE:
        den = fast[s, 1] * dx + fast[s, 2] * dy + fast[s, 3] * dz
        if den != 0.0:
            tp = (fast[s, 4] - (fast[s, 1] * ox + fast[s, 2] * oy + fast[s, 3] * oz)) / den
            t = tp if tp > 0.0 and tp < t_max else MISS
    elif not outside_sphere(bound[s, 0], bound[s, 1], bound[s, 2], bound[s, 3], ox, oy, oz, dx,
                            dy, dz, t_max):
        t = ray_shape(shp[0][s], shp[1], s, ox, oy, oz, dx, dy, dz, 0.0, t_max)
    return t


NO_SKIP = -1  # the key of no surface


@inline
def _closest(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack, tstack, skip):
    """(t, kind, id, u, v, key): kind 0 a triangle (id its face), 1 a shape, -1 nothing
    (t = MISS); key: the packed index of the triangle hit, else NO_SKIP. The triangle whose key
    is ``skip`` is ignored: a ray going on through a flat triangle cannot meet it again, while
    a shape (a sphere, a box) can be crossed twice and is never skipped."""
    boxes, links, tri, sphere, prim = acc
    t, k, u, v = MISS, -1, 0.0, 0.0
    if tri.shape[0] > 0:  # a scene of analytic shapes only skips the call
        t, k, u, v = bvh_first(boxes, links, tri, sphere, bstack, tstack, ox, oy, oz, dx, dy,
                               dz, 0.0, t_max, skip)
    kind, ident, key = (0, prim[k], k) if k >= 0 else (-1, -1, NO_SKIP)
    for s in range(shp[0].shape[0]):
        ts = _shape_t(shp, s, ox, oy, oz, dx, dy, dz, min(t, t_max))
        if ts < t:
            t, kind, ident, key = ts, 1, s, NO_SKIP
    return t, kind, ident, u, v, key


@inline
def _blocked(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack):
    """Whether anything lies on the ray before t_max (an opaque shadow test)."""
    boxes, links, tri, sphere = acc[0], acc[1], acc[2], acc[3]
    hit = tri.shape[0] > 0 and bvh_any(boxes, links, tri, sphere, bstack, ox, oy, oz, dx, dy,
                                       dz, 0.0, t_max)
    for s in range(shp[0].shape[0]):
        hit = hit or _shape_t(shp, s, ox, oy, oz, dx, dy, dz, t_max) < MISS
    return hit


@inline
def _surface(geo, shp, tab, kind, ident, bu, bv, px, py, pz):
    """Attributes at a hit: (n (3), ng (3), u, v, vertex colour (3), material, object).

    n is the interpolated (or analytic) unit normal, bent by a normal map; ng the outward unit
    geometric normal."""
    positions, normals, uvs, colors, faces, face_material, face_object, tangents, bitangents = geo
    if kind == 1:
        m = shp[2][ident]
        fast, inv = shp[5], shp[1]
        mode, need_uv = fast[ident, 0], _needs_uv(tab[0], m)
        if mode == FAST_PLANE:  # uv = (x, -z) in object space: two rows of object_from_world
            nx, ny, nz, u, v = fast[ident, 1], fast[ident, 2], fast[ident, 3], 0.0, 0.0
            if need_uv:
                q = ident
                u = inv[q, 0, 0] * px + inv[q, 0, 1] * py + inv[q, 0, 2] * pz + inv[q, 0, 3]
                v = -(inv[q, 2, 0] * px + inv[q, 2, 1] * py + inv[q, 2, 2] * pz + inv[q, 2, 3])
        elif mode == FAST_SPHERE and not need_uv:
            k = fast[ident, 5]  # 1 / radius
            nx = (px - fast[ident, 1]) * k
            ny = (py - fast[ident, 2]) * k
            nz = (pz - fast[ident, 3]) * k
            u = v = 0.0
        else:
            nx, ny, nz, u, v = shape_normal_uv(shp[0][ident], inv, ident, px, py, pz, need_uv)
        return nx, ny, nz, nx, ny, nz, u, v, 1.0, 1.0, 1.0, m, shp[3][ident]
    f = ident
    a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
    w0, w1, w2 = 1.0 - bu - bv, bu, bv
    ax, ay, az = positions[a, 0], positions[a, 1], positions[a, 2]
    e1x, e1y, e1z = positions[b, 0] - ax, positions[b, 1] - ay, positions[b, 2] - az
    e2x, e2y, e2z = positions[c, 0] - ax, positions[c, 1] - ay, positions[c, 2] - az
    gx, gy, gz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
    g = 1.0 / math.sqrt(gx * gx + gy * gy + gz * gz)
    gx, gy, gz = gx * g, gy * g, gz * g
    nx = w0 * normals[a, 0] + w1 * normals[b, 0] + w2 * normals[c, 0]
    ny = w0 * normals[a, 1] + w1 * normals[b, 1] + w2 * normals[c, 1]
    nz = w0 * normals[a, 2] + w1 * normals[b, 2] + w2 * normals[c, 2]
    s = nx * nx + ny * ny + nz * nz
    if s > 1e-300:
        s = 1.0 / math.sqrt(s)
        nx, ny, nz = nx * s, ny * s, nz * s
    else:
        nx, ny, nz = gx, gy, gz
    u = w0 * uvs[a, 0] + w1 * uvs[b, 0] + w2 * uvs[c, 0]
    v = w0 * uvs[a, 1] + w1 * uvs[b, 1] + w2 * uvs[c, 1]
    m = face_material[f]
    materials = tab[0]
    if materials[m, M_NORMAL_TEX] >= 0.0 and tangents.shape[0] > 0:
        nx, ny, nz = material_normal((nx, ny, nz), f, materials, m, u, v, (0.0, 0.0, 0.0, 0.0),
                                     tab[3], tab[4], tab[5], tangents, bitangents)
    return (nx, ny, nz, gx, gy, gz, u, v,
            w0 * colors[a, 0] + w1 * colors[b, 0] + w2 * colors[c, 0],
            w0 * colors[a, 1] + w1 * colors[b, 1] + w2 * colors[c, 1],
            w0 * colors[a, 2] + w1 * colors[b, 2] + w2 * colors[c, 2], m, face_object[f])


@inline
def _base_color(tab, m, u, v):
    """(r, g, b, alpha) of the surface before lighting: the colour or the checkerboard's
    (M_COLOR where floor(u s) + floor(v s) is even, as the rasterizer), times the diffuse
    texture at its finest level (a ray has no screen footprint), alpha = opacity x its alpha."""
    materials = tab[0]
    o = M_COLOR
    sc = materials[m, M_CHECKER_SCALE]
    if sc > 0.0:
        k = np.floor(u * sc) + np.floor(v * sc)  # floats: math.floor would round-trip via int
        if k - 2.0 * np.floor(0.5 * k) == 1.0:
            o = M_CHECKER_COLOR
    r, g, b, a = materials[m, o], materials[m, o + 1], materials[m, o + 2], materials[m, M_OPACITY]
    if materials[m, M_DIFFUSE_TEX] >= 0.0:
        tr, tg, tb, ta = material_texture(materials, m, u, v, (0.0, 0.0, 0.0, 0.0), tab[3], tab[4],
                                          tab[5])
        r, g, b, a = r * tr, g * tg, b * tb, a * ta
    return r, g, b, a


@inline
def _transmittance(geo, acc, shp, tab, ox, oy, oz, dx, dy, dz, dist, eps, cutoff, bstack,
                   tstack):
    """The share of light that reaches along a shadow ray through transparent occluders: the
    product over the surfaces crossed of (1 - alpha) + alpha kt; 0 at the first opaque one.

    Past a triangle the ray goes on from the side it arrived at, ignoring that triangle: had it
    started eps past it, it would miss whatever lies within eps behind (a glass object standing
    on the floor would cast no shadow of its base). Past a shape, which it may cross again, it
    starts eps beyond the surface."""
    materials = tab[0]
    f = 1.0
    skip = NO_SKIP
    while f >= cutoff:
        t, kind, ident, bu, bv, skip = _closest(acc, shp, ox, oy, oz, dx, dy, dz, dist, bstack,
                                                tstack, skip)
        if kind < 0:
            break
        px, py, pz = ox + t * dx, oy + t * dy, oz + t * dz
        srf = _surface(geo, shp, tab, kind, ident, bu, bv, px, py, pz)
        m = srf[11]
        alpha = _base_color(tab, m, srf[6], srf[7])[3]
        f *= (1.0 - alpha) + alpha * materials[m, M_KT]
        side = 1.0 if srf[3] * dx + srf[4] * dy + srf[5] * dz > 0.0 else -1.0  # far side
        side = -side if skip >= 0 else side  # a triangle: the arrival side
        ox, oy, oz = px + side * eps * srf[3], py + side * eps * srf[4], pz + side * eps * srf[5]
        dist -= t
    return f if f >= cutoff else 0.0


@njit
def _needs_uv(materials, m):
    """Whether material m reads texture coordinates (a texture, a map or the checkerboard)."""
    return (materials[m, M_CHECKER_SCALE] > 0.0 or materials[m, M_DIFFUSE_TEX] >= 0.0
            or materials[m, M_NORMAL_TEX] >= 0.0)


@njit
def _power(x, e):
    """x ** e for x >= 0: by squaring for a whole e in [0, 1024] (0 ** 0 = 1), else float **."""
    if e >= 0.0 and e <= 1024.0 and e == math.floor(e):
        n, r = int(e), 1.0
        while n:
            if n & 1:
                r *= x
            x *= x
            n >>= 1
        return r
    return x ** e


@inline
def light_term(materials, m, lights, li, p, n, vx, vy, vz):
    """One light's share of the rasterizer's lighting equation (durer.kernels.shade):
    (kd (N.L) att I, ks [N.L > 0] spec^n att I S, in r, g, b), then the unit direction to the
    light and its distance (MISS for a directional light). A point light touching the surface
    lights it head-on; a spot light is 0 outside its cone, (cos)^exponent inside."""
    px, py, pz = p
    nx, ny, nz = n
    lx, ly, lz, dist, att = -lights[li, L_DIRECTION], -lights[li, L_DIRECTION + 1], \
        -lights[li, L_DIRECTION + 2], MISS, 1.0
    if int(lights[li, L_TYPE]) != LIGHT_DIRECTIONAL:
        lx = lights[li, L_POSITION] - px
        ly = lights[li, L_POSITION + 1] - py
        lz = lights[li, L_POSITION + 2] - pz
        dist = math.sqrt(lx * lx + ly * ly + lz * lz)
        if dist > 0.0:
            k = 1.0 / dist
            lx, ly, lz = lx * k, ly * k, lz * k
        else:
            lx, ly, lz = nx, ny, nz
        kc, kl, kq = lights[li, L_KC], lights[li, L_KL], lights[li, L_KQ]
        if kl != 0.0 or kq != 0.0 or kc != 1.0:  # the default (1, 0, 0) needs no division
            den = kc + kl * dist + kq * dist * dist
            att = 1.0 / den if den > 1e-300 else 1e300
        if int(lights[li, L_TYPE]) == LIGHT_SPOT:
            cos_a = -(lx * lights[li, L_DIRECTION] + ly * lights[li, L_DIRECTION + 1]
                      + lz * lights[li, L_DIRECTION + 2])
            inside = cos_a >= lights[li, L_COS_CUTOFF]
            att = att * _power(cos_a, lights[li, L_SPOT_EXPONENT]) if inside else 0.0
    ndl = nx * lx + ny * ly + nz * lz
    d = s = 0.0
    if ndl > 0.0 and att != 0.0:
        d = materials[m, M_KD] * ndl * att
        ks = materials[m, M_KS]
        if ks != 0.0:
            if int(materials[m, M_SPECULAR_MODEL]) == SPEC_BLINN:
                hx, hy, hz = lx + vx, ly + vy, lz + vz
                hl = math.sqrt(hx * hx + hy * hy + hz * hz)
                base = (nx * hx + ny * hy + nz * hz) / hl if hl > 1e-150 else 1.0
            else:
                base = 2.0 * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)
            s = ks * _power(max(base, 0.0), materials[m, M_SHININESS]) * att
    ir, ig, ib = lights[li, L_COLOR], lights[li, L_COLOR + 1], lights[li, L_COLOR + 2]
    sc = M_SPECULAR_COLOR
    return (d * ir, d * ig, d * ib, s * ir * materials[m, sc], s * ig * materials[m, sc + 1],
            s * ib * materials[m, sc + 2], lx, ly, lz, dist)


@inline
def _local(geo, acc, shp, tab, params, p, n, g, vx, vy, vz, m, col, bstack, tstack):
    """Ie + C (ka Ia + sum_L S_L D_L) + sum_L S_L Spec_L at point p (3-tuple) with shading
    normal n and geometric normal g (both facing the viewer), C = col (3), V = (vx, vy, vz),
    S_L the shadow ray's verdict. Returns r, g, b and the number of shadow rays cast."""
    materials, lights, ambient = tab[0], tab[1], tab[2]
    ka = materials[m, M_KA]
    dr, dg, db = ka * ambient[0], ka * ambient[1], ka * ambient[2]
    sr, sg, sb = 0.0, 0.0, 0.0
    eps, cutoff = params[P_EPS], params[P_CUTOFF]
    cast = 0
    for li in range(lights.shape[0]):
        d = light_term(materials, m, lights, li, p, n, vx, vy, vz)
        if d[0] == d[1] == d[2] == d[3] == d[4] == d[5] == 0.0:
            continue  # this light does not reach the point: no shadow ray needed
        shadow = 1.0
        if params[P_SHADOWS] != 0.0 and lights[li, L_SHADOWS] != 0.0:
            lx, ly, lz, dist = d[6], d[7], d[8], d[9]
            side = eps if lx * g[0] + ly * g[1] + lz * g[2] >= 0.0 else -eps
            ox, oy, oz = p[0] + side * g[0], p[1] + side * g[1], p[2] + side * g[2]
            cast += 1
            if params[P_TRANSPARENT] != 0.0:
                shadow = _transmittance(geo, acc, shp, tab, ox, oy, oz, lx, ly, lz, dist, eps,
                                        cutoff, bstack, tstack)
            elif _blocked(acc, shp, ox, oy, oz, lx, ly, lz, dist, bstack):
                shadow = 0.0
        dr, dg, db = dr + shadow * d[0], dg + shadow * d[1], db + shadow * d[2]
        sr, sg, sb = sr + shadow * d[3], sg + shadow * d[4], sb + shadow * d[5]
    return (materials[m, M_EMISSIVE] + col[0] * dr + sr,
            materials[m, M_EMISSIVE + 1] + col[1] * dg + sg,
            materials[m, M_EMISSIVE + 2] + col[2] * db + sb, cast)


@inline
def _push(rays, sp, ox, oy, oz, dx, dy, dz, weight, depth, ior, skip=NO_SKIP):
    """Push a ray (unbounded) onto the stack if there is room; returns the new stack size."""
    if sp < rays.shape[0]:
        rays[sp, 0], rays[sp, 1], rays[sp, 2] = ox, oy, oz
        rays[sp, 3], rays[sp, 4], rays[sp, 5] = dx, dy, dz
        rays[sp, 6], rays[sp, 7], rays[sp, 8], rays[sp, 9] = MISS, weight, depth, ior
        rays[sp, 10] = skip
        sp += 1
    return sp


@inline
def _spawn(rays, sp, params, materials, m, alpha, w, depth, ior, p, d, n, g, front, key):
    """Push the reflected, refracted and pass-through children of a hit; returns the new sp.

    n, g: shading and geometric normals, both turned to face the incoming direction d;
    front: the ray hit the outer side (it enters the object); key: the surface hit.
    """
    eps, cutoff = params[P_EPS], params[P_CUTOFF]
    kr, kt = materials[m, M_KR], materials[m, M_KT]
    if kt > 0.0 and alpha * w * kt >= cutoff:
        n1, n2 = ior, (materials[m, M_IOR] if front else 1.0)
        tx, ty, tz, cos_t, ok = refract(d[0], d[1], d[2], n[0], n[1], n[2], n1 / n2)
        if ok:
            wt = kt
            if params[P_FRESNEL] != 0.0:
                fr = schlick(-(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]), cos_t, n1, n2)
                kr, wt = kr + kt * fr, kt * (1.0 - fr)
            if alpha * w * wt >= cutoff:
                side = eps if tx * g[0] + ty * g[1] + tz * g[2] >= 0.0 else -eps
                sp = _push(rays, sp, p[0] + side * g[0], p[1] + side * g[1], p[2] + side * g[2],
                           tx, ty, tz, alpha * w * wt, depth + 1, n2)
        else:
            kr += kt  # total internal reflection: the transmitted energy is reflected
    if kr > 0.0 and alpha * w * kr >= cutoff:
        rx, ry, rz = reflect(d[0], d[1], d[2], n[0], n[1], n[2])
        side = eps if rx * g[0] + ry * g[1] + rz * g[2] >= 0.0 else -eps
        sp = _push(rays, sp, p[0] + side * g[0], p[1] + side * g[1], p[2] + side * g[2],
                   rx, ry, rz, alpha * w * kr, depth + 1, ior)
    if alpha < 1.0 and (1.0 - alpha) * w >= cutoff:  # seen through: the ray goes on unbent
        # past a triangle, from its near side (g faces the incoming ray) ignoring it: started
        # past it, the ray would skip a surface within eps behind (the floor under a glass
        # object's base); past a shape, which it may cross again, from its far side
        side = eps if key >= 0 else -eps
        sp = _push(rays, sp, p[0] + side * g[0], p[1] + side * g[1], p[2] + side * g[2],
                   d[0], d[1], d[2], (1.0 - alpha) * w, depth + 1, ior, key)
    return sp


@inline
def _shade_hit(geo, acc, shp, tab, params, view_row, kind, ident, bu, bv, p, d, bstack, tstack):
    """Local colour and the surface at a hit: (r, g, b, alpha, material, n (3), g (3), normal
    for the AOV (3), object, shadow rays cast, front); n and g turned to face the incoming d,
    front whether d hit the outer side."""
    materials = tab[0]
    srf = _surface(geo, shp, tab, kind, ident, bu, bv, p[0], p[1], p[2])
    m, obj = srf[11], srf[12]
    sign = -1.0 if d[0] * srf[3] + d[1] * srf[4] + d[2] * srf[5] > 0.0 else 1.0
    g = (sign * srf[3], sign * srf[4], sign * srf[5])
    n = (sign * srf[0], sign * srf[1], sign * srf[2])
    if n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0.0:
        n = g  # an interpolated normal turned away from the viewer: use the true one
    c = _base_color(tab, m, srf[6], srf[7])
    col = (c[0] * srf[8], c[1] * srf[9], c[2] * srf[10])
    model = int(materials[m, M_SHADING])
    cast = 0
    if model == SHADE_UNLIT:
        r, gr, b = col
    elif model == SHADE_NORMALS:
        r, gr, b = 0.5 * (srf[0] + 1.0), 0.5 * (srf[1] + 1.0), 0.5 * (srf[2] + 1.0)
    elif model == SHADE_DEPTH:
        z = -(view_row[0] * p[0] + view_row[1] * p[1] + view_row[2] * p[2] + view_row[3])
        r = gr = b = min(max((params[P_FAR] - z) / (params[P_FAR] - params[P_NEAR]), 0.0), 1.0)
    else:
        ns = g if model == SHADE_FLAT else n
        r, gr, b, cast = _local(geo, acc, shp, tab, params, p, ns, g, -d[0], -d[1], -d[2], m,
                                col, bstack, tstack)
    return r, gr, b, c[3], m, n, g, (srf[0], srf[1], srf[2]), obj, cast, sign > 0.0


@inline
def trace_sample(geo, acc, shp, tab, params, view_row, rays, bstack, tstack, ox, oy, oz, dx, dy,
                 dz, t_far, counts):
    """Colour of one camera ray and its primary hit: (r, g, b, hit, view depth, normal (3),
    object); view_row (4,) is row 2 of view_from_world (depth = -view_row . (p, 1)).

    rays (S, RAY_FIELDS) float64, bstack (D,) int32, tstack (D,) float64: scratch; counts
    (3,) int64 += rays traced: camera, secondary (reflected, refracted, seen-through), shadow.
    """
    r = g = b = 0.0
    first_t, first_obj, fx, fy, fz = MISS, -1, 0.0, 0.0, 0.0
    t_max, w, depth, ior = t_far, 1.0, 1.0, 1.0  # the camera ray ends at the far plane
    sp, first, more, skip = 0, True, True, NO_SKIP
    n_camera = n_other = n_shadow = 0
    while more:  # the ray in hand is traced; its children wait on the stack
        if first:
            n_camera += 1
        else:
            n_other += 1
        t, kind, ident, bu, bv, key = _closest(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack,
                                               tstack, skip)
        if kind < 0:
            r += w * params[P_BACKGROUND]
            g += w * params[P_BACKGROUND + 1]
            b += w * params[P_BACKGROUND + 2]
        else:
            p = (ox + t * dx, oy + t * dy, oz + t * dz)
            d = (dx, dy, dz)
            lr, lg, lb, alpha, m, n, gn, an, obj, cast, front = _shade_hit(
                geo, acc, shp, tab, params, view_row, kind, ident, bu, bv, p, d, bstack, tstack)
            n_shadow += cast
            if first:
                first_t = -(view_row[0] * p[0] + view_row[1] * p[1] + view_row[2] * p[2]
                            + view_row[3])
                first_obj, fx, fy, fz = obj, an[0], an[1], an[2]
            r += w * alpha * lr
            g += w * alpha * lg
            b += w * alpha * lb
            if depth < params[P_MAX_DEPTH]:
                sp = _spawn(rays, sp, params, tab[0], m, alpha, w, depth, ior, p, d, n, gn, front,
                            key)
        first = False
        more = sp > 0
        if more:
            sp -= 1
            ox, oy, oz = rays[sp, 0], rays[sp, 1], rays[sp, 2]
            dx, dy, dz = rays[sp, 3], rays[sp, 4], rays[sp, 5]
            t_max, w, depth, ior = rays[sp, 6], rays[sp, 7], rays[sp, 8], rays[sp, 9]
            skip = int(rays[sp, 10])
    counts[0] += n_camera
    counts[1] += n_other
    counts[2] += n_shadow
    return r, g, b, first_obj >= 0, first_t, fx, fy, fz, first_obj


@njit
def _clamp01(x):
    return min(max(x, 0.0), 1.0)


@inline
def _pixel(geo, acc, shp, tab, params, view_row, cam, rays, bstack, tstack, pix,
           width, height, n, jitter, seed, counts):
    """Pixel pix over n x n sub-pixel samples (a grid, or jittered within its cells): mean
    clamped colour (3), coverage, and the centre sample's (view depth, normal (3), object),
    object -2 when no sample lies at the centre (n even, or jittered)."""
    i = pix // width  # one integer division: it costs as much as a box test
    j = pix - i * width
    r = g = b = cover = 0.0
    aov = (np.inf, 0.0, 0.0, 0.0, -2)
    step = 1.0 / n
    for a in range(n):
        for c in range(n):
            k = a * n + c
            sx = hash_uniform(seed, pix, 2 * k) if jitter else 0.5
            sy = hash_uniform(seed, pix, 2 * k + 1) if jitter else 0.5
            o = camera_ray(cam, j + (c + sx) * step, i + (a + sy) * step)
            res = trace_sample(geo, acc, shp, tab, params, view_row, rays, bstack, tstack,
                               o[0], o[1], o[2], o[3], o[4], o[5], o[6], counts)
            r += _clamp01(res[0])
            g += _clamp01(res[1])
            b += _clamp01(res[2])
            cover += 1.0 if res[3] else 0.0
            if not jitter and 2 * a + 1 == n and 2 * c + 1 == n:
                aov = (res[4] if res[3] else np.inf, res[5], res[6], res[7], res[8])
    k = 1.0 / (n * n)
    return r * k, g * k, b * k, cover * k, aov


@inline
def _centre_hit(acc, shp, geo, tab, cam, view_row, bstack, tstack, pix, width,
                height):
    """The pixel centre's primary hit for the AOVs: (view depth, normal (3), object)."""
    i = pix // width
    j = pix - i * width
    o = camera_ray(cam, j + 0.5, i + 0.5)
    t, kind, ident, bu, bv, _ = _closest(acc, shp, o[0], o[1], o[2], o[3], o[4], o[5], o[6],
                                         bstack, tstack, NO_SKIP)
    if kind < 0:
        return np.inf, 0.0, 0.0, 0.0, -1
    p = (o[0] + t * o[3], o[1] + t * o[4], o[2] + t * o[5])
    srf = _surface(geo, shp, tab, kind, ident, bu, bv, p[0], p[1], p[2])
    z = -(view_row[0] * p[0] + view_row[1] * p[1] + view_row[2] * p[2] + view_row[3])
    return z, srf[0], srf[1], srf[2], srf[12]


CHUNK = 256  # pixels per parallel work item
MODE_COLOR, MODE_BOTH, MODE_AOV = 0, 1, 2  # what _render writes: colour, both, depth-normal-id


@njit
def _trace_chunk(q0, q1, pixels, width, height, n, jitter, seed, mode, positions, normals,
                 uvs, colors, faces, face_material, face_object, tangents, bitangents, boxes, links,
                 tri, sphere, prim, shape_type, shape_inv, shape_material, shape_object,
                 shape_bound, shape_fast, materials, lights, ambient, texels, levels, textures, cam_table, view_row,
                 params, rays, bstack, tstack, color, alpha, zbuf, normal, object_id, counts):
    """Pixels pixels[q0:q1]: one call per work item, every per-ray step inlined into it."""
    geo = (borrow(positions), borrow(normals), borrow(uvs), borrow(colors), borrow(faces),
           borrow(face_material), borrow(face_object), borrow(tangents), borrow(bitangents))
    acc = (borrow(boxes), borrow(links), borrow(tri), borrow(sphere), borrow(prim))
    shp = (borrow(shape_type), borrow(shape_inv), borrow(shape_material), borrow(shape_object),
           borrow(shape_bound), borrow(shape_fast))
    tab = (borrow(materials), borrow(lights), borrow(ambient), borrow(texels), borrow(levels),
           borrow(textures))
    m, vr, prm = borrow(cam_table), borrow(view_row), borrow(params)
    rs, bs, ts, cnt = borrow(rays), borrow(bstack), borrow(tstack), borrow(counts)
    for q in range(q0, q1):
        pix = pixels[q]
        aov = (np.inf, 0.0, 0.0, 0.0, -2)
        if mode != MODE_AOV:
            r, g, b, cov, aov = _pixel(geo, acc, shp, tab, prm, vr, m, rs, bs, ts, pix, width,
                                       height, n, jitter, seed, cnt)
            color[pix, 0], color[pix, 1], color[pix, 2] = r, g, b
            alpha[pix] = cov
        if mode != MODE_COLOR:
            if aov[4] == -2:
                aov = _centre_hit(acc, shp, geo, tab, m, vr, bs, ts, pix, width, height)
            zbuf[pix] = aov[0]
            normal[pix, 0], normal[pix, 1], normal[pix, 2] = aov[1], aov[2], aov[3]
            object_id[pix] = aov[4]


@pjit
def _render(pixels, width, height, n, jitter, seed, mode, positions, normals, uvs, colors,
            faces, face_material, face_object, tangents, bitangents, boxes, links, tri, sphere,
            prim, depth, shape_type, shape_inv, shape_material, shape_object, shape_bound,
            shape_fast, materials, lights,
            ambient, texels, levels, textures, cam_table, view_row, params, color, alpha,
            zbuf, normal, object_id, counts):
    """Trace the pixels listed in pixels (P,) int64 (row-major ids) with n x n samples each.

    Geometry as in RenderScene (tangents, bitangents (M, 3) or (0, 3)); boxes, links, tri,
    sphere, prim, depth the BVH over the triangles that are not analytic shapes; shape_inv
    (s, 4, 4) object_from_world, shape_bound (s, 4) a bounding ball per shape (radius < 0:
    none), shape_fast (s, 6) the world-space forms (see FAST_SPHERE); the tables of
    durer.kernels.layout with the ambient lights folded into ambient (3,); cam_table (6, 3)
    (see camera_ray); view_row (4,); params (P_FIELDS,). Fills, at each listed pixel, color
    (h w, 3) float32 and alpha (h w,) float32 (mode MODE_COLOR or MODE_BOTH), zbuf (h w,)
    float32 view depth, normal (h w, 3) float32 and object_id (h w,) int32 (MODE_AOV,
    MODE_BOTH); counts (chunks, 3) int64: rays traced per work item (camera, secondary,
    shadow).
    """
    cap = 3 * int(params[P_MAX_DEPTH]) + 3  # each level leaves at most two siblings pending
    n_pix = pixels.shape[0]
    for ch in prange((n_pix + CHUNK - 1) // CHUNK):
        rays = np.empty((cap, RAY_FIELDS))
        bstack = np.empty(depth + 1, np.int32)
        tstack = np.empty(depth + 1)
        _trace_chunk(ch * CHUNK, min(n_pix, (ch + 1) * CHUNK), pixels, width, height, n, jitter,
                     seed, mode, positions, normals, uvs, colors, faces, face_material,
                     face_object, tangents, bitangents, boxes, links, tri, sphere, prim,
                     shape_type, shape_inv, shape_material, shape_object, shape_bound,
                     shape_fast, materials, lights, ambient, texels, levels, textures, cam_table,
                     view_row, params, rays, bstack, tstack, color, alpha, zbuf, normal,
                     object_id, counts[ch])


def render_kernel(*args):
    """:func:`_render` with pixels handed out ``CHUNK`` at a time as threads become free:
    pixels differ in cost (glass, mirrors, background), a static split leaves a thread idle."""
    return scheduled(_render, 1, *args)


@njit
def edge_pixels(color, width, height, threshold):
    """Pixels whose clamped colour differs from the left or the upper neighbour's by more
    than threshold (summed over the channels): POV-Ray's adaptive anti-aliasing, method 1.

    color (h w, 3) float32. Returns (k,) int64 row-major pixel ids.
    """
    flag = np.zeros(width * height, np.bool_)
    count = 0
    for pix in range(width * height):
        i, j = pix // width, pix % width
        for nb in (pix - 1 if j > 0 else -1, pix - width if i > 0 else -1):
            if nb >= 0 and not flag[pix]:
                d = 0.0
                for c in range(3):
                    d += abs(_clamp01(color[pix, c]) - _clamp01(color[nb, c]))
                if d > threshold:
                    flag[pix] = True
                    count += 1
    out = np.empty(count, np.int64)
    k = 0
    for pix in range(width * height):
        if flag[pix]:
            out[k] = pix
            k += 1
    return out

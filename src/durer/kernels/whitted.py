"""The recursive (Whitted 1980) ray tracer, iterative: an explicit stack of rays per sample.

The recursion driver; what a ray hits is durer.kernels.surface, the local lighting
durer.kernels.lighting, Snell and Fresnel durer.kernels.optics, camera rays and samples
durer.kernels.sampling.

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


import numba
import numpy as np

from durer.kernels._jit import inline, njit, pjit, prange
from durer.kernels.intersect import (
    MISS,
    borrow,
    claim,
)
from durer.kernels.layout import (
    M_IOR,
    M_KR,
    M_KT,
)
from durer.kernels.lighting import (  # the settings table and light_term are re-exported
    P_BACKGROUND,
    P_CUTOFF,
    P_EPS,
    P_FAR,
    P_FIELDS,
    P_FRESNEL,
    P_MAX_DEPTH,
    P_NEAR,
    P_SHADOWS,
    P_TRANSPARENT,
    _shade_hit,
    light_term,
)
from durer.kernels.optics import reflect, refract, schlick
from durer.kernels.sampling import _clamp01, camera_ray, edge_pixels, hash_uniform
from durer.kernels.surface import (
    FAST_GENERAL,
    FAST_PLANE,
    FAST_SPHERE,
    NO_SKIP,
    _closest,
    _surface,
)

__all__ = [
    "CHUNK",
    "FAST_GENERAL",
    "FAST_PLANE",
    "FAST_SPHERE",
    "MODE_AOV",
    "MODE_BOTH",
    "MODE_COLOR",
    "P_BACKGROUND",
    "P_CUTOFF",
    "P_EPS",
    "P_FAR",
    "P_FIELDS",
    "P_FRESNEL",
    "P_MAX_DEPTH",
    "P_NEAR",
    "P_SHADOWS",
    "P_TRANSPARENT",
    "RAY_FIELDS",
    "camera_ray",
    "edge_pixels",
    "hash_uniform",
    "light_term",
    "reflect",
    "refract",
    "render_kernel",
    "schlick",
    "trace_sample",
]

RAY_FIELDS = 11  # a stacked ray: origin (3), direction (3), t_max, weight, depth, medium ior,
#   and the key of the surface it must not hit again (see _closest)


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





@inline
def _pixel(geo, acc, shp, tab, params, view_row, cam, rays, bstack, tstack, pix,
           width, height, n, jitter, seed, counts, centre):
    """Pixel pix over n x n sub-pixel samples (a grid, or jittered within its cells): mean
    clamped colour (3), coverage, and the centre sample's (view depth, normal (3), object),
    object -2 when no sample lies at the centre (n even, or jittered). centre: the camera ray
    through the pixel centre (7,) (see camera_ray), used for one sample, not jittered."""
    one = n == 1 and not jitter
    i = 0 if one else pix // width  # one integer division: it costs as much as a box test
    j = pix - i * width
    r = g = b = cover = 0.0
    aov = (np.inf, 0.0, 0.0, 0.0, -2)
    step = 1.0 / n
    for a in range(n):
        for c in range(n):
            k = a * n + c
            sx = hash_uniform(seed, pix, 2 * k) if jitter else 0.5
            sy = hash_uniform(seed, pix, 2 * k + 1) if jitter else 0.5
            o = ((centre[0], centre[1], centre[2], centre[3], centre[4], centre[5], centre[6])
                 if one else camera_ray(cam, j + (c + sx) * step, i + (a + sy) * step))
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
                 params, rays, bstack, tstack, centres, color, alpha, zbuf, normal, object_id,
                 counts):
    """Pixels pixels[q0:q1] (q0..q1 - 1 themselves when pixels is empty): one call per work
    item, every per-ray step inlined into it. centres (CHUNK, 7) scratch: with one sample per
    pixel, the camera rays of the chunk are made first, in a loop of their own, where the
    square roots and divisions of successive rays overlap (WHITTED 1 spp 5-8 % faster)."""
    geo = (borrow(positions), borrow(normals), borrow(uvs), borrow(colors), borrow(faces),
           borrow(face_material), borrow(face_object), borrow(tangents), borrow(bitangents))
    acc = (borrow(boxes), borrow(links), borrow(tri), borrow(sphere), borrow(prim))
    shp = (borrow(shape_type), borrow(shape_inv), borrow(shape_material), borrow(shape_object),
           borrow(shape_bound), borrow(shape_fast))
    tab = (borrow(materials), borrow(lights), borrow(ambient), borrow(texels), borrow(levels),
           borrow(textures))
    m, vr, prm = borrow(cam_table), borrow(view_row), borrow(params)
    rs, bs, ts, cnt = borrow(rays), borrow(bstack), borrow(tstack), borrow(counts)
    listed = pixels.shape[0] > 0
    cr = borrow(centres)
    if n == 1 and not jitter and mode != MODE_AOV:
        i = q0 // width  # the row and column of pixel q0, then of the next ones
        j = q0 - i * width
        for q in range(q0, q1):
            if listed:
                pix = pixels[q]
                i = pix // width
                j = pix - i * width
            o = camera_ray(m, j + 0.5, i + 0.5)
            for f in range(7):
                cr[q - q0, f] = o[f]
            j += 1
            if j == width:
                i, j = i + 1, 0
    for q in range(q0, q1):
        pix = pixels[q] if listed else q
        aov = (np.inf, 0.0, 0.0, 0.0, -2)
        if mode != MODE_AOV:
            r, g, b, cov, aov = _pixel(geo, acc, shp, tab, prm, vr, m, rs, bs, ts, pix, width,
                                       height, n, jitter, seed, cnt, cr[q - q0])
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
            zbuf, normal, object_id, counts, workers):
    """Trace the pixels listed in pixels (P,) int64 (row-major ids), all of them when it is
    empty, with n x n samples each.

    Geometry as in RenderScene (tangents, bitangents (M, 3) or (0, 3)); boxes, links (both
    flattened), tri, sphere, prim, depth the BVH over the triangles that are not analytic
    shapes; shape_inv (s, 4, 4) object_from_world, shape_bound (s, 4) a bounding ball per shape
    (radius < 0: none), shape_fast (s, 6) the world-space forms (see FAST_SPHERE); the tables of
    durer.kernels.layout with the ambient lights folded into ambient (3,); cam_table (6, 3) (see
    camera_ray); view_row (4,); params (P_FIELDS,). Fills, at each listed pixel, color (h w, 3)
    float32 and alpha (h w,) float32 (mode MODE_COLOR or MODE_BOTH), zbuf (h w,) float32 view
    depth, normal (h w, 3) float32 and object_id (h w,) int32 (MODE_AOV, MODE_BOTH); counts
    (chunks, 3) int64: rays traced per work item (camera, secondary, shadow); workers the number
    of threads.
    """
    cap = 3 * int(params[P_MAX_DEPTH]) + 3  # each level leaves at most two siblings pending
    n_pix = pixels.shape[0] if pixels.shape[0] > 0 else width * height
    n_chunks, counter = (n_pix + CHUNK - 1) // CHUNK, np.zeros(1, np.int64)
    for _ in prange(workers):  # the threads share out the chunks (claim)
        rays = np.empty((cap, RAY_FIELDS))
        bstack = np.empty(depth + 1, np.int32)
        tstack = np.empty(depth + 1)
        tally = np.zeros(3, np.int64)  # this thread's, not a row that shares a cache line
        centres = np.empty((CHUNK, 7))
        ch = claim(counter)
        while ch < n_chunks:
            tally[0], tally[1], tally[2] = 0, 0, 0
            _trace_chunk(ch * CHUNK, min(n_pix, (ch + 1) * CHUNK), pixels, width, height, n,
                         jitter, seed, mode, positions, normals, uvs, colors, faces,
                         face_material, face_object, tangents, bitangents, boxes, links, tri,
                         sphere, prim, shape_type, shape_inv, shape_material, shape_object,
                         shape_bound, shape_fast, materials, lights, ambient, texels, levels,
                         textures, cam_table, view_row, params, rays, bstack, tstack, centres,
                         color, alpha, zbuf, normal, object_id, tally)
            counts[ch, 0], counts[ch, 1], counts[ch, 2] = tally[0], tally[1], tally[2]
            ch = claim(counter)


def render_kernel(*args):
    """:func:`_render`: its threads claim ``CHUNK`` pixels at a time as they become free
    (pixels differ in cost: glass, mirrors, background; a static split leaves a thread idle)."""
    return _render(*args, numba.get_num_threads())

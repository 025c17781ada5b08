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
off the surface, on the side they travel to, by an offset scaled to the hit's magnitude
(durer.kernels.surface), so they do not hit it again. Shading models (M_SHADING): PHONG and
GOURAUD light every hit with its interpolated normal, FLAT with the face's geometric normal
(at the hit, not at the face's centroid), UNLIT, NORMALS and DEPTH give what the rasterizer
gives. Trilinear textures are read at the level of detail of the ray's footprint
(_footprint).

The camera ray, and its pass-through children while it goes on unbent ("straight"), are what
the rasterizer's pixels see: they are culled by P_CULL, end at the far plane, and the weight
of those that reach nothing is the sample's transmittance (1 - coverage). Reflected,
refracted and shadow rays are never culled.
"""

from __future__ import annotations

import numpy as np

from durer.kernels._intrinsics import borrow, claim
from durer.kernels._jit import get_num_threads, inline, njit, pjit, prange
from durer.kernels.intersect import CULL_NONE, MISS
from durer.kernels.layout import M_IOR, M_KR, M_KT, M_OPACITY
from durer.kernels.lighting import (  # the settings table, re-exported for render.raytrace
    P_BACKGROUND,
    P_CULL,
    P_CUTOFF,
    P_FAR,
    P_FIELDS,
    P_FOOT0,
    P_FOOT1,
    P_FRESNEL,
    P_MAX_DEPTH,
    P_NEAR,
    P_SHADOWS,
    P_TRANSPARENT,
    shade_hit,
)
from durer.kernels.optics import reflect, refract, schlick
from durer.kernels.records import Accel, Geometry, Shapes, Tables
from durer.kernels.sampling import camera_ray, edge_pixels, hash_uniform
from durer.kernels.scalar import clamp01
from durer.kernels.surface import (
    FAST_AXES,
    FAST_COLUMNS,
    FAST_CULLABLE,
    FAST_EXTENT,
    FAST_GENERAL,
    FAST_PLANE,
    FAST_SPHERE,
    NO_FOOT,
    NO_SKIPS,
    closest_hit,
    hit_point,
    lift,
    lod_material,
    surface_at,
)

__all__ = [
    "CHUNK",
    "FAST_AXES",
    "FAST_COLUMNS",
    "FAST_CULLABLE",
    "FAST_EXTENT",
    "FAST_GENERAL",
    "FAST_PLANE",
    "FAST_SPHERE",
    "MODE_AOV",
    "MODE_COLOR",
    "P_BACKGROUND",
    "P_CULL",
    "P_CUTOFF",
    "P_FAR",
    "P_FIELDS",
    "P_FOOT0",
    "P_FOOT1",
    "P_FRESNEL",
    "P_MAX_DEPTH",
    "P_NEAR",
    "P_SHADOWS",
    "P_TRANSPARENT",
    "RAY_FIELDS",
    "edge_pixels",
    "render_kernel",
    "trace_sample",
]

RAY_FIELDS = 14  # a stacked ray: origin (3), direction (3), t_max, weight, depth, medium ior,
#   the keys of the two surfaces it must not hit again (see closest_hit), the path length from
#   the camera to its origin, and whether it is the camera ray itself, gone on unbent (straight)


@inline
def _push(rays, sp, o, d, t_max, weight, depth, ior, skip, path, straight):
    """Push a ray onto the stack if there is room; returns the new stack size."""
    if sp < rays.shape[0]:
        rays[sp, 0], rays[sp, 1], rays[sp, 2] = o
        rays[sp, 3], rays[sp, 4], rays[sp, 5] = d
        rays[sp, 6], rays[sp, 7], rays[sp, 8], rays[sp, 9] = t_max, weight, depth, ior
        rays[sp, 10], rays[sp, 11] = skip
        rays[sp, 12], rays[sp, 13] = path, 1.0 if straight else 0.0
        sp += 1
    return sp


@inline
def _spawn(rays, sp, params, materials, m, alpha, w, depth, ior, p, mag, d, n, g, front, key,
           skip, path, straight, t_rest):
    """Push the reflected, refracted and pass-through children of a hit; returns the new sp.

    n, g: shading and geometric normals, both turned to face the incoming direction d;
    front: the ray hit the outer side (it enters the object); key: the surface hit, skip the
    pair the ray itself ignored (its pass-through child ignores key and skip[0]); mag: the
    hit's magnitude (see hit_point); path: the path length from the camera to the hit;
    straight, t_rest: the ray is the camera ray gone on unbent, with t_rest left to the far
    plane (its pass-through child stays so: culled, ended at the far plane, its coverage
    counted).
    """
    cutoff = params[P_CUTOFF]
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
                side = 1.0 if tx * g[0] + ty * g[1] + tz * g[2] >= 0.0 else -1.0
                sp = _push(rays, sp, lift(p, g, side, mag), (tx, ty, tz), MISS, alpha * w * wt,
                           depth + 1, n2, NO_SKIPS, path, False)
        else:
            kr += kt  # total internal reflection: the transmitted energy is reflected
    if kr > 0.0 and alpha * w * kr >= cutoff:
        rx, ry, rz = reflect(d[0], d[1], d[2], n[0], n[1], n[2])
        side = 1.0 if rx * g[0] + ry * g[1] + rz * g[2] >= 0.0 else -1.0
        sp = _push(rays, sp, lift(p, g, side, mag), (rx, ry, rz), MISS, alpha * w * kr,
                   depth + 1, ior, NO_SKIPS, path, False)
    if alpha < 1.0 and (1.0 - alpha) * w >= cutoff:  # seen through: the ray goes on unbent
        sp = _push(rays, sp, _through(p, g, key, mag), d, t_rest if straight else MISS,
                   (1.0 - alpha) * w, depth + 1, ior, (key, skip[0]), path, straight)
    return sp


@inline
def _through(p, g, key, mag):
    """Where a ray seen through the surface at p goes on from (g facing the incoming ray):
    past a triangle, from its near side, ignoring it (started past it, the ray would skip a
    surface just behind: the floor under a glass object's base); past a shape, which it may
    cross again, from its far side."""
    return lift(p, g, 1.0 if key >= 0 else -1.0, mag)


@njit
def _footprint(cam, params, step, straight, path, t, t_max, d):
    """The ray footprint at a hit t along the ray (see durer.kernels.surface): a (3), b (3), d.

    The camera ray, also gone on through surfaces (straight), has the exact ray differentials
    of the camera: the change of its point at the same fraction s of the way from the near to
    the far plane per pixel step, cam[1] + s cam[4] and cam[2] + s cam[5] (s from the path
    length: path + t_max is the far plane's distance). A reflected or refracted ray carries a
    cone of the camera's spread instead, P_FOOT0 + P_FOOT1 x path length wide, across d (exact
    after flat mirrors, an estimate after curved ones). step: the sample spacing, in pixels."""
    if straight:
        s = (path + t) / (path + t_max)
        return ((cam[1, 0] + s * cam[4, 0]) * step, (cam[1, 1] + s * cam[4, 1]) * step,
                (cam[1, 2] + s * cam[4, 2]) * step, (cam[2, 0] + s * cam[5, 0]) * step,
                (cam[2, 1] + s * cam[5, 1]) * step, (cam[2, 2] + s * cam[5, 2]) * step,
                d[0], d[1], d[2])
    wide = (params[P_FOOT0] + params[P_FOOT1] * (path + t)) * step
    sg = 1.0 if d[2] >= 0.0 else -1.0  # an orthonormal basis around d (Duff et al. 2017)
    k = -1.0 / (sg + d[2])
    c = d[0] * d[1] * k
    return (wide * (1.0 + sg * d[0] * d[0] * k), wide * sg * c, -wide * sg * d[0],
            wide * c, wide * (sg + d[1] * d[1] * k), -wide * d[1], d[0], d[1], d[2])


@inline
def _material_of(geo, shp, kind, ident):
    return geo.face_material[ident] if kind == 0 else shp.material[ident]


@inline
def trace_sample(geo, acc, shp, tab, params, view_row, cam, step, rays, bstack, tstack, ox, oy,
                 oz, dx, dy, dz, t_far, counts):
    """Colour of one camera ray: (r, g, b, transmittance), the transmittance the weight of the
    camera ray that reached nothing through the surfaces it crossed unbent (1 - coverage).

    view_row (4,) is row 2 of view_from_world (depth = -view_row . (p, 1)); cam (6, 3) the
    camera table (see camera_ray); step the sample spacing in pixels (texture footprints).
    rays (S, RAY_FIELDS) float64, bstack (D,) int32, tstack (D,) float64: scratch; counts
    (3,) int64 += rays traced: camera, secondary (reflected, refracted, seen-through), shadow.
    The camera ray and its pass-through children are culled by P_CULL and end at the far plane.
    """
    r = g = b = seen = 0.0
    t_max, w, depth, ior, path = t_far, 1.0, 1.0, 1.0, 0.0  # the camera ray ends at the far plane
    sp, first, more, skip, straight = 0, True, True, NO_SKIPS, True
    cull, materials = int(params[P_CULL]), tab.materials
    n_camera = n_other = n_shadow = 0
    while more:  # the ray in hand is traced; its children wait on the stack
        if first:
            n_camera += 1
        else:
            n_other += 1
        t, kind, ident, bu, bv, key = closest_hit(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack,
                                               tstack, skip, cull if straight else CULL_NONE)
        if kind < 0:
            r += w * params[P_BACKGROUND]
            g += w * params[P_BACKGROUND + 1]
            b += w * params[P_BACKGROUND + 2]
            seen += w if straight else 0.0
        else:
            px, py, pz, mag = hit_point(acc, kind, key, bu, bv, ox, oy, oz, dx, dy, dz, t)
            p, d = (px, py, pz), (dx, dy, dz)
            foot = NO_FOOT
            if lod_material(materials, _material_of(geo, shp, kind, ident)):
                foot = _footprint(cam, params, step, straight, path, t, t_max, d)
            lr, lg, lb, alpha, m, n, gn, cast, front = shade_hit(
                geo, acc, shp, tab, params, view_row, kind, ident, key, bu, bv, p, mag, d, foot,
                bstack, tstack)
            n_shadow += cast
            r += w * alpha * lr
            g += w * alpha * lg
            b += w * alpha * lb
            if depth < params[P_MAX_DEPTH]:
                sp = _spawn(rays, sp, params, materials, m, alpha, w, depth, ior, p, mag, d, n,
                            gn, front, key, skip, path + t, straight, t_max - t)
        first = False
        more = sp > 0
        if more:
            sp -= 1
            ox, oy, oz = rays[sp, 0], rays[sp, 1], rays[sp, 2]
            dx, dy, dz = rays[sp, 3], rays[sp, 4], rays[sp, 5]
            t_max, w, depth, ior = rays[sp, 6], rays[sp, 7], rays[sp, 8], rays[sp, 9]
            skip = (int(rays[sp, 10]), int(rays[sp, 11]))
            path, straight = rays[sp, 12], rays[sp, 13] != 0.0
    counts[0] += n_camera
    counts[1] += n_other
    counts[2] += n_shadow
    return r, g, b, seen


@inline
def _pixel(geo, acc, shp, tab, params, view_row, cam, rays, bstack, tstack, pix,
           width, height, n, jitter, seed, counts, centre):
    """Pixel pix over n x n sub-pixel samples (a grid, or jittered within its cells): mean
    clamped colour (3) and coverage (the mean of 1 - transmittance: a transparent surface over
    nothing covers by its opacity, as the rasterizer blends it). centre: the camera ray through
    the pixel centre (7,) (see camera_ray), used for one sample, not jittered."""
    one = n == 1 and not jitter
    i = 0 if one else pix // width  # one integer division: it costs as much as a box test
    j = pix - i * width
    r = g = b = cover = 0.0
    step = 1.0 / n
    for a in range(n):
        for c in range(n):
            k = a * n + c
            sx = hash_uniform(seed, pix, 2 * k) if jitter else 0.5
            sy = hash_uniform(seed, pix, 2 * k + 1) if jitter else 0.5
            o = ((centre[0], centre[1], centre[2], centre[3], centre[4], centre[5], centre[6])
                 if one else camera_ray(cam, j + (c + sx) * step, i + (a + sy) * step))
            res = trace_sample(geo, acc, shp, tab, params, view_row, cam, step, rays, bstack,
                               tstack, o[0], o[1], o[2], o[3], o[4], o[5], o[6], counts)
            r += clamp01(res[0])
            g += clamp01(res[1])
            b += clamp01(res[2])
            cover += 1.0 - res[3]
    k = 1.0 / (n * n)
    return r * k, g * k, b * k, cover * k


@njit
def _centre_hit(acc, shp, geo, tab, params, cam, view_row, bstack, tstack, pix, width):
    """The AOVs of pixel pix: (view depth, normal (3), object) of the first opaque surface
    (material opacity 1) that the ray through its centre meets, culled as camera rays are;
    surfaces seen through (opacity < 1) add to the colour and the coverage only, as in the
    rasterizer, where they are blended without writing its buffers. (inf, 0, 0, 0, -1): none
    within P_MAX_DEPTH surfaces, before the far plane. A call, not inlined: it compiles apart
    from the colour pass (the arrays are borrowed: no reference counts)."""
    i = pix // width
    j = pix - i * width
    ox, oy, oz, dx, dy, dz, t_max = camera_ray(cam, j + 0.5, i + 0.5)
    skip, cull = NO_SKIPS, int(params[P_CULL])
    for _ in range(int(params[P_MAX_DEPTH])):
        t, kind, ident, bu, bv, key = closest_hit(acc, shp, ox, oy, oz, dx, dy, dz, t_max, bstack,
                                               tstack, skip, cull)
        if kind < 0:
            break
        px, py, pz, mag = hit_point(acc, kind, key, bu, bv, ox, oy, oz, dx, dy, dz, t)
        srf = surface_at(geo, shp, tab, kind, ident, bu, bv, px, py, pz, NO_FOOT)
        if tab.materials[srf.material, M_OPACITY] >= 1.0:
            z = -(view_row[0] * px + view_row[1] * py + view_row[2] * pz + view_row[3])
            return z, srf.n[0], srf.n[1], srf.n[2], srf.object
        g = srf.g
        sign = -1.0 if dx * g[0] + dy * g[1] + dz * g[2] > 0.0 else 1.0
        ox, oy, oz = _through((px, py, pz), (sign * g[0], sign * g[1], sign * g[2]), key, mag)
        t_max, skip = t_max - t, (key, skip[0])
    return np.inf, 0.0, 0.0, 0.0, -1


CHUNK = 256  # pixels per parallel work item
MODE_COLOR, MODE_AOV = 0, 2  # what _render writes: colour and coverage, or depth-normal-id


@njit
def _trace_chunk(q0, q1, pixels, width, height, n, jitter, seed, mode, positions, normals,
                 uvs, colors, faces, face_material, face_object, tangents, bitangents, boxes,
                 links, tri, sphere, prim, cullable, corners, shape_type, shape_inv, shape_material,
                 shape_object, shape_bound, shape_fast, materials, lights, ambient, texels,
                 levels, textures, cam_table, view_row, params, rays, bstack, tstack, centres,
                 color, alpha, zbuf, normal, object_id, counts):
    """Pixels pixels[q0:q1] (q0..q1 - 1 themselves when pixels is empty): one call per work
    item, every per-ray step inlined into it. centres (CHUNK, 7) scratch: with one sample per
    pixel, the camera rays of the chunk are made first, in a loop of their own, where the
    square roots and divisions of successive rays overlap (WHITTED 1 spp 5-8 % faster)."""
    geo = Geometry(borrow(positions), borrow(normals), borrow(uvs), borrow(colors),
                   borrow(faces), borrow(face_material), borrow(face_object), borrow(tangents),
                   borrow(bitangents))
    acc = Accel(borrow(boxes), borrow(links), borrow(tri), borrow(sphere), borrow(prim),
                borrow(cullable), borrow(face_object), borrow(corners))
    shp = Shapes(borrow(shape_type), borrow(shape_inv), borrow(shape_material),
                 borrow(shape_object), borrow(shape_bound), borrow(shape_fast))
    tab = Tables(borrow(materials), borrow(lights), borrow(ambient), borrow(texels),
                 borrow(levels), borrow(textures))
    m, vr, prm = borrow(cam_table), borrow(view_row), borrow(params)
    rs, bs, ts, cnt = borrow(rays), borrow(bstack), borrow(tstack), borrow(counts)
    listed = pixels.shape[0] > 0
    cr = borrow(centres)
    if n == 1 and not jitter and mode == MODE_COLOR:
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
        if mode == MODE_COLOR:
            r, g, b, cov = _pixel(geo, acc, shp, tab, prm, vr, m, rs, bs, ts, pix, width,
                                  height, n, jitter, seed, cnt, cr[q - q0])
            color[pix, 0], color[pix, 1], color[pix, 2] = r, g, b
            alpha[pix] = cov
        else:
            aov = _centre_hit(acc, shp, geo, tab, prm, m, vr, bs, ts, pix, width)
            zbuf[pix] = aov[0]
            normal[pix, 0], normal[pix, 1], normal[pix, 2] = aov[1], aov[2], aov[3]
            object_id[pix] = aov[4]


@pjit
def _render(pixels, width, height, n, jitter, seed, mode, positions, normals, uvs, colors,
            faces, face_material, face_object, tangents, bitangents, boxes, links, tri, sphere,
            prim, cullable, corners, depth, shape_type, shape_inv, shape_material, shape_object,
            shape_bound, shape_fast, materials, lights, ambient, texels, levels, textures,
            cam_table, view_row, params, color, alpha, zbuf, normal, object_id, counts, workers):
    """Trace the pixels listed in pixels (P,) int64 (row-major ids), all of them when it is
    empty, with n x n samples each.

    Geometry as in RenderScene (tangents, bitangents (M, 3) or (0, 3)); boxes, links (both
    flattened), tri, sphere, prim, depth the BVH over the triangles that are not analytic
    shapes, cullable (m,) uint8 their back-face culling flags and corners (m, 3) int32 their
    vertex ids (both in leaf order); shape_inv (s, 4, 4)
    object_from_world, shape_bound (s, 4) a bounding ball per shape (radius < 0: none),
    shape_fast (s, FAST_COLUMNS) the world-space forms (see FAST_SPHERE); the tables of
    durer.kernels.layout with the ambient lights folded into ambient (3,); cam_table (6, 3) (see
    camera_ray); view_row (4,); params (P_FIELDS,). Fills, at each listed pixel, color (h w, 3)
    float32 and alpha (h w,) float32 (mode MODE_COLOR), or zbuf (h w,) float32 view depth,
    normal (h w, 3) float32 and object_id (h w,) int32 (MODE_AOV); counts (chunks, 3) int64:
    rays traced per work item (camera, secondary, shadow); workers the number of threads.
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
                         sphere, prim, cullable, corners, shape_type, shape_inv, shape_material,
                         shape_object, shape_bound, shape_fast, materials, lights, ambient,
                         texels, levels, textures, cam_table, view_row, params, rays, bstack,
                         tstack, centres, color, alpha, zbuf, normal, object_id, tally)
            counts[ch, 0], counts[ch, 1], counts[ch, 2] = tally[0], tally[1], tally[2]
            ch = claim(counter)


def render_kernel(*args):
    """:func:`_render`: its threads claim ``CHUNK`` pixels at a time as they become free
    (pixels differ in cost: glass, mirrors, background; a static split leaves a thread idle)."""
    return _render(*args, get_num_threads())

"""Local lighting of a ray-traced hit: the rasterizer's equation, one light at a time (the
same durer.kernels.scalar.light_term that durer.kernels.shade sums), with a shadow ray per
light (opaque, or through transparent occluders).

    Ie + C (ka Ia + sum_L S_L D_L) + sum_L S_L Spec_L

with S_L the shadow ray's verdict (1 lit, 0 blocked; with transparent shadows the product of
the occluders' transmittances). Shading models (M_SHADING): PHONG and GOURAUD light every hit
with its interpolated normal, FLAT with the face's geometric normal (at the hit), UNLIT,
NORMALS and DEPTH give what the rasterizer gives.

A shadow ray ignores the triangle it leaves (a flat face cannot shade itself) and, from a
smooth-shaded triangle that the light grazes (g.L < RAISE_BAND, g the face's normal), starts
at the shadow-terminator point of :func:`_terminator`, blended in as g.L falls to 0. Where
the light grazes it (N.L < RING_BAND, N the shading normal), nor does a smooth-shaded face's
shadow ray stop at the faces that share a corner with it: they stand for the same smooth
surface, which its shading normal says faces the light (the raised point lifts it over convex
neighbours only; saddles and the pits of a noisy scan left dark specks).
"""

from __future__ import annotations

from durer.kernels._jit import inline, njit
from durer.kernels.intersect import CULL_NONE, NO_RING
from durer.kernels.layout import (
    L_SHADOWS,
    M_EMISSIVE,
    M_KA,
    M_KD,
    M_KS,
    M_KT,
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
from durer.kernels.scalar import light_term, whole_exponent
from durer.kernels.surface import (
    NO_FOOT,
    NO_SKIP,
    base_color,
    closest_hit,
    hit_point,
    lift,
    shadow_blocked,
    surface_at,
)

__all__ = [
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
]


RAISE_BAND = 0.1  # g.L under which a shadow ray starts from the raised point (fully at g.L <= 0)
RING_BAND = 0.5  # N.L under which a shadow ray passes over the faces around its own

# params (P_FIELDS,) float64: the scalar settings of a render, by column
P_MAX_DEPTH, P_CUTOFF, P_SHADOWS, P_TRANSPARENT, P_FRESNEL = 0, 1, 2, 3, 4
P_CULL = 5  # CULL_* of durer.kernels.intersect, for camera rays
P_BACKGROUND = 6  # 6..8
P_NEAR, P_FAR = 9, 10
P_FOOT0, P_FOOT1 = 11, 12  # a secondary ray's footprint: P_FOOT0 + P_FOOT1 x path length, per pixel
P_FIELDS = 13


@njit
def _transmittance(geo, acc, shp, tab, ox, oy, oz, dx, dy, dz, dist, cutoff, bstack, tstack,
                   skip, ring):
    """The share of light that reaches along a shadow ray through transparent occluders: the
    product over the surfaces crossed of (1 - alpha) + alpha kt; 0 at the first opaque one.
    The triangle whose key is ``skip`` (the one the ray leaves) is ignored, and with ring the
    triangles that share a corner with it (see durer.kernels.surface.shadow_blocked).

    Past a triangle the ray goes on from the side it arrived at, ignoring that triangle: had it
    started past it, it would miss whatever lies just behind (a glass object standing on the
    floor would cast no shadow of its base). Past a shape, which it may cross again, it starts
    beyond the surface. A call of its own, not inlined: the kernel compiles faster, and the
    arrays are borrowed (durer.kernels._intrinsics.borrow), so the call counts no references."""
    materials = tab.materials
    f = 1.0
    skips = (skip, NO_SKIP)
    while f >= cutoff:
        t, kind, ident, bu, bv, key = closest_hit(acc, shp, ox, oy, oz, dx, dy, dz, dist, bstack,
                                               tstack, skips, CULL_NONE, ring)
        if kind < 0:
            break
        skips = (key, skips[0])
        px, py, pz, mag = hit_point(acc, kind, key, bu, bv, ox, oy, oz, dx, dy, dz, t)
        srf = surface_at(geo, shp, tab, kind, ident, bu, bv, px, py, pz, NO_FOOT)
        m, g = srf.material, srf.g
        alpha = base_color(tab, m, srf.u, srf.v, (0.0, 0.0, 0.0, 0.0))[3]
        f *= (1.0 - alpha) + alpha * materials[m, M_KT]
        side = 1.0 if g[0] * dx + g[1] * dy + g[2] * dz > 0.0 else -1.0  # far side
        side = -side if key >= 0 else side  # a triangle: the arrival side
        ox, oy, oz = lift((px, py, pz), g, side, mag)
        dist -= t
    return f if f >= cutoff else 0.0


@njit
def _terminator(positions, normals, faces, f, bu, bv, p, sign):
    """The shadow-ray origin of a point p of triangle f seen from the side ``sign`` (+1 front,
    -1 back) of its vertex normals (Hanika 2021, "Hacking the Shadow Terminator", Ray Tracing
    Gems II ch. 4): p raised to the tangent plane of each corner's normal that it lies below,
    the three blended by the barycentrics. On a coarse smooth-shaded mesh the points that the
    interpolated normal turns to a light then see it past the neighbouring faces, which the
    flat faces themselves would not (the jagged dark patches of the shadow terminator)."""
    qx, qy, qz = p
    for k in range(3):
        w = 1.0 - bu - bv if k == 0 else (bu if k == 1 else bv)
        c = faces[f, k]
        nx, ny, nz = sign * normals[c, 0], sign * normals[c, 1], sign * normals[c, 2]
        h = (p[0] - positions[c, 0]) * nx + (p[1] - positions[c, 1]) * ny + \
            (p[2] - positions[c, 2]) * nz  # height over corner c's tangent plane
        if h < 0.0:
            qx, qy, qz = qx - w * h * nx, qy - w * h * ny, qz - w * h * nz
    return qx, qy, qz


@inline
def _local(geo, acc, shp, tab, params, p, n, g, vx, vy, vz, m, col, bstack, tstack, hit):
    """Ie + C (ka Ia + sum_L S_L D_L) + sum_L S_L Spec_L at point p (3-tuple) with shading
    normal n and geometric normal g (both facing the viewer), C = col (3), V = (vx, vy, vz),
    S_L the shadow ray's verdict. hit: (kind, face, key, u, v, magnitude, sign, smooth) of the
    point (see hit_point; sign +1 where the ray met the front; smooth: the shading normal is
    interpolated, so shadow rays start from the terminator-corrected point). Returns r, g, b
    and the number of shadow rays cast."""
    materials, lights, ambient = tab.materials, tab.lights, tab.ambient
    kind, face, key, bu, bv, mag, sign, smooth = hit
    key = key + 0  # an int64, never the literal -1 of a shape hit: one compiled signature
    ka, kd, ks, shin = materials[m, M_KA], materials[m, M_KD], materials[m, M_KS], \
        materials[m, M_SHININESS]
    blinn, ishin = int(materials[m, M_SPECULAR_MODEL]) == SPEC_BLINN, whole_exponent(shin)
    dr, dg, db = ka * ambient[0], ka * ambient[1], ka * ambient[2]
    sr, sg, sb = 0.0, 0.0, 0.0
    cutoff = params[P_CUTOFF]
    cast = 0
    q, raised = p, False  # the raised point, made when the first shadow ray needs it
    ring = NO_RING
    if kind == 0 and smooth:
        faces = geo.faces
        ring = (int(faces[face, 0]), int(faces[face, 1]), int(faces[face, 2]))
    for li in range(lights.shape[0]):
        d = light_term(lights, li, p[0], p[1], p[2], n[0], n[1], n[2], vx, vy, vz, kd, ks, blinn,
                       ishin, shin)
        if d[0] == d[1] == d[2] == d[3] == d[4] == d[5] == 0.0:
            continue  # this light does not reach the point: no shadow ray needed
        shadow = 1.0
        if params[P_SHADOWS] != 0.0 and lights[li, L_SHADOWS] != 0.0:
            lx, ly, lz, dist = d[6], d[7], d[8], d[9]
            g_dot_l = lx * g[0] + ly * g[1] + lz * g[2]
            side = 1.0 if g_dot_l >= 0.0 else -1.0
            # the raised point where the light grazes the face or lies below it, blended out
            # above: well lit, the neighbours of a convex patch are below the ray anyway, and
            # the raised point could sink into other nearby geometry (eyes set in a head)
            o = p
            if ring[0] >= 0 and g_dot_l < RAISE_BAND:  # a smooth-shaded triangle, grazed
                if not raised:
                    q, raised = _terminator(geo.positions, geo.normals, geo.faces, face, bu, bv, p,
                                            sign), True
                amount = min(1.0 - g_dot_l * (1.0 / RAISE_BAND), 1.0)
                o = (p[0] + amount * (q[0] - p[0]), p[1] + amount * (q[1] - p[1]),
                     p[2] + amount * (q[2] - p[2]))
            ox, oy, oz = lift(o, g, side, mag)
            cast += 1
            # the neighbours are passed over where the light grazes the shading normal only:
            # there they stand for a surface that faces it; under a high light a neighbour in
            # the way is a crease (and passing over it would cost every crease's shadow ray)
            near = ring if n[0] * lx + n[1] * ly + n[2] * lz < RING_BAND else NO_RING
            if params[P_TRANSPARENT] != 0.0:
                shadow = _transmittance(geo, acc, shp, tab, ox, oy, oz, lx, ly, lz, dist, cutoff,
                                        bstack, tstack, key, near)
            elif shadow_blocked(acc, shp, ox, oy, oz, lx, ly, lz, dist, bstack, key, near):
                shadow = 0.0
        dr, dg, db = dr + shadow * d[0], dg + shadow * d[1], db + shadow * d[2]
        sr, sg, sb = sr + shadow * d[3], sg + shadow * d[4], sb + shadow * d[5]
    sc = M_SPECULAR_COLOR
    return (materials[m, M_EMISSIVE] + col[0] * dr + sr * materials[m, sc],
            materials[m, M_EMISSIVE + 1] + col[1] * dg + sg * materials[m, sc + 1],
            materials[m, M_EMISSIVE + 2] + col[2] * db + sb * materials[m, sc + 2], cast)


@inline
def shade_hit(geo, acc, shp, tab, params, view_row, kind, ident, key, bu, bv, p, mag, d, foot,
               bstack, tstack):
    """Local colour and the surface at a hit: (r, g, b, alpha, material, n (3), g (3), shadow
    rays cast, front); n and g turned to face the incoming d,
    front whether d hit the outer side. key, mag: the hit's packed triangle (NO_SKIP for a
    shape) and magnitude (hit_point); foot: its ray footprint (durer.kernels.surface)."""
    materials = tab.materials
    srf = surface_at(geo, shp, tab, kind, ident, bu, bv, p[0], p[1], p[2], foot)
    m, sn, sg = srf.material, srf.n, srf.g
    sign = -1.0 if d[0] * sg[0] + d[1] * sg[1] + d[2] * sg[2] > 0.0 else 1.0
    g = (sign * sg[0], sign * sg[1], sign * sg[2])
    n = (sign * sn[0], sign * sn[1], sign * sn[2])
    if n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0.0:
        n = g  # an interpolated normal turned away from the viewer: use the true one
    c = base_color(tab, m, srf.u, srf.v, srf.duv)
    col = (c[0] * srf.color[0], c[1] * srf.color[1], c[2] * srf.color[2])
    model = int(materials[m, M_SHADING])
    cast = 0
    if model == SHADE_UNLIT:
        r, gr, b = col
    elif model == SHADE_NORMALS:
        r, gr, b = 0.5 * (sn[0] + 1.0), 0.5 * (sn[1] + 1.0), 0.5 * (sn[2] + 1.0)
    elif model == SHADE_DEPTH:
        z = -(view_row[0] * p[0] + view_row[1] * p[1] + view_row[2] * p[2] + view_row[3])
        r = gr = b = min(max((params[P_FAR] - z) / (params[P_FAR] - params[P_NEAR]), 0.0), 1.0)
    else:
        flat = model == SHADE_FLAT
        hit = (kind, ident, key, bu, bv, mag, sign, not flat)
        r, gr, b, cast = _local(geo, acc, shp, tab, params, p, g if flat else n, g, -d[0], -d[1],
                                -d[2], m, col, bstack, tstack, hit)
    return r, gr, b, c[3], m, n, g, cast, sign > 0.0

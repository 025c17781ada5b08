"""Fragment processing: the lighting equation and the built-in shading models.

Per fragment, in world space, with C = base colour x vertex colour x diffuse texture and S the
specular colour (not multiplied by C):

    I = Ie + ka C Ia + sum_L att_L spot_L (kd max(N.L, 0) C + ks [N.L > 0] spec^n S) I_L

spec = max(R.V, 0), R = 2 (N.L) N - L (SPEC_PHONG) or max(N.H, 0), H = normalize(L + V)
(SPEC_BLINN); V = normalize(eye - p); Ia is the sum of the ambient lights' colours (the caller
folds them into ``ambient`` and passes the other lights only). A directional light has
L = -direction and att = 1; a point light L = normalize(position - p) and
att = 1 / (kc + kl d + kq d^2); a spot light is a point light times a cone: 0 where the angle
to its axis has cos < cos_cutoff, (cos angle)^spot_exponent inside, so the falloff is smooth
towards the edge but the cone still ends with a step of height cos_cutoff^spot_exponent
(none only when that is ~0). Integer exponents (shininess, spot exponent) use repeated squaring:
a float ``**`` costs about a third of the whole shading; n = 0 gives 1. The result is clamped
to [0, 1]; alpha = opacity x diffuse-texture alpha.

Models (M_SHADING): FLAT evaluates the equation once per face, at its centroid with the face's
geometric normal and the centroid's vertex colour (the texture still modulates C per pixel, so
an untextured face has exactly one colour); GOURAUD interpolates lit corner colours from
:func:`light_vertices_kernel`, then multiplies them by the texture (and the checker colour)
per pixel, the classic "modulate" that also tints the specular; PHONG lights every fragment
with the interpolated, renormalised normal, bent by the material's normal or bump map (FLAT
and GOURAUD ignore those maps); UNLIT gives C; NORMALS gives 0.5 (n + 1) of PHONG's world
normal; DEPTH gives (far - z) / (far - near) clamped to [0, 1] with z = -z_view the metric
view-space depth: 1 at the near plane, 0 at the far plane, linear in between.

The procedural checkerboard (M_CHECKER_SCALE = s > 0) takes M_COLOR where
floor(u s) + floor(v s) is even and M_CHECKER_COLOR where it is odd: squares of side 1/s in uv.
M_DOUBLE_SIDED flips the normal of a fragment whose geometric normal faces away from the eye.
"""

from __future__ import annotations

import math

from durer.kernels import layout as L
from durer.kernels._jit import inline, njit, pjit_contract, prange
from durer.kernels.scalar import checker_odd, clamp01, light_term, unit3, whole_exponent
from durer.kernels.texture import material_normal, material_texture

__all__ = [
    "lighting", "material_flags", "shade_one", "write_rgba", "shade_kernel",
    "light_vertices_kernel",
]

# The big steps of the hot path are inlined into the fragment loop by numba itself: as calls,
# LLVM keeps them out of line and each passes a dozen arrays (measured 5x slower). Small
# helpers are left to LLVM, which inlines them anyway; numba-level inlining of everything
# costs three times the compile time for no speed. Texture lookups stay out-of-line calls,
# paid only by textured fragments. The two kernels fuse multiply-adds (pjit_contract): about
# 10 % faster.

# Per-material flags, decoded once per call instead of per fragment (see material_flags).
SHADING_BITS = 7  # the low bits hold the SHADE_* id
F_UV = 8  # needs interpolated uvs (a texture or the checkerboard)
F_DIFFUSE_TEX = 16
F_NORMAL_TEX = 32
F_CHECKER = 64
F_DOUBLE_SIDED = 128
F_DERIVATIVES = 256  # trilinear filtering of some texture: needs uv derivatives
F_BLINN = 512  # SPEC_BLINN
SHIFT_SHININESS = 16  # bits 16..: 1 + shininess where it is a whole number <= 1024, else 0


@njit
def material_flags(materials, out):
    """Fill out : (K,) int64 with each material row's SHADE_* id and F_* bits."""
    for m in range(materials.shape[0]):
        f = int(materials[m, L.M_SHADING])
        if materials[m, L.M_DIFFUSE_TEX] >= 0.0:
            f |= F_DIFFUSE_TEX | F_UV
        if materials[m, L.M_NORMAL_TEX] >= 0.0:
            f |= F_NORMAL_TEX | F_UV
        if materials[m, L.M_CHECKER_SCALE] > 0.0:
            f |= F_CHECKER | F_UV
        if materials[m, L.M_DOUBLE_SIDED] != 0.0:
            f |= F_DOUBLE_SIDED
        trilinear = int(materials[m, L.M_FILTER]) == L.FILTER_TRILINEAR
        if trilinear and f & (F_DIFFUSE_TEX | F_NORMAL_TEX):
            f |= F_DERIVATIVES
        if int(materials[m, L.M_SPECULAR_MODEL]) == L.SPEC_BLINN:
            f |= F_BLINN
        f |= (whole_exponent(materials[m, L.M_SHININESS]) + 1) << SHIFT_SHININESS
        out[m] = f


@njit
def _lerp3(a, i, j, k, w0, w1, w2):
    return (w0 * a[i, 0] + w1 * a[j, 0] + w2 * a[k, 0],
            w0 * a[i, 1] + w1 * a[j, 1] + w2 * a[k, 1],
            w0 * a[i, 2] + w1 * a[j, 2] + w2 * a[k, 2])


@njit
def _face_normal(pos, i, j, k):
    """Unit geometric normal of a counter-clockwise triangle ((0, 0, 1) if degenerate)."""
    ax = pos[j, 0] - pos[i, 0]
    ay = pos[j, 1] - pos[i, 1]
    az = pos[j, 2] - pos[i, 2]
    bx = pos[k, 0] - pos[i, 0]
    by = pos[k, 1] - pos[i, 1]
    bz = pos[k, 2] - pos[i, 2]
    return unit3(ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx, 0.0, 0.0, 1.0)


@njit
def _faces_away(g, p, eye):
    """True where the geometric normal g points away from the eye seen from p."""
    return g[0] * (eye[0] - p[0]) + g[1] * (eye[1] - p[1]) + g[2] * (eye[2] - p[2]) < 0.0


# a call, not inlined: reached from the Phong, flat and Gouraud paths, inlined it made shade_kernel
# compile for 14.6 s instead of 4.2 s, for no speed (the showcase at 1920 x 1080: 178-193 ms inlined,
# 182 ms called); the ray tracer's light_term stays inlined: called, WHITTED took 97 ms against 74-84
@njit
def lighting(px, py, pz, nx, ny, nz, vx, vy, vz, materials, m, flags, lights, ambient):
    """Diffuse factor D and specular term S of the lighting equation: I = Ie + C D + S.

    N = (nx, ny, nz) and V = (vx, vy, vz) unit; flags the material's :func:`material_flags`;
    lights : (L, LIGHT_FIELDS) float64 without ambient lights; ambient : (3,) float64 their
    summed colour Ia. Returns six floats.
    """
    ka = materials[m, L.M_KA]
    kd = materials[m, L.M_KD]
    ks = materials[m, L.M_KS]
    shin = materials[m, L.M_SHININESS]
    blinn = flags & F_BLINN
    ishin = (flags >> SHIFT_SHININESS) - 1  # -1: not a small whole number
    dr = ka * ambient[0]
    dg = ka * ambient[1]
    db = ka * ambient[2]
    sr, sg, sb = 0.0, 0.0, 0.0
    for li in range(lights.shape[0]):
        d = light_term(lights, li, px, py, pz, nx, ny, nz, vx, vy, vz, kd, ks, blinn, ishin, shin)
        dr, dg, db = dr + d[0], dg + d[1], db + d[2]
        sr, sg, sb = sr + d[3], sg + d[4], sb + d[5]
    sc = L.M_SPECULAR_COLOR
    return (dr, dg, db, sr * materials[m, sc], sg * materials[m, sc + 1],
            sb * materials[m, sc + 2])


@njit
def _checker(materials, m, u, v):
    """M_COLOR on the even squares of the checkerboard, M_CHECKER_COLOR on the odd ones."""
    o = L.M_COLOR
    if checker_odd(u, v, materials[m, L.M_CHECKER_SCALE]):
        o = L.M_CHECKER_COLOR
    return materials[m, o], materials[m, o + 1], materials[m, o + 2]


@njit
def _uv_derivatives(d, uvs, a, b, c):
    """(du/dx, dv/dx, du/dy, dv/dy) from the barycentric derivatives d = (dx0, dx1, dx2, dy0, dy1, dy2)."""
    x0, x1, x2, y0, y1, y2 = d
    return (x0 * uvs[a, 0] + x1 * uvs[b, 0] + x2 * uvs[c, 0],
            x0 * uvs[a, 1] + x1 * uvs[b, 1] + x2 * uvs[c, 1],
            y0 * uvs[a, 0] + y1 * uvs[b, 0] + y2 * uvs[c, 0],
            y0 * uvs[a, 1] + y1 * uvs[b, 1] + y2 * uvs[c, 1])


@inline
def _lit(p, n, col, cr, cg, cb, materials, m, flags, lights, ambient, eye):
    """Ie + C D + S at point p with unit normal n; C = (cr, cg, cb) x vertex colour col."""
    vx, vy, vz = unit3(eye[0] - p[0], eye[1] - p[1], eye[2] - p[2], n[0], n[1], n[2])
    dr, dg, db, sr, sg, sb = lighting(p[0], p[1], p[2], n[0], n[1], n[2], vx, vy, vz,
                                      materials, m, flags, lights, ambient)
    return (materials[m, L.M_EMISSIVE] + cr * col[0] * dr + sr,
            materials[m, L.M_EMISSIVE + 1] + cg * col[1] * dg + sg,
            materials[m, L.M_EMISSIVE + 2] + cb * col[2] * db + sb)


@inline
def _flat(a, b, c, positions, colors, cr, cg, cb, materials, m, flags, lights, ambient, eye):
    """The flat model: the equation at the centroid with the geometric normal."""
    third = 1.0 / 3.0
    p = _lerp3(positions, a, b, c, third, third, third)
    col = (1.0, 1.0, 1.0)
    if colors.shape[0]:
        col = _lerp3(colors, a, b, c, third, third, third)
    g = _face_normal(positions, a, b, c)
    if flags & F_DOUBLE_SIDED and _faces_away(g, p, eye):
        g = (-g[0], -g[1], -g[2])
    return _lit(p, g, col, cr, cg, cb, materials, m, flags, lights, ambient, eye)


@njit
def _gouraud(f, w0, w1, w2, corner_colors):
    cc = corner_colors
    return (w0 * cc[f, 0, 0] + w1 * cc[f, 1, 0] + w2 * cc[f, 2, 0],
            w0 * cc[f, 0, 1] + w1 * cc[f, 1, 1] + w2 * cc[f, 2, 1],
            w0 * cc[f, 0, 2] + w1 * cc[f, 1, 2] + w2 * cc[f, 2, 2])


@njit
def _depth_grey(p, view_from_world, near, far):
    """(far - z) / (far - near), z = -z_view the metric depth in front of the camera."""
    z = -(view_from_world[2, 0] * p[0] + view_from_world[2, 1] * p[1]
          + view_from_world[2, 2] * p[2] + view_from_world[2, 3])
    return (far - z) / (far - near)


@inline
def _shading_normal(a, b, c, w0, w1, w2, positions, normals):
    """Interpolated unit normal (the geometric one where it vanishes), before any normal map."""
    nx, ny, nz = _lerp3(normals, a, b, c, w0, w1, w2)
    s = nx * nx + ny * ny + nz * nz
    if s > 1e-300:
        k = 1.0 / math.sqrt(s)
        return nx * k, ny * k, nz * k
    return _face_normal(positions, a, b, c)


@inline
def surface_at(a, b, c, w0, w1, w2, d, flags, uvs, materials, m, texels, levels, textures):
    """uv, its derivatives, the base colour (checker), the texture's rgb and alpha."""
    u, v = 0.0, 0.0
    duv = (0.0, 0.0, 0.0, 0.0)
    if flags & F_UV:
        u = w0 * uvs[a, 0] + w1 * uvs[b, 0] + w2 * uvs[c, 0]
        v = w0 * uvs[a, 1] + w1 * uvs[b, 1] + w2 * uvs[c, 1]
        if flags & F_DERIVATIVES:
            duv = _uv_derivatives(d, uvs, a, b, c)
    base = (materials[m, L.M_COLOR], materials[m, L.M_COLOR + 1], materials[m, L.M_COLOR + 2])
    if flags & F_CHECKER:
        base = _checker(materials, m, u, v)
    tex = (1.0, 1.0, 1.0)
    alpha = materials[m, L.M_OPACITY]
    if flags & F_DIFFUSE_TEX:
        tr, tg, tb, ta = material_texture(materials, m, u, v, duv, texels, levels, textures)
        tex = (tr, tg, tb)
        alpha *= ta
    return u, v, duv, base, tex, alpha


@inline
def shade_one(f, w0, w1, w2, d, positions, normals, uvs, colors, faces, face_material, materials,
              mflags, lights, ambient, texels, levels, textures, tangents, bitangents, eye,
              view_from_world, near, far, corner_colors):
    """RGBA, unclamped, of a fragment of face f with barycentrics (w0, w1, w2) and their
    derivatives d = (dx0, dx1, dx2, dy0, dy1, dy2) (zeros where not needed); other arguments
    as in :func:`shade_kernel`."""
    m = face_material[f]
    a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
    flags = mflags[m]
    shading = flags & SHADING_BITS
    u, v, duv, base, tex, alpha = surface_at(a, b, c, w0, w1, w2, d, flags, uvs, materials, m,
                                           texels, levels, textures)
    cr, cg, cb = base
    tr, tg, tb = tex
    if shading == L.SHADE_GOURAUD:
        r, g, bl = _gouraud(f, w0, w1, w2, corner_colors)
        if flags & F_CHECKER:  # the corners were lit with a white base
            r, g, bl = r * cr, g * cg, bl * cb
        return r * tr, g * tg, bl * tb, alpha
    cr, cg, cb = cr * tr, cg * tg, cb * tb
    if shading == L.SHADE_FLAT:
        r, g, bl = _flat(a, b, c, positions, colors, cr, cg, cb, materials, m, flags, lights,
                         ambient, eye)
        return r, g, bl, alpha
    p = _lerp3(positions, a, b, c, w0, w1, w2)
    if shading == L.SHADE_DEPTH:
        g = _depth_grey(p, view_from_world, near, far)
        return g, g, g, alpha
    col = (1.0, 1.0, 1.0)
    if colors.shape[0]:  # no rows: the mesh has no vertex colours
        col = _lerp3(colors, a, b, c, w0, w1, w2)
    if shading == L.SHADE_UNLIT:
        return cr * col[0], cg * col[1], cb * col[2], alpha
    n = _shading_normal(a, b, c, w0, w1, w2, positions, normals)
    if flags & F_NORMAL_TEX:
        n = material_normal(n, f, materials, m, u, v, duv, texels, levels, textures, tangents,
                            bitangents)
    if flags & F_DOUBLE_SIDED:
        if _faces_away(_face_normal(positions, a, b, c), p, eye):
            n = (-n[0], -n[1], -n[2])
    if shading == L.SHADE_NORMALS:
        return 0.5 * (n[0] + 1.0), 0.5 * (n[1] + 1.0), 0.5 * (n[2] + 1.0), alpha
    r, g, bl = _lit(p, n, col, cr, cg, cb, materials, m, flags, lights, ambient, eye)
    return r, g, bl, alpha


@inline
def write_rgba(out, i, r, g, b, a):
    """out[i] = (r, g, b, a) clamped to [0, 1]."""
    out[i, 0] = clamp01(r)
    out[i, 1] = clamp01(g)
    out[i, 2] = clamp01(b)
    out[i, 3] = clamp01(a)


@pjit_contract
def shade_kernel(face, bary, dbdx, dbdy, positions, normals, uvs, colors, faces, face_material,
                 materials, mflags, lights, ambient, texels, levels, textures, tangents,
                 bitangents, eye, view_from_world, near, far, corner_colors, out):
    """Shade fragments; out : (F, 4) float32 RGBA in [0, 1], filled.

    face (F,) uint32; bary, dbdx, dbdy (F, 3) float32 (dbdx, dbdy may have 0 rows: level 0);
    positions, normals, colors (N, 3) float64; uvs (N, 2) float64; faces (M, 3) uint32;
    face_material (M,) uint32 (unsigned: validated indices need no negative-index fix-up,
    about 15 % faster); materials, lights, ambient as in :func:`lighting`; mflags (K,) int64
    from :func:`material_flags`; texels, levels, textures the texture pack; tangents,
    bitangents (M, 3) float64 dP/du, dP/dv (0 rows when no material has a normal map); eye
    (3,); view_from_world (4, 4); corner_colors (M, 3, 3) float64 Gouraud corner colours (0 rows
    when no material is Gouraud); colors may have 0 rows (no vertex colours: all ones).
    """
    has_d = dbdx.shape[0] != 0
    for i in prange(face.shape[0]):
        d = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        if has_d:
            d = (float(dbdx[i, 0]), float(dbdx[i, 1]), float(dbdx[i, 2]),
                 float(dbdy[i, 0]), float(dbdy[i, 1]), float(dbdy[i, 2]))
        r, g, b, a = shade_one(face[i], float(bary[i, 0]), float(bary[i, 1]), float(bary[i, 2]), d,
                               positions, normals, uvs, colors, faces, face_material, materials,
                               mflags, lights, ambient, texels, levels, textures, tangents,
                               bitangents, eye, view_from_world, near, far, corner_colors)
        write_rgba(out, i, r, g, b, a)


@pjit_contract
def light_vertices_kernel(positions, normals, colors, faces, face_material, materials, mflags,
                          lights, ambient, eye, out):
    """Gouraud corner colours; out : (M, 3, 3) float64 clamped RGB per face corner, filled.

    Each corner is lit with its face's material and its vertex normal (flipped on a
    double-sided face seen from behind); C = M_COLOR x vertex colour, or the vertex colour
    alone when the material has a checkerboard (the fragment stage multiplies the checker in).
    """
    for f in prange(faces.shape[0]):
        m = face_material[f]
        flags = mflags[m]
        g = _face_normal(positions, faces[f, 0], faces[f, 1], faces[f, 2])
        c0 = L.M_COLOR
        cr, cg, cb = materials[m, c0], materials[m, c0 + 1], materials[m, c0 + 2]
        if flags & F_CHECKER:
            cr, cg, cb = 1.0, 1.0, 1.0
        for k in range(3):
            vi = faces[f, k]
            p = (positions[vi, 0], positions[vi, 1], positions[vi, 2])
            n = unit3(normals[vi, 0], normals[vi, 1], normals[vi, 2], g[0], g[1], g[2])
            if flags & F_DOUBLE_SIDED and _faces_away(g, p, eye):
                n = (-n[0], -n[1], -n[2])
            col = (colors[vi, 0], colors[vi, 1], colors[vi, 2])
            r, gr, bl = _lit(p, n, col, cr, cg, cb, materials, m, flags, lights, ambient, eye)
            out[f, k, 0] = clamp01(r)
            out[f, k, 1] = clamp01(gr)
            out[f, k, 2] = clamp01(bl)


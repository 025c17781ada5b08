"""Deferred shading straight from the visibility buffer: resolve and lighting fused.

For the common case, every material plain Phong or Blinn-Phong (no texture, checkerboard,
normal map or double-sided face, a whole shininess up to 1024) and every spot light with a
whole exponent up to 1024, each covered pixel is resolved (perspective-correct barycentrics
from the planes of its item's weights, see ``_planes``) and its surface point and normal are
interpolated while the face's corners are at hand, into a small batch; each full batch is lit
at once: structure of arrays, lights in the outer loop and fragments in the inner, branch-free
loops, which LLVM turns into SIMD code. The per-fragment faces and barycentrics never travel
through main memory, and the colours are those of ``resolve_kernel`` followed by
``shade_kernel`` (:mod:`durer.kernels.shade`, the same lighting equation), to rounding. Other
scenes take that two-step path.

What keeps a loop vectorized here (each was found by LLVM's remarks, -pass-remarks-missed=
loop-vectorize): no loop inside it, not even a short constant one (LLVM vectorizes innermost
loops only); no branch around a square root or a division (it will not speculate them: compute
them always and select); no array handed to a helper called inside it (the reference counting
calls that come with it are removed only after the vectorizer has given up).
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels import layout as L
from durer.kernels._jit import inline, njit, njit_contract, pjit_contract, prange
from durer.kernels.resolve import setup
from durer.kernels.shade import F_BLINN, SHIFT_SHININESS

__all__ = ["BATCH", "shade_visibility_phong_kernel", "ipow_fixed", "shade_batch_phong"]

BATCH = 128  # fragments shaded together: their work arrays (about 35 KiB) stay in the L1 cache


@inline
def ipow_fixed(x, n):
    """x ** n for a whole n in [0, 2047] by eleven fixed squaring steps (branch-free, so it
    vectorizes); the same products, in the same order, as repeated squaring.

    Written out: a loop over the bits, even of constant length, would be the innermost loop,
    and LLVM vectorizes only innermost loops, so the loop over fragments around it would not.
    """
    r, x = _square_step(1.0, x, n & 1)
    r, x = _square_step(r, x, n & 2)
    r, x = _square_step(r, x, n & 4)
    r, x = _square_step(r, x, n & 8)
    r, x = _square_step(r, x, n & 16)
    r, x = _square_step(r, x, n & 32)
    r, x = _square_step(r, x, n & 64)
    r, x = _square_step(r, x, n & 128)
    r, x = _square_step(r, x, n & 256)
    r, x = _square_step(r, x, n & 512)
    r, _ = _square_step(r, x, n & 1024)
    return r


@inline
def _square_step(r, x, bit):
    """One step of repeated squaring: (r x where the exponent's bit is set, else r; x^2)."""
    return (r * x if bit else r), x * x


# The batch's work array: per-fragment values, a row of BATCH each (structure of arrays), one
# flat array with rows at constant offsets. So the compiler sees that the rows do not overlap
# (the distance between any two is a constant BATCH or more) and vectorizes the loops, where
# separate arrays would need more run-time overlap checks than it is willing to make.
WORK_ROWS = 33
(_P, _N, _V, _D, _S, _C, _NDV, _G, _KA, _KD, _KS, _BLINN, _E, _SC, _OPACITY) = (
    r * BATCH for r in (0, 3, 6, 9, 12, 15, 18, 19, 22, 23, 24, 25, 26, 29, 32))  # 3 rows: x, y, z


@njit_contract
def shade_batch_phong(n, bface, bw, bmat, bexp, positions, normals, colors, faces, face_material,
                      materials, mflags, lights, ambient, eye, work, out_index, out_rgba):
    """Phong / Blinn-Phong lighting of the batch's n fragments, vectorized (see the module notes).

    work (WORK_ROWS * BATCH,) float64 holds on entry each fragment's surface point and
    interpolated normal in rows _P and _N (filled by the resolve loop, which has the face's
    corners at hand); bface (BATCH,) uint32 their faces, bw (3, BATCH) float64 barycentrics,
    bmat (BATCH,) int64 materials; bexp (BATCH,) int64 scratch; out_index (BATCH,) int64 rows
    of out_rgba to write. Other arguments as in ``shade_kernel``. Loads through indices
    (gathers) happen in scalar loops; the arithmetic runs in loops over contiguous rows, which
    vectorize.
    """
    _material_rows(n, bmat, bexp, materials, mflags, work)
    if colors.shape[0] != 0:  # C = base colour x interpolated vertex colour
        for k in range(n):
            f = bface[k]
            a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
            for j in range(3):
                work[_C + j * BATCH + k] *= bw[0, k] * colors[a, j] + bw[1, k] * colors[b, j] + bw[2, k] * colors[c, j]
    eye_x, eye_y, eye_z = eye[0], eye[1], eye[2]
    ar, ag, ab = ambient[0], ambient[1], ambient[2]
    vanished = 0
    for k in range(n):  # unit normal, view vector, ambient
        ux, uy, uz = work[_N + k], work[_N + BATCH + k], work[_N + 2 * BATCH + k]
        s = ux * ux + uy * uy + uz * uz
        gone = s <= 1e-300
        vanished += gone
        work[_G + k] = 1.0 if gone else 0.0
        uk = _inv_norm(s)
        ux, uy, uz = ux * uk, uy * uk, uz * uk
        qx, qy, qz, ndv = _view(ux, uy, uz, eye_x - work[_P + k], eye_y - work[_P + BATCH + k],
                                eye_z - work[_P + 2 * BATCH + k])
        work[_N + k], work[_N + BATCH + k], work[_N + 2 * BATCH + k] = ux, uy, uz
        work[_V + k], work[_V + BATCH + k], work[_V + 2 * BATCH + k] = qx, qy, qz
        work[_NDV + k] = ndv
        ka = work[_KA + k]
        work[_D + k], work[_D + BATCH + k], work[_D + 2 * BATCH + k] = ka * ar, ka * ag, ka * ab
        work[_S + k], work[_S + BATCH + k], work[_S + 2 * BATCH + k] = 0.0, 0.0, 0.0
    if vanished:  # rare: an interpolated normal of zero length takes the face's geometric normal
        _geometric_normals(n, bface, positions, faces, eye_x, eye_y, eye_z, work)
    blinn_any = False
    for k in range(n):
        blinn_any |= work[_BLINN + k] != 0.0
    for li in range(lights.shape[0]):
        _add_light(n, lights, li, work, bexp, blinn_any)
    for k in range(n):  # I = Ie + C D + S x specular colour, clamped (no inner loop: see ipow_fixed)
        work[_D + k] = _unit(work[_E + k] + work[_C + k] * work[_D + k] + work[_S + k] * work[_SC + k])
        j = BATCH + k
        work[_D + j] = _unit(work[_E + j] + work[_C + j] * work[_D + j] + work[_S + j] * work[_SC + j])
        j = 2 * BATCH + k
        work[_D + j] = _unit(work[_E + j] + work[_C + j] * work[_D + j] + work[_S + j] * work[_SC + j])
        work[_OPACITY + k] = _unit(work[_OPACITY + k])
    for k in range(n):
        i = out_index[k]
        out_rgba[i, 0] = work[_D + k]
        out_rgba[i, 1] = work[_D + BATCH + k]
        out_rgba[i, 2] = work[_D + 2 * BATCH + k]
        out_rgba[i, 3] = work[_OPACITY + k]


@njit
def _geometric_normals(n, bface, positions, faces, eye_x, eye_y, eye_z, work):
    """Unit geometric normal (of the face's corners, counter-clockwise; +z for a degenerate
    face) for the fragments whose interpolated normal vanished (marked in row _G), with their
    view vector and N.V made anew."""
    for k in range(n):
        if work[_G + k] == 0.0:
            continue
        f = bface[k]
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        ex, ey, ez = positions[b, 0] - positions[a, 0], positions[b, 1] - positions[a, 1], \
            positions[b, 2] - positions[a, 2]
        fx, fy, fz = positions[c, 0] - positions[a, 0], positions[c, 1] - positions[a, 1], \
            positions[c, 2] - positions[a, 2]
        gx, gy, gz = ey * fz - ez * fy, ez * fx - ex * fz, ex * fy - ey * fx
        g = gx * gx + gy * gy + gz * gz
        gk = _inv_norm(g)
        ux, uy, uz = (gx * gk, gy * gk, gz * gk) if g > 1e-300 else (0.0, 0.0, 1.0)
        qx, qy, qz, ndv = _view(ux, uy, uz, eye_x - work[_P + k], eye_y - work[_P + BATCH + k],
                                eye_z - work[_P + 2 * BATCH + k])
        work[_N + k], work[_N + BATCH + k], work[_N + 2 * BATCH + k] = ux, uy, uz
        work[_V + k], work[_V + BATCH + k], work[_V + 2 * BATCH + k] = qx, qy, qz
        work[_NDV + k] = ndv


@inline
def _view(ux, uy, uz, qx, qy, qz):
    """(unit view vector V of the vector q towards the eye, N.V) for unit N = u; V = N where
    the eye is on the surface."""
    q = qx * qx + qy * qy + qz * qz
    qk = _inv_norm(q)
    qx, qy, qz = (qx * qk, qy * qk, qz * qk) if q > 1e-300 else (ux, uy, uz)
    return qx, qy, qz, ux * qx + uy * qy + uz * qz


@inline
def _inv_norm(s):
    """1 / sqrt(s) for a squared length s > 1e-300 (callers use it only there). Computed for
    every s, with no branch around it: LLVM does not speculate a square root and a division,
    and a loop with a branch left in it does not vectorize."""
    return 1.0 / math.sqrt(max(s, 1e-300))


@inline
def _unit(x):
    """x clamped to [0, 1]."""
    return min(max(x, 0.0), 1.0)


@inline
def _material_rows(n, bmat, bexp, materials, mflags, work):
    """The material parameters of each fragment of the batch into their rows (broadcast when the
    batch has one material, the common case)."""
    m0 = bmat[0]
    same = True
    for k in range(n):
        same &= bmat[k] == m0
    if same:
        _fill_material(0, n, m0, bexp, materials, mflags, work)
    else:
        for k in range(n):
            _fill_material(k, k + 1, bmat[k], bexp, materials, mflags, work)


@inline
def _fill_material(k0, k1, m, bexp, materials, mflags, work):
    flags = mflags[m]
    values = (materials[m, L.M_KA], materials[m, L.M_KD], materials[m, L.M_KS],
              1.0 if flags & F_BLINN else 0.0)
    for j in range(4):
        work[_KA + j * BATCH + k0:_KA + j * BATCH + k1] = values[j]
    for j in range(3):
        work[_C + j * BATCH + k0:_C + j * BATCH + k1] = materials[m, L.M_COLOR + j]
        work[_E + j * BATCH + k0:_E + j * BATCH + k1] = materials[m, L.M_EMISSIVE + j]
        work[_SC + j * BATCH + k0:_SC + j * BATCH + k1] = materials[m, L.M_SPECULAR_COLOR + j]
    work[_OPACITY + k0:_OPACITY + k1] = materials[m, L.M_OPACITY]
    bexp[k0:k1] = (flags >> SHIFT_SHININESS) - 1


@inline
def _add_light(n, lights, li, work, bexp, blinn_any):
    """Add light li's diffuse and specular terms to the batch's n fragments (rows of work as in
    shade_batch_phong); blinn_any: whether a fragment of the batch takes the half vector.

    One loop for every kind: a directional light is a light at (ox, oy, oz) = -direction
    seen from the origin with no attenuation (pf = 0 drops the surface point), a point light
    a spot light with no cone (every cos passes, and cos^0 is exactly 1). The common case, a
    directional light on Phong materials, gets its own copy of the loop, with no square root
    or power that would come out as 1.
    """
    kind = int(lights[li, L.L_TYPE])
    positional = kind != L.LIGHT_DIRECTIONAL
    spot = kind == L.LIGHT_SPOT
    t = (lights[li, L.L_DIRECTION], lights[li, L.L_DIRECTION + 1], lights[li, L.L_DIRECTION + 2])
    o = (lights[li, L.L_POSITION], lights[li, L.L_POSITION + 1], lights[li, L.L_POSITION + 2]) if positional \
        else (-t[0], -t[1], -t[2])
    light = (lights[li, L.L_COLOR], lights[li, L.L_COLOR + 1], lights[li, L.L_COLOR + 2], 1.0 if positional else 0.0,
             lights[li, L.L_KC], lights[li, L.L_KL], lights[li, L.L_KQ],
             lights[li, L.L_COS_CUTOFF] if spot else -np.inf)
    spot_e = int(lights[li, L.L_SPOT_EXPONENT]) if spot else 0
    if positional or blinn_any:
        _lights_general(n, work, bexp, o, t, light, spot_e)
    else:
        _lights_directional_phong(n, work, bexp, o, t, light)


# The two copies of the light loop are functions of their own: inlined into the batch, they
# made it compile 40 % longer (LLVM's time grows faster than the size of a function).
@njit_contract
def _lights_general(n, work, bexp, o, t, light, spot_e):
    """_light_loop for any light and material."""
    _light_loop(n, work, bexp, o, t, light, spot_e, True)


@njit_contract
def _lights_directional_phong(n, work, bexp, o, t, light):
    """_light_loop for a directional light on Phong materials."""
    _light_loop(n, work, bexp, o, t, light, 0, False)


@inline
def _light_loop(n, work, bexp, o, t, light, spot_e, general):
    """The loop of _add_light: o the light's position (or -direction), t its direction,
    light = (r, g, b, pf, kc, kl, kq, cos cutoff); general False for a directional light on
    Phong materials only. The loop calls only helpers taking numbers: an array handed to an
    inlined helper inside it brings reference counting calls that are removed only after LLVM
    has given up vectorizing the loop.
    """
    ox, oy, oz = o
    tx, ty, tz = t
    lr, lg, lb, pf, kc, kl, kq, cutoff = light
    for k in range(n):
        nx, ny, nz = work[_N + k], work[_N + BATCH + k], work[_N + 2 * BATCH + k]
        if general:
            lx, ly, lz = ox - pf * work[_P + k], oy - pf * work[_P + BATCH + k], oz - pf * work[_P + 2 * BATCH + k]
            d = math.sqrt(lx * lx + ly * ly + lz * lz)
            di = 1.0 / max(d, 1e-300)  # used only where d > 0
            lx, ly, lz = (lx * di, ly * di, lz * di) if d > 0.0 else (nx, ny, nz)
            den = kc + kl * d + kq * d * d
            att = (1.0 / den if den > 1e-300 else 1e300) if pf != 0.0 else 1.0
            cos_a = -(lx * tx + ly * ty + lz * tz)
            att = 0.0 if cos_a < cutoff else att * ipow_fixed(cos_a, spot_e)
        else:
            lx, ly, lz, att = ox, oy, oz, 1.0
        dif, spec = _light_terms(nx, ny, nz, work[_V + k], work[_V + BATCH + k], work[_V + 2 * BATCH + k],
                                 work[_NDV + k], lx, ly, lz, att, work[_KD + k], work[_KS + k],
                                 work[_BLINN + k], bexp[k], general)
        work[_D + k] += dif * lr
        work[_D + BATCH + k] += dif * lg
        work[_D + 2 * BATCH + k] += dif * lb
        work[_S + k] += spec * lr
        work[_S + BATCH + k] += spec * lg
        work[_S + 2 * BATCH + k] += spec * lb


@inline
def _light_terms(nx, ny, nz, vx, vy, vz, ndv, lx, ly, lz, att, kd, ks, blinn, e, half):
    """(att kd (N.L), att ks max(R.V or N.H, 0)^e) for unit N, V (N.V = ndv) and L towards the
    light; both 0 where N.L <= 0 or att == 0. blinn != 0 takes the half vector H, which is
    made only when half is true."""
    ndl = nx * lx + ny * ly + nz * lz
    lit = (ndl > 0.0) & (att != 0.0)  # [N.L > 0] gates the specular too
    r_dot_v = 2.0 * ndl * ndv - (lx * vx + ly * vy + lz * vz)  # R = 2 (N.L) N - L
    base = r_dot_v
    if half:
        hx, hy, hz = lx + vx, ly + vy, lz + vz
        h = hx * hx + hy * hy + hz * hz
        hk = _inv_norm(h)
        hx, hy, hz = (hx * hk, hy * hk, hz * hk) if h > 1e-300 else (nx, ny, nz)
        base = nx * hx + ny * hy + nz * hz if blinn != 0.0 else r_dot_v
    spec = ks * ipow_fixed(max(base, 0.0), e)
    return (att * kd * ndl if lit else 0.0), (att * spec if lit else 0.0)


@pjit_contract
def shade_visibility_phong_kernel(ids, rows, row_start, win, faces_drawn, sub_win, sub_bary, sub_face,
                                  n_faces, face_map, nthreads, positions, normals, colors, faces,
                                  face_material, materials, mflags, lights, ambient, eye, out_pixel,
                                  out_rgba):
    """Shade every covered pixel of a visibility buffer, in row-major pixel order, with
    :func:`shade_batch_phong` (materials and lights must qualify: see the module notes).

    ids, rows, row_start, win, faces_drawn (the faces as drawn), sub_win, sub_bary, sub_face,
    n_faces, nthreads : as in ``resolve_kernel``. face_map : (n_faces,) uint32 scene face of
    each drawn face, or 0 rows when they are the same. The shading arguments are those of
    ``shade_kernel`` (faces, face_material as uint32: the scene's). Out: out_pixel (F,) int64
    row * W + column and out_rgba (F, 4) float32 clamped RGBA. Pixels are resolved into
    batches, each batch lit at once.
    """
    height, width = ids.shape
    mapped = face_map.shape[0] != 0
    for t in prange(nthreads):
        bface = np.empty(BATCH, np.uint32)
        bw = np.empty((3, BATCH), np.float64)
        bout = np.empty(BATCH, np.int64)
        bmat = np.empty(BATCH, np.int64)
        bexp = np.empty(BATCH, np.int64)
        work = np.empty(WORK_ROWS * BATCH, np.float64)
        n = np.int64(0)  # not the literal 0: a call taking it would be compiled twice
        for r in range(t, height, nthreads):
            f = row_start[r]
            last = -1
            face = 0
            plane = p = q = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            for c in range(rows[r, 1], rows[r, 2] + 1):
                item = ids[r, c]
                if item < 0:
                    continue
                if item != last:  # the item's planes, and its face's vertices, once per run
                    plane = _planes(setup(item, n_faces, win, faces_drawn, sub_win), item, n_faces, sub_bary)
                    last = item
                    face = item if item < n_faces else sub_face[item - n_faces]
                    face = face_map[face] if mapped else face
                    p = _corners3(positions, faces, face)
                    q = _corners3(normals, faces, face)
                px, py = c + 0.5, r + 0.5
                u0 = plane[0] * px + plane[1] * py + plane[2]
                u1 = plane[3] * px + plane[4] * py + plane[5]
                u2 = plane[6] * px + plane[7] * py + plane[8]
                iq = 1.0 / (u0 + u1 + u2)
                b0, b1, b2 = u0 * iq, u1 * iq, u2 * iq
                bface[n] = face
                bmat[n] = face_material[face]
                bw[0, n], bw[1, n], bw[2, n] = b0, b1, b2
                work[_P + n] = b0 * p[0] + b1 * p[3] + b2 * p[6]  # surface point
                work[_P + BATCH + n] = b0 * p[1] + b1 * p[4] + b2 * p[7]
                work[_P + 2 * BATCH + n] = b0 * p[2] + b1 * p[5] + b2 * p[8]
                work[_N + n] = b0 * q[0] + b1 * q[3] + b2 * q[6]  # interpolated normal
                work[_N + BATCH + n] = b0 * q[1] + b1 * q[4] + b2 * q[7]
                work[_N + 2 * BATCH + n] = b0 * q[2] + b1 * q[5] + b2 * q[8]
                bout[n] = f
                out_pixel[f] = r * width + c
                f += 1
                n += 1
                if n == BATCH:
                    shade_batch_phong(n, bface, bw, bmat, bexp, positions, normals, colors, faces,
                                      face_material, materials, mflags, lights, ambient, eye, work, bout,
                                      out_rgba)
                    n = np.int64(0)
        if n:
            shade_batch_phong(n, bface, bw, bmat, bexp, positions, normals, colors, faces, face_material,
                              materials, mflags, lights, ambient, eye, work, bout, out_rgba)


@inline
def _corners3(values, faces, f):
    """Rows of values (N, 3) at face f's three corners: (x0, y0, z0, x1, ..., z2)."""
    a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
    return (values[a, 0], values[a, 1], values[a, 2], values[b, 0], values[b, 1], values[b, 2],
            values[c, 0], values[c, 1], values[c, 2])


@inline
def _planes(corner, t, n_faces, sub_bary):
    """The source face's perspective weights u_k = a_k x + b_k y + c_k of item t, affine in the
    window position, as (a0, b0, c0, a1, b1, c1, a2, b2, c2); corner: the item's ``setup``.

    The barycentrics at a pixel centre are u_k / (u0 + u1 + u2): those of ``barycentrics``, to
    rounding (three products per weight where the edge functions take five operations).
    For a clipped piece the weights are carried to the source face: u_face = u_piece @ B,
    whose sum is the piece's (each row of B sums to 1).
    """
    x0, y0, x1, y1, x2, y2, s0, s1, s2 = corner
    a = ((y1 - y2) * s0, (y2 - y0) * s1, (y0 - y1) * s2)  # d e_k / dx = -(yb - ya), scaled
    b = ((x2 - x1) * s0, (x0 - x2) * s1, (x1 - x0) * s2)  # d e_k / dy = xb - xa
    c = (((y2 - y1) * x1 - (x2 - x1) * y1) * s0, ((y0 - y2) * x2 - (x0 - x2) * y2) * s1,
         ((y1 - y0) * x0 - (x1 - x0) * y0) * s2)
    if t < n_faces:
        return a[0], b[0], c[0], a[1], b[1], c[1], a[2], b[2], c[2]
    B = sub_bary[t - n_faces]
    return (a[0] * B[0, 0] + a[1] * B[1, 0] + a[2] * B[2, 0], b[0] * B[0, 0] + b[1] * B[1, 0] + b[2] * B[2, 0],
            c[0] * B[0, 0] + c[1] * B[1, 0] + c[2] * B[2, 0], a[0] * B[0, 1] + a[1] * B[1, 1] + a[2] * B[2, 1],
            b[0] * B[0, 1] + b[1] * B[1, 1] + b[2] * B[2, 1], c[0] * B[0, 1] + c[1] * B[1, 1] + c[2] * B[2, 1],
            a[0] * B[0, 2] + a[1] * B[1, 2] + a[2] * B[2, 2], b[0] * B[0, 2] + b[1] * B[1, 2] + b[2] * B[2, 2],
            c[0] * B[0, 2] + c[1] * B[1, 2] + c[2] * B[2, 2])

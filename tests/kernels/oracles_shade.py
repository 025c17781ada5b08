"""Slow, obviously right references for fragment processing, and table builders for tests.

Everything here is plain numpy, one fragment or one sample at a time, written from the
definitions (the lighting equation, a tent filter over texel centres, the cross product of a
displaced surface's derivatives) rather than from the kernels' formulas.
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels import layout as L

# --- table builders ------------------------------------------------------------------------------


def material(
    color=(0.8, 0.8, 0.8),
    ka=0.1,
    kd=0.7,
    ks=0.2,
    shininess=32.0,
    emissive=(0, 0, 0),
    opacity=1.0,
    shading=L.SHADE_PHONG,
    specular_model=L.SPEC_PHONG,
    diffuse_tex=-1,
    normal_tex=-1,
    normal_kind=0,
    bump_scale=1.0,
    filter=L.FILTER_BILINEAR,
    wrap=L.WRAP_REPEAT,
    specular_color=(1, 1, 1),
    checker_scale=0.0,
    checker_color=(0, 0, 0),
    double_sided=0,
):
    """One row of the material table, (MAT_FIELDS,) float64."""
    row = np.zeros(L.MAT_FIELDS)
    row[L.M_COLOR : L.M_COLOR + 3] = color
    row[L.M_KA], row[L.M_KD], row[L.M_KS], row[L.M_SHININESS] = ka, kd, ks, shininess
    row[L.M_EMISSIVE : L.M_EMISSIVE + 3] = emissive
    row[L.M_OPACITY], row[L.M_SHADING], row[L.M_SPECULAR_MODEL] = opacity, shading, specular_model
    row[L.M_DIFFUSE_TEX], row[L.M_NORMAL_TEX] = diffuse_tex, normal_tex
    row[L.M_NORMAL_KIND], row[L.M_BUMP_SCALE] = normal_kind, bump_scale
    row[L.M_FILTER], row[L.M_WRAP] = filter, wrap
    row[L.M_SPECULAR_COLOR : L.M_SPECULAR_COLOR + 3] = specular_color
    row[L.M_CHECKER_SCALE] = checker_scale
    row[L.M_CHECKER_COLOR : L.M_CHECKER_COLOR + 3] = checker_color
    row[L.M_DOUBLE_SIDED] = double_sided
    return row


def light(
    kind,
    color=(1, 1, 1),
    position=(0, 0, 0),
    direction=(0, 0, -1),
    kc=1.0,
    kl=0.0,
    kq=0.0,
    cos_cutoff=-1.0,
    spot_exponent=0.0,
):
    """One row of the light table, (LIGHT_FIELDS,) float64."""
    row = np.zeros(L.LIGHT_FIELDS)
    row[L.L_TYPE] = kind
    row[L.L_COLOR : L.L_COLOR + 3] = color
    row[L.L_POSITION : L.L_POSITION + 3] = position
    d = np.asarray(direction, dtype=float)
    row[L.L_DIRECTION : L.L_DIRECTION + 3] = d / np.linalg.norm(d)
    row[L.L_KC], row[L.L_KL], row[L.L_KQ] = kc, kl, kq
    row[L.L_COS_CUTOFF], row[L.L_SPOT_EXPONENT] = cos_cutoff, spot_exponent
    return row


def empty_pack():
    return np.zeros((0, 4), np.float32), np.zeros((0, 3), np.int64), np.zeros((0, 2), np.int64)


def scene(
    positions,
    faces,
    materials,
    lights,
    *,
    normals=None,
    uvs=None,
    colors=None,
    face_material=None,
    pack=None,
    eye=(0, 0, 5),
    near=0.5,
    far=20.0,
):
    """Keyword arguments of shade_fragments for a small scene (camera at eye looking down -Z)."""
    positions = np.asarray(positions, dtype=float)
    n = len(positions)
    texels, levels, textures = empty_pack() if pack is None else pack
    view = np.eye(4)
    view[:3, 3] = -np.asarray(eye, dtype=float)
    return dict(
        positions=positions,
        faces=np.asarray(faces, dtype=np.int32),
        normals=np.tile([0.0, 0.0, 1.0], (n, 1)) if normals is None else np.asarray(normals),
        uvs=np.zeros((n, 2)) if uvs is None else np.asarray(uvs, dtype=float),
        colors=np.ones((n, 3)) if colors is None else np.asarray(colors, dtype=float),
        face_material=np.zeros(len(faces), np.int32)
        if face_material is None
        else np.asarray(face_material, dtype=np.int32),
        materials=np.atleast_2d(materials),
        lights=np.atleast_2d(lights).reshape(-1, L.LIGHT_FIELDS),
        texels=texels,
        levels=levels,
        textures=textures,
        eye=np.asarray(eye, dtype=float),
        view_from_world=view,
        near=near,
        far=far,
    )


# --- textures ------------------------------------------------------------------------------------


def unpack(texels, levels, textures, tex):
    """The levels of texture tex as a list of (h, w, 4) arrays, row 0 the top."""
    first, count = textures[tex]
    out = []
    for k in range(first, first + count):
        off, w, h = levels[k]
        out.append(np.asarray(texels[off : off + w * h], dtype=np.float64).reshape(h, w, 4))
    return out


def sample_nearest(img, u, v, wrap):
    """The texel whose centre is closest to (u, v) (in the wrapped sense for repeat)."""
    h, w = img.shape[:2]
    x, y = u * w, (1.0 - v) * h  # texel units from the top-left corner
    cx = np.arange(w) + 0.5
    cy = np.arange(h) + 0.5
    if wrap == L.WRAP_REPEAT:
        dx = np.abs((x - cx + w / 2) % w - w / 2)
        dy = np.abs((y - cy + h / 2) % h - h / 2)
    else:
        dx = np.abs(np.clip(x, 0, w) - cx)
        dy = np.abs(np.clip(y, 0, h) - cy)
    return img[int(np.argmin(dy)), int(np.argmin(dx))]


def sample_bilinear(img, u, v, wrap):
    """Tent-filter sum over texel centres: weight max(0, 1 - |dx|) max(0, 1 - |dy|)."""
    h, w = img.shape[:2]
    x, y = u * w, (1.0 - v) * h
    if wrap == L.WRAP_CLAMP:
        x, y = min(max(x, 0.5), w - 0.5), min(max(y, 0.5), h - 0.5)
        shifts = (0,)
    else:
        x, y = x % w, y % h
        shifts = (-1, 0, 1)
    acc = np.zeros(4)
    for j in range(h):
        for sy in shifts:
            wy = max(0.0, 1.0 - abs(y - (j + 0.5 + sy * h)))
            if wy == 0.0:
                continue
            for i in range(w):
                for sx in shifts:
                    wx = max(0.0, 1.0 - abs(x - (i + 0.5 + sx * w)))
                    acc += wx * wy * img[j, i]
    return acc


def lod(duv_dx, duv_dy, w, h):
    rho = max(math.hypot(duv_dx[0] * w, duv_dx[1] * h), math.hypot(duv_dy[0] * w, duv_dy[1] * h))
    return math.log2(rho) if rho > 0 else -math.inf


def sample(pyramid, u, v, lam, filt, wrap):
    """Sample a list of levels with a FILTER_* id; lam the level of detail (trilinear only)."""
    if filt == L.FILTER_NEAREST:
        return sample_nearest(pyramid[0], u, v, wrap)
    if filt == L.FILTER_BILINEAR or len(pyramid) == 1:
        return sample_bilinear(pyramid[0], u, v, wrap)
    lam = min(max(lam, 0.0), len(pyramid) - 1.0)
    k = min(int(math.floor(lam)), len(pyramid) - 1)
    t = lam - k
    a = sample_bilinear(pyramid[k], u, v, wrap)
    if t == 0.0:
        return a
    return (1 - t) * a + t * sample_bilinear(pyramid[k + 1], u, v, wrap)


# --- shading -------------------------------------------------------------------------------------


def _unit(x):
    return x / np.linalg.norm(x)


def uv_frame(P, UV):
    """(dP/du, dP/dv) of a triangle from P = p0 + T (u - u0) + B (v - v0), or None."""
    duv = np.array([UV[1] - UV[0], UV[2] - UV[0]]).T  # columns: the edges in uv
    if abs(np.linalg.det(duv)) <= 1e-12:
        return None
    edges = np.array([P[1] - P[0], P[2] - P[0]]).T  # (3, 2)
    tb = edges @ np.linalg.inv(duv)
    return tb[:, 0], tb[:, 1]


def bend_normal(n, frame, mat, pyramid, u, v, lam):
    if frame is None:
        return n
    t_raw, b_raw = frame
    s = mat[L.M_BUMP_SCALE]
    wrap = int(mat[L.M_WRAP])
    t_perp = t_raw - n * (n @ t_raw)
    b_perp = b_raw - n * (n @ b_raw)
    if int(mat[L.M_NORMAL_KIND]) == 0:
        t = _unit(t_perp)
        b = np.cross(n, t) * np.sign(np.cross(n, t) @ b_raw)
        rgb = sample(pyramid, u, v, lam, int(mat[L.M_FILTER]), wrap)[:3]
        local = np.array([s * (2 * rgb[0] - 1), s * (2 * rgb[1] - 1), 2 * rgb[2] - 1])
        return _unit(np.column_stack([t, b, n]) @ local)
    h, w = pyramid[0].shape[:2]
    height = lambda uu, vv: sample_bilinear(pyramid[0], uu, vv, wrap)[0]  # noqa: E731
    hu = (height(u + 1 / w, v) - height(u - 1 / w, v)) * w / 2
    hv = (height(u, v + 1 / h) - height(u, v - 1 / h)) * h / 2
    c = np.cross(t_perp + s * hu * n, b_perp + s * hv * n)  # the displaced surface's normal
    return _unit(c) * np.sign(np.cross(t_perp, b_perp) @ n)


def lit(p, n, C, mat, lights, eye):
    """The lighting equation at p with unit normal n and colour C, unclamped."""
    V = _unit(eye - p)
    S = mat[L.M_SPECULAR_COLOR : L.M_SPECULAR_COLOR + 3]
    ka, kd, ks, shin = mat[L.M_KA], mat[L.M_KD], mat[L.M_KS], mat[L.M_SHININESS]
    out = mat[L.M_EMISSIVE : L.M_EMISSIVE + 3].copy()
    for row in lights:
        kind = int(row[L.L_TYPE])
        color = row[L.L_COLOR : L.L_COLOR + 3]
        if kind == L.LIGHT_AMBIENT:
            out += ka * C * color
            continue
        direction = _unit(row[L.L_DIRECTION : L.L_DIRECTION + 3])
        if kind == L.LIGHT_DIRECTIONAL:
            Lv, att = -direction, 1.0
        else:
            to_light = row[L.L_POSITION : L.L_POSITION + 3] - p
            d = np.linalg.norm(to_light)
            Lv = to_light / d
            att = 1.0 / (row[L.L_KC] + row[L.L_KL] * d + row[L.L_KQ] * d * d)
            if kind == L.LIGHT_SPOT:
                cos_a = -Lv @ direction
                att = 0.0 if cos_a < row[L.L_COS_CUTOFF] else att * cos_a ** row[L.L_SPOT_EXPONENT]
        ndl = n @ Lv
        if ndl <= 0:
            continue
        if int(mat[L.M_SPECULAR_MODEL]) == L.SPEC_BLINN:
            spec = max(n @ _unit(Lv + V), 0.0)
        else:
            spec = max((2 * ndl * n - Lv) @ V, 0.0)
        out += att * (kd * ndl * C + ks * spec**shin * S) * color
    return out


def base_color(mat, u, v):
    s = mat[L.M_CHECKER_SCALE]
    if s > 0 and (math.floor(u * s) + math.floor(v * s)) % 2 == 1:
        return mat[L.M_CHECKER_COLOR : L.M_CHECKER_COLOR + 3].copy()
    return mat[L.M_COLOR : L.M_COLOR + 3].copy()


def shade(face, bary, dbdx=None, dbdy=None, *, corner_colors=None, **S):
    """RGBA (F, 4) of fragments, one at a time, from the definitions."""
    pack = (S["texels"], S["levels"], S["textures"])
    out = np.zeros((len(face), 4))
    for i, (f, w) in enumerate(zip(face, np.asarray(bary, dtype=np.float64))):
        ids = S["faces"][f]
        P, UV, Col = S["positions"][ids], S["uvs"][ids], S["colors"][ids]
        mat = S["materials"][S["face_material"][f]]
        model = int(mat[L.M_SHADING])
        u, v = w @ UV
        duv_dx = np.zeros(2) if dbdx is None else np.asarray(dbdx[i], np.float64) @ UV
        duv_dy = np.zeros(2) if dbdy is None else np.asarray(dbdy[i], np.float64) @ UV
        trilinear = int(mat[L.M_FILTER]) == L.FILTER_TRILINEAR
        base = base_color(mat, u, v)
        tex = np.ones(4)
        if mat[L.M_DIFFUSE_TEX] >= 0:
            pyr = unpack(*pack, int(mat[L.M_DIFFUSE_TEX]))
            lam = lod(duv_dx, duv_dy, pyr[0].shape[1], pyr[0].shape[0]) if trilinear else 0.0
            tex = sample(pyr, u, v, lam, int(mat[L.M_FILTER]), int(mat[L.M_WRAP]))
        alpha = mat[L.M_OPACITY] * tex[3]
        g = _unit(np.cross(P[1] - P[0], P[2] - P[0]))
        eye = S["eye"]
        if model == L.SHADE_GOURAUD:
            rgb = w @ corner_colors[f]
            rgb = rgb * (base if mat[L.M_CHECKER_SCALE] > 0 else 1.0) * tex[:3]
        elif model == L.SHADE_FLAT:
            p = P.mean(axis=0)
            n = -g if mat[L.M_DOUBLE_SIDED] and g @ (eye - p) < 0 else g
            rgb = lit(p, n, base * tex[:3] * Col.mean(axis=0), mat, S["lights"], eye)
        else:
            p = w @ P
            n = _unit(w @ S["normals"][ids])
            if mat[L.M_NORMAL_TEX] >= 0:
                pyr = unpack(*pack, int(mat[L.M_NORMAL_TEX]))
                lam = lod(duv_dx, duv_dy, pyr[0].shape[1], pyr[0].shape[0]) if trilinear else 0.0
                n = bend_normal(n, uv_frame(P, UV), mat, pyr, u, v, lam)
            if mat[L.M_DOUBLE_SIDED] and g @ (eye - p) < 0:
                n = -n
            if model == L.SHADE_DEPTH:
                z = -(S["view_from_world"] @ np.append(p, 1.0))[2]
                rgb = np.full(3, (S["far"] - z) / (S["far"] - S["near"]))
            elif model == L.SHADE_UNLIT:
                rgb = base * tex[:3] * (w @ Col)
            elif model == L.SHADE_NORMALS:
                rgb = 0.5 * (n + 1)
            else:
                rgb = lit(p, n, base * tex[:3] * (w @ Col), mat, S["lights"], eye)
        out[i, :3] = rgb
        out[i, 3] = alpha
    return np.clip(out, 0.0, 1.0)


def light_vertices(*, positions, normals, colors, faces, face_material, materials, lights, eye, **_):
    """Gouraud corner colours (M, 3, 3), clamped, from the definitions."""
    out = np.zeros((len(faces), 3, 3))
    for f, ids in enumerate(faces):
        mat = materials[face_material[f]]
        P = positions[ids]
        g = _unit(np.cross(P[1] - P[0], P[2] - P[0]))
        base = np.ones(3) if mat[L.M_CHECKER_SCALE] > 0 else mat[L.M_COLOR : L.M_COLOR + 3]
        for k, vi in enumerate(ids):
            n = _unit(normals[vi])
            if mat[L.M_DOUBLE_SIDED] and g @ (eye - positions[vi]) < 0:
                n = -n
            out[f, k] = lit(positions[vi], n, base * colors[vi], mat, lights, eye)
    return np.clip(out, 0.0, 1.0)

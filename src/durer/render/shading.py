"""Fragment processing, public side: validate, convert once, allocate, call the kernels.

The shading models and the lighting equation are documented in :mod:`durer.kernels.shade`;
texture filtering in :mod:`durer.kernels.texture`. Every array is world space. Fragments come
from the rasterizer: ``face (F,) int32`` and perspective-correct ``bary (F, 3) float32`` with
respect to that face's corners, optionally ``dbdx, dbdy (F, 3) float32``, the change of bary
per pixel step to the right and down (trilinear filtering needs them; without them it reads
level 0).
"""

from __future__ import annotations

import numpy as np

from durer.config import EPS
from durer.errors import RenderError
from durer.kernels import get_num_threads
from durer.kernels import layout as L
from durer.kernels.deferred import shade_visibility_phong_kernel
from durer.kernels.interp import interpolate_kernel, normals_kernel
from durer.kernels.shade import (
    F_CHECKER,
    F_DIFFUSE_TEX,
    F_DOUBLE_SIDED,
    F_NORMAL_TEX,
    SHADING_BITS,
    SHIFT_SHININESS,
    light_vertices_kernel,
    material_flags,
    shade_kernel,
)

__all__ = [
    "face_tangents",
    "interpolate",
    "light_vertices",
    "shade_fragments",
    "shade_visibility",
    "split_lights",
    "stretch_depth_grey",
    "world_normals",
]

_SHADINGS = (L.SHADE_FLAT, L.SHADE_GOURAUD, L.SHADE_PHONG, L.SHADE_UNLIT, L.SHADE_NORMALS, L.SHADE_DEPTH)
_LIGHT_TYPES = (L.LIGHT_AMBIENT, L.LIGHT_DIRECTIONAL, L.LIGHT_POINT, L.LIGHT_SPOT)


def _finite(a):
    """True if every value of a is finite: NaN and inf survive a sum, so one fast reduction
    decides unless the sum overflows."""
    return bool(np.isfinite(np.add.reduce(a, axis=None))) or bool(np.isfinite(a).all())


def _float(name, a, dtype, cols, rows=None, values=True):
    """a as a C-contiguous (rows, *cols) array of dtype (with finite values), else RenderError."""
    try:
        out = np.ascontiguousarray(a, dtype=dtype)
    except (TypeError, ValueError) as exc:
        raise RenderError(f"{name} must be a numeric array: {exc}") from None
    if out.ndim != 1 + len(cols) or tuple(out.shape[1:]) != tuple(cols) or (rows is not None and out.shape[0] != rows):
        want = ", ".join(["n" if rows is None else str(rows)] + [str(c) for c in cols])
        raise RenderError(f"{name} must have shape ({want}), got {np.shape(a)}")
    if values and out.size and not _finite(out):
        raise RenderError(f"{name} holds NaN or infinite values")
    return out


def _index(name, a, shape_tail, bound, what, rows=None, values=True):
    """a as C-contiguous int32 indices (in [0, bound)), else RenderError."""
    arr = np.asarray(a)
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise RenderError(f"{name} must hold integers, got dtype {arr.dtype}")
    if arr.size == 0:
        arr = arr.reshape((0,) + tuple(shape_tail))
    if (
        arr.ndim != 1 + len(shape_tail)
        or tuple(arr.shape[1:]) != tuple(shape_tail)
        or (rows is not None and arr.shape[0] != rows)
    ):
        want = ", ".join(["n" if rows is None else str(rows)] + [str(c) for c in shape_tail])
        raise RenderError(f"{name} must have shape ({want}), got {arr.shape}")
    if values and arr.size and (arr.min() < 0 or arr.max() >= bound):
        raise RenderError(f"{name} out of range: values span [{arr.min()}, {arr.max()}], {what} has {bound} entries")
    return np.ascontiguousarray(arr, dtype=np.int32)


def _u32(a):
    """Validated, non-negative int32 indices seen as uint32 (no copy): unsigned indices spare
    the kernels numba's negative-index fix-up."""
    return a.view(np.uint32)


def _flags(materials):
    out = np.empty(len(materials), dtype=np.int64)
    material_flags(materials, out)
    return out


def _fragments(face, bary, n_faces, values=True):
    face = _index("face", face, (), n_faces, "faces", values=values)
    bary = _float("bary", bary, np.float32, (3,), len(face), values)
    return face, bary


def _mesh(positions, faces, values=True, **attributes):
    """Validated positions (N, 3), faces (M, 3) int32 and per-vertex attributes (N, k)."""
    positions = _float("positions", positions, np.float64, (3,), None, values)
    faces = _index("faces", faces, (3,), len(positions), "positions", values=values)
    out = [positions, faces]
    for name, (a, k) in attributes.items():
        out.append(_float(name, a, np.float64, (k,), len(positions), values))
    return out


def interpolate(face, bary, faces, attribute):
    """Per-vertex attribute blended at fragments: sum_c bary[:, c] attribute[faces[face, c]].

    face : (F,) int; bary : (F, 3) float; faces : (M, 3) int; attribute : (N,) or (N, k).
    Returns (F, k) (or (F,) for a 1-D attribute), float32 for a float32 attribute, else
    float64.
    """
    attr = np.asarray(attribute)
    dtype = np.float32 if attr.dtype == np.float32 else np.float64
    flat = attr.ndim == 1
    attr = _float("attribute", attr.reshape(-1, 1) if flat else attr, dtype, attr.shape[1:2] if not flat else (1,))
    faces = _index("faces", faces, (3,), len(attr), "attribute")
    face, bary = _fragments(face, bary, len(faces))
    out = np.empty((len(face), attr.shape[1]), dtype=dtype)
    if len(face):
        interpolate_kernel(face, bary, faces, attr, out)
    return out[:, 0] if flat else out


def face_tangents(positions, uvs, faces):
    """Per-face tangent frame (dP/du, dP/dv) of the linear map from uv to position.

    positions : (N, 3) float64; uvs : (N, 2) float64; faces : (M, 3) int.
    Returns (tangents, bitangents), each (M, 3) float64; both rows are zero on a face whose
    uvs are degenerate (|du1 dv2 - du2 dv1| <= EPS, e.g. a mesh without uvs), which normal
    and bump maps then leave alone.
    """
    positions, faces, uvs = _mesh(positions, faces, uvs=(uvs, 2))
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    t0, t1, t2 = (uvs[faces[:, k]] for k in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > EPS
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    tangents = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv  # P - p0 = T (u - u0) + B (v - v0)
    bitangents = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    return tangents, bitangents


def world_normals(face, bary, *, positions, normals, faces):
    """Interpolated, renormalised vertex normals at fragments (a normals AOV).

    positions, normals : (N, 3) float64; faces : (M, 3) int. Returns (F, 3) float32 unit
    normals; where the interpolated normal vanishes, the face's geometric normal.
    """
    positions, faces, normals = _mesh(positions, faces, normals=(normals, 3))
    face, bary = _fragments(face, bary, len(faces))
    out = np.empty((len(face), 3), dtype=np.float32)
    if len(face):
        normals_kernel(face, bary, positions, normals, faces, out)
    return out


def split_lights(lights):
    """Validate a light table and fold its ambient lights into one colour.

    lights : (L, LIGHT_FIELDS) float64. Returns (ambient (3,) float64 the summed ambient
    colour Ia, others (L', LIGHT_FIELDS) float64 the other lights, directions normalised).
    """
    if np.size(lights) == 0:
        lights = np.zeros((0, L.LIGHT_FIELDS))
    lights = _float("lights", lights, np.float64, (L.LIGHT_FIELDS,))
    kind = lights[:, L.L_TYPE]
    if not set(kind.tolist()) <= set(_LIGHT_TYPES):
        bad = ~np.isin(kind, _LIGHT_TYPES)
        raise RenderError(f"light {int(np.argmax(bad))}: unknown type {kind[bad][0]!r}")
    ambient = lights[kind == L.LIGHT_AMBIENT, L.L_COLOR : L.L_COLOR + 3].sum(axis=0)
    others = lights[kind != L.LIGHT_AMBIENT].copy()
    for i, row in enumerate(others):
        t = int(row[L.L_TYPE])
        if t in (L.LIGHT_DIRECTIONAL, L.LIGHT_SPOT):
            d = row[L.L_DIRECTION : L.L_DIRECTION + 3]
            n = np.linalg.norm(d)
            if n <= EPS:
                raise RenderError(f"light {i}: direction has zero length")
            row[L.L_DIRECTION : L.L_DIRECTION + 3] = d / n
        if t in (L.LIGHT_POINT, L.LIGHT_SPOT):
            k = row[[L.L_KC, L.L_KL, L.L_KQ]]
            if (k < 0).any() or k.sum() <= 0:
                raise RenderError(
                    f"light {i}: attenuation (kc, kl, kq) = {tuple(k)} must be non-negative and not all zero"
                )
    return ambient, others


def _check_materials(materials, n_textures):
    materials = _float("materials", materials, np.float64, (L.MAT_FIELDS,))
    if len(materials) == 0:
        raise RenderError("materials: the table is empty")
    checks = (
        (L.M_SHADING, _SHADINGS, "shading model"),
        (L.M_SPECULAR_MODEL, (L.SPEC_PHONG, L.SPEC_BLINN), "specular model"),
        (L.M_FILTER, (L.FILTER_NEAREST, L.FILTER_BILINEAR, L.FILTER_TRILINEAR), "filter"),
        (L.M_WRAP, (L.WRAP_REPEAT, L.WRAP_CLAMP), "wrap mode"),
        (L.M_NORMAL_KIND, (0, 1), "normal map kind"),
    )
    for col, allowed, what in checks:  # sets: these tables are short, and np.isin is slow on them
        if not set(materials[:, col].tolist()) <= set(allowed):
            i = int(np.argmax(~np.isin(materials[:, col], allowed)))
            raise RenderError(f"material {i}: {what} {materials[i, col]!r} not in {allowed}")
    for col, what in ((L.M_DIFFUSE_TEX, "diffuse"), (L.M_NORMAL_TEX, "normal")):
        ids = materials[:, col]
        bad = (ids != np.floor(ids)) | (ids < -1) | (ids >= n_textures)
        if bad.any():
            i = int(np.argmax(bad))
            raise RenderError(
                f"material {i}: {what} texture id {ids[i]!r} is neither -1 nor one of the {n_textures} textures"
            )
    if (materials[:, L.M_SHININESS] < 0).any():
        raise RenderError("materials: shininess must be >= 0")
    return materials


def _check_pack(texels, levels, textures):
    """The texture pack, checked so that no lookup can leave the texel array."""
    texels = _float("texels", np.reshape(texels, (-1, 4)) if np.size(texels) == 0 else texels, np.float32, (4,))
    levels = np.ascontiguousarray(np.reshape(levels, (-1, 3)) if np.size(levels) == 0 else levels, dtype=np.int64)
    textures = np.ascontiguousarray(
        np.reshape(textures, (-1, 2)) if np.size(textures) == 0 else textures, dtype=np.int64
    )
    if levels.ndim != 2 or levels.shape[1] != 3 or textures.ndim != 2 or textures.shape[1] != 2:
        raise RenderError(f"levels must be (n, 3) and textures (n, 2), got {levels.shape} and {textures.shape}")
    off, w, h = levels[:, 0], levels[:, 1], levels[:, 2]
    if ((w < 1) | (h < 1) | (off < 0) | (off + w * h > len(texels))).any():
        raise RenderError(f"levels: a level is empty or reaches past the {len(texels)} texels")
    first, count = textures[:, 0], textures[:, 1]
    if ((count < 1) | (first < 0) | (first + count > len(levels))).any():
        raise RenderError(f"textures: a texture has no levels or reaches past the {len(levels)} levels")
    return texels, levels, textures


def light_vertices(*, positions, normals, colors, faces, face_material, materials, lights, eye, validate=True):
    """Gouraud shading's vertex stage: lit colours at every face corner.

    positions, normals, colors : (N, 3) float64 world space; faces : (M, 3) int;
    face_material : (M,) int rows of materials (K, MAT_FIELDS); lights (L, LIGHT_FIELDS);
    eye : (3,) world camera position. A vertex shared by faces of different materials is lit
    with each face's material. Returns (M, 3, 3) float32 RGB in [0, 1], without the diffuse
    texture, which the fragment stage multiplies in. validate as in :func:`shade_fragments`.
    """
    positions, faces, normals, colors = _mesh(positions, faces, validate, normals=(normals, 3), colors=(colors, 3))
    materials = _check_materials(materials, np.inf)  # textures play no part here
    face_material = _index("face_material", face_material, (), len(materials), "materials", len(faces), validate)
    ambient, others = split_lights(lights)
    eye = _float("eye", eye, np.float64, (), 3)
    out = np.empty((len(faces), 3, 3), dtype=np.float64)
    if len(faces):
        light_vertices_kernel(
            positions,
            normals,
            colors,
            _u32(faces),
            _u32(face_material),
            materials,
            _flags(materials),
            others,
            ambient,
            eye,
            out,
        )
    return out.astype(np.float32)


def _derivatives(dbdx, dbdy, n, values=True):
    if dbdx is None and dbdy is None:
        return np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32)
    if dbdx is None or dbdy is None:
        raise RenderError("give both dbdx and dbdy, or neither")
    return (_float("dbdx", dbdx, np.float32, (3,), n, values), _float("dbdy", dbdy, np.float32, (3,), n, values))


def _corners(corner_colors, positions, normals, colors, faces, face_material, materials, lights, eye, validate):
    """Gouraud corner colours (M, 3, 3) float64 if some material is Gouraud, else 0 rows."""
    if not (materials[:, L.M_SHADING] == L.SHADE_GOURAUD).any():
        return np.zeros((0, 3, 3), np.float64)
    if corner_colors is None:
        corner_colors = light_vertices(
            positions=positions,
            normals=normals,
            colors=colors,
            faces=faces,
            face_material=face_material,
            materials=materials,
            lights=lights,
            eye=eye,
            validate=validate,
        )
    return _float("corner_colors", corner_colors, np.float64, (3, 3), len(faces), validate)


def _tangent_frames(tangents, positions, uvs, faces, materials):
    """(tangents, bitangents) (M, 3) float64 if some material has a normal map, else 0 rows."""
    if not (materials[:, L.M_NORMAL_TEX] >= 0).any():
        return np.zeros((0, 3), np.float64), np.zeros((0, 3), np.float64)
    if tangents is None:
        tangents = face_tangents(positions, uvs, faces)
    return (
        _float("tangents", tangents[0], np.float64, (3,), len(faces)),
        _float("bitangents", tangents[1], np.float64, (3,), len(faces)),
    )


def shade_fragments(
    face,
    bary,
    dbdx=None,
    dbdy=None,
    *,
    positions,
    normals,
    uvs,
    colors,
    faces,
    face_material,
    materials,
    lights,
    texels,
    levels,
    textures,
    eye,
    view_from_world,
    near,
    far,
    corner_colors=None,
    tangents=None,
    validate=True,
):
    """Fragment processing with the built-in shading models: RGBA per fragment.

    face : (F,) int32; bary, dbdx, dbdy : (F, 3) float32 (see the module docstring).
    positions, normals, colors : (N, 3) float64 (normals unit; colors ones when the mesh has
    none); uvs : (N, 2) float64 (zeros when none); faces : (M, 3) int32; face_material : (M,)
    int32; materials : (K, MAT_FIELDS) float64; lights : (L, LIGHT_FIELDS) float64; texels
    (T, 4) float32, levels (nl, 3) int64, textures (nt, 2) int64: the texture pack; eye (3,)
    float64; view_from_world (4, 4) float64 and near < far (view-space distances) for
    SHADE_DEPTH. corner_colors : (M, 3, 3) from :func:`light_vertices` (computed here when a
    material is Gouraud and none is given); tangents : (tangents, bitangents) from
    :func:`face_tangents` (computed here when a material has a normal map and none is given).
    validate=False skips the O(n) value checks (index ranges, finiteness) of the fragment and
    mesh arrays, for data the pipeline has checked already: out-of-range indices then read
    out of bounds. Shapes, dtypes and the small tables are always checked.
    Returns (F, 4) float32 RGBA in [0, 1].
    """
    face, bary = _fragments(face, bary, len(faces), validate)
    dbdx, dbdy = _derivatives(dbdx, dbdy, len(face), validate)
    args = _shading_arguments(
        positions,
        normals,
        uvs,
        colors,
        faces,
        face_material,
        materials,
        lights,
        texels,
        levels,
        textures,
        eye,
        view_from_world,
        near,
        far,
        corner_colors,
        tangents,
        validate,
    )
    out = np.empty((len(face), 4), dtype=np.float32)
    if len(face):
        shade_kernel(_u32(face), bary, dbdx, dbdy, *args, out)
    return out


def _shading_arguments(
    positions,
    normals,
    uvs,
    colors,
    faces,
    face_material,
    materials,
    lights,
    texels,
    levels,
    textures,
    eye,
    view_from_world,
    near,
    far,
    corner_colors,
    tangents,
    validate,
):
    """The scene arguments of the shading kernels, validated and converted, in their order."""
    positions, faces, normals, uvs, colors = _mesh(
        positions, faces, validate, normals=(normals, 3), uvs=(uvs, 2), colors=(colors, 3)
    )
    texels, levels, textures = _check_pack(texels, levels, textures)
    materials = _check_materials(materials, len(textures))
    face_material = _index("face_material", face_material, (), len(materials), "materials", len(faces), validate)
    ambient, others = split_lights(lights)
    eye = _float("eye", eye, np.float64, (), 3)
    view_from_world = _float("view_from_world", view_from_world, np.float64, (4,), 4)
    near, far = float(near), float(far)
    if not (np.isfinite(near) and np.isfinite(far) and far > near):
        raise RenderError(f"need finite near < far, got near={near}, far={far}")
    corner_colors = _corners(
        corner_colors, positions, normals, colors, faces, face_material, materials, lights, eye, validate
    )
    tan, bit = _tangent_frames(tangents, positions, uvs, faces, materials)
    if (colors == 1.0).all():  # no vertex colours: the kernel skips their interpolation
        colors = colors[:0]
    return (
        positions,
        normals,
        uvs,
        colors,
        _u32(faces),
        _u32(face_material),
        materials,
        _flags(materials),
        others,
        ambient,
        texels,
        levels,
        textures,
        tan,
        bit,
        eye,
        view_from_world,
        near,
        far,
        corner_colors,
    )


def shade_visibility(
    vis,
    face_map=None,
    *,
    positions,
    normals,
    uvs,
    colors,
    faces,
    face_material,
    materials,
    lights,
    texels,
    levels,
    textures,
    eye,
    view_from_world,
    near,
    far,
    corner_colors=None,
    tangents=None,
):
    """Resolve and lighting in one pass: (pixel (F,) int64, RGBA (F, 4) float32).

    Only for materials and lights that :func:`vectorizable` accepts (RenderError otherwise:
    shade ``resolve(vis)`` with :func:`shade_fragments` instead). vis : a
    :class:`durer.render.pipeline.VisibilityBuffer` of the drawn faces; face_map : (n,) int
    scene face of each drawn face (None: the drawn faces are the scene's). The pixels come in
    row-major order and the colours equal ``shade_fragments`` of ``resolve(vis)`` to rounding.
    The scene arguments are as in :func:`shade_fragments`, from the pipeline (not re-validated
    value by value).
    """
    args = _shading_arguments(
        positions,
        normals,
        uvs,
        colors,
        faces,
        face_material,
        materials,
        lights,
        texels,
        levels,
        textures,
        eye,
        view_from_world,
        near,
        far,
        corner_colors,
        tangents,
        False,
    )
    (positions, normals, _, colors, faces, face_material, materials, mflags, lights, ambient, *_, eye, _, _, _, _) = (
        args
    )
    if not _batchable(materials, mflags, lights):
        raise RenderError(
            "shade_visibility takes plain Phong materials only (no texture, "
            "checkerboard, normal map, double-sided face or fractional exponent)"
        )
    b = vis.binned
    count = vis.rows[:, 0]
    start = np.cumsum(count) - count
    n = int(count.sum())
    pixel, rgba = _pixel_rgba(n)
    fmap = np.zeros(0, np.uint32) if face_map is None else np.ascontiguousarray(face_map, np.uint32)
    if n:
        shade_visibility_phong_kernel(
            vis.ids,
            vis.rows,
            start,
            b.win,
            b.faces,
            b.pieces.win,
            b.pieces.bary,
            b.pieces.face,
            len(b.faces),
            fmap,
            get_num_threads(),
            positions,
            normals,
            colors,
            faces,
            face_material,
            materials,
            mflags,
            lights,
            ambient,
            eye,
            pixel,
            rgba,
        )
    return pixel, rgba


_PLAIN = SHADING_BITS | F_DIFFUSE_TEX | F_NORMAL_TEX | F_CHECKER | F_DOUBLE_SIDED


def vectorizable(materials, lights) -> bool:
    """Whether :func:`shade_visibility` serves these tables: every material plain Phong or
    Blinn-Phong with a whole shininess up to 1024, every spot light a whole exponent up to
    1024. materials : (K, MAT_FIELDS), lights : (L, LIGHT_FIELDS) float64."""
    materials = np.ascontiguousarray(materials, np.float64)
    lights = np.ascontiguousarray(lights, np.float64).reshape(-1, L.LIGHT_FIELDS)
    return _batchable(materials, _flags(materials), lights)


def _batchable(materials, mflags, lights) -> bool:
    plain = (mflags & _PLAIN) == L.SHADE_PHONG
    whole = (mflags >> SHIFT_SHININESS) > 0
    spot = lights[:, L.L_TYPE] == L.LIGHT_SPOT
    e = lights[spot, L.L_SPOT_EXPONENT]
    return bool(plain.all() and whole.all() and np.all((e >= 0) & (e <= 1024) & (e == np.floor(e))))


def _pixel_rgba(n):
    """(pixel (n,) int64, rgba (n, 4) float32) carved from one block: one large allocation
    gets huge pages, where two would take thousands of page faults on first touch."""
    block = np.empty(n * 24, np.uint8)
    return block[: n * 8].view(np.int64), block[n * 8 :].view(np.float32).reshape(n, 4)


def stretch_depth_grey(color, alpha, depth, near, far, background=(0.0, 0.0, 0.0)) -> np.ndarray:
    """A depth-shaded image's greys spread over the visible depths: (h, w, 3) float32.

    The depth model writes g = (far - z) / (far - near) for the camera's planes, which leaves a
    model a sliver of greys; here the nearest covered depth z_min becomes 1 (white) and the
    farthest z_max 0 (black): g' = (z_max - z) / (z_max - z_min). The map is applied to each
    pixel's blend c = a g + (1 - a) background (a the coverage), which is linear in g, so
    anti-aliased edges keep their blend: c' = (c - (1 - a) bg - a g_lo) / (g_hi - g_lo)
    + (1 - a) bg, clamped to [0, 1]. Lines drawn over the image map the same way (black and
    white ones stay as they are). color (h, w, 3), alpha (h, w), depth (h, w) metric view
    depth (inf where nothing), float32; near < far the camera's planes.
    """
    color = np.asarray(color, np.float32)
    d = np.asarray(depth)
    hit = np.isfinite(d)
    if not hit.any():
        return color
    z_lo, z_hi = float(d[hit].min()), float(d[hit].max())
    g_hi, g_lo = ((far - z_lo) / (far - near), (far - z_hi) / (far - near))
    a = np.asarray(alpha, np.float32)[..., None]
    under = (1.0 - a) * np.asarray(background, np.float32)
    if g_hi - g_lo <= 1e-9:  # one depth (a face-on plane): all of it nearest
        out = a + under
    else:
        out = (color - under - a * np.float32(g_lo)) * np.float32(1.0 / (g_hi - g_lo)) + under
    return np.clip(out, 0.0, 1.0).astype(np.float32)

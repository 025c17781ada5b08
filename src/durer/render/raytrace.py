"""The recursive (Whitted) ray tracer: a RenderScene and a camera to a Framebuffer.

Orchestration only; the tracing loop is :mod:`durer.kernels.whitted`, the BVH
:mod:`durer.kernels.bvh`, the intersection tests :mod:`durer.kernels.intersect`. Triangles
are traced through a BVH; the faces that tessellate an analytic shape are skipped and the
exact shape is intersected instead, within what the rasterizer draws: a plane is the square
its tessellation covers (the shape's extent), not the infinite plane. Local lighting is the
rasterizer's equation (:mod:`durer.kernels.shade`, evaluated one light at a time by
:func:`durer.kernels.scalar.light_term`) with a shadow ray per light that reaches the point;
a smooth-shaded triangle's shadow rays start from its shadow-terminator point (Hanika 2021,
:func:`durer.kernels.lighting._terminator`), and every new ray starts off its surface by an
offset scaled to the hit's magnitude (Waechter and Binder 2019, :mod:`durer.kernels.surface`).
Trilinear textures are read at the level of detail of the ray's footprint: the camera's ray
differentials for camera rays (and through what they see through), the same level as the
rasterizer's; a cone of the pixel's spread for reflected and refracted rays.

Its settings are :class:`durer.render.settings.RaytraceSettings`. Culling applies to
camera rays and to their continuation through what they see through (as the rasterizer culls
its blended faces too), never to reflected, refracted or shadow rays. Gouraud shading lights
every hit with its interpolated normal, as Phong does.

Line segments, points and wireframe edges are not traced: they are drawn over the traced
image with the rasterizer's kernels (:mod:`durer.render.primitives`,
:func:`durer.render.pipeline.draw_mesh_edges`), depth tested against the depth of each
pixel's centre ray, so both renderers give them the same pixels.

The framebuffer's ``stats`` (a dict attribute) counts the rays traced (camera, secondary,
shadow) and the pixels that adaptive anti-aliasing supersampled. Depth, normal and object id
come from the ray through each pixel's centre, traced the first time one of them is read, so
a render that wants colour only does not pay for them. They are those of the first opaque
surface (material opacity 1) the ray meets: a transparent surface in front never writes them,
as the rasterizer blends transparent faces without writing its buffers. Alpha is the coverage
by opacity: 1 - the share of the camera rays that reach nothing through the surfaces they cross
(a surface of opacity 0.4 over nothing: 0.4, as the rasterizer blends it). Camera rays start
on the near plane and end on the far plane, as the rasterizer clips; secondary rays are
unbounded.
"""

from __future__ import annotations

import numpy as np

from durer.errors import RenderError
from durer.kernels import intersect as ki
from durer.kernels import layout as L
from durer.kernels import threads
from durer.kernels import whitted as kw
from durer.render import pipeline
from durer.render.bvh import build_bvh
from durer.render.framebuffer import Framebuffer
from durer.render.primitives import (
    draw_primitives,
    empty_frame,
    nothing_in_view,
    window_depth_from_view,
)
from durer.render.rays import camera_table
from durer.render.settings import RaytraceSettings
from durer.render.shading import face_tangents, split_lights
from durer.render.tables import scene_tables
from durer.scene.camera import Camera
from durer.scene.render_scene import RenderScene

__all__ = ["render_raytrace", "scene_bvh"]

_CULL_ID = {"none": ki.CULL_NONE, "back": ki.CULL_BACK, "front": ki.CULL_FRONT}


def render_raytrace(
    scene: RenderScene, camera: Camera, settings: RaytraceSettings | None = None, **overrides
) -> Framebuffer:
    """Ray trace ``scene`` as seen by ``camera``; keyword arguments override ``settings``."""
    if not isinstance(scene, RenderScene):
        raise RenderError(f"render_raytrace needs a RenderScene, got {type(scene).__name__}")
    if not isinstance(camera, Camera):
        raise RenderError(f"render_raytrace needs a Camera, got {type(camera).__name__}")
    settings = settings or RaytraceSettings()
    if overrides:
        settings = settings.replace(**overrides)
    if scene.n_faces == 0 and scene.n_lines == 0 and scene.n_points == 0:
        return nothing_in_view(scene, settings)
    st = settings
    with threads(st.threads):
        if scene.n_faces == 0:  # only lines and points: no ray meets anything
            fb = empty_frame(st.width, st.height, st.background, transparent_background=st.transparent_background)
            return draw_primitives(fb, scene, camera, np.ones((st.height, st.width), np.float32), st.point_size)
        fb = _render(scene, camera, st)
        if st.wireframe != "none":
            _draw_wireframe(fb, scene, camera, st)
        if scene.n_lines == 0 and scene.n_points == 0:
            return fb
        return draw_primitives(fb, scene, camera, window_depth_from_view(fb.depth, camera), st.point_size)


def _draw_wireframe(fb, scene, camera, st):
    """The mesh edges over the traced image, as the rasterizer draws them: every edge ("over",
    "only"), or those its surfaces do not hide, depth tested against the window depth of the
    centre rays ("visible", "hidden-line")."""
    w, h = st.width, st.height
    tested = st.wireframe in ("visible", "hidden-line")
    depth = window_depth_from_view(fb.depth, camera) if tested else None
    pipeline.draw_mesh_edges(
        scene.positions,
        scene.faces,
        camera.clip_from_world(w / h),
        w,
        h,
        np.asarray(st.raster_view().line_color, np.float32),
        fb.color,
        depth_buffer=depth,
        coverage=fb.alpha,
    )


def scene_bvh(scene: RenderScene):
    """The BVH over the scene's triangles that stand for no analytic shape (cached)."""
    if "raytrace_bvh" not in scene._cache:
        mine = np.ones(scene.n_faces, bool) if scene.face_shape is None else scene.face_shape < 0
        ids = np.flatnonzero(mine).astype(np.int32)
        scene._cache["raytrace_bvh"] = build_bvh(scene.positions, scene.faces[ids], ids=ids)
    return scene._cache["raytrace_bvh"]


_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)


def _shapes(scene, materials):
    """Shape arrays for the kernel: types, object_from_world (s, 4, 4), materials, objects,
    a world bounding ball (centre, radius; radius -1 for the plane) and the world forms of
    round spheres and planes, each plane's square and the culling flags (see
    durer.kernels.whitted.FAST_SPHERE)."""
    if scene.shape_type is None or len(scene.shape_type) == 0:
        return (
            np.zeros(0, np.int32),
            np.zeros((0, 4, 4)),
            np.zeros(0, np.int32),
            np.zeros(0, np.int32),
            np.zeros((0, 4)),
            np.zeros((0, kw.FAST_COLUMNS)),
        )
    xf = np.asarray(scene.shape_world_from_object, np.float64)
    if (np.abs(np.linalg.det(xf[:, :3, :3])) < 1e-300).any():
        raise RenderError("an analytic shape has a singular world_from_object matrix")
    kind = np.asarray(scene.shape_type, np.int32)
    bound = np.empty((len(kind), 4))
    bound[:, :3] = xf[:, :3, 3]
    reach = np.linalg.norm(_CORNERS @ np.transpose(xf[:, :3, :3], (0, 2, 1)), axis=2).max(axis=1)
    sphere_reach = np.linalg.norm(xf[:, :3, :3], ord=2, axis=(1, 2))  # largest stretch
    bound[:, 3] = np.where(kind == L.SHAPE_SPHERE, sphere_reach, reach) * (1 + 1e-9) + 1e-12
    bound[kind == L.SHAPE_PLANE, 3] = -1.0
    inv = np.linalg.inv(xf)
    shape_material = np.ascontiguousarray(scene.shape_material, np.int32)
    fast = _fast_forms(kind, xf, inv)
    fast[:, kw.FAST_EXTENT : kw.FAST_EXTENT + 4] = _plane_squares(scene, kind, inv)
    fast[:, kw.FAST_AXES : kw.FAST_AXES + 8] = inv[:, [0, 2], :].reshape(-1, 8)
    fast[:, kw.FAST_CULLABLE] = materials[shape_material, L.M_DOUBLE_SIDED] == 0.0
    return (kind, inv, shape_material, np.ascontiguousarray(scene.shape_object, np.int32), bound, fast)


def _plane_squares(scene, kind, inv):
    """(s, 4) per plane (x_lo, x_hi, z_lo, z_hi): the object-space bounds of the faces that
    tessellate it, the square the rasterizer draws (empty where it has none; unbounded when
    the scene does not say which faces stand for which shape)."""
    out = np.tile([-np.inf, np.inf, -np.inf, np.inf], (len(kind), 1))
    for s in np.flatnonzero(kind == L.SHAPE_PLANE):
        if scene.face_shape is None:
            continue
        corners = np.unique(scene.faces[scene.face_shape == s])
        if len(corners) == 0:
            out[s] = (np.inf, -np.inf, np.inf, -np.inf)
            continue
        obj = scene.positions[corners] @ inv[s, :3, :3].T + inv[s, :3, 3]
        out[s] = (obj[:, 0].min(), obj[:, 0].max(), obj[:, 2].min(), obj[:, 2].max())
    return out


def _fast_forms(kind, xf, inv):
    """(s, FAST_COLUMNS) rows: (FAST_SPHERE, centre, radius^2, 1 / radius) for a sphere placed
    by a similarity (its world form is a round sphere), (FAST_PLANE, unit normal, n . origin, 0)
    for every plane, else FAST_GENERAL (the object-space path); the other columns 0."""
    fast = np.zeros((len(kind), kw.FAST_COLUMNS))
    for s, (k, m, mi) in enumerate(zip(kind, xf, inv)):
        lin = m[:3, :3]
        gram = lin.T @ lin
        r2 = np.trace(gram) / 3.0
        if k == L.SHAPE_SPHERE and np.abs(gram - r2 * np.eye(3)).max() <= 1e-12 * r2:
            fast[s, :6] = (kw.FAST_SPHERE, *m[:3, 3], r2, 1.0 / np.sqrt(r2))
        elif k == L.SHAPE_PLANE:
            n = mi[1, :3] / np.linalg.norm(mi[1, :3])  # the inverse transpose maps the normal
            fast[s, :6] = (kw.FAST_PLANE, *n, float(n @ m[:3, 3]), 0.0)
    return fast


def _check_materials(materials):
    """The tracer's own checks of the material table (the Material class checks too)."""
    m = materials
    for col, name in ((L.M_KR, "kr"), (L.M_KT, "kt")):
        bad = ~(np.isfinite(m[:, col]) & (m[:, col] >= 0))
        if bad.any():
            raise RenderError(f"material {int(np.argmax(bad))}: {name} must be >= 0, got {m[bad, col][0]}")
    ior = m[:, L.M_IOR]
    bad = (m[:, L.M_KT] > 0) & ~(np.isfinite(ior) & (ior > 0))  # Snell's law divides by it
    if bad.any():
        raise RenderError(f"material {int(np.argmax(bad))}: ior must be > 0, got {ior[bad][0]}")


def _kernel_inputs(scene, camera, st):
    tables = scene_tables(scene, st.shading)
    _check_materials(tables.materials)
    ambient, lights = split_lights(tables.lights)
    bvh = scene_bvh(scene)
    if np.any(tables.materials[:, L.M_NORMAL_TEX] >= 0):
        tangents, bitangents = face_tangents(scene.positions, scene.uvs, scene.faces)
    else:
        tangents = bitangents = np.zeros((0, 3))
    single = tables.materials[:, L.M_DOUBLE_SIDED] == 0.0
    cullable = single[scene.face_material[bvh.prim]].astype(np.uint8)  # leaf order
    cam = camera_table(camera, st.width, st.height)
    params = np.zeros(kw.P_FIELDS)
    params[[kw.P_MAX_DEPTH, kw.P_CUTOFF, kw.P_SHADOWS, kw.P_TRANSPARENT, kw.P_FRESNEL]] = (
        st.max_depth,
        st.cutoff,
        st.shadows,
        st.transparent_shadows,
        st.fresnel,
    )
    params[kw.P_CULL] = _CULL_ID[st.cull]
    params[kw.P_BACKGROUND : kw.P_BACKGROUND + 3] = st.background
    params[kw.P_NEAR], params[kw.P_FAR] = camera.near, camera.far
    params[kw.P_FOOT0], params[kw.P_FOOT1] = _spread(cam, st.width, st.height)
    geometry = (
        scene.positions,
        scene.normals,
        scene.uvs,
        scene.colors,
        scene.faces,
        scene.face_material,
        scene.face_object,
        tangents,
        bitangents,
    )
    accel = (
        bvh.boxes.reshape(-1),
        bvh.links.reshape(-1),
        bvh.triangles,
        bvh.sphere,
        bvh.prim,
        cullable,
        scene.faces[bvh.prim],
        bvh.depth,
    )  # the pair records read flattened
    table_args = (tables.materials, lights, ambient, tables.texels, tables.levels, tables.textures)
    view = (cam, np.ascontiguousarray(camera.view_from_world[2]), params)
    return tuple(_frozen(a) for a in geometry + accel + _shapes(scene, tables.materials) + table_args + view)


def _spread(cam, width, height):
    """(width at the near plane, growth per unit of distance) of the footprint of one pixel,
    from the camera table (6, 3): the pixel's step there, and the step of the far-minus-near
    vector over the length of the centre ray's (the spread angle; 0 for orthographic)."""
    centre = cam[3] + 0.5 * width * cam[4] + 0.5 * height * cam[5]
    return float(np.linalg.norm(cam[1])), float(np.linalg.norm(cam[4]) / np.linalg.norm(centre))


_DTYPES = {"f": np.float64, "i": np.int32}


def _frozen(a):
    """A C-contiguous read-only view with a canonical dtype (float64, int32; float32 texels,
    int64 texture indices and uint8 flags kept): the kernel then compiles for one signature
    only."""
    if not isinstance(a, np.ndarray):
        return a
    dtype = a.dtype if a.dtype in (np.float32, np.int64, np.uint8) else _DTYPES[a.dtype.kind]
    out = np.ascontiguousarray(a, dtype=dtype).view()
    out.flags.writeable = False
    return out


_ALL = np.zeros(0, np.int64)  # the pixel list that stands for every pixel


def _trace(pixels, n, jitter, mode, st, inputs, out):
    """Trace the pixels listed (every one when pixels is None); returns the rays counted."""
    count = st.width * st.height if pixels is None else len(pixels)
    chunks = (count + kw.CHUNK - 1) // kw.CHUNK
    counts = np.zeros((max(chunks, 1), 3), np.int64)
    if count:
        kw.render_kernel(
            _ALL if pixels is None else pixels, st.width, st.height, n, jitter, st.seed, mode, *inputs, *out, counts
        )
    return counts.sum(axis=0)


def _lazy_aovs(st, inputs, n_pixels):
    """Depth, normal and object id from one more pass of pixel-centre rays, run the first time
    any of them is read: a render that only wants colour does not write them."""
    done = {}

    def compute():
        if not done:
            w, h = st.width, st.height
            depth = np.full(n_pixels, np.inf, np.float32)
            normal = np.zeros((n_pixels, 3), np.float32)
            object_id = np.full(n_pixels, -1, np.int32)
            none = np.zeros((0, 3), np.float32), np.zeros(0, np.float32)
            _trace(None, 1, False, kw.MODE_AOV, st, inputs, (*none, depth, normal, object_id))
            done.update(depth=depth.reshape(h, w), normal=normal.reshape(h, w, 3), object_id=object_id.reshape(h, w))
        return done

    return {name: (lambda name=name: compute()[name]) for name in ("depth", "normal", "object_id")}


def _render(scene, camera, st):
    w, h = st.width, st.height
    inputs = _kernel_inputs(scene, camera, st)
    color = np.empty((h * w, 3), np.float32)  # every pixel is written
    alpha = np.empty(h * w, np.float32)
    counts, refined = np.zeros(3, np.int64), 0
    if st.wireframe in ("only", "hidden-line"):  # edges on the background: no surface shaded
        color[:] = np.asarray(st.background, np.float32)
        alpha.fill(0.0)
    else:
        nothing = np.zeros(0, np.float32), np.zeros((0, 3), np.float32), np.zeros(0, np.int32)
        out = (color, alpha, *nothing)
        counts = _trace(None, st.samples, st.sampling == "jittered", kw.MODE_COLOR, st, inputs, out)
        if st.adaptive:
            edges = kw.edge_pixels(color, w, h, st.adaptive_threshold)
            refined = len(edges)
            counts = counts + _trace(edges, st.adaptive_n, True, kw.MODE_COLOR, st, inputs, out)
    stats = {
        "camera_rays": int(counts[0]),
        "secondary_rays": int(counts[1]),
        "shadow_rays": int(counts[2]),
        "rays": int(counts.sum()),
        "supersampled_pixels": refined,
    }
    fb = Framebuffer(
        color.reshape(h, w, 3),
        alpha.reshape(h, w),
        transparent_background=st.transparent_background,
        lazy=_lazy_aovs(st, inputs, h * w),
    )
    fb.stats = stats  # the renderer's counts, beside the buffers
    return fb

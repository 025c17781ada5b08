"""The rasterizer: a RenderScene and a camera through the graphics pipeline to a Framebuffer.

The stages, in order (each lives in its own module and is tested on its own):

1. vertex processing (``pipeline.vertex_processing``; Gouraud lighting per vertex here),
2. clipping in homogeneous clip space (``pipeline.clip_triangles``),
3. perspective division and the viewport transform,
4. back-face culling,
5. rasterization with the top-left rule and perspective-correct barycentrics, with the
   z-buffer test (early: each pixel keeps its nearest fragment, so each is shaded once),
6. fragment processing: plain Phong scenes are lit straight from the visibility buffer in
   vectorized batches (``shading.shade_visibility``); otherwise the visible fragments are
   resolved and shaded (``shading.shade_fragments``, or a user's numpy fragment shader),
7. output merging: opaque fragments replace, transparent ones are blended back to front,
   then edges for wireframe modes, then the supersampling resolve, then the scene's line
   segments and points (:mod:`durer.render.primitives`, which the ray tracer shares).

Depth, normal and object id are those of the nearest opaque surface (material opacity 1): a
transparent face in front never writes them, as it never writes the z-buffer; it is blended
into the colour and the alpha only (alpha = a + (1 - a) alpha behind, so a face of opacity
0.4 over nothing gives 0.4). The ray tracer follows the same rule (durer.render.raytrace).
"""

from __future__ import annotations

import numpy as np

from durer.errors import RenderError
from durer.kernels import layout as L
from durer.kernels import merge, resample, threads
from durer.render import pipeline, shading
from durer.render.framebuffer import BACKGROUND_DEPTH, Framebuffer
from durer.render.primitives import draw_primitives, empty_frame, nothing_in_view
from durer.render.programmable import run_fragment_shader
from durer.render.settings import RasterSettings
from durer.render.tables import scene_tables
from durer.scene.camera import Camera
from durer.scene.render_scene import RenderScene

__all__ = ["render_raster", "RasterSettings"]


def render_raster(
    scene: RenderScene, camera: Camera, settings: RasterSettings | None = None, **overrides
) -> Framebuffer:
    """Rasterize ``scene`` as seen by ``camera``; keyword arguments override ``settings``."""
    if not isinstance(scene, RenderScene):
        raise RenderError(f"render_raster needs a RenderScene, got {type(scene).__name__}")
    if not isinstance(camera, Camera):
        raise RenderError(f"render_raster needs a Camera, got {type(camera).__name__}")
    settings = settings or RasterSettings()
    if overrides:
        settings = settings.replace(**overrides)
    if scene.n_faces == 0 and scene.n_lines == 0 and scene.n_points == 0:
        return nothing_in_view(scene, settings)
    with threads(settings.threads):
        if scene.n_faces == 0:  # only lines and points: no surface pass
            st = settings
            fb = empty_frame(st.width, st.height, st.background, st.aovs, st.transparent_background)
            return draw_primitives(fb, scene, camera, np.ones((st.height, st.width), np.float32), st.point_size)
        return _render(scene, camera, settings)


def _render(scene, camera, st):
    s = st.ssaa
    primitives = scene.n_lines > 0 or scene.n_points > 0
    W, H = st.width * s, st.height * s
    clip_from_world = camera.clip_from_world(st.width / st.height)
    tables = scene_tables(scene, st.shading)
    opaque = tables.opaque
    all_opaque = opaque is None
    drawn, cull = cull_double_sided(scene, camera, tables, st.cull, opaque)
    faces = scene.faces if drawn is None else scene.faces[drawn]
    order = None
    compare = st.depth_compare
    if st.hidden_surface == "painter":
        order = pipeline.painter_order(scene.positions, faces, camera.view_from_world)
        compare = "always"
    lines_only = st.wireframe in ("only", "hidden-line")
    vis = pipeline.rasterize_visibility(
        scene.positions, faces, clip_from_world, W, H, cull=cull, depth_compare=compare, order=order
    )
    zbuf = vis.depth
    face_map = None if drawn is None else np.flatnonzero(drawn).astype(np.int32)
    resolved = []

    def fragments():  # (Fragments, scene face of each), resolved once, when first needed
        if not resolved:
            frags = pipeline.resolve(vis, derivatives=tables.derivatives)
            resolved.append((frags, frags.face if face_map is None else face_map[frags.face]))
        return resolved[0]

    pixel = rgba = None
    if lines_only:
        pass
    elif st.fragment_shader is None and shading.vectorizable(tables.materials, tables.lights):
        # plain Phong: lit straight from the visibility buffer (kernels.deferred)
        pixel, rgba = shading.shade_visibility(vis, face_map, **_shade_inputs(scene, camera, tables))
    else:  # textures, other models, the user's shader: fragment processing over the resolved fragments
        frags, face_ids = fragments()
        pixel, rgba = frags.pixel, _shade(scene, camera, st, tables, face_ids, frags)
    background = np.asarray(st.background, np.float32)
    lazy = _aovs(scene, camera, st, fragments, W, H)
    if s == 1 and all_opaque and st.wireframe == "none" and not primitives:
        # only opaque fragments over the background: the dense colour is made on demand
        composed = []

        def dense():
            if not composed:
                composed.append(_compose(pixel, rgba, background, W, H))
            return composed[0]

        lazy["color"] = lambda: dense()[0].reshape(H, W, 3)
        lazy["alpha"] = lambda: dense()[1].reshape(H, W)
        return Framebuffer(
            size=(H, W), lazy=lazy, sparse=(pixel, rgba, background), transparent_background=st.transparent_background
        )
    color, alpha = _compose(pixel, rgba, background, W, H)
    if not lines_only and not all_opaque:
        _blend_transparent(scene, camera, st, tables, clip_from_world, zbuf, ~opaque, color, alpha, W, H)
    if st.wireframe != "none":
        _draw_wireframe(scene, st, clip_from_world, zbuf, color, alpha, W, H)
    fb = Framebuffer(
        color.reshape(H, W, 3),
        alpha.reshape(H, W),
        size=(H, W),
        lazy=lazy,
        transparent_background=st.transparent_background,
    )
    fb = _resolve_supersampling(fb, s, st.ssaa_filter, st.aovs) if s > 1 else fb
    if not primitives:
        return fb
    if s > 1:  # each output pixel's depth is its nearest sample's, as the resolved AOVs are
        nearest = np.empty((st.height, st.width), np.int64)
        resample.nearest_sample(zbuf, s, nearest)
        zbuf = zbuf.reshape(-1)[nearest]
    return draw_primitives(fb, scene, camera, zbuf, st.point_size)


def _compose(pixel, rgba, background, W, H):
    """Output merging of the opaque pass: background, then each pixel's visible fragment."""
    color = pipeline.work_buffer("color", (H * W, 3), np.float32)
    alpha = pipeline.work_buffer("alpha", H * W, np.float32)
    if background[0] == background[1] == background[2]:
        # one value everywhere: numpy's fill is a memset, which writes without first reading
        # each cache line (the kernel's stores do, at half the speed on large frames)
        color.reshape(-1).fill(background[0])
        alpha.fill(0.0)
    else:
        merge.clear(color, alpha, background, np.empty(0, np.float32), np.float32(0))
    if rgba is not None:
        merge.write_opaque(pixel, rgba, color, alpha)
    return color, alpha


def _aovs(scene, camera, st, fragments, W, H):
    """The extra buffers asked for, each as a function computing it when first read.

    fragments() gives the frame's (Fragments, scene face ids), resolved on first use.
    """

    def depth():
        frags, _ = fragments()
        d = np.full(H * W, BACKGROUND_DEPTH, np.float32)
        merge.view_depth_from_window(
            frags.pixel, frags.depth, camera.near, camera.far, camera.kind != "orthographic", d
        )
        return d.reshape(H, W)

    def normal():
        frags, face_ids = fragments()
        out = np.zeros((H * W, 3), np.float32)
        n = shading.world_normals(
            face_ids, frags.bary, positions=scene.positions, normals=scene.normals, faces=scene.faces
        )
        merge.scatter_rows(frags.pixel, n, out)
        return out.reshape(H, W, 3)

    def object_id():
        frags, face_ids = fragments()
        out = np.full(H * W, -1, np.int32)
        merge.scatter_ints(frags.pixel, scene.face_object[face_ids], out)
        return out.reshape(H, W)

    makers = {"depth": depth, "normal": normal, "object_id": object_id}
    # supersampling picks each pixel's nearest sample, so it needs the depth
    return {k: f for k, f in makers.items() if k in st.aovs or (k == "depth" and st.ssaa > 1)}


def _shade_inputs(scene, camera, tables):
    return dict(
        positions=scene.positions,
        normals=scene.normals,
        uvs=scene.uvs,
        colors=scene.colors,
        faces=scene.faces,
        face_material=scene.face_material,
        materials=tables.materials,
        lights=tables.lights,
        texels=tables.texels,
        levels=tables.levels,
        textures=tables.textures,
        eye=camera.eye,
        view_from_world=camera.view_from_world,
        near=camera.near,
        far=camera.far,
    )


def _shade(scene, camera, st, tables, face_ids, frags):
    """Fragment processing: built-in shading models, or the user's numpy fragment shader."""
    if st.fragment_shader is not None:
        return run_fragment_shader(st.fragment_shader, scene, camera, face_ids, frags, st.width * st.ssaa)
    inputs = _shade_inputs(scene, camera, tables)
    # Gouraud materials get their per-vertex lighting (vertex processing) inside shade_fragments
    return shading.shade_fragments(face_ids, frags.bary, frags.dbdx, frags.dbdy, validate=False, **inputs)


def _blend_transparent(scene, camera, st, tables, clip_from_world, zbuf, mask, color, alpha, W, H):
    """Transparent faces, sorted back to front, blended over the opaque image (depth-tested, not written)."""
    mask, cull = cull_double_sided(scene, camera, tables, st.cull, mask)
    idx = np.flatnonzero(mask).astype(np.int32)
    faces = scene.faces[idx]
    order = pipeline.painter_order(scene.positions, faces, camera.view_from_world)
    frags = pipeline.rasterize_fragments(
        scene.positions,
        faces,
        clip_from_world,
        W,
        H,
        cull=cull,
        depth_buffer=zbuf,
        depth_compare=st.depth_compare,
        order=order,
    )
    if len(frags.pixel) == 0:
        return
    face_ids = idx[frags.face]
    rgba = _shade(scene, camera, st, tables, face_ids, frags)
    merge.blend_over(frags.pixel, rgba, color, alpha)


def cull_double_sided(scene, camera, tables, cull, mask):
    """(faces to draw (m,) bool or None for all, cull mode for the rasterizer) where faces of
    double-sided materials are never culled.

    With such faces among those drawn and culling on, the single-sided ones are culled here
    instead (facing from the sign of (p1 - p0) x (p2 - p0) . (eye - p0), or . -forward for an
    orthographic camera), and the rasterizer culls nothing. ``mask`` : (m,) bool or None.
    """
    sided = tables.materials[:, L.M_DOUBLE_SIDED] != 0.0
    if cull == "none" or not sided.any():
        return mask, cull
    two = sided[scene.face_material]
    if mask is not None and not two[mask].any():
        return mask, cull
    p = scene.positions
    f = scene.faces
    p0 = p[f[:, 0]]
    n = np.cross(p[f[:, 1]] - p0, p[f[:, 2]] - p0)
    to_eye = -camera.forward if camera.kind == "orthographic" else camera.eye - p0
    front = np.einsum("ij,ij->i", n, np.broadcast_to(to_eye, n.shape)) > 0.0
    keep = two | (front if cull == "back" else ~front)
    return (keep if mask is None else keep & mask), "none"


def _draw_wireframe(scene, st, clip_from_world, zbuf, color, alpha, W, H):
    depth_tested = st.wireframe in ("visible", "hidden-line")
    img = color.reshape(H, W, 3)
    pipeline.draw_mesh_edges(
        scene.positions,
        scene.faces,
        clip_from_world,
        W,
        H,
        np.asarray(st.line_color, np.float32),
        img,
        depth_buffer=zbuf if depth_tested else None,
        coverage=alpha.reshape(H, W),
    )


def _resolve_supersampling(fb: Framebuffer, s: int, kind: str, aovs) -> Framebuffer:
    """s x s samples per pixel -> one: colour and coverage filtered, the nearest sample's AOVs."""
    h, w = fb.height // s, fb.width // s
    src = np.dstack([fb.color, fb.alpha[..., None]]).astype(np.float32)
    out = np.empty((h, w, 4), np.float32)
    (resample.downsample_box if kind == "box" else resample.downsample_tent)(src, s, out)
    lazy = {}
    if aovs:
        nearest = np.empty((h, w), np.int64)
        resample.nearest_sample(
            fb.depth if fb.depth is not None else np.zeros((fb.height, fb.width), np.float32), s, nearest
        )
        pick = nearest.ravel()
        for name in aovs:
            full = getattr(fb, name)
            lazy[name] = (lambda a: lambda: a.reshape(fb.height * fb.width, -1)[pick].reshape((h, w) + a.shape[2:]))(
                full
            )
    return Framebuffer(
        np.ascontiguousarray(out[..., :3]),
        np.ascontiguousarray(out[..., 3]),
        size=(h, w),
        lazy=lazy,
        transparent_background=fb.transparent_background,
    )

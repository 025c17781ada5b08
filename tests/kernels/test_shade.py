"""Fragment shading against slow oracles and analytic facts.

Tolerances: the kernels return float32 RGBA, so agreement with the float64 oracles is asked to
2e-5 absolute (float32 rounding of values in [0, 1] is 6e-8; the rest is the oracle computing
the same quantities in another order).
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from durer.errors import RenderError
from durer.kernels import layout as L
from durer.kernels.scalar import power
from durer.render.shading import (
    face_tangents,
    light_vertices,
    shade_fragments,
    split_lights,
    world_normals,
)
from durer.render.texture import pack_textures
from tests.kernels import oracles_shade as O

ATOL = 2e-5


def _random_bary(rng, n):
    b = rng.dirichlet([1.0, 1.0, 1.0], size=n)
    return b.astype(np.float32)


def _random_scene(rng, n_faces=40):
    """Random triangles, one material per built-in feature, every light type."""
    n = 3 * n_faces
    positions = rng.uniform(-1, 1, (n, 3))
    normals = rng.normal(size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    uvs = rng.uniform(-0.5, 1.5, (n, 2))
    colors = rng.uniform(0.3, 1.0, (n, 3))
    faces = np.arange(n, dtype=np.int32).reshape(-1, 3)
    textures = [
        (rng.random((6, 5, 4)) * 255).astype(np.uint8),  # colour, with alpha
        rng.uniform(0.2, 0.8, (8, 8, 3)),  # a normal map (float: linear)
        rng.uniform(0, 1, (7, 9)),  # a height map
    ]
    pack = pack_textures(textures, srgb=[True, False, False])
    kinds = [
        dict(shading=L.SHADE_PHONG),
        dict(shading=L.SHADE_PHONG, specular_model=L.SPEC_BLINN, shininess=7.5),
        dict(shading=L.SHADE_PHONG, diffuse_tex=0, filter=L.FILTER_NEAREST),
        dict(
            shading=L.SHADE_PHONG,
            diffuse_tex=0,
            filter=L.FILTER_TRILINEAR,
            wrap=L.WRAP_CLAMP,
            emissive=(0.05, 0.0, 0.1),
        ),
        dict(shading=L.SHADE_PHONG, normal_tex=1, bump_scale=0.7),
        dict(shading=L.SHADE_PHONG, normal_tex=2, normal_kind=1, bump_scale=0.05, double_sided=1),
        dict(
            shading=L.SHADE_PHONG,
            checker_scale=3.0,
            checker_color=(0.1, 0.5, 0.2),
            double_sided=1,
            specular_color=(0.5, 0.9, 0.3),
            shininess=0.0,
        ),
        dict(shading=L.SHADE_FLAT, diffuse_tex=0, double_sided=1),
        dict(shading=L.SHADE_GOURAUD, diffuse_tex=0),
        dict(shading=L.SHADE_GOURAUD, checker_scale=2.0, checker_color=(1, 0, 0)),
        dict(shading=L.SHADE_UNLIT, diffuse_tex=0, opacity=0.5),
        dict(shading=L.SHADE_NORMALS, normal_tex=1, filter=L.FILTER_TRILINEAR),
        dict(shading=L.SHADE_DEPTH),
    ]
    materials = np.array(
        [
            O.material(
                color=rng.uniform(0.2, 1, 3),
                ka=rng.uniform(0, 0.3),
                kd=rng.uniform(0.3, 0.9),
                ks=rng.uniform(0.1, 0.6),
                **{"shininess": float(rng.integers(1, 64)), **k},
            )
            for k in kinds
        ]
    )
    lights = np.array(
        [
            O.light(L.LIGHT_AMBIENT, color=(0.2, 0.25, 0.3)),
            O.light(L.LIGHT_AMBIENT, color=(0.1, 0.0, 0.05)),
            O.light(L.LIGHT_DIRECTIONAL, color=(0.9, 0.8, 0.7), direction=(-1, -2, -0.5)),
            O.light(L.LIGHT_POINT, color=(1.5, 1.2, 1.0), position=(0.5, 2.0, 1.5), kc=0.5, kl=0.2, kq=0.1),
            O.light(
                L.LIGHT_SPOT,
                color=(2, 2, 2),
                position=(0, 0, 3),
                direction=(0, 0.1, -1),
                cos_cutoff=np.cos(0.5),
                spot_exponent=3.0,
                kc=1.0,
                kq=0.05,
            ),
        ]
    )
    face_material = rng.integers(0, len(materials), n_faces).astype(np.int32)
    return O.scene(
        positions,
        faces,
        materials,
        lights,
        normals=normals,
        uvs=uvs,
        colors=colors,
        face_material=face_material,
        pack=pack,
        eye=(0.3, -0.2, 4.0),
        near=1.0,
        far=8.0,
    )


def _fragments(rng, S, n):
    face = rng.integers(0, len(S["faces"]), n).astype(np.int32)
    bary = _random_bary(rng, n)
    dbdx = (rng.normal(size=(n, 3)) * 0.05).astype(np.float32)
    dbdy = (rng.normal(size=(n, 3)) * 0.05).astype(np.float32)
    return face, bary, dbdx, dbdy


def test_every_model_matches_the_oracle():
    rng = np.random.default_rng(7)
    S = _random_scene(rng)
    face, bary, dbdx, dbdy = _fragments(rng, S, 400)
    got = shade_fragments(face, bary, dbdx, dbdy, **S)
    corners = O.light_vertices(**S)
    want = O.shade(face, bary, dbdx, dbdy, corner_colors=corners, **S)
    assert got.dtype == np.float32 and got.shape == (400, 4)
    np.testing.assert_allclose(got, want, atol=ATOL)
    used = set(S["materials"][S["face_material"][face], L.M_SHADING].astype(int))
    assert used == set(range(6))  # every model was exercised


def test_light_vertices_matches_the_oracle():
    rng = np.random.default_rng(8)
    S = _random_scene(rng, n_faces=30)
    got = light_vertices(
        **{k: S[k] for k in ("positions", "normals", "colors", "faces", "face_material", "materials", "lights", "eye")}
    )
    assert got.shape == (30, 3, 3) and got.dtype == np.float32
    np.testing.assert_allclose(got, O.light_vertices(**S), atol=ATOL)


def test_a_shared_vertex_is_lit_with_each_faces_material():
    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3]], np.int32)  # vertices 0 and 2 are shared
    mats = np.array(
        [
            O.material(color=(1, 0, 0), shading=L.SHADE_GOURAUD, ka=1, kd=0, ks=0),
            O.material(color=(0, 0, 1), shading=L.SHADE_GOURAUD, ka=1, kd=0, ks=0),
        ]
    )
    S = O.scene(pos, faces, mats, O.light(L.LIGHT_AMBIENT), face_material=[0, 1])
    corners = light_vertices(
        **{k: S[k] for k in ("positions", "normals", "colors", "faces", "face_material", "materials", "lights", "eye")}
    )
    np.testing.assert_array_equal(corners[0], np.tile([1, 0, 0], (3, 1)))
    np.testing.assert_array_equal(corners[1], np.tile([0, 0, 1], (3, 1)))
    # the fragment stage interpolates whatever corner colours it is given
    given = np.random.default_rng(0).random((2, 3, 3))
    bary = np.array([[0.2, 0.3, 0.5], [0.6, 0.1, 0.3]], np.float32)
    got = shade_fragments(np.array([0, 1], np.int32), bary, corner_colors=given, **S)
    want = np.einsum("fc,fcj->fj", bary.astype(float), given)
    np.testing.assert_allclose(got[:, :3], want, atol=1e-6)


def test_without_derivatives_trilinear_reads_level_zero():
    rng = np.random.default_rng(9)
    S = _random_scene(rng)
    face, bary, _, _ = _fragments(rng, S, 200)
    got = shade_fragments(face, bary, **S)
    want = O.shade(face, bary, corner_colors=O.light_vertices(**S), **S)
    np.testing.assert_allclose(got, want, atol=ATOL)


def test_benchmark_pixels_follow_the_stated_formula():
    """rgb = ka C + kd max(N.L, 0) C + ks [N.L > 0] max(R.V, 0)^32, C = 0.8, S white."""
    rng = np.random.default_rng(10)
    n = 600
    positions = rng.normal(size=(n, 3))
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    faces = rng.integers(0, n, (300, 3)).astype(np.int32)
    mat = O.material(color=(0.8, 0.8, 0.8), ka=0.1, kd=0.7, ks=0.2, shininess=32)
    direction = np.array([-0.3, -1.0, -0.6]) / np.linalg.norm([-0.3, -1.0, -0.6])
    lights = [O.light(L.LIGHT_AMBIENT), O.light(L.LIGHT_DIRECTIONAL, direction=direction)]
    S = O.scene(positions, faces, mat, lights, normals=normals, eye=(0.5, 1.0, 6.0))
    face = rng.integers(0, 300, 5000).astype(np.int32)
    bary = _random_bary(rng, 5000)
    got = shade_fragments(face, bary, **S)
    w = bary.astype(np.float64)
    p = np.einsum("fc,fcj->fj", w, positions[faces[face]])
    N = np.einsum("fc,fcj->fj", w, normals[faces[face]])
    N /= np.linalg.norm(N, axis=1, keepdims=True)
    V = S["eye"] - p
    V /= np.linalg.norm(V, axis=1, keepdims=True)
    Lv = -direction
    ndl = N @ Lv
    R = 2 * ndl[:, None] * N - Lv
    rv = np.maximum(np.einsum("fj,fj->f", R, V), 0)
    rgb = 0.1 * 0.8 + 0.7 * np.maximum(ndl, 0) * 0.8 + 0.2 * (ndl > 0) * rv**32
    np.testing.assert_allclose(got[:, :3], np.repeat(np.clip(rgb, 0, 1)[:, None], 3, 1), atol=1e-6)
    assert np.all(got[:, 3] == 1.0)


def _sphere(subdivisions=4):
    import trimesh

    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    v = np.asarray(s.vertices, dtype=float)
    return v, np.asarray(s.faces, dtype=np.int32), v / np.linalg.norm(v, axis=1, keepdims=True)


def _dense_fragments(faces, k=6):
    """Every face sampled on a barycentric grid of (k+1)(k+2)/2 points."""
    grid = np.array([(i, j, k - i - j) for i in range(k + 1) for j in range(k + 1 - i)]) / k
    face = np.repeat(np.arange(len(faces), dtype=np.int32), len(grid))
    return face, np.tile(grid, (len(faces), 1)).astype(np.float32)


def test_phong_highlight_sits_where_r_is_parallel_to_v():
    pos, faces, nrm = _sphere(3)
    eye = np.array([0.0, 0.0, 5.0])
    to_light = np.array([1.0, 1.0, 1.0]) / np.sqrt(3)
    mat = O.material(ka=0, kd=0, ks=1, shininess=200)
    S = O.scene(pos, faces, mat, O.light(L.LIGHT_DIRECTIONAL, direction=-to_light), normals=nrm, eye=eye)
    face, bary = _dense_fragments(faces)
    rgb = shade_fragments(face, bary, **S)
    p = np.einsum("fc,fcj->fj", bary.astype(float), pos[faces[face]])
    brightest = p[np.argmax(rgb[:, 0])]
    # analytic: on the unit sphere N = p and R || V where N bisects L and V(p)
    q = np.array([0.0, 0.0, 1.0])
    for _ in range(100):
        v = (eye - q) / np.linalg.norm(eye - q)
        q = (to_light + v) / np.linalg.norm(to_light + v)
    angle = np.degrees(np.arccos(np.clip(brightest @ q / np.linalg.norm(brightest), -1, 1)))
    assert angle < 1.0, angle
    assert rgb[:, 0].max() > 0.95


def test_gouraud_misses_a_highlight_that_phong_shows():
    big = np.array([[-4.0, -4.0, 0.0], [4.0, -4.0, 0.0], [0.0, 4.0, 0.0]])
    normals = np.array([[-0.6, -0.6, 0.5], [0.6, -0.6, 0.5], [0.0, 0.8, 0.6]])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    lights = O.light(L.LIGHT_DIRECTIONAL, direction=(0, 0, -1))
    face, bary = _dense_fragments(np.zeros((1, 3)), k=40)
    out = {}
    for model in (L.SHADE_PHONG, L.SHADE_GOURAUD):
        mat = O.material(ka=0, kd=0, ks=1, shininess=64, shading=model)
        S = O.scene(big, [[0, 1, 2]], mat, lights, normals=normals, eye=(0, 0, 10))
        out[model] = shade_fragments(face, bary, **S)[:, 0]
    assert out[L.SHADE_PHONG].max() > 0.9  # the interpolated normal meets N = V inside
    assert out[L.SHADE_GOURAUD].max() < 0.05  # the corners see no highlight


def test_flat_gives_one_colour_per_face():
    pos, faces, nrm = _sphere(2)
    rng = np.random.default_rng(3)
    mat = O.material(shading=L.SHADE_FLAT, ks=0.5, shininess=10)
    lights = [O.light(L.LIGHT_AMBIENT, color=(0.2, 0.2, 0.2)), O.light(L.LIGHT_POINT, position=(2, 3, 4), kq=0.05)]
    S = O.scene(pos, faces, mat, lights, normals=nrm)
    face = np.repeat(np.arange(len(faces), dtype=np.int32), 5)
    rgb = shade_fragments(face, _random_bary(rng, len(face)), **S).reshape(len(faces), 5, 4)
    assert np.all(rgb == rgb[:, :1])  # bit-identical within each face
    assert len(np.unique(rgb[:, 0, 0])) > len(faces) // 4  # but faces differ


def test_spot_light_is_zero_outside_the_cone_and_brightest_on_its_axis():
    plane = np.array([[-5, -5, 0], [5, -5, 0], [5, 5, 0], [-5, 5, 0]], float)
    faces = [[0, 1, 2], [0, 2, 3]]
    h, cut = 2.0, np.radians(20)
    spot = O.light(L.LIGHT_SPOT, position=(0, 0, h), direction=(0, 0, -1), cos_cutoff=np.cos(cut), spot_exponent=8)
    S = O.scene(plane, faces, O.material(ka=0, kd=1, ks=0, color=(1, 1, 1)), spot, eye=(0, 0, 9))
    r = np.linspace(0, 2, 201)
    pts = np.stack([r, np.zeros_like(r), np.zeros_like(r)], 1)
    # barycentrics of the points in triangle 0 (x >= y on this half line)
    A = np.column_stack([plane[1] - plane[0], plane[2] - plane[0]])[:2]
    st_ = np.linalg.solve(A, (pts[:, :2] - plane[0, :2]).T).T
    bary = np.column_stack([1 - st_.sum(1), st_]).astype(np.float32)
    rgb = shade_fragments(np.zeros(len(r), np.int32), bary, **S)[:, 0]
    inside = np.arctan2(r, h) <= cut - 1e-6
    assert np.all(rgb[~inside & (np.arctan2(r, h) > cut + 1e-6)] == 0.0)
    assert np.argmax(rgb) == 0 and rgb[0] > 0.99
    cos_a = h / np.hypot(r, h)
    np.testing.assert_allclose(rgb[inside], (cos_a**8 * cos_a)[inside], atol=1e-6)
    assert np.all(np.diff(rgb[inside]) < 0)  # brighter towards the centre


@pytest.mark.parametrize("kc,kl,kq", [(1.0, 0.0, 0.0), (0.5, 0.3, 0.0), (0.0, 0.0, 1.0), (0.2, 0.1, 0.05)])
def test_point_attenuation_is_exact(kc, kl, kq):
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    d = np.array([0.5, 1.0, 2.0, 3.5])
    out = []
    for dist in d:
        lamp = O.light(L.LIGHT_POINT, color=(0.3, 0.3, 0.3), position=(0, 0, dist), kc=kc, kl=kl, kq=kq)
        S = O.scene(tri, [[0, 1, 2]], O.material(ka=0, kd=1, ks=0, color=(1, 1, 1)), lamp, eye=(0, 0, 9))
        bary = np.array([[0.25, 0.25, 0.5]], np.float32)  # the point (0, 0, 0)
        out.append(shade_fragments(np.zeros(1, np.int32), bary, **S)[0, 0])
    np.testing.assert_allclose(out, np.minimum(0.3 / (kc + kl * d + kq * d * d), 1), rtol=1e-6)


def test_blinn_and_phong_use_n_dot_h_and_r_dot_v():
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    a = np.radians(40)
    to_light = np.array([np.sin(a), 0, np.cos(a)])
    bary = np.array([[0.25, 0.25, 0.5]], np.float32)  # p = origin, V = N = +z
    got = {}
    for model in (L.SPEC_PHONG, L.SPEC_BLINN):
        mat = O.material(ka=0, kd=0, ks=1, shininess=10, specular_model=model)
        S = O.scene(tri, [[0, 1, 2]], mat, O.light(L.LIGHT_DIRECTIONAL, direction=-to_light), eye=(0, 0, 5))
        got[model] = shade_fragments(np.zeros(1, np.int32), bary, **S)[0, 0]
    assert got[L.SPEC_PHONG] == pytest.approx(np.cos(a) ** 10, rel=1e-6)  # R.V = cos a
    assert got[L.SPEC_BLINN] == pytest.approx(np.cos(a / 2) ** 10, rel=1e-6)  # N.H = cos a/2


def _quad(normal_tex=-1, kind=0, scale=1.0, pack=None, shading=L.SHADE_NORMALS, **kw):
    """A unit quad in z = 0 with u = x, v = y (uv frame T = +x, B = +y)."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    mat = O.material(
        shading=shading, normal_tex=normal_tex, normal_kind=kind, bump_scale=scale, wrap=L.WRAP_REPEAT, **kw
    )
    return O.scene(
        pos, [[0, 1, 2], [0, 2, 3]], mat, O.light(L.LIGHT_AMBIENT), uvs=pos[:, :2].copy(), pack=pack, eye=(0.5, 0.5, 3)
    )


def _normals_of(rgba):
    return 2.0 * rgba[:, :3].astype(np.float64) - 1.0


def test_flat_normal_map_leaves_normals_unchanged():
    rng = np.random.default_rng(4)
    flat = np.tile([0.5, 0.5, 1.0], (4, 4, 1))
    S = _quad(0, pack=pack_textures([flat], srgb=[False]))
    tilted = rng.normal(size=(4, 3)) * 0.3 + [0, 0, 1]
    S["normals"] = tilted / np.linalg.norm(tilted, axis=1, keepdims=True)
    face = rng.integers(0, 2, 100).astype(np.int32)
    bary = _random_bary(rng, 100)
    with_map = shade_fragments(face, bary, **S)
    S["materials"][0, L.M_NORMAL_TEX] = -1
    np.testing.assert_allclose(with_map, shade_fragments(face, bary, **S), atol=1e-6)


def test_normal_map_tilts_along_the_uv_frame():
    # (1, 0.5, 0.5) decodes to the tangent-space (1, 0, 0): the direction of increasing u, +x
    S = _quad(0, pack=pack_textures([np.tile([1.0, 0.5, 0.5], (2, 2, 1))], srgb=[False]))
    n = _normals_of(shade_fragments(np.array([0, 1], np.int32), np.full((2, 3), 1 / 3, np.float32), **S))
    np.testing.assert_allclose(n, [[1, 0, 0], [1, 0, 0]], atol=1e-6)
    # a mirrored uv mapping (u = 1 - x) turns the tangent frame around
    S["uvs"][:, 0] = 1 - S["uvs"][:, 0]
    n = _normals_of(shade_fragments(np.array([0], np.int32), np.full((1, 3), 1 / 3, np.float32), **S))
    np.testing.assert_allclose(n, [[-1, 0, 0]], atol=1e-6)


def test_height_map_tilts_by_the_height_gradient():
    w = 16
    ramp = np.tile((np.arange(w) + 0.5) / w, (w, 1))  # h = u at texel centres: slope 1 in u
    s = 0.3
    S = _quad(0, kind=1, scale=s, pack=pack_textures([ramp], srgb=[False]))
    bary = np.array([[0.5, 0.3, 0.2]], np.float32)  # an interior point, away from the wrap seam
    n = _normals_of(shade_fragments(np.array([0], np.int32), bary, **S))[0]
    want = np.array([-s, 0, 1]) / np.hypot(s, 1)  # z = s u: normal (-s, 0, 1)
    np.testing.assert_allclose(n, want, atol=1e-6)


def test_maps_leave_faces_without_uvs_alone():
    bumpy = np.random.default_rng(5).random((4, 4, 3))
    for kind in (0, 1):
        S = _quad(0, kind=kind, pack=pack_textures([bumpy], srgb=[False]))
        S["uvs"][:] = 0.0
        n = _normals_of(shade_fragments(np.array([0, 1], np.int32), np.full((2, 3), 1 / 3, np.float32), **S))
        np.testing.assert_allclose(n, [[0, 0, 1], [0, 0, 1]], atol=1e-6)


def test_double_sided_flips_back_faces_only():
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    lamp = O.light(L.LIGHT_DIRECTIONAL, direction=(0, 0, 1))  # lights the -z side
    bary = np.full((1, 3), 1 / 3, np.float32)
    for sided, want in ((0, 0.0), (1, 1.0)):
        mat = O.material(ka=0, kd=1, ks=0, color=(1, 1, 1), double_sided=sided)
        S = O.scene(tri, [[0, 1, 2]], mat, lamp, eye=(0, 0, -5))  # seen from behind
        assert shade_fragments(np.zeros(1, np.int32), bary, **S)[0, 0] == pytest.approx(want)
        S["eye"] = np.array([0.0, 0.0, 5.0])  # seen from the front: never flipped
        assert shade_fragments(np.zeros(1, np.int32), bary, **S)[0, 0] == 0.0


def test_checkerboard_alternates_by_floor_parity():
    rng = np.random.default_rng(6)
    scale = 4.0
    S = _quad(shading=L.SHADE_UNLIT, checker_scale=scale, color=(1, 1, 1), checker_color=(0, 0, 0))
    face = rng.integers(0, 2, 500).astype(np.int32)
    bary = _random_bary(rng, 500)
    got = shade_fragments(face, bary, **S)[:, 0]
    uv = np.einsum("fc,fcj->fj", bary.astype(float), S["uvs"][S["faces"][face]])
    odd = (np.floor(uv[:, 0] * scale) + np.floor(uv[:, 1] * scale)) % 2 == 1
    assert np.array_equal(got, np.where(odd, 0.0, 1.0).astype(np.float32))


def test_depth_model_is_linear_in_metric_depth():
    tri = np.array([[-1, 0, -2], [1, 0, -2], [0, 0, -12]], float)  # depths 2 and 12
    S = O.scene(tri, [[0, 1, 2]], O.material(shading=L.SHADE_DEPTH), [], eye=(0, 0, 0), near=2.0, far=12.0)
    t = np.linspace(0, 1, 11)
    bary = np.column_stack([(1 - t) / 2, (1 - t) / 2, t]).astype(np.float32)
    got = shade_fragments(np.zeros(11, np.int32), bary, **S)
    np.testing.assert_allclose(got[:, 0], 1 - t, atol=1e-6)  # near 1, far 0
    assert np.all(got[:, 0] == got[:, 1]) and np.all(got[:, 3] == 1)


def test_vertex_colours_tint_the_diffuse_but_not_the_specular():
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 2, 0]], float)  # centroid at the origin
    lamp = O.light(L.LIGHT_DIRECTIONAL, direction=(0, 0, -1))
    mat = O.material(ka=0, kd=0.5, ks=0.4, shininess=1, color=(1, 1, 1))
    S = O.scene(tri, [[0, 1, 2]], mat, lamp, colors=np.tile([1.0, 0.0, 0.5], (3, 1)), eye=(0, 0, 5))
    rgb = shade_fragments(np.zeros(1, np.int32), np.full((1, 3), 1 / 3, np.float32), **S)[0]
    # at the centroid N = L = V: diffuse 0.5 C, specular 0.4 in every channel
    np.testing.assert_allclose(rgb[:3], [0.9, 0.4, 0.65], atol=1e-6)


def test_alpha_is_opacity_times_texture_alpha():
    tex = np.zeros((1, 1, 4), np.float32)
    tex[..., 3] = 0.25
    S = _quad(shading=L.SHADE_UNLIT, opacity=0.5, diffuse_tex=0, pack=pack_textures([tex], srgb=[False]))
    got = shade_fragments(np.array([0], np.int32), np.full((1, 3), 1 / 3, np.float32), **S)
    assert got[0, 3] == pytest.approx(0.125)


@settings(max_examples=60, deadline=None)
@given(st.floats(0, 1), st.one_of(st.integers(0, 1024).map(float), st.floats(0, 200)))
def test_power_matches_float_pow(x, e):
    assert power(x, e) == pytest.approx(x**e, rel=1e-12, abs=1e-300)


def test_zero_shininess_gives_a_specular_of_one():
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    lamp = O.light(L.LIGHT_DIRECTIONAL, direction=(0, -0.6, -0.8))  # N.L = 0.8, R.V < 0
    S = O.scene(tri, [[0, 1, 2]], O.material(ka=0, kd=0, ks=0.3, shininess=0), lamp, eye=(0, 3, 1))
    rgb = shade_fragments(np.zeros(1, np.int32), np.full((1, 3), 1 / 3, np.float32), **S)
    assert rgb[0, 0] == pytest.approx(0.3)


def test_world_normals_and_face_tangents_match_the_oracle():
    rng = np.random.default_rng(11)
    S = _random_scene(rng, 20)
    face, bary, _, _ = _fragments(rng, S, 100)
    got = world_normals(face, bary, positions=S["positions"], normals=S["normals"], faces=S["faces"])
    want = np.einsum("fc,fcj->fj", bary.astype(float), S["normals"][S["faces"][face]])
    np.testing.assert_allclose(got, want / np.linalg.norm(want, axis=1, keepdims=True), atol=1e-6)
    t, b = face_tangents(S["positions"], S["uvs"], S["faces"])
    for f, ids in enumerate(S["faces"]):
        ot, ob = O.uv_frame(S["positions"][ids], S["uvs"][ids])
        np.testing.assert_allclose([t[f], b[f]], [ot, ob], rtol=1e-9, atol=1e-9)
    t, b = face_tangents(S["positions"], np.zeros_like(S["uvs"]), S["faces"])
    assert not t.any() and not b.any()


def test_split_lights_sums_ambient_and_normalises_directions():
    sun = O.light(L.LIGHT_DIRECTIONAL)
    sun[L.L_DIRECTION : L.L_DIRECTION + 3] = (0, 0, -3)
    amb, rest = split_lights(
        [O.light(L.LIGHT_AMBIENT, color=(0.1, 0.2, 0.3)), O.light(L.LIGHT_AMBIENT, color=(0.3, 0.2, 0.1)), sun]
    )
    np.testing.assert_allclose(amb, [0.4, 0.4, 0.4])
    np.testing.assert_allclose(rest[0, L.L_DIRECTION : L.L_DIRECTION + 3], [0, 0, -1])


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(face=np.array([5], np.int32)), "face out of range"),
        (dict(bary=np.zeros((1, 2), np.float32)), "bary must have shape"),
        (dict(faces=np.array([[0, 1, 9]])), "faces out of range"),
        (dict(positions=np.full((3, 3), np.nan)), "NaN"),
        (dict(face_material=np.array([3], np.int32)), "face_material out of range"),
        (dict(materials=O.material(shading=9)[None]), "shading model"),
        (dict(materials=O.material(diffuse_tex=2)[None]), "texture id"),
        (dict(materials=O.material(shininess=-1)[None]), "shininess"),
        (dict(lights=O.light(7)[None]), "unknown type"),
        (dict(lights=O.light(L.LIGHT_POINT, kc=0)[None]), "attenuation"),
        (dict(near=5.0, far=1.0), "near < far"),
        (dict(levels=np.array([[0, 4, 4]]), textures=np.array([[0, 1]])), "reaches past"),
        (dict(dbdx=np.zeros((1, 3), np.float32)), "both dbdx and dbdy"),
    ],
)
def test_bad_input_raises_render_error(change, match):
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    S = O.scene(tri, [[0, 1, 2]], O.material(), O.light(L.LIGHT_AMBIENT))
    args = dict(face=np.zeros(1, np.int32), bary=np.full((1, 3), 1 / 3, np.float32), **S)
    args.update(change)
    with pytest.raises(RenderError, match=match):
        shade_fragments(**args)


def test_empty_fragments_give_an_empty_result():
    tri = np.array([[-1, -1, 0], [1, -1, 0], [0, 1, 0]], float)
    S = O.scene(tri, [[0, 1, 2]], O.material(), O.light(L.LIGHT_AMBIENT))
    out = shade_fragments(np.zeros(0, np.int32), np.zeros((0, 3), np.float32), **S)
    assert out.shape == (0, 4) and out.dtype == np.float32


_NO_JIT_SCRIPT = """
import numpy as np
from tests.kernels.test_shade import _random_scene, _fragments
from tests.kernels import oracles_shade as O
from durer.render.shading import shade_fragments
from durer.render.texture import sample_texture
rng = np.random.default_rng(12)
S = _random_scene(rng, n_faces=14)
face, bary, dbdx, dbdy = _fragments(rng, S, 40)
got = shade_fragments(face, bary, dbdx, dbdy, **S)
want = O.shade(face, bary, dbdx, dbdy, corner_colors=O.light_vertices(**S), **S)
np.testing.assert_allclose(got, want, atol=2e-5)
uv = rng.uniform(-1, 2, (20, 2))
for f in range(3):
    sample_texture(S["texels"], S["levels"], S["textures"], 0, uv, filter=f, lod=uv[:, 0])
print("ok")
"""


def test_kernels_run_as_plain_python():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=os.pathsep.join([os.path.join(root, "src"), root]))
    res = subprocess.run(
        [sys.executable, "-c", _NO_JIT_SCRIPT], cwd=root, env=env, capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr[-3000:]
    assert res.stdout.strip().endswith("ok")

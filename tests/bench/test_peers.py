"""The benchmark scenes and the peer renderers, each peer skipped where it is not installed.

Truths: SCENES.md's published numbers (counts, c, d, coverage), PyGLM's camera matrices,
trimesh's OBJ reader and ray caster, slow per-face loops, analytic sphere and plane geometry,
and llvmpipe's own reference images in ../shared/bench/ref/.
"""

from __future__ import annotations

import dataclasses
import math
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bench import peers, scenes

REF_DIR = scenes.REPO_ROOT.parent / "shared" / "bench" / "ref"


def _have_llvmpipe() -> bool:
    try:
        import moderngl

        ctx = moderngl.create_standalone_context(backend="egl")
        ok = "llvmpipe" in ctx.info["GL_RENDERER"]
        ctx.release()
        return ok
    except Exception:
        return False


def _have_embree() -> bool:
    try:
        import embreex.rtcore_scene  # noqa: F401

        return True
    except ImportError:
        return False


needs_llvmpipe = pytest.mark.skipif(not _have_llvmpipe(), reason="llvmpipe (moderngl EGL) absent")
needs_embree = pytest.mark.skipif(not _have_embree(), reason="embreex not installed")
needs_povray = pytest.mark.skipif(shutil.which("povray") is None, reason="povray not installed")
needs_bunny = pytest.mark.skipif(
    not any((d / "stanford-bunny.obj").is_file() for d in scenes.MODEL_DIRS), reason="bunny model absent"
)


@pytest.fixture(scope="module")
def bunny():
    return scenes.bunny()


# --- scenes -----------------------------------------------------------------------------------


@pytest.mark.parametrize("segments, rings", [(3, 2), (12, 7), (64, 33)])
def test_uv_sphere_counts_closed_and_outward(segments, rings):
    import trimesh

    v, f = scenes.uv_sphere_arrays(1.0, segments, rings)
    assert v.shape == (2 + segments * (rings - 1), 3) and f.shape == (2 * segments * (rings - 1), 3)
    assert f.dtype == np.int32
    np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-12)
    mesh = trimesh.Trimesh(v, f, process=False)
    assert mesh.is_watertight and mesh.is_winding_consistent
    assert mesh.volume > 0  # counter-clockwise seen from outside
    centroids = v[f].mean(axis=1)
    face_n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    assert np.all(np.einsum("ij,ij->i", face_n, centroids) > 0)


def test_sphere1m_matches_scenes_md():
    mesh = scenes.sphere1m("bench")
    assert mesh.vertices.shape == (499002, 3) and mesh.faces.shape == (998000, 3)
    lo, hi = mesh.vertices.min(axis=0), mesh.vertices.max(axis=0)
    np.testing.assert_allclose([lo, hi], [[-1, -1, -1], [1, 1, 1]], atol=1e-12)
    assert math.isclose(scenes.frame(mesh.vertices).far, 10 * 2 * math.sqrt(3), rel_tol=1e-12)


def test_vertex_normals_against_a_per_face_loop():
    rng = np.random.default_rng(7)
    v = rng.normal(size=(30, 3))
    f = rng.integers(0, 30, size=(80, 3)).astype(np.int32)
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    expected = np.zeros_like(v)
    for a, b, c in f:  # the obvious loop: each face adds its unnormalised cross product
        n = np.cross(v[b] - v[a], v[c] - v[a])
        expected[a] += n
        expected[b] += n
        expected[c] += n
    lengths = np.linalg.norm(expected, axis=1, keepdims=True)
    expected = np.where(lengths > 0, expected / np.where(lengths > 0, lengths, 1), 0)
    np.testing.assert_allclose(scenes.vertex_normals(v, f), expected, atol=1e-12)


def test_read_obj_polygons_and_negative_indices(tmp_path):
    path = tmp_path / "quad.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1 4/1\nf -4 -2 -1\n")
    v, f = scenes.read_obj(path)
    assert v.shape == (4, 3)
    np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3], [0, 2, 3]])
    path.write_text("v 0 0 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match="out of range"):
        scenes.read_obj(path)


@needs_bunny
def test_bunny_against_trimesh_and_scenes_md(bunny):
    import trimesh

    ref = trimesh.load(bunny.path, process=False, maintain_order=True)
    v, f = scenes.read_obj(bunny.path)
    np.testing.assert_array_equal(v, ref.vertices)
    np.testing.assert_array_equal(f, ref.faces)
    np.testing.assert_allclose(bunny.vertices, ref.vertices, atol=1e-12)
    lo, hi = bunny.vertices.min(axis=0), bunny.vertices.max(axis=0)
    np.testing.assert_allclose((lo + hi) / 2, [-0.016841, 0.110154, -0.001537], atol=1e-6)
    cam = scenes.frame(bunny.vertices)
    d = np.linalg.norm(hi - lo)
    assert abs(d - 0.250247) < 1e-6
    np.testing.assert_allclose(cam.eye, (lo + hi) / 2 + d * np.array([0, 0.2, 1.5]), atol=1e-15)
    assert (cam.near, cam.far, cam.fov_y_deg) == (0.01 * d, 10 * d, 40.0)


def test_camera_matrices_against_pyglm():
    try:
        from pyglm import glm
    except ImportError:
        import glm
    eye, target, up = (0.3, 1.2, 2.5), (-0.1, 0.2, -0.4), (0.0, 1.0, 0.0)
    ours = scenes.look_at(eye, target, up)
    theirs = np.array(glm.lookAt(glm.dvec3(*eye), glm.dvec3(*target), glm.dvec3(*up)))
    np.testing.assert_allclose(ours, theirs, atol=1e-12)
    ours = scenes.perspective(40.0, 16 / 9, 0.01, 10.0)
    theirs = np.array(glm.perspective(math.radians(40.0), 16 / 9, 0.01, 10.0))  # float32
    np.testing.assert_allclose(ours, theirs, rtol=1e-6, atol=1e-7)


@settings(max_examples=25, deadline=None)
@given(st.floats(10, 120), st.integers(2, 40), st.integers(2, 40), st.tuples(*[st.floats(-3, 3)] * 3))
def test_primary_rays_pass_through_pixel_centres(fov, width, height, eye):
    cam = scenes.BenchCamera(
        np.array(eye) + [0, 0, 5.0], np.zeros(3), np.array([0, 1.0, 0]), fov, width, height, 0.1, 100.0
    )
    origins, dirs = scenes.primary_rays(cam)
    np.testing.assert_allclose(np.linalg.norm(dirs, axis=1), 1.0, atol=1e-12)
    p = origins + 2.0 * dirs  # a point on each ray, projected back to the image
    clip = np.c_[p, np.ones(len(p))] @ (cam.clip_from_view() @ cam.view_from_world()).T
    ndc = clip[:, :2] / clip[:, 3:]
    col = (ndc[:, 0] + 1) / 2 * width - 0.5
    row = (1 - ndc[:, 1]) / 2 * height - 0.5  # row 0 at the top
    jj, ii = np.divmod(np.arange(width * height), width)
    np.testing.assert_allclose(col, ii, atol=1e-7)
    np.testing.assert_allclose(row, jj, atol=1e-7)


def test_checker_colour_parity():
    c = scenes.checker_color(np.array([0.5, 1.5, -0.5, -0.5, 2.25]), np.array([0.5, 0.5, 0.5, -0.5, -3.5]))
    even, odd = scenes.WHITTED.checker_even, scenes.WHITTED.checker_odd
    np.testing.assert_array_equal(c, [even, odd, odd, even, even])


# --- Mesa llvmpipe ----------------------------------------------------------------------------


def _plane_oracle(cam, z, material=scenes.MATERIAL):
    """SCENES.md's shading of the plane z = ``z`` (normal +Z) at every pixel centre, uint8."""
    origins, dirs = scenes.primary_rays(cam)
    p = origins + ((z - origins[:, 2]) / dirs[:, 2])[:, None] * dirs
    n, to_light = np.array([0.0, 0.0, 1.0]), scenes.TO_LIGHT
    v = cam.eye - p
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    r = 2 * (n @ to_light) * n - to_light
    n_dot_l = n @ to_light
    spec = np.maximum(v @ r, 0.0) ** 32 if n_dot_l > 0 else 0.0
    rgb = material.ka * 0.8 + material.kd * max(n_dot_l, 0.0) * 0.8 + material.ks * spec
    rgb = np.clip(rgb, 0, 1)[:, None] * np.ones(3)
    return np.rint(rgb * 255).reshape(cam.height, cam.width, 3).astype(np.uint8)


@needs_llvmpipe
def test_llvmpipe_shades_a_plane_like_the_formula():
    # a large square at z = -1 seen head-on; the highlight sweeps across the image
    v = np.array([[-5, -5, -1], [5, -5, -1], [5, 5, -1], [-5, 5, -1]], float)
    f = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    n = np.tile([0.0, 0.0, 1.0], (4, 1))
    cam = scenes.BenchCamera(
        np.array([0.2, -0.1, 1.0]), np.array([0.2, -0.1, -1.0]), np.array([0, 1.0, 0]), 60.0, 64, 36, 0.1, 10.0
    )
    image, times = peers.render_llvmpipe(
        v, f, n, cam.eye, cam.target, cam.up, cam.fov_y_deg, cam.width, cam.height, cam.near, cam.far, frames=2
    )
    assert image.shape == (36, 64, 3) and image.dtype == np.uint8 and len(times) == 2
    expected = _plane_oracle(cam, -1.0)
    assert np.abs(image.astype(int) - expected).max() <= 1  # float32 shader arithmetic
    assert expected.max() - expected.min() > 20  # the test sees the specular term vary


@needs_llvmpipe
def test_llvmpipe_rows_start_at_the_top():
    # a triangle only in the upper half of the view
    v = np.array([[-1, 0.2, -2], [1, 0.2, -2], [0, 1, -2]], float)
    n = np.tile([0.0, 0.0, 1.0], (3, 1))
    image, _ = peers.render_llvmpipe(
        v, np.array([[0, 1, 2]]), n, (0, 0, 0), (0, 0, -1), (0, 1, 0), 90.0, 32, 32, 0.1, 10.0
    )
    covered = image.sum(axis=2) > 0
    assert covered[:16].sum() > 30 and covered[16:].sum() == 0


@needs_llvmpipe
@needs_bunny
def test_llvmpipe_bunny_matches_reference_and_culling_changes_nothing(bunny):
    from PIL import Image

    cam = scenes.frame(bunny.vertices)
    images = {}
    for cull in (True, False):
        r = peers.LlvmpipeRenderer(bunny.vertices, bunny.faces, bunny.normals, cam, cull=cull)
        images[cull] = r.frame().copy()
        r.release()
    np.testing.assert_array_equal(images[True], images[False])
    assert abs((images[True].sum(axis=2) > 0).mean() - 0.123) < 0.001  # SCENES.md: 12.3 %
    ref_path = REF_DIR / "bunny_llvmpipe.png"
    if ref_path.is_file():
        ref = np.asarray(Image.open(ref_path).convert("RGB"))
        assert np.any(images[True] != ref, axis=2).sum() <= 50


# --- Embree -----------------------------------------------------------------------------------


@needs_embree
def test_embree_distances_against_trimesh():
    import trimesh
    from trimesh.ray.ray_triangle import RayMeshIntersector

    v, f = scenes.uv_sphere_arrays(1.0, 24, 12)
    rng = np.random.default_rng(3)
    origins = rng.normal(size=(400, 3)) * 0.3 + [0, 0, 4.0]
    target = rng.uniform(-1.3, 1.3, size=(400, 3)) * [1, 1, 0]
    dirs = target - origins
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    res = peers.embree_cast(v, f, origins, dirs, builds=1)
    locations, ray_ids, _ = RayMeshIntersector(trimesh.Trimesh(v, f, process=False)).intersects_location(
        origins, dirs, multiple_hits=True
    )
    expected = np.full(len(origins), np.inf)
    np.minimum.at(expected, ray_ids, np.linalg.norm(locations - origins[ray_ids], axis=1))
    assert np.isfinite(expected).sum() > 100 and np.isinf(expected).sum() > 50
    np.testing.assert_array_equal(np.isfinite(res.t), np.isfinite(expected))
    hit = np.isfinite(expected)
    np.testing.assert_allclose(res.t[hit], expected[hit], atol=2e-5)  # float32 in Embree


@needs_embree
def test_embree_shadow_rays_and_timings():
    # a floor square at y = 0 under a unit sphere at y = 2; the light straight above
    sv, sf = scenes.uv_sphere_arrays(1.0, 48, 24)
    sv = sv + [0, 2.0, 0]
    fv = np.array([[-4, 0, -4], [4, 0, -4], [4, 0, 4], [-4, 0, 4]], float)
    v = np.vstack([sv, fv])
    f = np.vstack([sf, np.array([[0, 2, 1], [0, 3, 2]]) + len(sv)]).astype(np.int32)
    xs = np.linspace(-2.5, 2.5, 41)
    xs[np.abs(np.hypot(xs, 0.25) - 1) < 0.05] += 0.07  # keep away from the sphere's rim
    origins = np.c_[xs, np.full_like(xs, -1.0), np.full_like(xs, 0.25)]  # under the floor
    dirs = np.tile([0.0, 1.0, 0.0], (len(xs), 1))
    res = peers.embree_cast(v, f, origins, dirs, to_light=(0, 1.0, 0), repeats=2, threads=2, builds=1)
    np.testing.assert_allclose(res.t, 1.0, atol=1e-6)  # every ray stops at the floor
    # a floor point is in shadow exactly when it lies under the sphere
    assert res.n_shadow == len(xs)
    np.testing.assert_array_equal(res.occluded, np.hypot(xs, 0.25) < 1)
    assert len(res.primary_s) == 2 and len(res.shadow_s) == 2
    assert res.mrays_primary > 0 and res.mrays_primary_shadow > 0 and res.build_s > 0


# --- POV-Ray ----------------------------------------------------------------------------------


def test_whitted_pov_camera_and_handedness():
    text = peers.whitted_pov()
    angle = math.degrees(2 * math.atan(math.tan(math.radians(22.5)) * 1280 / 720))
    assert f"angle {angle:.9g}" in text
    assert "location <0, 2.5, -7>" in text and "<0, 0.5, 2>, 0.5" in text  # z negated
    assert "max_trace_level 5" in text and "adc_bailout 0.00392156863" in text


@needs_povray
def test_povray_renders_whitted_as_the_scene_says(tmp_path):
    from PIL import Image

    cam = dataclasses.replace(scenes.WHITTED.camera, width=320, height=180)
    scene = dataclasses.replace(scenes.WHITTED, camera=cam)
    out = peers.render_povray(tmp_path / "w.png", threads=1, scene=scene)
    assert out["trace_s"] > 0 and out["total_s"] >= out["trace_s"]
    image = np.asarray(Image.open(tmp_path / "w.png").convert("RGB")).astype(float) / 255
    clip_from_world = cam.clip_from_view() @ cam.view_from_world()

    def pixel(p):
        q = clip_from_world @ np.r_[p, 1.0]
        x, y = (q[0] / q[3] + 1) / 2 * cam.width, (1 - q[1] / q[3]) / 2 * cam.height
        return image[int(y), int(x)]

    for p in [(2.5, 0, 2.5), (3.5, 0, 2.5), (-2.5, 0, 2.5), (-3.5, 0, 2.5)]:  # lit floor
        c = scenes.checker_color(np.array(p[0]), np.array(p[2]))[0]
        lam = sum(
            light.intensity * max(0.0, (np.array(light.position) - p)[1] / np.linalg.norm(np.array(light.position) - p))
            for light in scene.lights
        )  # the floor's normal is +Y
        expected = scene.plane_material.ka * c + scene.plane_material.kd * c * lam
        np.testing.assert_allclose(pixel(np.array(p, float)), expected, atol=2.5 / 255)
    red = pixel(np.array([0.0, 0.5, -1.6]))  # the front of the red sphere
    assert red[0] > 0.3 and red[1] < 0.2 * red[0]


# --- what the harness does without its peers ---------------------------------------------------


def test_missing_peers_say_not_installed(monkeypatch, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "moderngl", None)  # import moderngl -> ImportError
    cam = scenes.BenchCamera(np.array([0, 0, 1.0]), np.zeros(3), np.array([0, 1.0, 0]), 40.0, 8, 8, 0.1, 10.0)
    with pytest.raises(peers.PeerUnavailable, match="not installed: moderngl"):
        peers.LlvmpipeRenderer(np.zeros((3, 3)), np.array([[0, 1, 2]]), np.zeros((3, 3)), cam)
    monkeypatch.setitem(sys.modules, "embreex", None)
    with pytest.raises(peers.PeerUnavailable, match="not installed: embreex"):
        peers.embree_cast(np.eye(3), np.array([[0, 1, 2]]), np.zeros((1, 3)), np.ones((1, 3)))
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(peers.PeerUnavailable, match="not installed: povray"):
        peers.render_povray(tmp_path / "x.png")
    assert peers.time_povray(runs=1, out_dir=tmp_path)["error"].startswith("not installed")


def test_compare_images_counts_pixels_and_psnr():
    from bench.raster import compare_images

    rng = np.random.default_rng(11)
    a = rng.integers(0, 256, size=(20, 30, 3), dtype=np.uint8)
    assert compare_images(a, a) == {"differing": 0, "max_diff": 0, "psnr_db": float("inf")}
    b = a.copy()
    b[3, 4, 1] = (int(a[3, 4, 1]) + 7) % 256
    b[5, 6] = 255 - a[5, 6]
    c = compare_images(a, b)
    d = np.abs(a.astype(float) - b)
    assert c["differing"] == 2 and c["max_diff"] == d.max()
    assert math.isclose(c["psnr_db"], 20 * math.log10(255) - 10 * math.log10((d**2).mean()))
    assert "error" in compare_images(a, a[:10])

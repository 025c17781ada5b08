"""The ray tracer's image quality: shadow rays from smooth-shaded meshes (the shadow terminator,
self-intersection) and texture filtering by ray footprint, against analytic values and the
rasterizer."""

import math
from pathlib import Path

import numpy as np
import pytest

from durer.geometry.mesh import TriangleMesh
from durer.geometry.primitives import icosphere, plane_grid
from durer.render.raster import RasterSettings, render_raster
from durer.render.rays import primary_rays
from durer.render.raytrace import render_raytrace
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight, PointLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance

DATA = Path(__file__).resolve().parents[1] / "data"
MATTE = {"color": (1.0, 1.0, 1.0), "ka": 0.1, "kd": 0.8, "ks": 0.0}


def dark_speckles(color, drop=0.05):
    """Pixels darker than each of their 8 neighbours by more than ``drop`` (mean of RGB)."""
    y = np.asarray(color, float).mean(axis=2)
    h, w = y.shape
    core = y[1:-1, 1:-1]
    around = [y[1 + i : h - 1 + i, 1 + j : w - 1 + j] for i in (-1, 0, 1) for j in (-1, 0, 1) if i or j]
    return int(np.all([a - core > drop for a in around], axis=0).sum())


# --- the shadow terminator ----------------------------------------------------------------------


@pytest.mark.parametrize("subdivisions", [1, 2])
def test_the_lit_side_of_a_smooth_low_poly_sphere_is_lambert_of_its_interpolated_normal(subdivisions):
    """Where the interpolated normal faces the light (N.L > 0.05), the shadow ray must not find
    the flat faces in the way: the pixel is ka + kd N.L, as the rasterizer (no shadows) draws it.
    Started from the hit on the flat face, the rays met the neighbouring faces or went through
    the sphere, darkening jagged triangles along the terminator (by up to 0.16 here)."""
    sphere = Instance(icosphere(1.0, subdivisions), Material(**MATTE))
    to_light = np.array([0.9, 0.25, 0.35])
    to_light /= np.linalg.norm(to_light)  # the terminator runs across the visible half
    scene = RenderScene.from_instances([sphere], [DirectionalLight(direction=-to_light), AmbientLight()])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=35)
    w = h = 96
    fb = render_raytrace(scene, cam, width=w, height=h)
    n = fb.normal.astype(float)
    n_dot_l = n @ to_light
    _, view = primary_rays(cam, w, h)
    # on the silhouette an interpolated normal may face away from the eye: lit by the face's
    facing = np.einsum("ij,ij->i", n.reshape(-1, 3), view).reshape(h, w) < 0
    lit = fb.mask & facing & (n_dot_l > 0.05)
    expected = 0.1 + 0.8 * n_dot_l
    assert lit.sum() > 0.5 * fb.mask.sum()
    np.testing.assert_allclose(fb.color[lit][:, 0], expected[lit], atol=1e-5)
    raster = render_raster(scene, cam, RasterSettings(w, h, shading="phong"))
    both = lit & raster.mask
    assert np.abs(fb.color[both] - raster.color[both]).max() < 1e-3
    shadowed = fb.mask & (n_dot_l < -0.05)  # the far side still gets only the ambient light
    assert shadowed.sum() > 0.1 * fb.mask.sum()
    np.testing.assert_allclose(fb.color[shadowed][:, 0], 0.1, atol=1e-6)


def test_the_terminator_point_still_receives_the_shadows_of_other_objects():
    """The raised shadow-ray origin lies within a hair of the face (a few hundredths of an
    edge): a small ball just above the top of a smooth sphere still shades it."""
    receiver = Instance(icosphere(1.0, 2), Material(**MATTE))
    occluder = ShapeInstance("sphere", Material(**MATTE), _translate(0, 1.5, 0) @ np.diag([0.15, 0.15, 0.15, 1]))
    scene = RenderScene.from_instances([receiver, occluder], [PointLight(position=(0, 6, 0)), AmbientLight()])
    cam = Camera.look_at((0, 3, 3), (0, 1, 0), fov_y_deg=30)
    fb = render_raytrace(scene, cam, width=41, height=41)  # pixel (20, 20) sees the top
    assert fb.object_id[20, 20] == 0
    np.testing.assert_allclose(fb.color[20, 20], 0.1, atol=1e-6)  # only the ambient light
    unshadowed = render_raytrace(scene, cam, width=41, height=41, shadows=False)
    assert unshadowed.color[20, 20, 0] > 0.8


def _translate(x, y, z):
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


@pytest.mark.parametrize("light", [(-1.0, -0.3, -0.4), (-0.3, -1.0, -0.2)])
def test_a_scanned_mesh_has_few_shadow_specks(light):
    """Shadow specks: the patches of one to three pixels that the shadow rays darken (the
    image against the same one without shadows), on a dense, noisy scan lit from the side.
    Shadow rays that met the faces around their own, which the interpolated normal smooths
    over, left about 30 of them here, three times as many as the pits of the scan that do
    shade a pixel or two; real shadows (the head's on the back) are large."""
    ndimage = pytest.importorskip("scipy.ndimage")
    path = DATA / "stanford-bunny.obj"
    if not path.exists():
        pytest.skip(f"{path} is not there")
    import durer

    scene = RenderScene.from_instances(
        [Instance(durer.load(path), Material(**MATTE))], [DirectionalLight(direction=light), AmbientLight()]
    )
    lo, hi = scene.bounds
    size = float(np.linalg.norm(hi - lo))
    cam = Camera.look_at(
        0.5 * (lo + hi) + size * np.array([0, 0.2, 1.5]), 0.5 * (lo + hi), fov_y_deg=40, near=0.01 * size, far=10 * size
    )
    w, h = 400, 300
    fb = render_raytrace(scene, cam, width=w, height=h)
    lit = render_raytrace(scene, cam, width=w, height=h, shadows=False)
    shadow = lit.color[..., 0] - fb.color[..., 0] > 0.05
    labels, _ = ndimage.label(shadow, structure=np.ones((3, 3)))
    sizes = np.bincount(labels.ravel())[1:]
    assert shadow.sum() > 1000  # the scene has shadows
    assert (sizes <= 3).sum() <= 20
    assert dark_speckles(fb.color) <= 4  # pixels darker than all their neighbours: a few pits


# --- self-intersection ---------------------------------------------------------------------------


@pytest.mark.parametrize("far", [0.0, 1e6])
def test_a_small_scene_far_from_the_origin_keeps_its_contact_shadow(far):
    """New rays start off a surface by an amount scaled to the hit point's magnitude, not to
    the scene's extent: a ball 1 mm across, 1e6 from the origin, still shades the floor it
    nearly touches (an offset of 1e-8 of the distance, 1 cm, started shadow rays above it)."""
    s = 1e-3
    place = np.diag([s, s, s, 1.0])
    place[:3, 3] = (far, 0.0, 0.0)
    ball = place @ np.diag([0.5, 0.5, 0.5, 1.0])
    ball[:3, 3] += place[:3, :3] @ np.array([0.0, 1.0, 0.0])
    floor = ShapeInstance("plane", Material(**MATTE), place)
    scene = RenderScene.from_instances(
        [floor, ShapeInstance("sphere", Material(color=(1, 0, 0)), ball)],
        [PointLight(position=(far, 5 * s, 0)), AmbientLight()],
    )
    cam = Camera.look_at((far, 2 * s, 4 * s), (far, 0, 0), fov_y_deg=40, near=0.1 * s, far=100 * s)
    fb = render_raytrace(scene, cam, width=33, height=33)  # pixel (16, 16) sees the origin
    np.testing.assert_allclose(fb.color[16, 16], [0.1, 0.1, 0.1], atol=1e-6)  # ka C Ia
    assert fb.color[28, 24, 0] > 0.5  # the lit floor beside the shadow: no acne


# --- texture filtering ---------------------------------------------------------------------------


def checker(n=256, squares=32):
    i = np.arange(n) * squares // n
    board = (i[:, None] + i[None, :]) % 2 == 0
    return np.repeat(np.where(board, 255, 0).astype(np.uint8)[:, :, None], 3, axis=2)


def grazing_plane(kind, filter="trilinear"):
    """A checkered plane 40 x 40 seen at a grazing angle, its texture repeated 10 times."""
    mat = Material(color=(1, 1, 1), shading="unlit", texture=checker(32, 4), filter=filter)
    if kind == "mesh":
        grid = plane_grid(40.0, 40.0, 1, 1)
        floor = Instance(TriangleMesh(grid.vertices, grid.faces, normals=grid.normals, uvs=grid.uvs * 10.0), mat)
    else:  # the analytic plane: uv = (x, -z) / 4, a texture repeat every 4 units
        floor = ShapeInstance("plane", mat, np.diag([4.0, 1.0, 4.0, 1.0]), extent=5.0)
    cam = Camera.look_at((0, 1.0, 19.5), (0, 0, 0), fov_y_deg=30, near=0.1, far=100)
    return RenderScene.from_instances([floor]), cam


@pytest.mark.parametrize("kind", ["mesh", "shape"])
def test_a_texture_seen_at_a_grazing_angle_is_filtered_like_the_rasterizers(kind):
    """Far away a texel pattern is finer than the pixels: read at level 0 it aliases into
    noise; read at the footprint's level of detail it fades to its mean grey, as the
    rasterizer's trilinear mipmaps do. Near, where texels are larger than pixels, level 0 is
    read as before (the bilinear image)."""
    scene, cam = grazing_plane(kind)
    w, h = 160, 120
    rt = render_raytrace(scene, cam, width=w, height=h)
    ra = render_raster(scene, cam, RasterSettings(w, h))
    level0 = render_raytrace(grazing_plane(kind, filter="bilinear")[0], cam, width=w, height=h)
    rows = np.flatnonzero(rt.mask.mean(axis=1) > 0.99)
    far_rows = rows[:8]  # the eight rows nearest the horizon that the plane fills
    near_rows = rows[-20:]

    def spread(fb, r):
        return float(fb.color[r][:, 20:-20, 0].var())

    assert spread(level0, far_rows) > 20 * spread(ra, far_rows)  # aliasing, unfiltered
    assert spread(ra, far_rows) / 3 <= spread(rt, far_rows) <= 3 * spread(ra, far_rows) + 1e-6
    np.testing.assert_allclose(rt.color[far_rows].mean(), ra.color[far_rows].mean(), atol=0.03)
    np.testing.assert_allclose(rt.color[near_rows], level0.color[near_rows], atol=1e-6)
    both = rt.mask & ra.mask
    assert np.abs(rt.color[both] - ra.color[both]).mean() < 0.01


def test_a_mirror_filters_what_it_reflects_by_the_length_of_the_path():
    """Seen in a flat mirror, a texture is as far as the path through the mirror: its level of
    detail there is that of the texture seen straight at that distance."""
    tex = Material(color=(1, 1, 1), shading="unlit", texture=checker(256, 64))
    wall = TriangleMesh(
        np.array([[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]], float),
        np.array([[0, 1, 2], [0, 2, 3]]),
        uvs=np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float),
    )
    mirror = Material(color=(1, 1, 1), ka=0, kd=0, ks=0, kr=1.0)
    quad = TriangleMesh(
        np.array([[-20, -20, 0], [20, -20, 0], [20, 20, 0], [-20, 20, 0]], float), np.array([[0, 1, 2], [0, 2, 3]])
    )
    # the camera at z = 10 looks down -z at a mirror at z = 0; the wall behind it, at z = 30,
    # faces the mirror: its image lies 40 away, as far as the wall seen straight from z = -10
    seen = RenderScene.from_instances([Instance(quad, mirror), Instance(wall, tex, _turn_y(30.0))])
    cam = Camera.look_at((0, 0, 10), (0, 0, 0), fov_y_deg=20, near=0.1, far=100)
    direct = RenderScene.from_instances([Instance(wall, tex)])
    cam_direct = Camera.look_at((0, 0, 40), (0, 0, 0), fov_y_deg=20, near=0.1, far=100)
    w = h = 48
    a = render_raytrace(seen, cam, width=w, height=h).color[12:36, 12:36, 0]
    b = render_raytrace(direct, cam_direct, width=w, height=h).color[12:36, 12:36, 0]
    assert b.var() < 0.05  # filtered: far from the 0.25 of the two colours
    assert a.var() == pytest.approx(b.var(), rel=0.3, abs=2e-3)
    assert a.mean() == pytest.approx(b.mean(), abs=0.02)


def _turn_y(z):
    """world_from_object: turned 180 degrees about y (facing -z), at depth z."""
    m = np.diag([-1.0, 1.0, -1.0, 1.0])
    m[2, 3] = z
    return m


def test_grazing_footprint_gives_the_coarsest_level_not_a_division_by_zero():
    from durer.kernels.texture import footprint_duv

    duv = footprint_duv((0.01, 0, 0, 0, 0.01, 0, 1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0, 0), (0, 0, 1.0))
    assert all(math.isfinite(x) for x in duv)
    straight = footprint_duv((0.01, 0, 0, 0, 0, 0.01, 0.0, -1.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0, 0), (0, 0, 1.0))
    assert straight == pytest.approx((0.01, 0.0, 0.0, 0.01))  # head-on: the offsets themselves

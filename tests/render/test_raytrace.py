"""The ray tracer, scene to framebuffer, against analytic optics, the rasterizer and a slow
textbook tracer."""

import math
from pathlib import Path

import numpy as np
import pytest

from durer.errors import RenderError, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.primitives import icosphere
from durer.render.rays import primary_rays
from durer.render.raytrace import render_raytrace
from durer.render.settings import RaytraceSettings
from durer.scene.camera import Camera, frame_bounds
from durer.scene.light import AmbientLight, DirectionalLight, PointLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance
from tests.kernels import oracles_rt as orc

BUNNY = Path(__file__).resolve().parents[1] / "data" / "stanford-bunny.obj"


def place(t=(0, 0, 0), s=1.0, rot=None):
    m = np.eye(4)
    m[:3, :3] = (np.eye(3) if rot is None else rot) @ np.diag(np.broadcast_to(s, 3).astype(float))
    m[:3, 3] = t
    return m


def rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def unlit(color, **kw):
    return Material(color=color, shading="unlit", ka=0, kd=0, ks=0, **kw)


GLASS = {"color": (1, 1, 1), "ka": 0.0, "kd": 0.0, "ks": 0.0, "kt": 1.0}


def project(camera, w, h, p):
    """Window coordinates (x, y) of world point p."""
    c = camera.clip_from_world(w / h) @ np.append(p, 1.0)
    ndc = c[:3] / c[3]
    return (ndc[0] + 1) * w / 2, (1 - ndc[1]) * h / 2


# --- against the rasterizer -------------------------------------------------------------------------


def test_without_recursion_the_tracer_draws_the_rasterizers_phong_image():
    raster = pytest.importorskip("durer.render.raster")
    if not BUNNY.exists():
        pytest.skip(f"{BUNNY} is not there")
    import durer

    mesh = durer.load(BUNNY)
    scene = RenderScene.from_instances(
        [Instance(mesh, Material(color=(0.8, 0.8, 0.8), ka=0.1, kd=0.7, ks=0.2, shininess=32))],
        [DirectionalLight(direction=(-1, -1, -1)), AmbientLight()],
    )
    camera = frame_bounds(scene.bounds)
    w, h = 320, 180
    ref = raster.render_raster(scene, camera, raster.RasterSettings(w, h))
    fb = render_raytrace(scene, camera, width=w, height=h, shadows=False, max_depth=1)
    mse = np.mean((fb.color.astype(float) - np.clip(ref.color, 0, 1)) ** 2)
    psnr = 10 * math.log10(1.0 / mse)
    assert psnr >= 40.0, psnr
    assert (fb.mask != ref.mask).mean() < 0.002  # coverage differs on a few silhouette pixels only
    both = fb.mask & ref.mask
    close = np.abs(fb.depth[both] - ref.depth[both]) <= 1e-4 * ref.depth[both]
    assert close.mean() > 0.995  # the same surface at the same depth (but a few creases)


@pytest.mark.parametrize(
    "camera",
    [
        Camera.look_at((0.5, 1.0, 4.0), (0, 0, 0), fov_y_deg=40, near=0.5, far=20),
        Camera.look_at(
            (0.5, 1.0, 4.0), (0, 0, 0), kind="frustum", left=-0.15, right=0.1, bottom=-0.08, top=0.1, near=0.5, far=20
        ),
        Camera.look_at(
            (0.5, 1.0, 4.0),
            (0, 0, 0),
            kind="orthographic",
            left=-1.5,
            right=1.2,
            bottom=-1.0,
            top=1.3,
            near=0.5,
            far=20,
        ),
    ],
)
def test_every_camera_kind_sees_what_the_rasterizer_sees(camera):
    raster = pytest.importorskip("durer.render.raster")
    scene = RenderScene.from_instances([Instance(icosphere(1.0, 3), unlit((1, 1, 1)))])
    w, h = 48, 40
    ref = raster.render_raster(scene, camera, raster.RasterSettings(w, h))
    fb = render_raytrace(scene, camera, width=w, height=h)
    assert (fb.mask != ref.mask).sum() <= 6  # exact ties on the silhouette only


# --- optics -------------------------------------------------------------------------------------------


def checker_at(x, y, c0, c1):
    """Colour of a unit checkerboard in (u, v) = (x, y): c0 on the even squares."""
    odd = (np.floor(x) + np.floor(y)) % 2 == 1
    return np.where(odd[..., None], c1, c0)


def test_a_glass_slab_shifts_a_ray_by_the_analytic_offset_and_keeps_its_direction():
    theta, thick, n_glass = math.radians(40.0), 1.0, 1.5
    c0, c1 = np.array([1.0, 0.2, 0.2]), np.array([0.1, 0.1, 0.9])
    slab = ShapeInstance("box", Material(**GLASS, ior=n_glass), place(s=(50, 50, thick / 2)))
    target = ShapeInstance(
        "plane", unlit(tuple(c0), checker_color=tuple(c1), checker_scale=1.0), place((0, 0, -3), rot=rot_x(90))
    )  # faces +z, uv = (x, y)
    scene = RenderScene.from_instances([slab, target])
    d = np.array([0.0, -math.sin(theta), -math.cos(theta)])
    cam = Camera.look_at(-10 * d, (0, 0, 0), kind="orthographic", left=-1, right=1, bottom=-1, top=1, near=0.1, far=100)
    n = 64
    fb = render_raytrace(scene, cam, width=n, height=n)
    o, dirs = primary_rays(cam, n, n)
    t = (-3 - o[:, 2]) / dirs[:, 2]
    straight = o + t[:, None] * dirs
    shift = thick * (math.tan(theta) - math.tan(math.asin(math.sin(theta) / n_glass)))
    x, y = straight[:, 0], straight[:, 1] + shift  # the exit ray runs parallel, displaced
    px = 2.0 / n  # a pixel, in plane units (the ray footprint is about this wide)
    clear = (np.abs(x - np.round(x)) > 2 * px) & (np.abs(y - np.round(y)) > 2 * px)
    got = fb.color.reshape(-1, 3)
    expected = checker_at(x, y, c0, c1)
    assert clear.sum() > 0.5 * n * n
    np.testing.assert_allclose(got[clear], expected[clear], atol=1e-5)
    unshifted = checker_at(straight[:, 0], straight[:, 1], c0, c1)
    assert np.mean(np.abs(unshifted[clear] - got[clear]).max(axis=1) > 0.1) > 0.2  # not trivial


def prism(n_glass):
    """A right-angle glass prism with flat faces: front z = 0, left x = 0, hypotenuse x - z = 1,
    ends y = -1 and y = 1."""
    v = np.array([[0, -1, 0], [1, -1, 0], [0, -1, -1], [0, 1, 0], [1, 1, 0], [0, 1, -1]], float)
    quads = [(0, 1, 4, 3), (0, 3, 5, 2), (1, 2, 5, 4)]
    tris = [(0, 2, 1), (3, 4, 5)] + [t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]
    centre = v.mean(axis=0)
    corners, normals = [], []
    for a, b, c in tris:  # counter-clockwise seen from outside, one normal per face
        n = np.cross(v[b] - v[a], v[c] - v[a])
        if n @ (v[a] - centre) < 0:
            b, c, n = c, b, -n
        corners += [v[a], v[b], v[c]]
        normals += [n / np.linalg.norm(n)] * 3
    faces = np.arange(len(corners)).reshape(-1, 3)
    mesh = TriangleMesh(np.array(corners), faces, normals=np.array(normals))
    return Instance(mesh, Material(**GLASS, ior=n_glass))


@pytest.mark.parametrize(
    "n_glass, expected",
    [
        (math.sqrt(2) * 1.001, (1.0, 0.0, 0.0)),  # critical angle just under 45 degrees: reflected
        (math.sqrt(2) * 0.999, (0.0, 1.0, 0.0)),  # just over: refracted out of the hypotenuse
        (1.3, (0.0, 1.0, 0.0)),
    ],
)
def test_at_the_critical_angle_refraction_turns_into_total_internal_reflection(n_glass, expected):
    # the rays meet the hypotenuse at 45 degrees; totally reflected they leave through the left
    # face towards the red wall at x = -10, refracted they reach the green wall at z = -5
    to_x = np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])  # turns the plane's +y normal to +x
    red = ShapeInstance("plane", unlit((1, 0, 0)), place((-10, 0, 0), rot=to_x))
    green = ShapeInstance("plane", unlit((0, 1, 0)), place((0, 0, -5), rot=rot_x(90)))
    scene = RenderScene.from_instances([prism(n_glass), red, green])
    cam = Camera.look_at(
        (0.5, 0, 5), (0.5, 0, 0), kind="orthographic", left=-0.3, right=0.3, bottom=-0.3, top=0.3, near=0.1, far=100
    )
    fb = render_raytrace(scene, cam, width=9, height=9)
    np.testing.assert_allclose(fb.color.reshape(-1, 3), np.tile(expected, (81, 1)), atol=1e-6)


def test_a_mirror_facing_the_camera_shows_what_is_behind_the_camera():
    mirror = ShapeInstance(
        "plane", Material(color=(1, 1, 1), ka=0, kd=0, ks=0, kr=1.0), place((0, 0, -5), rot=rot_x(90))
    )
    ball = ShapeInstance("sphere", unlit((1, 0, 0)), place((0.5, 0.3, 4.0), 0.5))
    scene = RenderScene.from_instances([mirror, ball])
    cam = Camera.look_at((0, 0, 0), (0, 0, -1), fov_y_deg=60, near=0.1, far=100)
    w, h = 61, 41
    fb = render_raytrace(scene, cam, width=w, height=h)
    x, y = project(cam, w, h, np.array([0.5, 0.3, -14.0]))  # the ball mirrored in z = -5
    np.testing.assert_allclose(fb.color[int(y), int(x)], [1, 0, 0], atol=1e-6)
    assert fb.color[:, :, 0].sum() < 0.1 * w * h  # and it is small
    assert fb.object_id[int(y), int(x)] == 0  # the mirror is what the camera ray hits
    flat = render_raytrace(scene, cam, width=w, height=h, max_depth=1)
    assert flat.color.max() == 0.0  # no recursion: the mirror has no colour of its own


def shadow_scene(ball):
    floor = ShapeInstance("plane", Material(color=(1, 1, 1), ka=0.1, kd=0.8, ks=0.0))
    return RenderScene.from_instances(
        [floor, ShapeInstance("sphere", ball, place((0, 1, 0), 0.5))], [PointLight(position=(0, 5, 0)), AmbientLight()]
    )


SHADOW_CAM = Camera.look_at((0, 2, 4), (0, 0, 0), fov_y_deg=40, near=0.1, far=100)


def test_a_point_exactly_in_shadow_gets_only_the_ambient_light():
    scene = shadow_scene(Material(color=(1, 0, 0)))
    fb = render_raytrace(scene, SHADOW_CAM, width=33, height=33)  # pixel (16, 16) sees the origin
    np.testing.assert_allclose(fb.color[16, 16], [0.1, 0.1, 0.1], atol=1e-6)  # ka C Ia
    o, d = primary_rays(SHADOW_CAM, 33, 33)
    k = 28 * 33 + 24  # a pixel on the lit floor: its point, and N.L there, exactly
    p = o[k] - o[k, 1] / d[k, 1] * d[k]
    n_dot_l = (5.0 - p[1]) / np.linalg.norm(np.array([0, 5, 0]) - p)
    assert np.hypot(p[0], p[2]) > 0.8  # outside the ball's shadow
    assert fb.color.reshape(-1, 3)[k, 0] == pytest.approx(0.1 + 0.8 * n_dot_l, abs=1e-6)
    unshadowed = render_raytrace(scene, SHADOW_CAM, width=33, height=33, shadows=False)
    np.testing.assert_allclose(unshadowed.color[16, 16], [0.9, 0.9, 0.9], atol=1e-6)  # 0.1 + 0.8


def test_transparent_shadows_let_the_occluders_transmission_through():
    ball = Material(color=(1, 1, 1), ka=0, kd=0, ks=0, kt=0.5, ior=1.0)
    scene = shadow_scene(ball)
    hard = render_raytrace(scene, SHADOW_CAM, width=33, height=33)
    soft = render_raytrace(scene, SHADOW_CAM, width=33, height=33, transparent_shadows=True)
    np.testing.assert_allclose(hard.color[16, 16], 0.1, atol=1e-6)
    # the shadow ray crosses the ball's surface twice: kt^2 of the light gets through
    np.testing.assert_allclose(soft.color[16, 16], 0.1 + 0.25 * 0.8, atol=1e-6)


def test_a_translucent_sheet_lying_on_the_floor_shows_the_floor_through_it():
    """The ray seen through a surface goes on from where it hit: started eps past the surface,
    it missed a surface just behind (a glass object's base standing on the floor) and showed
    the background there instead, in a speckle of the pixels where the sheet won the tie."""
    rng = np.random.default_rng(3)
    corners = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], float)
    sheet = TriangleMesh(corners, np.array([[0, 2, 1], [0, 3, 2]]))
    for floor_kind in ("shape", "mesh"):
        floor_mat = unlit((1, 1, 1))
        floor = (
            ShapeInstance("plane", floor_mat)
            if floor_kind == "shape"
            else Instance(TriangleMesh(4 * corners, np.array([[0, 2, 1], [0, 3, 2]])), floor_mat)
        )
        scene = RenderScene.from_instances([floor, Instance(sheet, unlit((1, 0, 0), opacity=0.5))])
        x, z = rng.uniform(-0.2, 0.2, 2)
        cam = Camera.look_at((x, 3.0, z), (x, 0, z), (0, 0, -1), fov_y_deg=20, near=0.1, far=10)
        fb = render_raytrace(scene, cam, width=40, height=40)
        c = fb.color.reshape(-1, 3)
        # each pixel is the floor, or the sheet over the floor: (1, 1, 1) or (1, 0.5, 0.5);
        # never the sheet over the black background (0.5, 0, 0)
        np.testing.assert_allclose(c[:, 0], 1.0, atol=1e-6)
        assert np.all(np.isclose(c[:, 1], 1.0, atol=1e-6) | np.isclose(c[:, 1], 0.5, atol=1e-6))


# --- against the textbook tracer -------------------------------------------------------------------


def whitted_spec():
    """WHITTED-like: a checkered floor, a mirror ball, a glass ball, a red ball, two lights."""
    floor = orc.Mat((0.2, 0.2, 0.2), 0.1, 0.8, 0.0, checker=(0.9, 0.9, 0.9))
    spheres = [
        ((-1.2, 1, 0), 1.0, orc.Mat((1, 1, 1), 0.1, 0.1, 0.5, 64, kr=0.8)),
        ((1.2, 1, 0.5), 1.0, orc.Mat((1, 1, 1), 0.1, 0.05, 0.5, 128, kt=0.9, ior=1.5)),
        ((0, 0.5, -2), 0.5, orc.Mat((0.9, 0.1, 0.1), 0.1, 0.8, 0.3, 16)),
    ]
    lights = [((5, 8, 5), (0.7, 0.7, 0.7)), ((-5, 6, 3), (0.7, 0.7, 0.7))]
    return floor, spheres, lights


def as_durer(m):
    extra = {"checker_color": m.checker, "checker_scale": 1.0} if m.checker else {}
    return Material(
        color=m.color, ka=m.ka, kd=m.kd, ks=m.ks, shininess=m.shininess, kr=m.kr, kt=m.kt, ior=m.ior, **extra
    )


@pytest.mark.parametrize("options", [{}, {"fresnel": True}, {"transparent_shadows": True}, {"max_depth": 2}])
def test_the_tracer_agrees_with_the_textbook_recursion(options):
    floor, spheres, lights = whitted_spec()
    inst = [ShapeInstance("plane", as_durer(floor), extent=1e5)]  # the textbook's is infinite
    inst += [ShapeInstance("sphere", as_durer(m), place(c, r)) for c, r, m in spheres]
    scene = RenderScene.from_instances(inst, [PointLight(position=p, color=c) for p, c in lights] + [AmbientLight()])
    eye, target, fov, w, h = (0, 2.5, 7), (0, 1, 0), 45.0, 40, 24
    cam = Camera.look_at(eye, target, fov_y_deg=fov, near=1e-3, far=1e4)
    fb = render_raytrace(scene, cam, width=w, height=h, **options)
    world = orc.World(
        [orc.Plane(0.0, floor)] + [orc.Sphere(c, r, m) for c, r, m in spheres], lights, eps=1e-8 * 7.0, **options
    )
    ref = orc.render(world, eye, target, fov, w, h)
    diff = np.abs(fb.color - ref).max(axis=2)
    assert np.mean(diff < 1e-5) >= 0.995  # the same rays: equal but for a grazing hit or so
    assert np.mean(diff) < 1e-4  # (depth 3 instead of 5 already gives 6e-4)


# --- anti-aliasing ----------------------------------------------------------------------------------


def edge_scene():
    ball = ShapeInstance("sphere", unlit((1, 1, 1)), place((0, 0, 0), 1.0))
    return RenderScene.from_instances([ball]), Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40)


def test_the_same_seed_gives_the_same_image_on_one_and_two_threads():
    scene, cam = edge_scene()
    opts = {"width": 40, "height": 30, "samples": 3, "sampling": "jittered", "seed": 12}
    one = render_raytrace(scene, cam, threads=1, **opts)
    two = render_raytrace(scene, cam, threads=2, **opts)
    np.testing.assert_array_equal(one.color, two.color)
    ada = [render_raytrace(scene, cam, threads=t, adaptive=True, **opts) for t in (1, 2)]
    np.testing.assert_array_equal(ada[0].color, ada[1].color)
    other = render_raytrace(scene, cam, threads=2, **{**opts, "seed": 13})
    assert np.abs(other.color - one.color).max() > 0.05  # the jitter follows the seed


def test_adaptive_antialiasing_supersamples_exactly_the_pixels_that_differ_from_a_neighbour():
    scene, cam = edge_scene()
    w, h = 48, 36
    base = render_raytrace(scene, cam, width=w, height=h)
    ada = render_raytrace(scene, cam, width=w, height=h, adaptive=True, adaptive_n=4)
    c = base.color.astype(float)
    flag = np.zeros((h, w), bool)
    flag[:, 1:] |= np.abs(c[:, 1:] - c[:, :-1]).sum(axis=2) > 0.3
    flag[1:] |= np.abs(c[1:] - c[:-1]).sum(axis=2) > 0.3
    assert ada.stats["supersampled_pixels"] == flag.sum() > 0
    assert base.stats["supersampled_pixels"] == 0
    np.testing.assert_array_equal(ada.color[~flag], base.color[~flag])
    fine = render_raytrace(scene, cam, width=w, height=h, samples=16)  # the reference coverage
    err = lambda fb: np.abs(fb.color[flag] - fine.color[flag]).mean()
    assert err(ada) < 0.4 * err(base)
    np.testing.assert_allclose(ada.alpha[flag], fine.alpha[flag], atol=0.35)
    assert ada.stats["camera_rays"] == w * h + 16 * flag.sum()
    none = render_raytrace(scene, cam, width=w, height=h, adaptive=True, adaptive_threshold=3.1)
    assert none.stats["supersampled_pixels"] == 0


def test_a_regular_grid_of_samples_gives_fractional_coverage_on_edges():
    scene, cam = edge_scene()
    fb = render_raytrace(scene, cam, width=40, height=30, samples=4)
    partial = (fb.alpha > 0) & (fb.alpha < 1)
    assert partial.sum() > 20
    levels = np.unique(np.round(fb.alpha * 16))
    assert set(levels.tolist()) <= set(range(17))  # multiples of 1/16
    assert fb.stats["camera_rays"] == 40 * 30 * 16


# --- buffers, stats, odd scenes --------------------------------------------------------------------


def test_depth_normal_object_and_background():
    wall = ShapeInstance("plane", unlit((0.5, 0.5, 0.5)), place((0, 0, -3), rot=rot_x(90)))
    ball = ShapeInstance("sphere", unlit((1, 0, 0)), place((0, 0, 0), 0.5))
    scene = RenderScene.from_instances([wall, ball])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40, near=0.1, far=7.1)
    fb = render_raytrace(scene, cam, width=41, height=41, background=(0, 0, 0.25))
    assert fb.object_id[20, 20] == 1 and fb.depth[20, 20] == pytest.approx(3.5, abs=1e-6)
    np.testing.assert_allclose(fb.normal[20, 20], [0, 0, 1], atol=1e-6)
    assert fb.object_id[2, 2] == 0 and fb.depth[2, 2] == pytest.approx(7.0, abs=1e-5)
    # the wall is 7 units away along the view axis: beyond a far plane at 6.9, as in a rasterizer
    far = render_raytrace(
        scene,
        Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40, near=0.1, far=6.9),
        width=41,
        height=41,
        background=(0, 0, 0.25),
    )
    assert far.object_id[2, 2] == -1 and np.isinf(far.depth[2, 2]) and far.alpha[2, 2] == 0
    np.testing.assert_allclose(far.color[2, 2], [0, 0, 0.25])


def test_depth_normals_and_ids_are_traced_only_when_read():
    scene, cam = edge_scene()
    fb = render_raytrace(scene, cam, width=21, height=21)
    assert fb.stats["camera_rays"] == 441  # the colour pass alone
    assert fb.object_id[10, 10] == 0 and fb.object_id[0, 0] == -1
    assert fb.depth[10, 10] == pytest.approx(3.0, abs=1e-6)  # the ball's front, 4 - 1 away
    np.testing.assert_allclose(fb.normal[10, 10], [0, 0, 1], atol=1e-6)
    assert np.array_equal(fb.mask, fb.object_id >= 0)


def test_the_cutoff_stops_rays_of_negligible_weight():
    _, cam = edge_scene()
    dim = RenderScene.from_instances(
        [ShapeInstance("sphere", Material(kr=0.003), place((0, 0, 0), 1.0))], [AmbientLight()]
    )
    assert render_raytrace(dim, cam, width=16, height=16).stats["secondary_rays"] == 0
    bright = RenderScene.from_instances(
        [ShapeInstance("sphere", Material(kr=0.01), place((0, 0, 0), 1.0))], [AmbientLight()]
    )
    assert render_raytrace(bright, cam, width=16, height=16).stats["secondary_rays"] > 0


def test_a_camera_inside_a_closed_mesh_sees_its_inside():
    room = Instance(icosphere(5.0, 2), Material(color=(1, 1, 1), ka=0.2, kd=0.8, ks=0))
    scene = RenderScene.from_instances([room], [PointLight(position=(0, 0, 0)), AmbientLight()])
    cam = Camera.look_at((0, 0, 0), (0, 0, -1), fov_y_deg=60)
    fb = render_raytrace(scene, cam, width=24, height=16, cull="none")
    assert fb.mask.all() and np.isfinite(fb.depth).all()
    assert fb.color.min() > 0.5  # lit from inside: shading normals face the ray
    culled = render_raytrace(scene, cam, width=24, height=16)  # its inside is all back faces
    assert not culled.mask.any() and (culled.object_id == -1).all()


def test_degenerate_triangles_and_an_empty_scene_render():
    v = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [-1, -1, -2], [1, -1, -2], [0, 1, -2]], float)
    mesh = TriangleMesh(v, [[0, 1, 2], [3, 4, 5]])
    scene = RenderScene.from_instances([Instance(mesh, unlit((1, 1, 1)))])
    cam = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=60)
    fb = render_raytrace(scene, cam, width=16, height=16)
    assert fb.mask[8, 8] and fb.color[8, 8].tolist() == [1, 1, 1]
    empty = RenderScene.from_instances([])  # nothing at all: the same error as the rasterizer's
    with pytest.raises(RenderError, match="nothing to render: the scene has no faces, lines or points"):
        render_raytrace(empty, cam, width=8, height=8, background=(0.2, 0.3, 0.4))


@pytest.mark.parametrize(
    "bad, match",
    [
        ({"max_depth": 65}, "max_depth must be at most 64"),
        ({"max_depth": 0}, "max_depth"),
        ({"samples": 0}, "samples"),
        ({"sampling": "random"}, "sampling"),
        ({"cutoff": -0.1}, "cutoff"),
        ({"cutoff": 1.0}, "cutoff"),
        ({"seed": -1}, "seed"),
        ({"background": (1, 2)}, "background"),
        ({"width": 0}, "width"),
        ({"width": 100000}, "too large"),
        ({"threads": 0}, "threads"),
        ({"bogus": 1}, "unknown"),
    ],
)
def test_bad_settings_are_refused(bad, match):
    scene, cam = edge_scene()
    with pytest.raises(RenderError, match=match):
        render_raytrace(scene, cam, **{"width": 8, "height": 8, **bad})


def test_bad_inputs_are_refused():
    scene, cam = edge_scene()
    with pytest.raises(RenderError, match="RenderScene"):
        render_raytrace("scene", cam)
    with pytest.raises(RenderError, match="Camera"):
        render_raytrace(scene, "camera")
    with pytest.raises(SceneError, match="ior"):
        Material(ior=0.0)
    glass = RenderScene.from_instances([ShapeInstance("sphere", Material(kt=0.5, ior=1.5))])
    from durer.kernels import layout as L
    from durer.render.tables import scene_tables

    scene_tables(glass).materials[:, L.M_IOR] = 0.0  # a table built by other means
    with pytest.raises(RenderError, match="ior must be > 0"):
        render_raytrace(glass, cam, width=8, height=8)
    assert RaytraceSettings().max_depth == 5 and RaytraceSettings().cutoff == pytest.approx(1 / 255)


# --- the rasterizer's options --------------------------------------------------------------------


def test_the_rasterizers_options_are_ray_tracing_settings_with_its_defaults_and_checks():
    from dataclasses import fields

    from durer.render.settings import RasterSettings

    shared = ("transparent_background", "shading", "cull", "wireframe", "line_color")
    rt, ra = RaytraceSettings(), RasterSettings()
    names = {f.name for f in fields(RaytraceSettings)}
    for name in shared:
        assert name in names
        assert getattr(rt.raster_view(), name) == getattr(ra, name)
    for bad in ({"cull": "sideways"}, {"shading": "toon"}, {"wireframe": "dotted"}, {"line_color": (1, 2)}):
        ((name, _value),) = bad.items()
        with pytest.raises(RenderError, match=name) as raster_error:
            RasterSettings(**bad)
        with pytest.raises(RenderError, match=name) as tracer_error:
            RaytraceSettings(**bad)
        assert str(raster_error.value) == str(tracer_error.value)
    with pytest.raises(RenderError, match="the ray tracer has no ssaa"):
        rt.replace(ssaa=2)


def test_the_rasterizer_refuses_adaptive_anti_aliasing_naming_itself():
    from durer.render.raster import render_raster
    from durer.render.settings import RasterSettings

    scene, cam = edge_scene()
    for options in ({"adaptive": True}, {"adaptive_n": 4}):
        with pytest.raises(RenderError, match="the rasterizer has no adaptive anti-aliasing"):
            render_raster(scene, cam, width=8, height=8, **options)
    with pytest.raises(RenderError, match="the rasterizer has no setting named bogus"):
        RasterSettings().replace(bogus=1)
    assert render_raytrace(scene, cam, width=8, height=8, adaptive=True).mask.any()


def test_a_transparent_background_gives_rgba_with_alpha_zero_where_rays_miss():
    from durer.render.raster import RasterSettings, render_raster

    scene, cam = edge_scene()
    fb = render_raytrace(scene, cam, width=24, height=18, transparent_background=True, background=(0.2, 0.3, 0.4))
    img = fb.to_uint8()
    assert img.shape == (18, 24, 4)
    np.testing.assert_array_equal(img[..., 3] == 0, ~fb.mask)
    assert (img[..., 3][fb.mask] == 255).all()
    ref = render_raster(scene, cam, RasterSettings(24, 18, transparent_background=True, background=(0.2, 0.3, 0.4)))
    assert (ref.to_uint8()[..., 3] != img[..., 3]).sum() <= 4  # silhouette ties
    assert render_raytrace(scene, cam, width=8, height=8).to_uint8().shape == (8, 8, 3)


@pytest.mark.parametrize("shading", ["unlit", "normals", "depth", "flat"])
def test_a_shading_override_applies_to_every_material_as_in_the_rasterizer(shading):
    from durer.render.raster import RasterSettings, render_raster

    ball = Instance(icosphere(1.0, 3), Material(color=(0.9, 0.5, 0.2), ka=0.1, kd=0.8, ks=0.3))
    scene = RenderScene.from_instances([ball], [DirectionalLight(direction=(-1, -1, -1)), AmbientLight()])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40, near=2.0, far=6.0)
    w = h = 48
    fb = render_raytrace(scene, cam, width=w, height=h, shading=shading)
    ref = render_raster(scene, cam, RasterSettings(w, h, shading=shading))
    lit = render_raytrace(scene, cam, width=w, height=h)
    m = fb.mask & ref.mask
    if shading == "unlit":
        np.testing.assert_allclose(fb.color[m], np.tile([0.9, 0.5, 0.2], (m.sum(), 1)), atol=1e-6)
    elif shading == "normals":
        np.testing.assert_allclose(fb.color[m], 0.5 * (fb.normal[m] + 1), atol=1e-6)
    elif shading == "depth":
        np.testing.assert_allclose(fb.color[m][:, 0], (6.0 - fb.depth[m]) / 4.0, atol=1e-5)
    else:  # flat: one normal per face, lit at the hit rather than at the face's centroid
        assert np.abs(fb.color[m] - ref.color[m]).mean() < 0.02
    if shading != "flat":
        np.testing.assert_allclose(fb.color[m], ref.color[m], atol=2e-3)
    assert np.abs(lit.color[m] - fb.color[m]).max() > 0.05  # the override changed the image


def open_sheet(double_sided=False):
    """One quad facing +z, seen from behind (its back) and from the front by two cameras."""
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float)
    sheet = TriangleMesh(v, np.array([[0, 1, 2], [0, 2, 3]]))
    return RenderScene.from_instances([Instance(sheet, unlit((1, 1, 1), double_sided=double_sided))])


@pytest.mark.parametrize(
    "cull, front_seen, back_seen", [("back", True, False), ("front", False, True), ("none", True, True)]
)
def test_culling_of_camera_rays_matches_the_rasterizer(cull, front_seen, back_seen):
    from durer.render.raster import RasterSettings, render_raster

    front = Camera.look_at((0, 0, 3), (0, 0, 0), fov_y_deg=30)
    back = Camera.look_at((0, 0, -3), (0, 0, 0), fov_y_deg=30)
    for cam, seen in ((front, front_seen), (back, back_seen)):
        for sided in (False, True):
            scene = open_sheet(sided)
            fb = render_raytrace(scene, cam, width=16, height=16, cull=cull)
            ref = render_raster(scene, cam, RasterSettings(16, 16, cull=cull))
            assert fb.mask[8, 8] == (seen or sided)  # double-sided faces are never culled
            assert (fb.object_id[8, 8] == 0) == (seen or sided)
            np.testing.assert_array_equal(fb.mask, ref.mask)
    mirror = ShapeInstance(
        "plane", Material(color=(1, 1, 1), ka=0, kd=0, ks=0, kr=1.0), place((0, 0, -5), rot=rot_x(90))
    )
    ball = ShapeInstance("sphere", unlit((1, 0, 0)), place((0, 0, 4.0), 0.5))
    cam = Camera.look_at((0, 0, 0), (0, 0, -1), fov_y_deg=30)  # the ball is behind the camera
    seen = render_raytrace(RenderScene.from_instances([mirror, ball]), cam, width=15, height=15, cull=cull)
    if front_seen:  # reflected rays are never culled: the mirror shows the ball's back
        np.testing.assert_allclose(seen.color[7, 7], [1, 0, 0])


@pytest.mark.parametrize("mode", ["over", "visible", "only", "hidden-line"])
def test_wireframe_edges_are_the_rasterizers_drawn_over_the_traced_image(mode):
    from durer.render.raster import RasterSettings, render_raster

    ball = Instance(icosphere(1.0, 1), Material(color=(0.8, 0.8, 0.8)))
    scene = RenderScene.from_instances([ball], [DirectionalLight(direction=(-1, -1, -1))])
    cam = Camera.look_at((0, 0, 4), (0, 0, 0), fov_y_deg=40)
    w = h = 64
    opts = {"wireframe": mode, "line_color": (1, 0, 1)}
    fb = render_raytrace(scene, cam, width=w, height=h, **opts)
    ref = render_raster(scene, cam, RasterSettings(w, h, **opts))
    line = lambda img: np.all(np.isclose(img, [1, 0, 1], atol=1e-6), axis=2)
    ours, theirs = line(fb.color), line(ref.color)
    assert theirs.sum() > 100
    assert (ours != theirs).sum() <= (0 if mode in ("over", "only") else 0.03 * theirs.sum())
    plain = render_raytrace(scene, cam, width=w, height=h)
    if mode in ("only", "hidden-line"):  # on the background: no surface shaded
        np.testing.assert_array_equal(fb.color[~ours], 0.0)
        np.testing.assert_array_equal(fb.alpha, ours.astype(np.float32))
    else:
        np.testing.assert_array_equal(fb.color[~ours], plain.color[~ours])
    if mode in ("visible", "hidden-line"):  # the edges of the far side are hidden
        assert (
            ours.sum()
            < 0.75
            * line(render_raytrace(scene, cam, width=w, height=h, wireframe="over", line_color=(1, 0, 1)).color).sum()
        )
    np.testing.assert_array_equal(fb.object_id, plain.object_id)  # the buffers stay the surfaces'

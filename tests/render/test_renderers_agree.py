"""One scene, one meaning: the rasterizer and the ray tracer draw the same surfaces at the same
pixels, with the same coverage, depth, normal and object id."""

from pathlib import Path

import numpy as np
import pytest

from durer.geometry.mesh import TriangleMesh
from durer.render.raster import RasterSettings, render_raster
from durer.render.raytrace import render_raytrace
from durer.scene.camera import Camera, frame_bounds
from durer.scene.light import AmbientLight, DirectionalLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene, ShapeInstance
from durer.scene.showcase import showcase

DATA = Path(__file__).resolve().parents[1] / "data"


def quad(x0, x1, y0, y1, z):
    """A rectangle in the plane z, facing +z."""
    v = np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], float)
    return TriangleMesh(v, np.array([[0, 1, 2], [0, 2, 3]]))


def both(scene, camera, w, h, **options):
    return (
        render_raster(scene, camera, RasterSettings(w, h, **options)),
        render_raytrace(scene, camera, width=w, height=h, **options),
    )


def test_a_transparent_surface_writes_colour_and_alpha_but_never_the_buffers():
    """The rule, in both renderers: depth, normal and object id are the first opaque surface's
    (a transparent one in front never writes them); alpha is the coverage by opacity."""
    wall = Instance(quad(-2, 0, -2, 2, -1.0), Material(color=(1, 0, 0), shading="unlit"), name="wall")
    sheet = Instance(quad(-1, 1, -1, 1, 0.0), Material(color=(0, 0, 1), shading="unlit", opacity=0.4), name="sheet")
    scene = RenderScene.from_instances([wall, sheet])
    cam = Camera.look_at(
        (0, 0, 5), (0, 0, 0), kind="orthographic", left=-2, right=2, bottom=-2, top=2, near=0.5, far=20
    )
    w = h = 40
    x = (np.arange(w) + 0.5) / w * 4 - 2  # pixel centres in world x (and y, downwards)
    y = -x
    on_wall = np.broadcast_to(x[None, :] < 0, (h, w))
    on_sheet = (np.abs(x)[None, :] < 1) & (np.abs(y)[:, None] < 1)
    expected_id = np.where(on_wall, 0, -1)
    expected_alpha = np.where(on_wall, 1.0, np.where(on_sheet, 0.4, 0.0))
    expected_depth = np.where(on_wall, 6.0, np.inf)
    for fb in both(scene, cam, w, h, background=(0, 1, 0)):
        np.testing.assert_array_equal(fb.object_id, expected_id)
        np.testing.assert_allclose(fb.alpha, expected_alpha, atol=1e-6)
        np.testing.assert_allclose(fb.depth, expected_depth, rtol=1e-5)
        over_wall = on_sheet & on_wall
        np.testing.assert_allclose(fb.color[over_wall], [[0.6, 0, 0.4]] * over_wall.sum(), atol=1e-5)
        over_nothing = on_sheet & ~on_wall
        np.testing.assert_allclose(fb.color[over_nothing], [[0, 0.6, 0.4]] * over_nothing.sum(), atol=1e-5)
        np.testing.assert_array_equal(fb.normal[~on_wall], 0.0)


@pytest.mark.parametrize("extent, edge_seen", [(6.0, True), (100.0, False)])
def test_a_plane_seen_towards_the_horizon_covers_the_same_pixels(extent, edge_seen):
    """The rasterizer draws a plane as the square of its extent, so the ray tracer meets it
    only there: the far edge of a small square, the far plane's clip of a large one."""
    floor = ShapeInstance("plane", Material(color=(0.8, 0.8, 0.8)), extent=extent)
    scene = RenderScene.from_instances([floor], [DirectionalLight(direction=(0, -1, -0.3))])
    cam = Camera.look_at((0, 1.5, 8), (0, 1.0, -10), fov_y_deg=50, near=0.1, far=60)
    w, h = 120, 90
    ra, rt = both(scene, cam, w, h)
    assert 0.1 < ra.mask.mean() < 0.9
    assert (ra.mask != rt.mask).sum() <= w // 10  # a few ties on the edges
    assert rt.mask[h - 1].all()  # the floor fills the bottom row
    assert (~ra.mask.any(axis=1)).sum() > 5  # rows above the square's far edge or the far plane
    unbounded = ShapeInstance("plane", Material(color=(0.8, 0.8, 0.8)), extent=1e6)
    beyond = render_raytrace(RenderScene.from_instances([unbounded]), cam, width=w, height=h)
    if edge_seen:  # without the extent the horizon would differ
        assert beyond.mask.sum() > rt.mask.sum() + w
    else:  # the far plane ends the view first
        np.testing.assert_array_equal(beyond.mask, rt.mask)


def assert_buffers_agree(ra, rt, edge_share=0.004, depth_rtol=1e-4):
    """Coverage, object ids, depth and normals of two framebuffers, but for a few pixels on
    silhouettes (a pixel centre on an edge goes either way)."""
    n = ra.mask.size
    assert (ra.mask != rt.mask).sum() <= edge_share * n
    assert (ra.object_id != rt.object_id).sum() <= edge_share * n
    same = ra.mask & rt.mask & (ra.object_id == rt.object_id)
    close = np.abs(ra.depth[same] - rt.depth[same]) <= depth_rtol * ra.depth[same]
    assert (~close).sum() <= edge_share * n
    dots = np.einsum("ij,ij->i", ra.normal[same].astype(float), rt.normal[same].astype(float))
    assert (dots < 0.99).sum() <= edge_share * n
    np.testing.assert_allclose(rt.alpha[same], ra.alpha[same], atol=1e-6)


@pytest.mark.parametrize("name", ["suzanne.obj", "cow.obj", "teapot.obj", "spot.obj", "fandisk.obj"])
def test_the_buffers_agree_on_real_meshes(name):
    path = DATA / name
    if not path.exists():
        pytest.skip(f"{path} is not there")
    import durer

    mesh = durer.load(path)
    scene = RenderScene.from_instances([Instance(mesh)], [DirectionalLight(direction=(-1, -1, -1)), AmbientLight()])
    cam = frame_bounds(scene.bounds)
    ra, rt = both(scene, cam, 160, 120)
    assert ra.mask.mean() > 0.05
    assert_buffers_agree(ra, rt)


def test_the_buffers_agree_on_the_showcase():
    scene, cam = showcase()
    ra, rt = both(scene, cam, 200, 150)
    opacity = np.array([m.opacity for m in scene.materials])[scene.face_material]
    glass = set(np.unique(scene.face_object[opacity < 1]).tolist())  # never writes the ids
    assert glass  # the translucent cylinder
    seen = set(range(len(scene.object_names))) - glass | {-1}
    assert set(np.unique(ra.object_id)) == set(np.unique(rt.object_id)) == seen
    # analytic shapes are exact in the ray tracer: a 96 x 48 sphere is within 5e-4 of its radius
    assert_buffers_agree(ra, rt, depth_rtol=1e-3)


def test_the_buffers_agree_with_culling_off_and_on_front_faces():
    """An open box (no lid) seen from above: inner faces are back faces."""
    import durer.geometry.primitives as prim

    box = prim.box(1.0)
    keep = np.flatnonzero(box.vertices[box.faces].mean(axis=1)[:, 1] < 0.49)  # drop the lid
    mesh = TriangleMesh(box.vertices, box.faces[keep], normals=box.normals)
    scene = RenderScene.from_instances(
        [Instance(mesh, Material(color=(0.8, 0.7, 0.6)))],
        [DirectionalLight(direction=(-0.3, -1, -0.5)), AmbientLight()],
    )
    cam = Camera.look_at((0.6, 2.0, 1.4), (0, 0, 0), fov_y_deg=40)
    for cull in ("back", "front", "none"):
        ra, rt = both(scene, cam, 80, 60, cull=cull)
        assert ra.mask.mean() > 0.05
        assert_buffers_agree(ra, rt, edge_share=0.01)

"""Deferred shading from the visibility buffer against the two-step path it replaces.

The truth here is the pipeline's own reference composition: ``resolve`` (tested against its
oracle in test_raster) followed by ``shade_fragments`` (tested against the lighting oracle in
test_shade). Fusing them, and vectorizing the Phong batch, must not move a colour.
"""

import numpy as np
import pytest

from durer.errors import RenderError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.primitives import icosphere, plane_grid
from durer.kernels._jit import threads
from durer.kernels.deferred import ipow_fixed
from durer.kernels.scalar import power
from durer.render import pipeline, shading
from durer.render.raster import _shade_inputs, render_raster
from durer.render.tables import scene_tables
from durer.scene.camera import Camera
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import Material
from durer.scene.render_scene import Instance, RenderScene

CAMERA = Camera.look_at((0.4, 1.2, 3.0), (0, 0, 0), fov_y_deg=50, near=0.05, far=20)
W, H = 96, 72
LIGHTS = [
    AmbientLight(intensity=0.2),
    DirectionalLight(direction=(-1, -1, -1), intensity=0.6),
    PointLight(position=(1.5, 1.0, 1.0), intensity=0.8, attenuation=(1.0, 0.2, 0.1)),
    SpotLight(position=(-0.5, 2.0, 0.5), direction=(0.2, -1, -0.2), cutoff_deg=35, exponent=5, intensity=0.9),
]


def _scene(second: Material) -> RenderScene:
    ball = icosphere(0.8, 3)
    rng = np.random.default_rng(3)
    ball = TriangleMesh(ball.vertices, ball.faces, colors=rng.uniform(0.3, 1.0, (ball.n_vertices, 3)))
    floor = plane_grid(4.0, 4.0, 6, 6)
    floor = TriangleMesh(floor.vertices - [0, 0.8, 0], floor.faces, uvs=floor.uvs)
    first = Material(color=(0.9, 0.5, 0.3), ks=0.6, shininess=12, emissive=(0.02, 0.0, 0.05))
    return RenderScene.from_instances([Instance(ball, first), Instance(floor, second)], lights=LIGHTS)


def _both_ways(scene, camera=CAMERA, pieces=False):
    """(fused pixels, fused rgba, resolve + shade_fragments pixels, rgba); pieces: assert that
    some pixels are covered by pieces of clipped faces."""
    tables = scene_tables(scene, None)
    inputs = _shade_inputs(scene, camera, tables)
    m = camera.clip_from_world(W / H)
    vis = pipeline.rasterize_visibility(scene.positions, scene.faces, m, W, H, cull="none")
    assert not pieces or (vis.ids >= len(vis.binned.faces)).sum() > 100
    frags = pipeline.resolve(vis, derivatives=tables.derivatives)
    ref = shading.shade_fragments(frags.face, frags.bary, frags.dbdx, frags.dbdy, **inputs)
    pixel, rgba = shading.shade_visibility(vis, **inputs)
    return pixel, rgba, frags.pixel, ref


@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_the_vectorized_phong_batch_matches_fragment_by_fragment_shading(specular):
    floor = Material(color=(0.4, 0.7, 0.4), ks=0.3, shininess=40, specular=specular)
    scene = _scene(floor)
    assert shading.vectorizable(scene_tables(scene, None).materials, scene_tables(scene, None).lights)
    pixel, rgba, ref_pixel, ref = _both_ways(scene)
    assert len(pixel) > 2000
    np.testing.assert_array_equal(pixel, ref_pixel)
    np.testing.assert_allclose(rgba, ref, atol=2e-6)
    assert np.ptp(rgba[:, :3]) > 0.5  # a lit image, not a constant


def test_pieces_of_faces_clipped_by_the_near_plane_are_shaded_as_in_the_two_step_path():
    scene = _scene(Material(color=(0.4, 0.7, 0.4), ks=0.3, shininess=40))
    low = Camera.look_at((0.3, -0.7, 0.5), (0.0, -0.8, -2.0), fov_y_deg=70, near=0.05, far=20)
    pixel, rgba, ref_pixel, ref = _both_ways(scene, low, pieces=True)  # the floor runs under the eye
    np.testing.assert_array_equal(pixel, ref_pixel)
    np.testing.assert_allclose(rgba, ref, atol=2e-6)


def test_materials_the_batch_cannot_take_are_refused_and_rendered_the_two_step_way():
    checker = Material(color=(0.9, 0.9, 0.9), checker_scale=4.0, checker_color=(0.1, 0.1, 0.1))
    scene = _scene(checker)
    tables = scene_tables(scene, None)
    assert not shading.vectorizable(tables.materials, tables.lights)
    with pytest.raises(RenderError, match="plain Phong"):
        _both_ways(scene)
    fb = render_raster(scene, CAMERA, width=W, height=H, cull="none")
    floor = fb.to_uint8()[fb.object_id == 1]
    assert (floor.max(axis=1) > 200).any() and (floor.max(axis=1) < 60).any()  # both squares
    ref = _scene(Material(color=(0.9, 0.9, 0.9)))
    assert not np.array_equal(render_raster(ref, CAMERA, width=W, height=H, cull="none").to_uint8(), fb.to_uint8())


@pytest.mark.parametrize("x", [0.0, 0.37, 0.999, 1.0])
def test_fixed_step_powers_are_the_repeated_squaring_ones(x):
    for n in list(range(0, 70)) + [127, 128, 500, 1023, 1024]:
        assert ipow_fixed(x, n) == power(x, float(n))  # the same products in the same order
        assert ipow_fixed(x, n) == pytest.approx(x**n, rel=1e-12, abs=1e-300)


def test_a_kept_framebuffer_keeps_its_buffers_while_the_next_frames_render():
    scene = _scene(Material(color=(0.4, 0.7, 0.4)))
    first = render_raster(scene, CAMERA, width=W, height=H)
    other = Camera.look_at((2.0, 0.5, -2.0), (0, 0, 0), fov_y_deg=70, near=0.05, far=20)
    for _ in range(2):  # these reuse the work buffers first does not hold
        _ = render_raster(scene, other, width=W, height=H).depth
    again = render_raster(scene, CAMERA, width=W, height=H)
    np.testing.assert_array_equal(first.depth, again.depth)  # computed now, from first's buffers
    np.testing.assert_array_equal(first.normal, again.normal)
    np.testing.assert_array_equal(first.to_uint8(), again.to_uint8())


def test_the_fused_image_does_not_depend_on_the_thread_count():
    scene = _scene(Material(color=(0.4, 0.7, 0.4), specular="blinn"))
    with threads(1):
        one = render_raster(scene, CAMERA, width=W, height=H).to_uint8()
    with threads(2):
        two = render_raster(scene, CAMERA, width=W, height=H).to_uint8()
    np.testing.assert_array_equal(one, two)


def test_a_vanishing_interpolated_normal_takes_the_geometric_one_as_in_the_two_step_path():
    ball = icosphere(0.8, 2)
    normals = ball.normals.copy()
    normals[::3] = 0.0  # some corners without a normal: their fragments lean on the others ...
    floor = plane_grid(4.0, 4.0, 2, 2)
    floor = TriangleMesh(floor.vertices - [0, 0.8, 0], floor.faces, normals=np.zeros((floor.n_vertices, 3)))
    scene = RenderScene.from_instances(  # ... and the floor has none at all
        [
            Instance(TriangleMesh(ball.vertices, ball.faces, normals=normals), Material(ks=0.5, shininess=20)),
            Instance(floor, Material(color=(0.4, 0.7, 0.4), ks=0.3, shininess=9)),
        ],
        lights=LIGHTS,
    )
    pixel, rgba, ref_pixel, ref = _both_ways(scene)
    np.testing.assert_array_equal(pixel, ref_pixel)
    np.testing.assert_allclose(rgba, ref, atol=2e-6)
    floor_px = rgba[
        np.isin(
            pixel,
            np.flatnonzero(
                render_raster(scene, CAMERA, width=W, height=H, cull="none", aovs=("object_id",)).object_id.ravel() == 1
            ),
        )
    ]
    assert len(floor_px) > 500 and np.ptp(floor_px[:, :3]) > 0.05  # lit by the face normal, not flat

"""Line sets and point sets through both renderers, against the camera matrices and the kernels."""

import warnings

import numpy as np
import pytest

import durer
from durer.errors import DurerError, DurerWarning, RenderError, SceneError
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud
from durer.kernels import lines as klines
from durer.render.primitives import window_depth_from_view
from durer.render.raster import render_raster
from durer.render.raytrace import render_raytrace
from durer.scene.assemble import unlit_color
from durer.scene.camera import Camera
from durer.scene.flatten import flatten
from durer.scene.graph import Scene
from durer.scene.material import Material
from durer.scene.node import Group, Shape, Transform
from durer.scene.render_scene import Instance, RenderScene
from tests.scene.oracles import build_render_scene

W, H = 48, 36
CAM = Camera.look_at((0.3, 0.2, 4.0), (0.0, 0.0, 0.0), fov_y_deg=50, near=0.5, far=20)
RED, BLUE = (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)


def both(scene, **kw):
    """(raster framebuffer, ray traced framebuffer) of one scene and camera."""
    return (render_raster(scene, CAM, width=W, height=H, **kw), render_raytrace(scene, CAM, width=W, height=H, **kw))


def clip_of(p, camera=CAM):
    """Clip coordinates of world points (n, 3), straight from the camera's matrices."""
    m = camera.clip_from_view(W / H) @ camera.view_from_world
    return np.c_[p, np.ones(len(p))] @ m.T


def pixel_of(p, camera=CAM):
    """(row, column) of world point p (3,): NDC -> window (y down), then floor."""
    c = clip_of(np.asarray([p], float), camera)[0]
    x, y = c[0] / c[3], c[1] / c[3]
    return int(np.floor((1.0 - y) * 0.5 * H)), int(np.floor((x + 1.0) * 0.5 * W))


def quad(z, color=(0.5, 0.5, 0.5), size=3.0):
    v = np.array([[-size, -size, z], [size, -size, z], [size, size, z], [-size, size, z]], float)
    return Instance(TriangleMesh(v, [[0, 1, 2], [0, 2, 3]]), Material(color=color, shading="unlit"))


def segment(a, b, **kw):
    return LineSet(np.array([a, b], float), [[0, 1]], **kw)


def test_a_segment_draws_the_pixels_of_draw_segments():
    a, b = (-0.83, -0.41, 0.2), (0.67, 0.58, -0.3)
    scene = RenderScene.from_instances([Instance(segment(a, b), Material(color=RED))])
    c = clip_of(np.array([a, b]))
    img = np.zeros((H, W, 3), np.float32)
    cover = np.zeros((H, W), np.float32)
    klines.draw_segments(c[:1], c[1:], np.array(RED, np.float32), img, coverage=cover)
    assert cover.sum() > 10
    for fb in both(scene):
        np.testing.assert_array_equal(fb.mask, cover > 0)
        np.testing.assert_array_equal(fb.color[fb.mask], np.tile(RED, (int(cover.sum()), 1)))
        assert fb.mask[pixel_of(a)] and fb.mask[pixel_of(b)]


def test_a_surface_in_front_hides_a_segment_and_one_behind_does_not():
    line = Instance(segment((-0.9, 0.1, 0.0), (0.9, 0.1, 0.0)), Material(color=RED))
    alone = render_raster(RenderScene.from_instances([line]), CAM, width=W, height=H).mask
    assert alone.sum() > 15
    for z, hidden in ((0.5, True), (-0.5, False)):
        scene = RenderScene.from_instances([quad(z), line])
        for fb in both(scene):
            red = np.all(fb.color == np.array(RED, np.float32), axis=2)
            assert fb.mask.all()  # the quad covers the image
            np.testing.assert_array_equal(red, alone & (not hidden))
            np.testing.assert_array_equal(fb.object_id == 1, red)
            if not hidden:
                i, j = pixel_of((0.0, 0.1, 0.0))
                assert red[i, j] and fb.object_id[i, j] == 1
                # the line's own depth (within a pixel's change along it), not the quad's (4.5)
                np.testing.assert_allclose(fb.depth[i, j], CAM.view_depth([[0.0, 0.1, 0.0]])[0], atol=0.01)


def test_a_point_lands_on_the_pixel_the_projection_gives():
    p = (0.41, -0.27, 0.63)
    scene = RenderScene.from_instances([quad(-2.0), Instance(PointCloud([p], colors=[(0.2, 0.9, 0.4)]))])
    i, j = pixel_of(p)
    for fb in both(scene):
        diff = np.argwhere(fb.object_id == 1)
        np.testing.assert_array_equal(diff, [[i, j]])
        np.testing.assert_allclose(fb.color[i, j], (0.2, 0.9, 0.4), rtol=1e-6)
        np.testing.assert_allclose(fb.depth[i, j], CAM.view_depth([p])[0], rtol=1e-5)
        assert fb.normal[i, j].tolist() == [0.0, 0.0, 0.0]
    for fb in both(scene, point_size=3):  # a 3 x 3 square centred on that pixel
        np.testing.assert_array_equal(
            np.argwhere(fb.object_id == 1), [[i + a, j + b] for a in (-1, 0, 1) for b in (-1, 0, 1)]
        )


def test_points_outside_the_view_volume_are_not_drawn():
    behind = (0.0, 0.0, 10.0)  # behind the camera, which looks down -z from z = 4
    beyond = (0.0, 0.0, -30.0)  # past the far plane
    scene = RenderScene.from_instances([PointCloud([behind, beyond, (0.0, 0.0, 0.0)])])
    for fb in both(scene):
        assert fb.mask.sum() == 1 and fb.mask[pixel_of((0.0, 0.0, 0.0))]


def test_colours_per_segment_and_per_vertex():
    pts = np.array([[-0.9, -0.5, 0], [0.9, -0.5, 0], [-0.9, 0.5, 0], [0.9, 0.5, 0]], float)
    per_segment = LineSet(pts, [[0, 1], [2, 3]], segment_colors=[RED, BLUE])
    fb_r, fb_t = both(RenderScene.from_instances([per_segment]))
    for fb in (fb_r, fb_t):
        for end, col in ((0, RED), (2, BLUE)):
            assert fb.color[pixel_of(pts[end])].tolist() == list(col)
    # per vertex: interpolated linearly along the major axis between the end pixels
    a, b = (-0.9, 0.0, 0.0), (0.9, 0.0, 0.0)
    fade = segment(a, b, colors=[RED, BLUE])
    ja, jb = pixel_of(a)[1], pixel_of(b)[1]
    fb_r, fb_t = both(RenderScene.from_instances([fade]))
    np.testing.assert_array_equal(fb_r.color, fb_t.color)
    cols = np.nonzero(fb_r.mask.any(axis=0))[0]
    assert cols[0] == ja and cols[-1] == jb
    for j in cols:
        i = int(np.nonzero(fb_r.mask[:, j])[0][0])
        f = (j - ja) / (jb - ja)
        np.testing.assert_allclose(fb_r.color[i, j], [1 - f, 0, f], atol=1e-6)


def test_object_ids_follow_the_scene_graph_order():
    root = Group(
        [
            Shape(segment((-1, -0.6, 0), (1, -0.6, 0)), name="low"),
            Shape(PointCloud([(0.2, 0.7, 0.0)]), name="dot"),
            Shape(segment((-1, 0.3, 0), (1, 0.3, 0)), name="high"),
        ]
    )
    scene = flatten(root, CAM, W, H)
    assert scene.object_names == ("low", "dot", "high")
    assert scene.line_object.tolist() == [0, 2] and scene.point_object.tolist() == [1]
    for fb in both(scene):
        assert fb.object_id[pixel_of((0.2, 0.7, 0.0))] == 1
        assert fb.object_id[pixel_of((0.0, -0.6, 0.0))] == 0
        assert fb.object_id[pixel_of((0.0, 0.3, 0.0))] == 2
        assert set(np.unique(fb.object_id)) == {-1, 0, 1, 2}


def test_flatten_places_lines_and_points_with_their_world_transforms():
    cloud = PointCloud([(0.0, 0.0, 0.0), (1.0, 0.0, 0.0)])
    move = Transform(
        [Shape(cloud, Material(color=(0.1, 0.2, 0.3)))], translation=(0.0, 2.0, 0.0), scale=(2.0, 1.0, 1.0)
    )
    scene = Scene(Group([move, Shape(segment((0, 0, 0), (0, 0, -1)))]))
    rs = flatten(scene, None)
    np.testing.assert_allclose(rs.point_positions, [[0, 2, 0], [2, 2, 0]])
    np.testing.assert_allclose(rs.point_colors, np.tile([0.1, 0.2, 0.3], (2, 1)), rtol=1e-6)
    np.testing.assert_array_equal(rs.line_colors, np.ones((1, 2, 3)))  # no material: white
    np.testing.assert_allclose(scene.bounds(), [[0, 0, -1], [2, 2, 0]])
    np.testing.assert_allclose(rs.bounds, [[0, 0, -1], [2, 2, 0]])
    want = build_render_scene(  # the slow, independent builder of tests/scene/oracles.py
        [Instance(cloud, Material(color=(0.1, 0.2, 0.3)), move.local_matrix), Instance(segment((0, 0, 0), (0, 0, -1)))]
    )
    for name in ("line_positions", "line_colors", "line_object", "point_positions", "point_colors", "point_object"):
        np.testing.assert_array_equal(getattr(rs, name), want[name])
    # framed automatically, every point of a points-only scene is in the image
    fb = durer.render(Scene(Group([Shape(cloud)])), width=W, height=H)
    assert fb.mask.sum() == 2


def test_unlit_colour_rule():
    assert unlit_color(None).tolist() == [1, 1, 1]
    assert unlit_color(Material(color=(0.3, 0.4, 0.5))).tolist() == [0.3, 0.4, 0.5]
    assert unlit_color(Material(color=(0.3, 0.4, 0.5), emissive=(0, 1, 0))).tolist() == [0, 1, 0]


def test_points_only_and_lines_only_scenes_agree_between_renderers():
    rng = np.random.default_rng(7)
    cloud = PointCloud(rng.uniform(-1, 1, (300, 3)), colors=rng.uniform(0, 1, (300, 3)))
    pts = rng.uniform(-1.2, 1.2, (40, 3))
    wires = LineSet(pts, rng.integers(0, 40, (30, 2)), colors=rng.uniform(0, 1, (40, 3)))
    for items, kw in (([cloud], {}), ([wires], {}), ([wires, cloud], {"point_size": 2})):
        fb_r, fb_t = both(RenderScene.from_instances(items), **kw)
        assert fb_r.mask.sum() > 30
        np.testing.assert_array_equal(fb_r.mask, fb_t.mask)
        np.testing.assert_array_equal(fb_r.color, fb_t.color)
        np.testing.assert_array_equal(fb_r.object_id, fb_t.object_id)
        np.testing.assert_allclose(fb_r.depth, fb_t.depth, rtol=1e-6)


def test_lines_and_points_hide_each_other_by_depth():
    line = Instance(segment((-1, 0, 0), (1, 0, 0)), Material(color=RED))
    on_line = np.array([0.02, 0.0, 0.0])
    ray = on_line - CAM.eye  # points along the ray through on_line share its pixel
    for s, col in ((-0.1, BLUE), (0.1, RED)):
        dot = PointCloud([on_line + s * ray], colors=[BLUE])
        for fb in both(RenderScene.from_instances([line, dot])):
            i, j = pixel_of(on_line)
            assert pixel_of(dot.points[0]) == (i, j)
            assert fb.mask[i, j] and fb.color[i, j].tolist() == list(col)


def test_supersampling_keeps_lines_and_points_one_pixel_wide():
    items = [segment((-0.9, -0.3, 0), (0.8, 0.6, 0)), PointCloud([(0.5, -0.5, 0.0)])]
    scene = RenderScene.from_instances(items)
    plain = render_raster(scene, CAM, width=W, height=H)
    for s in (2, 3):
        fb = render_raster(scene, CAM, width=W, height=H, ssaa=s)
        np.testing.assert_array_equal(fb.mask, plain.mask)
        np.testing.assert_array_equal(fb.color, plain.color)
    # over a surface: the line is tested against each pixel's nearest sample
    with_quad = RenderScene.from_instances([quad(-1.0)] + items)
    np.testing.assert_array_equal(render_raster(with_quad, CAM, width=W, height=H, ssaa=2).object_id >= 1, plain.mask)


def test_scenes_without_lines_or_points_keep_the_sparse_fast_path():
    fb = render_raster(RenderScene.from_instances([quad(0.0, size=0.5)]), CAM, width=W, height=H)
    assert fb.covered_pixels() is not None
    with_dot = RenderScene.from_instances([quad(0.0, size=0.5), PointCloud([(2.0, 1.0, 0.0)])])
    assert render_raster(with_dot, CAM, width=W, height=H).covered_pixels() is None


def test_window_depth_is_the_inverse_of_the_depth_aov():
    d = np.array([[0.5, 1.0, 4.0, 19.9, np.inf]], np.float32)
    z = window_depth_from_view(d, CAM)
    c = CAM.clip_from_view(1.0) @ np.array([[0, 0, -v, 1] for v in d[0, :4]], float).T
    np.testing.assert_allclose(z[0, :4], 0.5 * c[2] / c[3] + 0.5, rtol=1e-6, atol=1e-7)
    assert z[0, 4] == 1.0


def test_render_accepts_point_clouds_and_a_vertex_only_ply(tmp_path):
    rng = np.random.default_rng(3)
    pts = rng.uniform(-2, 5, (60, 3))
    rgb = rng.integers(0, 256, (60, 3))
    path = tmp_path / "points.ply"
    rows = "".join(f"{x!r} {y!r} {z!r} {r} {g} {b}\n" for (x, y, z), (r, g, b) in zip(pts.tolist(), rgb.tolist()))
    path.write_text(
        "ply\nformat ascii 1.0\nelement vertex 60\nproperty double x\nproperty double y\n"
        "property double z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "end_header\n" + rows
    )
    colours = {tuple(c) for c in (rgb / 255.0).astype(np.float32).tolist()}
    masks = []
    for renderer in ("raster", "raytrace"):
        fb = durer.render(str(path), width=64, height=48, renderer=renderer)
        drawn = {tuple(c) for c in fb.color[fb.mask].tolist()}
        assert fb.mask.sum() >= 50 and drawn <= colours  # framed: (nearly) every point shows
        masks.append(fb.mask)
        fb2 = durer.render(PointCloud(pts, colors=rgb / 255.0), width=64, height=48, renderer=renderer)
        np.testing.assert_array_equal(fb2.mask, fb.mask)
    np.testing.assert_array_equal(*masks)
    scene, _ = durer.prepare(str(path), width=64, height=48)
    assert scene.n_points == 60 and scene.n_faces == 0 and masks[0].sum() <= 60


def test_empty_scenes_still_fail_clearly():
    with pytest.raises(RenderError, match="no faces, lines or points"):
        render_raster(RenderScene.from_instances([]), CAM)
    with pytest.raises(RenderError, match="nothing to render: the scene has no faces, lines or points"):
        durer.render(PointCloud(np.zeros((0, 3))))
    with pytest.raises(SceneError, match="no geometry"):
        _ = RenderScene.from_instances([LineSet(np.zeros((0, 3)), np.zeros((0, 2), int))]).bounds
    with pytest.raises(SceneError, match="holds no geometry"):
        Scene(Group([Shape(PointCloud(np.zeros((0, 3))))])).bounds()
    with pytest.raises(DurerError, match="cannot render a dict"):
        durer.render({"points": []})


def test_bad_line_sets_and_settings_are_refused():
    with pytest.raises(DurerError, match="segment 1 refers to point"):
        LineSet(np.zeros((3, 3)), [[0, 1], [1, 3]])
    with pytest.raises(DurerError, match="per point or per segment"):
        LineSet(np.zeros((2, 3)), [[0, 1]], colors=np.ones((2, 3)), segment_colors=np.ones((1, 3)))
    with pytest.raises(DurerError, match="segment_colors"):
        LineSet(np.zeros((2, 3)), [[0, 1]], segment_colors=np.ones((2, 3)))
    with pytest.raises(RenderError, match="point_size"):
        render_raster(RenderScene.from_instances([PointCloud([(0, 0, 0)])]), CAM, point_size=0)
    with pytest.raises(RenderError, match="point_size"):
        render_raytrace(RenderScene.from_instances([PointCloud([(0, 0, 0)])]), CAM, point_size=65)
    with pytest.raises(SceneError, match="PointCloud, LineSet"):
        Shape(np.zeros((3, 3)))


def test_polylines_and_point_alpha():
    ls = LineSet.from_polylines(np.eye(3), [[0, 1, 2], [2], [1, 0]], polyline_colors=[RED, BLUE, BLUE])
    assert ls.segments.tolist() == [[0, 1], [1, 2], [1, 0]]
    assert ls.segment_colors.tolist() == [list(RED), list(RED), list(BLUE)]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        RenderScene.from_instances([PointCloud(np.eye(3), colors=[(1, 0, 0, 0.5)] * 3)])
    assert [str(w.message) for w in caught if issubclass(w.category, DurerWarning)] == [
        "3 points have alpha < 1: points are drawn opaque"
    ]


def test_a_segment_through_the_near_plane_keeps_its_pixels_and_its_visible_colour():
    a, b = np.array([0.2, -0.3, 0.0]), np.array([0.5, 0.4, 6.0])  # b is behind the camera
    scene = RenderScene.from_instances([segment(a, b, colors=[RED, BLUE])])
    c = clip_of(np.array([a, b]))
    cover = np.zeros((H, W), np.float32)
    klines.draw_segments(c[:1], c[1:], np.ones(3, np.float32), np.zeros((H, W, 3), np.float32), coverage=cover)
    t_near = (c[0, 2] + c[0, 3]) / ((c[0, 2] + c[0, 3]) - (c[1, 2] + c[1, 3]))  # z = -w crossing
    for fb in both(scene):
        np.testing.assert_array_equal(fb.mask, cover > 0)
        assert fb.color[pixel_of(a)].tolist() == list(RED)  # the end left in view keeps its colour
        blue = fb.color[fb.mask][:, 2]
        assert blue.max() <= t_near + 1e-6 and blue.max() > 0.5 * t_near  # up to the clipped end

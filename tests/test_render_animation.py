"""The frame loop: PNG frames, GIF, video, resume; and the car-and-mirror example."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from durer.errors import DurerError, RenderError, SceneError
from durer.math.bounds import box_corners
from durer.render_animation import animate, load_animation
from durer.scene.graph import Scene
from durer.scene.keyframes import Animation, TranslationTrack
from durer.scene.light import AmbientLight
from durer.scene.node import CameraNode, LightNode, Shape, Transform

W, H = 64, 48
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "car_mirror.py"


class Stub:
    """A renderer that paints its k-th frame in grey level base + 40 k and counts its calls;
    at call ``fail_at`` it raises ``error`` (by default as a user pressing ^C)."""

    def __init__(self, fail_at=None, error=KeyboardInterrupt, base=20):
        self.calls, self.fail_at, self.error, self.base = [], fail_at, error, base
        self.cameras = []

    def __call__(self, render_scene, camera, settings):
        k = len(self.calls)
        if k == self.fail_at:
            raise self.error("stub failure") if self.error is not KeyboardInterrupt else KeyboardInterrupt
        self.calls.append(
            (
                render_scene.n_faces,
                camera.eye.copy(),
                settings.width,
                settings.height,
                float(render_scene.positions[:, 0].mean()) if render_scene.n_faces else None,
            )
        )
        self.cameras.append(camera)
        return np.full((settings.height, settings.width, 3), self.base + 40 * k, np.uint8)


def _scene():
    scene = Scene()
    ball = scene.add(Transform(name="ball", children=[Shape("box")]))
    ball.on_update = lambda node, t, dt: setattr(node, "translation", (t, 0.0, 0.0))
    scene.add(Transform(translation=(0.0, 0.0, 8.0), children=[CameraNode(near=0.5, far=50.0)]))
    scene.add(LightNode(AmbientLight()))
    return scene


def test_png_frames(tmp_path):
    stub = Stub()
    result = animate(
        _scene(), 3, 10.0, tmp_path / "shots" / "f_%03d.png", W, H, renderer=stub, progress=False, mkdir=True
    )
    files = sorted((tmp_path / "shots").glob("*.png"))
    assert [f.name for f in files] == ["f_000.png", "f_001.png", "f_002.png"]
    for k, f in enumerate(files):
        a = np.asarray(Image.open(f))
        assert a.shape == (H, W, 3) and np.all(a == 40 * k + 20)
    assert [c[2:4] for c in stub.calls] == [(W, H)] * 3 and stub.calls[0][0] == 12
    assert [c[4] for c in stub.calls] == pytest.approx([0.0, 0.1, 0.2])  # the box moves with t
    assert result.rendered == 3 and result.reused == 0


def test_a_three_frame_gif(tmp_path):
    out = tmp_path / "clip.gif"
    result = animate(_scene(), 3, 5.0, out, W, H, renderer=Stub(), progress=False)
    with Image.open(out) as im:
        assert im.n_frames == 3 and im.size == (W, H)
        assert im.info["duration"] == 200 and im.info.get("loop") == 0
        im.seek(2)
        assert np.all(np.asarray(im.convert("L")) == 100)
    assert result.output == out
    assert not (tmp_path / ".clip.gif.frames").exists()  # the frames were cleaned up


def test_an_interrupted_run_resumes_where_it_stopped(tmp_path):
    out = tmp_path / "clip.gif"
    with pytest.raises(KeyboardInterrupt):
        animate(_scene(), 5, 5.0, out, W, H, renderer=Stub(fail_at=3), progress=False)
    frames = tmp_path / ".clip.gif.frames"
    assert sorted(p.name for p in frames.glob("*.png")) == ["0000.png", "0001.png", "0002.png"]
    assert not out.exists()
    again = Stub()
    result = animate(_scene(), 5, 5.0, out, W, H, renderer=again, progress=False)
    assert len(again.calls) == 2 and (result.rendered, result.reused) == (2, 3)
    # the scene was advanced through the skipped frames too: frame 3 sees the box at t = 0.6
    assert again.calls[0][4] == pytest.approx(0.6)
    with Image.open(out) as im:
        assert im.n_frames == 5
    third = Stub()
    animate(_scene(), 2, 5.0, tmp_path / "f", W, H, renderer=third, progress=False)
    animate(_scene(), 2, 5.0, tmp_path / "f", W, H, renderer=third, progress=False, resume=False)
    assert len(third.calls) == 4  # resume=False renders everything again


def test_frames_of_another_size_are_rendered_again(tmp_path):
    animate(_scene(), 2, 5.0, tmp_path / "f", W, H, renderer=Stub(), progress=False)
    stub = Stub()
    animate(_scene(), 2, 5.0, tmp_path / "f", 32, 24, renderer=stub, progress=False)
    assert len(stub.calls) == 2


def test_an_mp4_video(tmp_path):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "clip.mp4"
    animate(_scene(), 3, 6.0, out, 63, 47, renderer=Stub(), progress=False)  # odd sides are padded
    reader = imageio_ffmpeg.read_frames(str(out))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(meta["size"][1], meta["size"][0], 3) for f in reader]
    assert len(frames) == 3 and meta["size"] == (64, 48)
    for k, f in enumerate(frames):  # lossy, but each frame keeps its grey level
        assert abs(float(f.mean()) - (40 * k + 20)) < 6


def test_builders_cameras_and_errors(tmp_path):
    from durer.scene.camera_path import OrbitPath

    orbit = OrbitPath(radius=5.0, period=4.0)
    stub = Stub()
    animate(lambda t: _scene(), 2, 1.0, tmp_path / "b", W, H, renderer=stub, progress=False, camera=orbit.camera)
    np.testing.assert_allclose(stub.calls[1][1], orbit.eye(1.0), atol=1e-12)
    with pytest.raises(DurerError):
        animate(_scene(), 0, 5.0, tmp_path / "x.gif", W, H, renderer=Stub())
    with pytest.raises(DurerError):
        animate(_scene(), 2, 5.0, tmp_path / "x.txt", W, H, renderer=Stub())
    with pytest.raises(DurerError):
        animate(lambda t: "nothing", 1, 5.0, tmp_path / "y", W, H, renderer=Stub(), progress=False)
    with pytest.raises(RenderError):
        animate(
            _scene(), 1, 5.0, tmp_path / "z", W, H, renderer=lambda *a: np.zeros((2, 2, 3), np.uint8), progress=False
        )


def _example():
    spec = importlib.util.spec_from_file_location("car_mirror", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _expected_mirror(s, m):
    """The path written out piece by piece: straight, left quarter turn, straight, left turn."""
    (_, l1), (_, r1), (_, l2), (_, r2) = m.SEGMENTS
    p0, arc1, arc2 = m.START, 0.5 * math.pi * r1, 0.5 * math.pi * r2
    if s <= l1:
        pos, heading = p0 + [s, 0, 0], 0.0
    elif s <= l1 + arc1:
        phi = (s - l1) / r1
        pos, heading = p0 + [l1, 0, -r1] + r1 * np.array([math.sin(phi), 0, math.cos(phi)]), phi
    elif s <= l1 + arc1 + l2:
        pos, heading = p0 + [l1 + r1, 0, -r1 - (s - l1 - arc1)], math.pi / 2
    else:
        phi = min(s - l1 - arc1 - l2, arc2) / r2
        centre = p0 + [l1 + r1 - r2, 0, -r1 - l2]
        pos, heading = centre + r2 * np.array([math.cos(phi), 0, -math.sin(phi)]), math.pi / 2 + phi
    return pos + Rotation.from_euler("y", heading).apply(m.MIRROR_LOCAL)


def test_car_mirror_positions_follow_the_analytic_path():
    m = _example()
    scene = m.build_scene()
    fps, n = 8.0, 60  # past the end of the path: the car stops there
    list(scene.frames(n, fps))
    trail = scene.find("marker").trail
    assert len(trail) == n
    for t, p in trail:
        np.testing.assert_allclose(p, _expected_mirror(m.SPEED * t, m), atol=1e-9)
    assert len(scene.find("trail").children) == n  # a dot per frame, all sharing one mesh
    assert len({id(c.children[0].geometry) for c in scene.find("trail").children}) == 1


def test_car_mirror_writes_a_gif(tmp_path):
    m = _example()
    scene = m.build_scene()
    stub = Stub()
    animate(scene, 3, 2.0, tmp_path / "car.gif", W, H, renderer=stub, progress=False)
    assert stub.calls[0][0] > 0 and (tmp_path / "car.gif").exists()
    assert stub.calls[0][1] == pytest.approx([-1.0, 21.0, 8.0])  # the scene's camera


# --- resume: only frames made from the same inputs and options ----------------------------------
def _grey(path) -> int:
    a = np.asarray(Image.open(path))
    assert np.all(a == a.flat[0])
    return int(a.flat[0])


def test_frames_are_reused_only_when_made_with_the_same_options(tmp_path):
    from durer.render.settings import RasterSettings

    out = tmp_path / "f"
    animate(_scene(), 3, 5.0, out, W, H, renderer=Stub(), progress=False)
    same, notes = Stub(), []
    r = animate(_scene(), 3, 5.0, out, W, H, renderer=same, progress=False, log=notes.append)
    assert (r.rendered, r.reused, r.note, same.calls, notes) == (0, 3, None, [], [])
    again = Stub(base=25)
    r = animate(_scene(), 3, 10.0, out, W, H, renderer=again, progress=False, log=notes.append)
    assert (r.rendered, r.reused) == (3, 0)
    assert notes == ["the options (fps) changed since the frames were made: rendering all 3 again"]
    assert [c[4] for c in again.calls] == pytest.approx([0.0, 0.1, 0.2])  # the new times
    assert [_grey(out / f"{i:04d}.png") for i in range(3)] == [25, 65, 105]
    red = RasterSettings(background=(1.0, 0.0, 0.0))
    r = animate(_scene(), 3, 10.0, out, W, H, renderer=Stub(), progress=False, settings=red, log=notes.append)
    assert r.rendered == 3 and "background" in notes[-1]


def test_a_changed_input_file_renders_every_frame_again(tmp_path):
    asset = tmp_path / "tex.png"
    asset.write_bytes(b"one")
    out = tmp_path / "f"
    animate(_scene(), 2, 5.0, out, W, H, renderer=Stub(), progress=False, inputs=[asset])
    r = animate(_scene(), 2, 5.0, out, W, H, renderer=Stub(), progress=False, inputs=[asset])
    assert (r.rendered, r.reused) == (0, 2)
    asset.write_bytes(b"two")
    r = animate(_scene(), 2, 5.0, out, W, H, renderer=Stub(), progress=False, inputs=[asset])
    assert (r.rendered, r.reused) == (2, 0) and r.note.startswith("the scene (tex.png) changed")
    asset.unlink()  # a file that went missing counts as a change too
    r = animate(_scene(), 2, 5.0, out, W, H, renderer=Stub(), progress=False, inputs=[asset])
    assert r.rendered == 2


def test_frames_without_a_record_are_rendered_again(tmp_path):
    out = tmp_path / "f"
    out.mkdir()
    for i in range(2):
        Image.fromarray(np.zeros((H, W, 3), np.uint8)).save(out / f"{i:04d}.png")
    r = animate(_scene(), 2, 5.0, out, W, H, renderer=Stub(), progress=False)
    assert r.rendered == 2 and "no record of how they were made" in r.note


def test_an_interrupted_rerender_never_mixes_in_stale_frames(tmp_path):
    out = tmp_path / "f"
    animate(_scene(), 4, 5.0, out, W, H, renderer=Stub(), progress=False)
    with pytest.raises(KeyboardInterrupt):  # new options, stopped after two new frames
        animate(_scene(), 4, 10.0, out, W, H, renderer=Stub(fail_at=2, base=30), progress=False)
    last = Stub(base=35)
    r = animate(_scene(), 4, 10.0, out, W, H, renderer=last, progress=False)
    assert (r.rendered, r.reused) == (2, 2)  # frames 2, 3 of the first run were stale
    assert [c[4] for c in last.calls] == pytest.approx([0.2, 0.3])
    assert [_grey(out / f"{i:04d}.png") for i in range(4)] == [30, 70, 35, 75]


def test_a_failed_run_removes_what_it_made_and_keeps_earlier_frames(tmp_path):
    with pytest.raises(RenderError):
        animate(
            _scene(),
            3,
            5.0,
            tmp_path / "new" / "deep" / "f_%d.png",
            W,
            H,
            mkdir=True,
            renderer=Stub(fail_at=1, error=RenderError),
            progress=False,
        )
    with pytest.raises(RenderError):
        animate(
            _scene(), 3, 5.0, tmp_path / "clip.gif", W, H, renderer=Stub(fail_at=2, error=RenderError), progress=False
        )
    with pytest.raises(KeyboardInterrupt):  # ^C before the first frame: nothing worth keeping
        animate(_scene(), 3, 5.0, tmp_path / "stopped.gif", W, H, renderer=Stub(fail_at=0), progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    out = tmp_path / "f"
    animate(_scene(), 3, 5.0, out, W, H, renderer=Stub(), progress=False)  # 20, 60, 100
    with pytest.raises(RenderError):  # other options: overwrites frame 0, then fails
        animate(_scene(), 3, 10.0, out, W, H, renderer=Stub(fail_at=1, error=RenderError), progress=False)
    assert sorted(p.name for p in out.glob("*.png")) == ["0001.png", "0002.png"]
    again = Stub(base=50)
    r = animate(_scene(), 3, 5.0, out, W, H, renderer=again, progress=False)
    assert (r.rendered, r.reused) == (1, 2)  # the earlier run's frames are still its own
    assert [_grey(out / f"{i:04d}.png") for i in range(3)] == [50, 60, 100]


# --- cameras ----------------------------------------------------------------------------------
def _moving_box_scene():
    """A box [-1, 1]^3 moved from x = -4 to (4, 1, 0) over one second; no camera."""
    scene = Scene()
    scene.add(Transform(name="mover", children=[Shape("box")]))
    scene.add(LightNode(AmbientLight()))
    scene.animations.append(Animation([TranslationTrack("mover", [0.0, 1.0], [[-4, 0, 0], [4, 1, 0]])]))
    return scene


def test_a_scene_without_a_camera_is_framed_once_for_the_whole_animation(tmp_path):
    from durer.scene.camera import frame_bounds

    stub = Stub()
    animate(_moving_box_scene(), 5, 4.0, tmp_path / "f", W, H, renderer=stub, progress=False)
    assert [c[4] for c in stub.calls] == pytest.approx([-4.0, -2.0, 0.0, 2.0, 4.0])  # posed per frame
    cam = stub.cameras[0]
    assert all(c is cam for c in stub.cameras)  # framed once, not per frame
    union = np.array([[-5.0, -1.0, -1.0], [5.0, 2.0, 1.0]])  # the track's ends, box half-size 1
    np.testing.assert_allclose(cam.eye, frame_bounds(union, fov_y_deg=40.0, aspect=W / H).eye, atol=1e-9)
    m = cam.clip_from_world(W / H)
    for t in np.linspace(0.0, 1.0, 5):  # every corner of the box, at every frame, is in view
        p = box_corners(np.array([[-1.0, -1, -1], [1, 1, 1]])) + [-4 + 8 * t, t, 0]
        clip = np.c_[p, np.ones(8)] @ m.T
        assert np.all(np.abs(clip[:, :3] / clip[:, 3:]) <= 1.0)
    builder = Stub()  # a builder of such scenes is framed the same way
    animate(lambda t: _moving_box_scene(), 5, 4.0, tmp_path / "g", W, H, renderer=builder, progress=False)
    np.testing.assert_allclose(builder.cameras[3].eye, cam.eye, atol=1e-9)
    with pytest.raises(RenderError, match="nothing to render"):
        animate(Scene(), 2, 5.0, tmp_path / "h", W, H, renderer=Stub(), progress=False)
    assert not (tmp_path / "h").exists()


def test_a_camera_is_chosen_by_name(tmp_path):
    def scene():
        s = _scene()
        s.add(Transform(translation=(8.0, 0.0, 0.0), children=[CameraNode(name="side")]))
        s.root.children[1].children[0].name = "front"
        return s

    stub = Stub()
    animate(scene(), 2, 5.0, tmp_path / "f", W, H, renderer=stub, progress=False, camera="side")
    np.testing.assert_allclose([c[1] for c in stub.calls], [[8.0, 0.0, 0.0]] * 2, atol=1e-12)
    with pytest.raises(SceneError, match="no camera named 'top': the scene's cameras are 'front', 'side'"):
        animate(scene(), 2, 5.0, tmp_path / "g", W, H, renderer=Stub(), progress=False, camera="top")
    assert not (tmp_path / "g").exists()


# --- outputs ----------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["f_%d_%d.png", "f_%s.png", "f_%.2f.png", "f_%x.png", "f_%.png"])
def test_a_frame_pattern_holds_one_integer_field(tmp_path, name):
    with pytest.raises(DurerError, match="exactly one integer field"):
        animate(_scene(), 2, 5.0, tmp_path / name, W, H, renderer=Stub(), progress=False)
    assert list(tmp_path.iterdir()) == []


def test_literal_percent_signs_in_names_and_folders(tmp_path):
    animate(_scene(), 2, 5.0, tmp_path / "100%" / "f_%%_%03d.png", W, H, renderer=Stub(), progress=False, mkdir=True)
    assert sorted(p.name for p in (tmp_path / "100%").glob("*.png")) == ["f_%_000.png", "f_%_001.png"]


def test_a_missing_folder_is_refused_unless_mkdir(tmp_path):
    for out in (tmp_path / "no" / "clip.gif", tmp_path / "no" / "f_%02d.png", tmp_path / "no" / "frames"):
        with pytest.raises(DurerError, match=f"the folder {tmp_path / 'no'} does not exist"):
            animate(_scene(), 1, 5.0, out, W, H, renderer=Stub(), progress=False)
    assert list(tmp_path.iterdir()) == []
    animate(_scene(), 1, 5.0, tmp_path / "no" / "clip.gif", W, H, renderer=Stub(), progress=False, mkdir=True)
    assert sorted(p.name for p in (tmp_path / "no").iterdir()) == ["clip.gif"]


# --- the files a scene file's frames are made from ----------------------------------------------
def test_load_animation_lists_the_scene_files_assets(tmp_path):
    (tmp_path / "cube.obj").write_text(
        "mtllib cube.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3\n"
    )
    (tmp_path / "cube.mtl").write_text("newmtl red\nKd 1 0 0\nmap_Kd skin.png\n")
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "skin.png")
    Image.fromarray(np.zeros((2, 2, 3), np.uint8)).save(tmp_path / "wood.png")
    (tmp_path / "s.yaml").write_text(
        "nodes:\n"
        "  - {type: shape, file: cube.obj}\n"
        "  - {type: shape, geometry: box, material: {color: [1, 1, 1], texture: wood.png}}\n"
        "  - {type: shape, geometry: box, material: {texture: gone.png}}\n"
    )
    with pytest.warns(Warning):  # gone.png is missing: warned, and listed (adding it is a change)
        scene, files = load_animation(tmp_path / "s.yaml")
    names = sorted(Path(f).name for f in files)
    assert names == ["cube.mtl", "cube.obj", "gone.png", "s.yaml", "skin.png", "wood.png"]
    assert all(Path(f).is_absolute() for f in files) and isinstance(scene, Scene)


def test_load_animation_follows_vrml_inlines_and_gltf_buffers(tmp_path):
    from durer.scene.build import save_scene

    (tmp_path / "part.wrl").write_text("#VRML V2.0 utf8\nShape { geometry Box { size 1 1 1 } }\n")
    (tmp_path / "world.wrl").write_text('#VRML V2.0 utf8\nInline { url "part.wrl" }\nShape { geometry Sphere { } }\n')
    _, files = load_animation(tmp_path / "world.wrl")
    assert sorted(Path(f).name for f in files) == ["part.wrl", "world.wrl"]
    scene, _ = load_animation(tmp_path / "world.wrl")
    save_scene(scene, tmp_path / "w.gltf", embed=False)
    _, files = load_animation(tmp_path / "w.gltf")
    assert sorted(Path(f).name for f in files) == ["w.bin", "w.gltf"]

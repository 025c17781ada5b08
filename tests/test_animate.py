"""The frame loop: PNG frames, GIF, video, resume; and the car-and-mirror example."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

from durer.animate import animate
from durer.errors import DurerError, RenderError
from durer.scene.graph import Scene
from durer.scene.node import CameraNode, Shape, Transform

W, H = 64, 48
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "car_mirror.py"


class Stub:
    """A renderer that paints frame k in grey level 40 k and counts its calls."""

    def __init__(self, fail_at=None):
        self.calls, self.fail_at = [], fail_at

    def __call__(self, render_scene, camera, settings):
        k = len(self.calls)
        if k == self.fail_at:
            raise KeyboardInterrupt  # as a user pressing ^C in the middle of a run
        self.calls.append((render_scene.n_faces, camera.eye.copy(), settings.width, settings.height,
                           float(render_scene.positions[:, 0].mean()) if render_scene.n_faces else None))
        return np.full((settings.height, settings.width, 3), 40 * k + 20, np.uint8)


def _scene():
    scene = Scene()
    ball = scene.add(Transform(name="ball", children=[Shape("box")]))
    ball.on_update = lambda node, t, dt: setattr(node, "translation", (t, 0.0, 0.0))
    scene.add(Transform(translation=(0.0, 0.0, 8.0), children=[CameraNode(near=0.5, far=50.0)]))
    return scene


def test_png_frames(tmp_path):
    stub = Stub()
    result = animate(_scene(), 3, 10.0, tmp_path / "shots" / "f_%03d.png", W, H, renderer=stub,
                     progress=False)
    files = sorted((tmp_path / "shots").iterdir())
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
    assert sorted(p.name for p in frames.iterdir()) == ["0000.png", "0001.png", "0002.png"]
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
    from durer.scene.behaviour import OrbitPath

    orbit = OrbitPath(radius=5.0, period=4.0)
    stub = Stub()
    animate(lambda t: _scene(), 2, 1.0, tmp_path / "b", W, H, renderer=stub, progress=False,
            camera=orbit.camera)
    np.testing.assert_allclose(stub.calls[1][1], orbit.eye(1.0), atol=1e-12)
    with pytest.raises(DurerError):
        animate(_scene(), 0, 5.0, tmp_path / "x.gif", W, H, renderer=Stub())
    with pytest.raises(DurerError):
        animate(_scene(), 2, 5.0, tmp_path / "x.txt", W, H, renderer=Stub())
    with pytest.raises(DurerError):
        animate(lambda t: "nothing", 1, 5.0, tmp_path / "y", W, H, renderer=Stub(), progress=False)
    with pytest.raises(RenderError):
        animate(_scene(), 1, 5.0, tmp_path / "z", W, H, renderer=lambda *a: np.zeros((2, 2, 3), np.uint8),
                progress=False)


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
    assert [c[0] for c in stub.calls][0] > 0 and (tmp_path / "car.gif").exists()
    assert stub.calls[0][1] == pytest.approx([-1.0, 21.0, 8.0])  # the scene's camera

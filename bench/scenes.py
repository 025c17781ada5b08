"""The benchmark scenes of ../shared/bench/SCENES.md as plain data: meshes, framing, cameras, rays.

Every benchmark and every peer renderer reads its scene from here, so that all of them draw the
same pixels. Conventions (SCENES.md): right-handed, +Y up, the camera looks down -Z, OpenGL
perspective, image row 0 at the top, float64 geometry, int32 indices.

BUNNY      stanford-bunny.obj, 35,947 vertices, 69,451 triangles, 1920x1080, Phong
SPHERE1M   UV sphere r 1, 1000 segments x 500 rings: 499,002 vertices, 998,000 triangles
WHITTED    three spheres over a checkered plane, two point lights, 1280x720 (``WHITTED``)
BUNNY-RT   BUNNY's mesh and camera, one primary ray per pixel centre (``primary_rays``)
"""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "BenchMesh",
    "BenchCamera",
    "PhongMaterial",
    "Sphere",
    "PointLight",
    "WhittedScene",
    "MATERIAL",
    "LIGHT_TRAVEL",
    "TO_LIGHT",
    "LIGHT_INTENSITY",
    "AMBIENT_INTENSITY",
    "WHITTED",
    "RASTER_SIZE",
    "REPO_ROOT",
    "find_model",
    "read_obj",
    "bunny",
    "sphere1m",
    "uv_sphere_arrays",
    "vertex_normals",
    "frame",
    "look_at",
    "perspective",
    "primary_rays",
    "checker_color",
    "load_scene",
    "bunny_rt",
]

REPO_ROOT = Path(__file__).resolve().parents[1]
if importlib.util.find_spec("durer") is None and (REPO_ROOT / "src").is_dir():
    # durer from the checkout where it is not installed; an installed durer (an editable install
    # is the checkout itself) stays the one imported, so the tests that import this module test
    # what the README's install put there, with the kernels it compiled
    sys.path.insert(0, str(REPO_ROOT / "src"))
#: Where a model is looked for, in order: the shared collection beside the checkout, then the tests.
MODEL_DIRS = (REPO_ROOT.parent / "shared" / "models", REPO_ROOT / "tests" / "data")

RASTER_SIZE = (1920, 1080)  # (width, height) of BUNNY, SPHERE1M and BUNNY-RT


@dataclass(frozen=True)
class PhongMaterial:
    """A Phong material: rgb = ka C + kd max(N.L, 0) C + ks [N.L > 0] max(R.V, 0)^shininess."""

    color: tuple = (0.8, 0.8, 0.8)  # C, linear RGB
    ka: float = 0.1  # ambient weight (times C)
    kd: float = 0.7  # diffuse weight (times C)
    ks: float = 0.2  # specular weight (white, not times C)
    shininess: float = 32.0  # Phong exponent of max(R.V, 0)
    kr: float = 0.0  # mirror reflection weight (WHITTED)
    kt: float = 0.0  # transmission weight (WHITTED)
    ior: float = 1.0  # index of refraction for kt > 0


#: BUNNY's and SPHERE1M's material.
MATERIAL = PhongMaterial()
#: The directional light travels along LIGHT_TRAVEL; shading uses TO_LIGHT = -LIGHT_TRAVEL.
LIGHT_TRAVEL = -np.ones(3) / np.sqrt(3.0)
TO_LIGHT = np.ones(3) / np.sqrt(3.0)
LIGHT_INTENSITY = 1.0
#: The ambient light's intensity: the ambient term is ka * C * AMBIENT_INTENSITY.
AMBIENT_INTENSITY = 1.0


@dataclass(frozen=True)
class BenchMesh:
    """A benchmark mesh.

    vertices : (n, 3) float64.  faces : (m, 3) int32, counter-clockwise seen from outside.
    normals : (n, 3) float64 unit area-weighted vertex normals.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    path: Path | None = None


@dataclass(frozen=True)
class BenchCamera:
    """A perspective camera; ``fov_y_deg`` is the vertical field of view in degrees."""

    eye: np.ndarray  # (3,) float64
    target: np.ndarray  # (3,) float64
    up: np.ndarray  # (3,) float64
    fov_y_deg: float
    width: int
    height: int
    near: float
    far: float

    @property
    def aspect(self) -> float:
        return self.width / self.height

    def view_from_world(self) -> np.ndarray:
        return look_at(self.eye, self.target, self.up)

    def clip_from_view(self) -> np.ndarray:
        return perspective(self.fov_y_deg, self.aspect, self.near, self.far)


def find_model(name: str) -> Path:
    """The path of a model file (``stanford-bunny.obj``) in ``MODEL_DIRS``; FileNotFoundError."""
    for folder in MODEL_DIRS:
        if (folder / name).is_file():
            return folder / name
    raise FileNotFoundError(f"{name} not found in " + ", ".join(str(d) for d in MODEL_DIRS))


def read_obj(path) -> tuple[np.ndarray, np.ndarray]:
    """Positions and triangles of a Wavefront OBJ, vectorised (``v`` and ``f`` lines only).

    Returns vertices (n, 3) float64 and faces (m, 3) int32 (0-based). Polygons are fanned;
    ``v/vt/vn`` references keep their position index; negative indices count from the end.
    Used only where ``durer.load`` is not available.
    """
    lines = Path(path).read_bytes().splitlines()
    vlines = [ln[2:] for ln in lines if ln.startswith(b"v ")]
    vertices = np.array(b" ".join(vlines).split(), dtype=np.float64).reshape(len(vlines), -1)[:, :3]
    tris = []
    for ln in lines:
        if ln.startswith(b"f "):
            idx = [int(tok.split(b"/")[0]) for tok in ln[2:].split()]
            idx = [i - 1 if i > 0 else len(vlines) + i for i in idx]
            tris.extend((idx[0], idx[k], idx[k + 1]) for k in range(1, len(idx) - 1))
    faces = np.array(tris, dtype=np.int32).reshape(-1, 3)
    if faces.size and (faces.min() < 0 or faces.max() >= len(vertices)):
        raise ValueError(f"{path}: face index out of range ({len(vertices)} vertices)")
    return np.ascontiguousarray(vertices), faces


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit vertex normals, each the sum of its faces' unnormalised cross products (area weighted).

    vertices : (n, 3) float64; faces : (m, 3) int. Returns (n, 3) float64; a vertex of no face
    (or whose sum is zero) gets (0, 0, 0).
    """
    v = np.asarray(vertices, dtype=np.float64)
    a, b, c = v[faces[:, 0]], v[faces[:, 1]], v[faces[:, 2]]
    face_n = np.cross(b - a, c - a)  # length = twice the area: the area weighting
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, faces[:, k], face_n)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)


def _load_positions(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Positions and faces through durer's loader when it can be imported, else ``read_obj``."""
    try:
        import durer

        load = getattr(durer, "load", None)
        if load is None:
            from durer.io import load
        mesh = load(path)
        return np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces, np.int32)
    except Exception:  # durer absent or mid-change: the benchmark still needs the mesh
        return read_obj(path)


def bunny() -> BenchMesh:
    """BUNNY's mesh: stanford-bunny.obj, winding as in the file, area-weighted normals."""
    path = find_model("stanford-bunny.obj")
    v, f = _load_positions(path)
    if (len(v), len(f)) != (35947, 69451):
        raise ValueError(f"{path}: {len(v)} vertices, {len(f)} triangles; expected 35947, 69451")
    return BenchMesh("bunny", v, f, vertex_normals(v, f), path)


def uv_sphere_arrays(radius: float = 1.0, segments: int = 1000, rings: int = 500):
    """A UV sphere about the Y axis, poles shared, no seam duplication, CCW seen from outside.

    Vertex 0 is the north pole (0, r, 0), then rings - 1 latitude circles of ``segments``
    vertices each, (sin t cos p, cos t, sin t sin p) r for polar angle t = pi k / rings and
    azimuth p = 2 pi j / segments (from +X towards +Z), then the south pole. This layout
    reproduces ref/sphere1m_llvmpipe.png pixel for pixel. Returns vertices
    (2 + segments (rings - 1), 3) float64 and faces (2 segments (rings - 1), 3) int32.
    """
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2.0 * np.pi * np.arange(segments) / segments
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack([st * np.cos(phi), np.broadcast_to(ct, (rings - 1, segments)), st * np.sin(phi)], axis=-1).reshape(
        -1, 3
    )
    vertices = radius * np.vstack([[0.0, 1.0, 0.0], ring, [0.0, -1.0, 0.0]])
    south = len(vertices) - 1
    j = np.arange(segments)
    jn = (j + 1) % segments
    row = 1 + segments * np.arange(rings - 1)[:, None]  # first vertex of each latitude circle
    # Seen from outside, +j runs to the left (the azimuth turns from +X to +Z) and +k downwards.
    north_fan = np.stack([np.zeros(segments, np.int64), 1 + jn, 1 + j], axis=1)
    a, b = row[:-1] + j, row[:-1] + jn  # circle k: a at j, b at j + 1
    c, d = row[1:] + j, row[1:] + jn  # circle k + 1 (further south)
    quads = np.concatenate([np.stack([a, d, c], -1).reshape(-1, 3), np.stack([a, b, d], -1).reshape(-1, 3)])
    last = row[-1, 0]
    south_fan = np.stack([last + j, last + jn, np.full(segments, south)], axis=1)
    faces = np.concatenate([north_fan, quads, south_fan]).astype(np.int32)
    return vertices, faces


def sphere1m(source: str = "durer") -> BenchMesh:
    """SPHERE1M's mesh, built by ``source``.

    "durer": ``durer.geometry.primitives.uv_sphere`` when it can be imported, else "bench";
    "bench": ``uv_sphere_arrays``, the layout of ref/sphere1m_llvmpipe.png. Both follow SCENES.md
    (counts, shared poles, winding); they may differ in azimuth direction, which moves a few
    shading values by one level but no silhouette.
    """
    if source not in ("durer", "bench"):
        raise ValueError(f"sphere source must be 'durer' or 'bench', got {source!r}")
    try:
        if source != "durer":
            raise ImportError
        from durer.geometry.primitives import uv_sphere

        mesh = uv_sphere(radius=1.0, segments=1000, rings=500)
        v, f = np.asarray(mesh.vertices, np.float64), np.asarray(mesh.faces, np.int32)
    except ImportError:
        v, f = uv_sphere_arrays(1.0, 1000, 500)
    if (len(v), len(f)) != (499002, 998000):
        raise ValueError(f"SPHERE1M has {len(v)} vertices, {len(f)} triangles; expected 499002, 998000")
    return BenchMesh("sphere1m", v, f, vertex_normals(v, f))


def frame(vertices: np.ndarray, width: int = RASTER_SIZE[0], height: int = RASTER_SIZE[1]):
    """The BUNNY framing rule: c = bbox centre, d = bbox diagonal, eye = c + d (0, 0.2, 1.5).

    vertices : (n, 3) float64. Returns a BenchCamera (fov 40 deg, near 0.01 d, far 10 d).
    """
    lo, hi = np.min(vertices, axis=0), np.max(vertices, axis=0)
    c, d = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    return BenchCamera(
        eye=c + d * np.array([0.0, 0.2, 1.5]),
        target=c,
        up=np.array([0.0, 1, 0]),
        fov_y_deg=40.0,
        width=width,
        height=height,
        near=0.01 * d,
        far=10.0 * d,
    )


def look_at(eye, target, up) -> np.ndarray:
    """view_from_world (4, 4) float64: the camera at ``eye`` looking down -Z towards ``target``."""
    eye = np.asarray(eye, np.float64)
    f = np.asarray(target, np.float64) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """clip_from_view (4, 4) float64, OpenGL's: NDC z in [-1, 1], near -> -1, far -> +1."""
    f = 1.0 / np.tan(np.radians(fov_y_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def primary_rays(camera: BenchCamera) -> tuple[np.ndarray, np.ndarray]:
    """One ray per pixel centre, row 0 at the top, row-major (ray j * width + i is pixel (j, i)).

    Returns origins (h w, 3) float64 (all ``camera.eye``) and unit directions (h w, 3) float64.
    """
    t = np.tan(np.radians(camera.fov_y_deg) / 2.0)
    x = (2.0 * (np.arange(camera.width) + 0.5) / camera.width - 1.0) * t * camera.aspect
    y = (1.0 - 2.0 * (np.arange(camera.height) + 0.5) / camera.height) * t
    d_view = np.empty((camera.height, camera.width, 3))
    d_view[..., 0], d_view[..., 1], d_view[..., 2] = x[None, :], y[:, None], -1.0
    d_view = d_view.reshape(-1, 3)
    world_from_view = np.linalg.inv(camera.view_from_world())
    d = d_view @ world_from_view[:3, :3].T
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.broadcast_to(camera.eye, d.shape).copy(), d


def bunny_rt() -> tuple[BenchMesh, BenchCamera, np.ndarray, np.ndarray]:
    """BUNNY-RT: BUNNY's mesh and camera and its 2,073,600 primary rays (``primary_rays``)."""
    mesh, camera = load_scene("bunny")
    origins, directions = primary_rays(camera)
    return mesh, camera, origins, directions


@dataclass(frozen=True)
class Sphere:
    center: tuple
    radius: float
    material: PhongMaterial


@dataclass(frozen=True)
class PointLight:
    position: tuple
    intensity: float  # white light; no distance falloff


@dataclass(frozen=True)
class WhittedScene:
    """WHITTED's constants. The plane y = 0 is a checkerboard of 1-unit squares: colour
    ``checker_even`` where floor(x) + floor(z) is even (so the square [0,1)x[0,1) is light),
    ``checker_odd`` elsewhere; its material's colour is replaced by the checker colour."""

    plane_material: PhongMaterial
    checker_even: tuple
    checker_odd: tuple
    spheres: tuple
    lights: tuple
    ambient: float  # ambient light intensity: the ambient term is ka C ambient (ka 0.1 for all)
    camera: BenchCamera
    max_depth: int  # primary ray = depth 1 (POV-Ray's max_trace_level)
    cutoff: float  # stop a branch once its weight falls below this (adc_bailout)
    aa_threshold: float  # adaptive anti-aliasing (POV-Ray method 1): colour difference ...
    aa_depth: int  # ... and recursion depth


WHITTED = WhittedScene(
    plane_material=PhongMaterial(color=(1.0, 1.0, 1.0), ka=0.1, kd=0.8, ks=0.0),
    checker_even=(0.9, 0.9, 0.9),
    checker_odd=(0.2, 0.2, 0.2),
    spheres=(
        Sphere((-1.2, 1.0, 0.0), 1.0, PhongMaterial((1.0, 1.0, 1.0), 0.1, 0.1, 0.5, 64.0, kr=0.8)),
        Sphere((1.2, 1.0, 0.5), 1.0, PhongMaterial((1.0, 1.0, 1.0), 0.1, 0.05, 0.5, 128.0, kt=0.9, ior=1.5)),
        Sphere((0.0, 0.5, -2.0), 0.5, PhongMaterial((0.9, 0.1, 0.1), 0.1, 0.8, 0.3, 16.0)),
    ),
    lights=(PointLight((5.0, 8.0, 5.0), 0.7), PointLight((-5.0, 6.0, 3.0), 0.7)),
    ambient=1.0,
    camera=BenchCamera(
        eye=np.array([0.0, 2.5, 7.0]),
        target=np.array([0.0, 1.0, 0.0]),
        up=np.array([0.0, 1.0, 0.0]),
        fov_y_deg=45.0,
        width=1280,
        height=720,
        near=0.01,
        far=1000.0,
    ),  # near, far: only for rasterizing it
    max_depth=5,
    cutoff=1.0 / 255.0,
    aa_threshold=0.3,
    aa_depth=3,
)


def checker_color(x, z) -> np.ndarray:
    """WHITTED's plane colour at (x, 0, z). x, z : (...) float64. Returns (..., 3) float64."""
    even = (np.floor(x).astype(np.int64) + np.floor(z).astype(np.int64)) % 2 == 0
    return np.where(even[..., None], WHITTED.checker_even, WHITTED.checker_odd)


def load_scene(name: str, sphere_source: str = "durer") -> tuple[BenchMesh, BenchCamera]:
    """("bunny" | "sphere1m") -> (mesh, camera framed by ``frame``)."""
    if name == "bunny":
        mesh = bunny()
    elif name == "sphere1m":
        mesh = sphere1m(sphere_source)
    else:
        raise KeyError(f"unknown scene {name!r}; choose from bunny, sphere1m")
    return mesh, frame(mesh.vertices)

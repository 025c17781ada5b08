"""The settings of the two renderers: :class:`RasterSettings` (the rasterizer,
:func:`durer.render.raster.render_raster`) and :class:`RaytraceSettings` (the recursive ray
tracer, :func:`durer.render.raytrace.render_raytrace`). Each is a dataclass whose fields are
checked when it is made; ``replace`` changes fields and refuses, naming it, a field the
renderer does not have (the other renderer's, or none).

Line sets and points are drawn after the supersampling resolve, in the output image: one pixel
wide (points point_size), aliased, depth tested against each pixel's nearest sample, as the
ray tracer draws them; so with ssaa they keep the look they have without it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from durer.config import MAX_PIXELS, MAX_SIDE
from durer.errors import RenderError
from durer.scene.material import SHADINGS

__all__ = [
    "CULL_MODES",
    "DEPTH_COMPARES",
    "MAX_DEPTH",
    "MAX_POINT_SIZE",
    "WIREFRAMES",
    "RasterSettings",
    "RaytraceSettings",
    "contrasting_line_color",
]

CULL_MODES = ("none", "back", "front")  # index = kernels.raster_bin.CULL_* id
DEPTH_COMPARES = ("less", "less_equal", "greater", "greater_equal", "equal", "not_equal", "always", "never")
WIREFRAMES = ("none", "over", "visible", "only", "hidden-line")
_AOVS = ("depth", "normal", "object_id")
_ADAPTIVE = ("adaptive", "adaptive_threshold", "adaptive_n")  # the ray tracer's, not the rasterizer's
MAX_POINT_SIZE = 64  # as OpenGL implementations bound their point sizes
MAX_DEPTH = 64  # deeper recursion buys nothing visible and only risks runaway renders
_SAMPLINGS = ("grid", "jittered")
_SHARED = ("cull", "shading", "wireframe", "line_color", "transparent_background")  # as raster's


@dataclass
class RasterSettings:
    """What the rasterizer draws and how.

    | setting | default | meaning |
    |---|---|---|
    | width, height | 800, 600 | image size in pixels |
    | cull | "back" | back-face culling: "back", "front" or "none" |
    | depth_compare | "less" | z-buffer test: less, less_equal, greater, greater_equal, equal, not_equal, always, never |
    | hidden_surface | "zbuffer" | "zbuffer", or "painter" (faces sorted by depth, drawn back to front, no depth test) |
    | shading | None | overrides every material's shading: flat, gouraud, phong, unlit, normals, depth (grey by view depth between the camera's planes; ``durer.render`` spreads it over the visible depths) |
    | wireframe | "none" | "none"; "over": every edge over the shaded image; "visible": edges not hidden by surfaces, over the shaded image; "only": every edge on the background; "hidden-line": visible edges on the background |
    | line_color | None | linear RGB of edges; None: white over a dark background (luminance under 0.18, mid grey), black over a light one |
    | point_size | 1 | pixels a point covers across (a square), in the output image |
    | ssaa | 1 | supersampling: ssaa x ssaa samples per pixel |
    | ssaa_filter | "box" | "box" (mean of a pixel's samples) or "tent" (triangle filter two pixels wide) |
    | background | (0, 0, 0) | linear RGB behind everything |
    | transparent_background | False | alpha 0 where nothing is drawn (RGBA output) |
    | fragment_shader | None | a numpy function over the covered pixels' varyings: see durer.render.programmable |
    | aovs | ("depth", "normal", "object_id") | which extra buffers to fill besides colour and alpha |
    | threads | None | threads for the parallel kernels (None: numba's default, all cores) |
    """

    width: int = 800
    height: int = 600
    cull: str = "back"
    depth_compare: str = "less"
    hidden_surface: str = "zbuffer"
    shading: str | None = None
    wireframe: str = "none"
    line_color: tuple | None = None
    point_size: int = 1
    ssaa: int = 1
    ssaa_filter: str = "box"
    background: tuple = (0.0, 0.0, 0.0)
    transparent_background: bool = False
    fragment_shader: object = None
    aovs: tuple = field(default=_AOVS)
    threads: int | None = None

    def __post_init__(self):
        for name in ("width", "height", "ssaa", "point_size"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise RenderError(f"{name} must be a positive integer, got {v!r}")
            setattr(self, name, int(v))
        if self.point_size > MAX_POINT_SIZE:
            raise RenderError(f"point_size must be at most {MAX_POINT_SIZE}, got {self.point_size}")
        if self.ssaa > 16:
            raise RenderError(f"ssaa must be at most 16, got {self.ssaa}")
        w, h = self.width * self.ssaa, self.height * self.ssaa
        if max(w, h) > MAX_SIDE or w * h > MAX_PIXELS:
            raise RenderError(
                f"image of {self.width}x{self.height} with ssaa {self.ssaa} is too large: at most "
                f"{MAX_SIDE} pixels a side and {MAX_PIXELS} samples in all"
            )
        for name, allowed in (
            ("cull", CULL_MODES),
            ("depth_compare", DEPTH_COMPARES),
            ("hidden_surface", ("zbuffer", "painter")),
            ("wireframe", WIREFRAMES),
            ("ssaa_filter", ("box", "tent")),
        ):
            if getattr(self, name) not in allowed:
                raise RenderError(f"{name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        if self.shading is not None and self.shading not in SHADINGS:
            raise RenderError(f"shading must be one of {', '.join(SHADINGS)}, got {self.shading!r}")
        self._auto_line = self.line_color is None  # follows the background through replace()
        if self._auto_line:
            self.line_color = contrasting_line_color(self.background)
        for name in ("background", "line_color"):
            c = np.asarray(getattr(self, name), dtype=np.float64)
            if c.shape != (3,) or not np.all(np.isfinite(c)):
                raise RenderError(f"{name} must be 3 numbers (linear RGB), got {getattr(self, name)!r}")
            setattr(self, name, tuple(float(x) for x in c))
        bad = [a for a in self.aovs if a not in _AOVS]
        if bad:
            raise RenderError(f"unknown aov {bad[0]!r}: choose from {', '.join(_AOVS)}")
        if self.fragment_shader is not None and not callable(self.fragment_shader):
            raise RenderError("fragment_shader must be a function")
        if self.threads is not None and (not isinstance(self.threads, int) or self.threads < 1):
            raise RenderError(f"threads must be a positive integer, got {self.threads!r}")

    def replace(self, **changes) -> RasterSettings:
        unknown = sorted(set(changes) - {f.name for f in fields(self)})
        if unknown:
            raise RenderError(_unknown_settings(unknown))
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        if self._auto_line:
            values["line_color"] = None
        values.update(changes)
        return RasterSettings(**values)


_RASTER_DEFAULT = {f.name: f.default for f in fields(RasterSettings)}


def _positive_int(name, v, top=None):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise RenderError(f"{name} must be a positive integer, got {v!r}")
    if top is not None and v > top:
        raise RenderError(f"{name} must be at most {top}, got {v}")
    return int(v)


@dataclass
class RaytraceSettings:
    """What the ray tracer traces and how.

    | setting | default | meaning |
    |---|---|---|
    | width, height | 800, 600 | image size in pixels |
    | max_depth | 5 | rays per path, the camera ray included (POV-Ray's max_trace_level); 1..64 |
    | cutoff | 1/255 | a ray whose accumulated weight is below this is not traced (adc_bailout) |
    | shadows | True | cast a shadow ray towards every light that can light a point |
    | transparent_shadows | False | an occluder lets (1 - opacity) + opacity kt of the light through instead of blocking it |
    | fresnel | False | split kt by Schlick's reflectance instead of using kr and kt as they are |
    | samples | 1 | supersampling: samples x samples rays per pixel, box-filtered |
    | sampling | "grid" | "grid" (cell centres) or "jittered" (one random point per cell) |
    | seed | 0 | seed of the jitter: the same seed gives the same image on any number of threads |
    | adaptive | False | POV-Ray's adaptive anti-aliasing (method 1): after the first pass, every pixel whose colour differs from its left or upper neighbour by more than adaptive_threshold (summed over RGB) is traced again with adaptive_n x adaptive_n jittered samples |
    | adaptive_threshold | 0.3 | |
    | adaptive_n | 3 | |
    | background | (0, 0, 0) | linear RGB of rays that hit nothing |
    | transparent_background | False | alpha 0 where nothing is drawn (RGBA output) |
    | shading | None | overrides every material's shading: flat, gouraud, phong, unlit, normals, depth |
    | cull | "back" | back-face culling of camera rays: "back", "front" or "none"; faces of double-sided materials are never culled |
    | wireframe | "none" | as the rasterizer's: "over", "visible", "only" (edges on the background), "hidden-line" |
    | line_color | as RasterSettings | linear RGB of edges |
    | point_size | 1 | pixels a point covers across (a square) |
    | threads | None | threads for the parallel kernels (None: all) |

    shading, cull, wireframe, line_color and transparent_background mean what they mean in
    :class:`durer.render.settings.RasterSettings`, whose checks they pass.
    """

    width: int = 800
    height: int = 600
    max_depth: int = 5
    cutoff: float = 1.0 / 255.0
    shadows: bool = True
    transparent_shadows: bool = False
    fresnel: bool = False
    samples: int = 1
    sampling: str = "grid"
    seed: int = 0
    adaptive: bool = False
    adaptive_threshold: float = 0.3
    adaptive_n: int = 3
    background: tuple = (0.0, 0.0, 0.0)
    transparent_background: bool = _RASTER_DEFAULT["transparent_background"]
    shading: str | None = _RASTER_DEFAULT["shading"]
    cull: str = _RASTER_DEFAULT["cull"]
    wireframe: str = _RASTER_DEFAULT["wireframe"]
    line_color: tuple | None = _RASTER_DEFAULT["line_color"]
    point_size: int = 1
    threads: int | None = None

    def __post_init__(self):
        self.width, self.height = (_positive_int(n, getattr(self, n)) for n in ("width", "height"))
        self.max_depth = _positive_int("max_depth", self.max_depth, MAX_DEPTH)
        self.samples = _positive_int("samples", self.samples, 16)
        self.adaptive_n = _positive_int("adaptive_n", self.adaptive_n, 16)
        self.point_size = _positive_int("point_size", self.point_size, MAX_POINT_SIZE)
        s = max(self.samples, self.adaptive_n if self.adaptive else 1)
        if max(self.width, self.height) > MAX_SIDE or self.width * self.height * s * s > MAX_PIXELS:
            raise RenderError(
                f"image of {self.width}x{self.height} with {s}x{s} samples is too "
                f"large: at most {MAX_SIDE} pixels a side and {MAX_PIXELS} samples"
            )
        for name in ("cutoff", "adaptive_threshold"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0.0):
                raise RenderError(f"{name} must be a finite number >= 0, got {getattr(self, name)!r}")
            setattr(self, name, v)
        if self.cutoff >= 1.0:
            raise RenderError(f"cutoff must be below 1 (else not even the camera ray is traced), got {self.cutoff}")
        if self.sampling not in _SAMPLINGS:
            raise RenderError(f"sampling must be one of {', '.join(_SAMPLINGS)}, got {self.sampling!r}")
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**32:
            raise RenderError(f"seed must be an integer in [0, 2**32), got {self.seed!r}")
        bg = np.asarray(self.background, dtype=np.float64)
        if bg.shape != (3,) or not np.isfinite(bg).all() or (bg < 0).any():
            raise RenderError(f"background must be 3 non-negative numbers, got {self.background!r}")
        self.background = tuple(float(x) for x in bg)
        if self.threads is not None:
            self.threads = _positive_int("threads", self.threads)
        self.raster_view()  # the settings shared with the rasterizer pass its checks

    def raster_view(self) -> RasterSettings:
        """The rasterizer's settings of the same size, background and shared fields (cull,
        shading, wireframe, line_color, transparent_background): their checks and defaults
        are the rasterizer's, and so is the line colour resolved from them."""
        return RasterSettings(
            width=self.width,
            height=self.height,
            background=self.background,
            **{name: getattr(self, name) for name in _SHARED},
        )

    def replace(self, **changes) -> RaytraceSettings:
        unknown = set(changes) - {f.name for f in fields(self)}
        raster_only = sorted(unknown & set(_RASTER_DEFAULT))
        if raster_only:
            raise RenderError(
                f"the ray tracer has no {', '.join(raster_only)}: rasterizer "
                "settings (samples supersamples the ray tracer)"
            )
        if unknown:
            raise RenderError(f"unknown ray tracing settings: {', '.join(sorted(unknown))}")
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return RaytraceSettings(**values)


def contrasting_line_color(background) -> tuple:
    """White lines over a dark background (Rec. 709 luminance of the linear RGB under 0.18,
    mid grey), black over a light one."""
    c = np.asarray(background, dtype=np.float64)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise RenderError(f"background must be 3 numbers (linear RGB), got {background!r}")
    dark = float(c @ (0.2126, 0.7152, 0.0722)) < 0.18
    return (1.0, 1.0, 1.0) if dark else (0.0, 0.0, 0.0)


def _unknown_settings(names) -> str:
    """The refusal of settings the rasterizer does not have, naming it (names sorted)."""
    adaptive = [n for n in names if n in _ADAPTIVE]
    others = [n for n in names if n not in _ADAPTIVE]
    kind = "a ray tracer setting" if len(adaptive) == 1 else "ray tracer settings"
    hint = f"({', '.join(adaptive)}: {kind}; render with the ray tracer, or supersample with ssaa)"
    parts = [f"adaptive anti-aliasing {hint}"] if adaptive else []
    parts += [f"setting named {', '.join(others)}"] if others else []
    return f"the rasterizer has no {'; no '.join(parts)}"

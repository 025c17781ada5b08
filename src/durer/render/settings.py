"""Settings of the rasterizer: image size and the pipeline's switches.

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

Line sets and points are drawn after the supersampling resolve, in the output image: one pixel
wide (points point_size), aliased, depth tested against each pixel's nearest sample, as the
ray tracer draws them; so with ssaa they keep the look they have without it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from durer.config import MAX_PIXELS, MAX_SIDE
from durer.errors import RenderError
from durer.scene.material import SHADINGS

__all__ = ["CULL_MODES", "DEPTH_COMPARES", "MAX_POINT_SIZE", "WIREFRAMES", "RasterSettings", "contrasting_line_color"]

CULL_MODES = ("back", "front", "none")
DEPTH_COMPARES = ("less", "less_equal", "greater", "greater_equal", "equal", "not_equal", "always", "never")
WIREFRAMES = ("none", "over", "visible", "only", "hidden-line")
_AOVS = ("depth", "normal", "object_id")
_ADAPTIVE = ("adaptive", "adaptive_threshold", "adaptive_n")  # the ray tracer's, not the rasterizer's
MAX_POINT_SIZE = 64  # as OpenGL implementations bound their point sizes


@dataclass
class RasterSettings:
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
                f"{MAX_SIDE} pixels a side and {MAX_PIXELS} samples in all")
        for name, allowed in (("cull", CULL_MODES), ("depth_compare", DEPTH_COMPARES),
                              ("hidden_surface", ("zbuffer", "painter")), ("wireframe", WIREFRAMES),
                              ("ssaa_filter", ("box", "tent"))):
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

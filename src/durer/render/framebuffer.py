"""The framebuffer: what a render produces, as numpy arrays.

Row 0 is the top of the image. Colour is linear RGB; it becomes sRGB only when converted to
8 or 16 bits (``to_uint8``), unless asked otherwise.

| array | shape, dtype | meaning |
|---|---|---|
| color | (h, w, 3) float32 | linear RGB in [0, 1], background included |
| alpha | (h, w) float32 | coverage: 1 where geometry is, 0 where only background |
| depth | (h, w) float32 | metric view-space depth (distance along the view direction); ``inf`` where nothing is |
| normal | (h, w, 3) float32 | world-space unit normal of the visible surface; 0 where nothing is |
| object_id | (h, w) int32 | index of the visible object (RenderScene.object_names); -1 where nothing is |
"""

from __future__ import annotations

import io

import numpy as np

from durer.kernels import encode
from durer.math.color import srgb_from_linear

__all__ = ["Framebuffer", "BACKGROUND_DEPTH"]

#: Depth of pixels that nothing covers.
BACKGROUND_DEPTH = np.inf


_TABLE = []


def _srgb_table():
    if not _TABLE:
        _TABLE.append(encode.srgb_table())
    return _TABLE[0]


_NAMES = ("color", "alpha", "depth", "normal", "object_id")


class Framebuffer:
    """The arrays of a rendered image (see the module docstring for their shapes and meaning).

    A renderer may hand over some buffers as functions that compute them: each is computed on
    first access and kept. So a render pays for depth, normals and ids only when they are read,
    and ``to_uint8`` encodes an image of opaque fragments over a plain background directly from
    the fragments (``sparse``), without the float colour buffer.
    """

    def __init__(
        self,
        color=None,
        alpha=None,
        depth=None,
        normal=None,
        object_id=None,
        transparent_background: bool = False,
        *,
        size=None,
        lazy=None,
        sparse=None,
    ):
        self._buffers = {k: v for k, v in zip(_NAMES, (color, alpha, depth, normal, object_id)) if v is not None}
        self._lazy = dict(lazy or {})
        self._sparse = sparse  # (pixel (n,) int64 ascending, rgb (n, >=3) float32, background (3,) float32)
        self.transparent_background = transparent_background
        self.stats: dict = {}  # what the renderer counted (rays traced, pixels supersampled, ...)
        if size is None:
            if color is None:
                raise ValueError("a Framebuffer needs its colour buffer or its size")
            size = color.shape[:2]
        self._size = (int(size[0]), int(size[1]))

    def has(self, name: str) -> bool:
        """Whether the buffer ``name`` (one of color, alpha, depth, normal, object_id) is
        there, computed or waiting to be: asking does not compute it."""
        if name not in _NAMES:
            raise ValueError(f"unknown buffer {name!r}: choose from {', '.join(_NAMES)}")
        return name in self._lazy or self._buffers.get(name) is not None

    def _get(self, name):
        if name not in self._buffers:
            make = self._lazy.pop(name, None)
            self._buffers[name] = None if make is None else make()
        return self._buffers[name]

    def _set(self, name, value):
        self._lazy.pop(name, None)
        self._buffers[name] = value
        if name == "color":
            self._sparse = None

    color = property(lambda self: self._get("color"), lambda self, v: self._set("color", v))
    alpha = property(lambda self: self._get("alpha"), lambda self, v: self._set("alpha", v))
    depth = property(lambda self: self._get("depth"), lambda self, v: self._set("depth", v))
    normal = property(lambda self: self._get("normal"), lambda self, v: self._set("normal", v))
    object_id = property(lambda self: self._get("object_id"), lambda self, v: self._set("object_id", v))

    def covered_pixels(self):
        """(pixel (n,) int64 flat row-major indices, background (3,) float32) when the renderer
        handed over its image as opaque fragments over a plain background (every other pixel
        is exactly the background colour, as rendered); None otherwise. Nothing is computed."""
        if self._sparse is None:  # a colour buffer that was set replaces the fragments
            return None
        pixel, _, background = self._sparse
        return pixel, background

    @property
    def width(self) -> int:
        return self._size[1]

    @property
    def height(self) -> int:
        return self._size[0]

    @property
    def mask(self) -> np.ndarray:
        """(h, w) bool: where any geometry is visible."""
        return self.alpha > 0

    def to_uint8(self, srgb: bool = True, alpha: bool | None = None) -> np.ndarray:
        """(h, w, 3) or (h, w, 4) uint8, sRGB-encoded unless ``srgb=False``; clamped to [0, 1],
        rounded to nearest (halves up).

        alpha : add the coverage as a fourth channel; default: when the background is transparent.
        """
        with_alpha = bool(alpha if alpha is not None else self.transparent_background)
        h, w = self.height, self.width
        out = np.empty((h * w, 4 if with_alpha else 3), np.uint8)
        if self._sparse is not None and "color" not in self._buffers:
            pixel, rgb, background = self._sparse
            row_start = np.searchsorted(pixel, np.arange(h + 1, dtype=np.int64) * w)
            encode.encode_sparse8(pixel, rgb, background, bool(srgb), _srgb_table(), with_alpha, out, row_start)
            return out.reshape(h, w, -1)
        color = np.ascontiguousarray(self.color, dtype=np.float32).reshape(-1, 3)
        cover = np.ascontiguousarray(self.alpha, dtype=np.float32).reshape(-1)
        encode.encode_rgb8(color, cover, bool(srgb), _srgb_table(), with_alpha, out)
        return out.reshape(h, w, -1)

    def to_uint16(self, srgb: bool = True) -> np.ndarray:
        """(h, w, 3) uint16 colour, for 16-bit PNG."""
        rgb = np.clip(self.color, 0.0, 1.0)
        if srgb:
            rgb = srgb_from_linear(rgb)
        return np.rint(rgb * 65535.0).astype(np.uint16)

    def depth_uint16(self, near: float | None = None, far: float | None = None) -> np.ndarray:
        """(h, w) uint16 depth image: near -> 0, far -> 65534 linearly, nothing covered -> 65535.

        near and far default to the nearest and farthest covered depths.
        """
        d = self.depth
        hit = np.isfinite(d)
        out = np.full(d.shape, 65535, np.uint16)
        if hit.any():
            lo = float(d[hit].min()) if near is None else float(near)
            hi = float(d[hit].max()) if far is None else float(far)
            scale = 65534.0 / (hi - lo) if hi > lo else 0.0
            out[hit] = np.rint(np.clip((d[hit] - lo) * scale, 0, 65534)).astype(np.uint16)
        return out

    def normal_uint8(self) -> np.ndarray:
        """(h, w, 3) uint8 normals mapped to colours: 0.5 (n + 1), black where nothing is."""
        if self.normal is None:
            raise ValueError("this framebuffer has no normals")
        out = np.rint((self.normal * 0.5 + 0.5) * 255.0).astype(np.uint8)
        out[~self.mask] = 0
        return out

    def _repr_png_(self) -> bytes:
        """PNG bytes, so that Jupyter shows a Framebuffer as an image."""
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.to_uint8()).save(buf, format="PNG")
        return buf.getvalue()

    def __repr__(self) -> str:
        covered = float(self.mask.mean()) * 100.0
        return f"<Framebuffer {self.width}x{self.height}, {covered:.1f} % covered>"

"""Images in and out: decoding textures, writing renders (PNG 8/16-bit, NPY, JPEG, TIFF, WebP
and the other 8-bit formats Pillow writes, OpenEXR float channels with the ``exr`` extra),
always atomically.

Arrays are (h, w, c) with row 0 at the top of the image, as framebuffers are.
"""

from __future__ import annotations

import os

import numpy as np

from durer.errors import DurerError, MeshFormatError
from durer.io.atomic import atomic_write

__all__ = ["read_image", "write_png", "write_npy", "write_image", "write_exr", "IMAGE_SUFFIXES"]

#: Extensions renders can be written to (write_image; .exr needs the exr extra).
IMAGE_SUFFIXES = (".png", ".npy", ".jpg", ".jpeg", ".tif", ".tiff", ".webp", ".bmp", ".exr")

# Pillow modes that are already plain 8-bit channels, and how many
_PLAIN = {"L": 1, "LA": 2, "RGB": 3, "RGBA": 4}
_MODE_OF_CHANNELS = {1: "L", 2: "LA", 3: "RGB", 4: "RGBA"}


def _to_array(img) -> np.ndarray:
    """(h, w, c) array of a Pillow image: uint8, uint16 for 16-bit grey, float32 for mode F."""
    mode = img.mode
    if mode in _PLAIN:
        a = np.asarray(img, dtype=np.uint8)
    elif mode.startswith("I;16") or mode == "I":
        a = np.asarray(img)
        if a.dtype.byteorder == ">" or a.dtype != np.uint16:
            if a.size and (a.min() < 0 or a.max() > 65535):
                raise ValueError(f"32-bit integer image with values outside 16 bits ({mode})")
            a = a.astype(np.uint16)
    elif mode == "F":
        a = np.asarray(img, dtype=np.float32)
    elif mode == "1":
        a = np.asarray(img.convert("L"), dtype=np.uint8)
    else:  # P, PA, CMYK, YCbCr, LAB, HSV, ...: to RGB, keeping an alpha channel where there is one
        has_alpha = "A" in img.getbands() or "transparency" in img.info
        a = np.asarray(img.convert("RGBA" if has_alpha else "RGB"), dtype=np.uint8)
    return a.reshape(a.shape[0], a.shape[1], -1)


def read_image(path) -> np.ndarray:
    """Decode the image at ``path`` (any format Pillow reads).

    Returns (h, w, c) uint8 (c = 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA), uint16 (16-bit grey)
    or float32 (32-bit float grey); row 0 is the top row. Raises MeshFormatError naming the
    file when it is missing or not a readable image.
    """
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as img:
            img.load()
            return _to_array(img)
    except FileNotFoundError:
        raise MeshFormatError("no such image file", path) from None
    except UnidentifiedImageError:
        raise MeshFormatError("not an image Pillow can read", path) from None
    except (OSError, ValueError, SyntaxError) as e:  # Pillow's errors for damaged files
        raise MeshFormatError(f"cannot decode the image ({e})", path) from None


def _check_image(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[:, :, 0]
    if a.ndim not in (2, 3) or (a.ndim == 3 and a.shape[2] not in (2, 3, 4)):
        raise DurerError(f"an image must have shape (h, w) or (h, w, 1..4), got {a.shape}")
    if a.shape[0] == 0 or a.shape[1] == 0:
        raise DurerError(f"cannot write an empty image of shape {a.shape}")
    return a


def write_png(path, image) -> None:
    """Write ``image`` as a PNG, atomically.

    image : (h, w) or (h, w, 1|2|3|4) uint8 (grey, grey+alpha, RGB, RGBA), or (h, w) / (h, w, 1)
        uint16 (16-bit grey, e.g. quantised depth). Row 0 is the top row. Other dtypes are
        refused: convert floats first (durer.math.color does sRGB encoding).
    """
    from PIL import Image

    a = _check_image(image)
    if a.dtype == np.uint16:
        if a.ndim != 2:
            raise DurerError("16-bit PNGs are written for grey images only, shape (h, w)")
        img = Image.frombuffer(
            "I;16", (a.shape[1], a.shape[0]), np.ascontiguousarray(a, dtype="<u2").tobytes(), "raw", "I;16", 0, 1
        )
    elif a.dtype == np.uint8:
        a = np.ascontiguousarray(a)
        if a.ndim == 3 and a.shape[2] == 2:  # fromarray has no grey+alpha mode of its own
            img = Image.frombuffer("LA", (a.shape[1], a.shape[0]), a.tobytes(), "raw", "LA", 0, 1)
        else:
            img = Image.fromarray(a)
    else:
        raise DurerError(f"write_png takes uint8 or uint16 arrays, got {a.dtype}")
    with atomic_write(path, "wb") as f:
        img.save(f, format="PNG")


def write_npy(path, array) -> None:
    """Write ``array`` (any shape and dtype, no Python objects) as a .npy file, atomically."""
    a = np.asarray(array)
    if a.dtype == object:
        raise DurerError("write_npy does not write object arrays")
    with atomic_write(path, "wb") as f:
        np.save(f, a, allow_pickle=False)


def write_image(path, image) -> None:
    """Write ``image`` in the format its extension names: .png, .npy, or any other 8-bit format
    Pillow writes (.jpg, .bmp, .tif, ...), atomically."""
    from PIL import Image

    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext == ".png":
        return write_png(path, image)
    if ext == ".npy":
        return write_npy(path, image)
    if ext == ".exr":
        return write_exr(path, {"Y" if np.ndim(image) == 2 else "RGB": image})
    a = _check_image(image)
    if a.dtype != np.uint8:
        raise DurerError(f"{ext or 'this'} images are written from uint8 arrays, got {a.dtype}")
    fmt = Image.registered_extensions().get(ext)
    if fmt is None:
        raise DurerError(f"unknown image format {ext!r}")
    if a.ndim == 3 and a.shape[2] == 2:
        raise DurerError("grey+alpha images can only be written as PNG")
    if fmt == "JPEG" and a.ndim == 3 and a.shape[2] == 4:
        raise DurerError(f"{path}: JPEG has no alpha channel: write .png, .tif or .webp for a transparent background")
    with atomic_write(path, "wb") as f:
        Image.fromarray(np.ascontiguousarray(a)).save(f, format=fmt)


def write_exr(path, channels: dict) -> None:
    """Write float channels as an OpenEXR file (ZIP-compressed scanlines), atomically.

    channels : name -> (h, w) or (h, w, c) array, written as 32-bit floats (uint32 for integer
    arrays such as object ids); a (h, w, 3) array named "RGB" becomes R, G and B. Needs the
    OpenEXR package: ``pip install 'durer[exr]'``.
    """
    try:
        import OpenEXR
    except ImportError:
        raise DurerError(f"{path}: writing .exr needs OpenEXR: pip install 'durer[exr]'") from None
    out = {}
    for name, a in channels.items():
        a = np.asarray(a)
        out[name] = np.ascontiguousarray(a, np.uint32 if a.dtype.kind in "iu" else np.float32)
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise OSError(2, f"the folder {folder} does not exist", path)
    tmp = os.path.join(folder, f".{os.path.basename(path)}.{os.getpid()}.tmp.exr")
    try:  # OpenEXR writes to a file name: write beside the target, then rename over it
        OpenEXR.File(header, out).write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise

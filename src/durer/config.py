"""Process-wide settings that are not part of any scene: numeric tolerances, limits, JIT flags.

This module imports nothing from durer, so everything may import it.
"""

from __future__ import annotations

import os

#: Tolerance below which a length or a determinant counts as zero.
EPS = 1e-12

#: Largest image durer agrees to allocate, in pixels (width * height * supersampling^2).
#: 16384 x 16384 = 268 M pixels, about 6 GiB of framebuffers; anything above is refused.
MAX_PIXELS = 16384 * 16384

#: Largest side of an image, in pixels.
MAX_SIDE = 32768

#: numba's on-disk cache of compiled kernels (True except when debugging numba itself).
JIT_CACHE = os.environ.get("DURER_JIT_CACHE", "1") != "0"

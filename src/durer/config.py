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

#: The analytic shapes durer draws exactly (ray tracing) and tessellates to rasterize, and their
#: integer ids (a RenderScene's shape_type, the kernels' SHAPE_* tags). In object space: the
#: unit sphere at the origin, the plane y = 0 facing +Y (uv = (x, -z)), the box [-1, 1]^3.
SHAPE_KINDS = {"sphere": 0, "plane": 1, "box": 2}

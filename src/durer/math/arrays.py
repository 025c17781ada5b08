"""Read-only arrays: what cached properties and immutable values hand out.

Every layer above math (geometry, io, scene, render) may import this module.
"""

from __future__ import annotations

import numpy as np

__all__ = ["readonly"]


def readonly(a: np.ndarray) -> np.ndarray:
    """A read-only view of ``a`` (same shape and dtype); ``a`` itself stays writeable for its owner."""
    out = a.view()
    out.flags.writeable = False
    return out

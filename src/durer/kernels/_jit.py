"""The one place where numba's flags are chosen.

``njit`` compiles a serial kernel, ``pjit`` a parallel one (``prange`` loops); both cache the
machine code on disk so only the first run on a machine pays for compilation. With the
environment variable ``NUMBA_DISABLE_JIT=1`` the same code runs as plain Python, which the
tests use to check kernels against their oracles.
"""

from __future__ import annotations

from contextlib import contextmanager

import numba

from durer.config import JIT_CACHE

__all__ = ["inline", "njit", "pjit", "prange", "set_num_threads", "get_num_threads", "threads"]

prange = numba.prange


def njit(*args, **kwargs):
    """``numba.njit`` with durer's defaults: cached, no fastmath (kernels rely on inf and NaN)."""
    kwargs.setdefault("cache", JIT_CACHE)
    kwargs.setdefault("nogil", True)
    return numba.njit(*args, **kwargs)


def pjit(*args, **kwargs):
    """``numba.njit(parallel=True)`` with durer's defaults."""
    kwargs.setdefault("parallel", True)
    return njit(*args, **kwargs)


def inline(fn):
    """``njit`` that numba inlines into its caller (``inline="always"``, at numba's own level):
    the per-ray steps of the ray tracer become one flat loop with no calls passing arrays."""
    return njit(inline="always")(fn)


def set_num_threads(n: int) -> None:
    """Number of threads the parallel kernels use (at most ``numba.config.NUMBA_NUM_THREADS``)."""
    numba.set_num_threads(int(n))


def get_num_threads() -> int:
    return numba.get_num_threads()


@contextmanager
def threads(n: int | None):
    """Run the block with ``n`` threads (None: as they are), at most as many as numba started."""
    previous = numba.get_num_threads()
    if n is not None:
        numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    try:
        yield
    finally:
        numba.set_num_threads(previous)

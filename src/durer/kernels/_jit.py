"""The one place where numba's flags are chosen: every kernel module decorates with these
names, bare, and imports nothing from numba itself (tests/kernels/test_jit.py checks).

``njit`` compiles a serial kernel, ``pjit`` a parallel one (``prange`` loops); ``inline`` a
helper that numba inlines into its caller; ``njit_contract`` and ``pjit_contract`` the same
with fused multiply-adds and without zero-division checks. All cache the machine code on disk
so only the first run on a machine pays for compilation. With the
environment variable ``NUMBA_DISABLE_JIT=1`` the same code runs as plain Python, which the
tests use to check kernels against their oracles.
"""

from __future__ import annotations

from contextlib import contextmanager

import numba

from durer.config import JIT_CACHE

__all__ = [
    "get_num_threads", "inline", "njit", "njit_contract", "pjit", "pjit_contract", "prange",
    "set_num_threads", "threads",
]

prange = numba.prange


# Fused multiply-adds ("contract") and no zero-division checks (every division is guarded):
# about 10 % faster in the shading loops; no flag that assumes away inf or NaN.
_CONTRACT = {"fastmath": {"contract"}, "error_model": "numpy"}


def _jit(fn, **flags):
    return numba.njit(cache=JIT_CACHE, nogil=True, **flags)(fn)


def njit(fn):
    """``numba.njit`` with durer's defaults: cached, no fastmath (kernels rely on inf and NaN)."""
    return _jit(fn)


def pjit(fn):
    """``njit`` with ``parallel=True``: its ``prange`` loops run on numba's threads."""
    return _jit(fn, parallel=True)


def njit_contract(fn):
    """``njit`` with fused multiply-adds and numpy's error model (no zero-division checks)."""
    return _jit(fn, **_CONTRACT)


def pjit_contract(fn):
    """``pjit`` with fused multiply-adds and numpy's error model (no zero-division checks)."""
    return _jit(fn, parallel=True, **_CONTRACT)


def inline(fn):
    """``njit`` that numba inlines into its caller (``inline="always"``, at numba's own level):
    a hot step becomes part of its caller's loop, with no call passing arrays. Each inlined
    copy compiles again: kept for the few steps where a call measured slower."""
    return _jit(fn, inline="always")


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

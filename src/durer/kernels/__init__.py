"""All of durer's numba code: plain arrays and scalars in and out.

Kernels import nothing from durer but :mod:`durer.config` and each other. Their public
wrappers, which validate input and allocate outputs, live in :mod:`durer.render` and friends.
"""

from durer.kernels._cache import install as _install_cache

_install_cache()  # durer's kernels are cached beside them (see durer.kernels._cache)

from durer.kernels._jit import get_num_threads, set_num_threads, threads  # noqa: E402 (after the cache)

__all__ = ["get_num_threads", "set_num_threads", "threads"]

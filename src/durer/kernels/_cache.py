"""Where the machine code of durer's kernels is kept: beside them, so that what the install compiled
is what every later process loads.

numba caches a kernel compiled with ``cache=True`` on disk, keyed by its source (a content hash),
its argument types and the CPU. By default it keeps that cache in ``NUMBA_CACHE_DIR`` when the
variable is set, else in ``__pycache__`` beside the module. durer's install (setup.py) compiles
the kernels of the common commands once (``python -m durer.precompile``) into
``durer/kernels/__pycache__``, so a user's first ``durer render`` loads them instead of compiling
for half a minute or more. :class:`KernelCacheLocator`, put first in numba's list of locators,
makes every process look there for durer's own kernels, ``NUMBA_CACHE_DIR`` or not, and keep the
kernels it compiles later there too. Where the installed package cannot be written to (a system
install), its compiled kernels are copied once into a folder of the user's
(``$XDG_CACHE_HOME/durer``, else ``~/.cache/durer``) and that folder is used instead. The
cache survives a reinstall of the same source: its key is the content, not the file's time.

``DURER_KERNEL_CACHE`` chooses otherwise: a folder (durer's kernels are cached there, e.g. a new
one to measure compilation), or ``numba`` (numba's own rule, as for any other package).
"""

from __future__ import annotations

import hashlib
import os
import shutil

from numba.core import caching

__all__ = ["KERNEL_DIR", "KernelCacheLocator", "install"]

KERNEL_DIR = os.path.dirname(os.path.abspath(__file__))  # durer/kernels
SHIPPED = os.path.join(KERNEL_DIR, "__pycache__")  # what the install compiled

# numba 0.68 made these names public; older releases had them private
_InTree = getattr(caching, "InTreeCacheLocator", None) or caching._InTreeCacheLocator
_Impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl


def _writable(folder: str) -> bool:
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError:
        return False
    return os.access(folder, os.W_OK | os.X_OK)


def _user_folder() -> str:
    """A folder of the user's for this installation's kernels, seeded once with the shipped ones."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    tag = hashlib.sha256(KERNEL_DIR.encode()).hexdigest()[:12]
    folder = os.path.join(base, "durer", f"kernels-{tag}")
    if not os.path.isdir(folder) and os.path.isdir(SHIPPED):
        try:
            shutil.copytree(SHIPPED, folder, ignore=shutil.ignore_patterns("*.pyc"))
        except OSError:
            pass  # then numba compiles into it (or, not writable either, its own rule applies)
    return folder


class KernelCacheLocator(_InTree):
    """numba's in-tree locator (``__pycache__`` beside the source, stamped by content), for the
    modules of durer.kernels only, taking precedence over ``NUMBA_CACHE_DIR``."""

    _chosen: str | None = None  # the folder, found once per process

    def __init__(self, py_func, py_file):
        super().__init__(py_func, py_file)
        self._cache_path = self.folder()

    @classmethod
    def folder(cls) -> str:
        if cls._chosen is None:
            chosen = os.environ.get("DURER_KERNEL_CACHE", "")
            if chosen:
                cls._chosen = os.path.join(os.path.abspath(chosen), "kernels")
            elif _writable(SHIPPED):
                cls._chosen = SHIPPED
            else:
                cls._chosen = _user_folder()
        return cls._chosen

    @classmethod
    def from_function(cls, py_func, py_file):
        if os.environ.get("DURER_KERNEL_CACHE") == "numba":
            return None
        if os.path.dirname(os.path.abspath(py_file)) != KERNEL_DIR:
            return None  # not one of durer's kernels: numba's own rule
        return super().from_function(py_func, py_file)  # None where the folder is not writable


def install() -> None:
    """Put KernelCacheLocator first among numba's cache locators (once)."""
    classes = _Impl._locator_classes
    if KernelCacheLocator not in classes:
        classes.insert(0, KernelCacheLocator)

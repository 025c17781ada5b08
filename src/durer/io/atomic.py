"""Atomic file writes: a reader sees the old file or the complete new one, never half of either.

The data goes to a temporary file in the target's own folder (so that the final rename stays on
one file system), is flushed and fsync'ed, and then ``os.replace`` swaps it in. If anything fails
on the way, the temporary file is removed and the target is left as it was.
"""

from __future__ import annotations

import contextlib
import os
import tempfile

__all__ = ["atomic_write", "write_bytes_atomic", "write_text_atomic"]

_UMASK = None


def _umask() -> int:
    """The process umask (read once: reading it means setting it, so do it only once)."""
    global _UMASK
    if _UMASK is None:
        _UMASK = os.umask(0o022)
        os.umask(_UMASK)
    return _UMASK


def _final_mode(path: str) -> int:
    """Permissions for the new file: the replaced file's, else what ``open`` would have given."""
    try:
        return os.stat(path).st_mode & 0o7777
    except OSError:
        return 0o666 & ~_umask()


def _fsync_dir(folder: str) -> None:
    """Make the rename itself durable (POSIX); a no-op where folders cannot be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def atomic_write(path, mode: str = "wb", *, encoding: str | None = None, newline: str | None = None):
    """Open ``path`` for writing so that it is replaced only when the ``with`` block succeeds.

    path : str or os.PathLike, the file to create or replace.
    mode : "wb" (binary, the default) or "w" (text; ``encoding`` defaults to UTF-8).

    Yields the open temporary file. On a normal exit it is flushed, fsync'ed and renamed over
    ``path``; on an exception it is deleted and ``path`` is untouched.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_write supports the write modes 'w' and 'wb', not {mode!r}")
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    binary = "b" in mode
    if not binary and encoding is None:
        encoding = "utf-8"
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    except OSError as e:  # name the file asked for, not the temporary one
        why = (
            f"the folder {folder} does not exist"
            if not os.path.isdir(folder)
            else f"cannot write in {folder} ({e.strerror})"
        )
        raise OSError(e.errno, why, path) from None
    try:
        with os.fdopen(fd, "wb" if binary else "w", encoding=encoding, newline=newline) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _final_mode(path))
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(folder)


def write_bytes_atomic(path, data: bytes) -> None:
    """Replace ``path`` with ``data`` atomically."""
    with atomic_write(path, "wb") as f:
        f.write(data)


def write_text_atomic(path, text: str, encoding: str = "utf-8") -> None:
    """Replace ``path`` with ``text`` (newlines written as they are) atomically."""
    with atomic_write(path, "w", encoding=encoding, newline="") as f:
        f.write(text)

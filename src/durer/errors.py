"""durer's exceptions and warnings.

Every error a user can cause is a :class:`DurerError`. The ones about bad values are also
``ValueError`` so that generic code catching ``ValueError`` keeps working.
"""

from __future__ import annotations

__all__ = [
    "DurerError",
    "DurerWarning",
    "MeshFormatError",
    "SceneError",
    "RenderError",
]


class DurerError(Exception):
    """Base class of every error durer raises on purpose."""


class DurerWarning(UserWarning):
    """Something was wrong but durer carried on (a missing texture, a missing MTL file)."""


class MeshFormatError(DurerError, ValueError):
    """A mesh file is malformed.

    The message names the file and, where known, the line (text formats) or byte offset
    (binary formats): ``bunny.obj:12: face index 40000 out of range (35947 vertices)``.
    """

    def __init__(self, message: str, path=None, line: int | None = None, offset: int | None = None):
        self.path = None if path is None else str(path)
        self.line = line
        self.offset = offset
        where = self.path or "<data>"
        if line is not None:
            where = f"{where}:{line}"
        elif offset is not None:
            where = f"{where}: byte {offset}"
        super().__init__(f"{where}: {message}")
        self.reason = message


class SceneError(DurerError, ValueError):
    """A scene, camera, light or material description is invalid."""


class RenderError(DurerError, ValueError):
    """A render was asked for with settings that cannot work (zero-size image, empty scene, ...)."""

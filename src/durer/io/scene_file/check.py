"""Value checks for scene files: each turns one YAML value into a description value, or raises.

A check is a function ``check(value, at) -> value``; ``at`` is the :class:`At` of the key (file,
line, the object it belongs to, the key), so that every message reads
``scene.yaml:14: light 'key': cutoff_deg must be between 0 and 90 degrees, got 120``.
"""

from __future__ import annotations

import itertools
import math
import numbers

import numpy as np

from durer.errors import SceneError
from durer.math.color import linear_from_srgb

__all__ = [
    "ANY",
    "MAX_DEPTH",
    "At",
    "boolean",
    "choice",
    "color",
    "integer",
    "matrix4",
    "node_name",
    "number",
    "quaternion",
    "scale3",
    "scene_error",
    "text",
    "times",
    "vector",
]

#: Marks a key whose value the caller converts itself, rather than a check.
ANY = object()

#: How deep nodes may nest (a guard against runaway recursion, not a modelling limit).
MAX_DEPTH = 200


def scene_error(source, line, message) -> SceneError:
    """A SceneError whose message starts with ``file:line:``; it keeps ``path`` and ``line``."""
    where = str(source or "<scene>")
    if line is not None:
        where = f"{where}:{line}"
    err = SceneError(f"{where}: {message}")
    err.path, err.line = source, line
    return err


class At:
    """Where a value stands: the file, its line, the object it is a key of, and the key."""

    def __init__(self, source, line, who: str, key: str):
        self.source, self.line, self.who, self.key = source, line, who, key

    def error(self, message: str) -> SceneError:
        """``file:line: who: key message``."""
        return scene_error(self.source, self.line, f"{self.who}: {self.key} {message}")


def _is_number(v) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def _show(v) -> str:
    return repr(v) if isinstance(v, str) else str(v).replace("'", "")


def number(lo=None, hi=None, *, lo_open=False, hi_open=False, unit=""):
    """A finite real number within [lo, hi] (ends open where asked); ``unit`` for messages."""

    def check(v, at):
        if not _is_number(v) or not math.isfinite(v):
            raise at.error(f"must be a finite number, got {_show(v)}")
        v = float(v)
        low_bad = lo is not None and (v < lo or (lo_open and v == lo))
        high_bad = hi is not None and (v > hi or (hi_open and v == hi))
        if low_bad or high_bad:
            tail = f" {unit}" if unit else ""
            if lo is not None and hi is not None:
                raise at.error(f"must be between {lo:g} and {hi:g}{tail}, got {v:g}")
            if lo is not None:
                raise at.error(f"must be {'>' if lo_open else '>='} {lo:g}{tail}, got {v:g}")
            raise at.error(f"must be {'<' if hi_open else '<='} {hi:g}{tail}, got {v:g}")
        return v

    return check


def integer(lo=None):
    def check(v, at):
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise at.error(f"must be an integer, got {_show(v)}")
        if lo is not None and v < lo:
            raise at.error(f"must be an integer >= {lo}, got {v}")
        return int(v)

    return check


def vector(n: int, *, nonzero=False):
    """n finite numbers, as a list of floats."""

    def check(v, at):
        if not isinstance(v, list) or len(v) != n or not all(_is_number(x) for x in v):
            raise at.error(f"must be a list of {n} numbers, got {_show(v)}")
        out = [float(x) for x in v]
        if not all(math.isfinite(x) for x in out):
            raise at.error(f"must be finite, got {_show(v)}")
        if nonzero and not any(out):
            raise at.error("must not be the zero vector")
        return out

    return check


def scale3(v, at):
    """A scale: one number (uniform) or three, none of them zero."""
    s = [number()(v, at)] * 3 if _is_number(v) else vector(3)(v, at)
    if any(x == 0 for x in s):
        raise at.error(f"must not be zero along any axis (it would flatten the subtree), got {_show(v)}")
    return s


def color(v, at):
    """Linear RGB: three numbers >= 0, one number (a grey), or '#rrggbb' (sRGB, linearised)."""
    if isinstance(v, str):
        s = v.strip()
        if len(s) == 7 and s[0] == "#":
            try:
                rgb = [int(s[i : i + 2], 16) / 255.0 for i in (1, 3, 5)]
            except ValueError:
                rgb = None
            if rgb is not None:
                return [float(x) for x in linear_from_srgb(np.array(rgb))]
        raise at.error(f"must be linear RGB [r, g, b], a grey level, or '#rrggbb', got {v!r}")
    if _is_number(v):
        v = [v, v, v]
    rgb = vector(3)(v, at)
    if any(x < 0 for x in rgb):
        raise at.error(f"must be non-negative, got {_show(v)}")
    return rgb


def boolean(v, at):
    if not isinstance(v, bool):
        raise at.error(f"must be true or false, got {_show(v)}")
    return v


def choice(*options):
    def check(v, at):
        if v not in options or not isinstance(v, str):
            raise at.error(f"must be one of {', '.join(options)}, got {_show(v)}")
        return v

    return check


def text(v, at):
    if not isinstance(v, str) or not v:
        raise at.error(f"must be a non-empty string, got {_show(v)}")
    return v


def node_name(v, at):
    """A name usable in scene paths: a non-empty string without '/'."""
    if not isinstance(v, str) or not v or "/" in v:
        raise at.error(f"must be a non-empty string without '/', got {_show(v)}")
    return v


def quaternion(v, at):
    """(w, x, y, z), normalised (kept as written when already unit to 1e-12, so that writing
    and reading a file gives the same numbers)."""
    q = np.asarray(vector(4)(v, at))
    n = float(np.linalg.norm(q))
    if n < 1e-12:
        raise at.error("must not be the zero quaternion")
    return q.tolist() if abs(n - 1.0) < 1e-12 else (q / n).tolist()


def matrix4(v, at):
    """A 4x4 matrix: four rows of four numbers (row-major, acting on column vectors)."""
    rows = v if isinstance(v, list) and len(v) == 4 and all(isinstance(r, list) for r in v) else None
    if rows is None and isinstance(v, list) and len(v) == 16:
        rows = [v[i : i + 4] for i in range(0, 16, 4)]
    if rows is None or not all(len(r) == 4 and all(_is_number(x) for x in r) for r in rows):
        raise at.error("must be four rows of four numbers")
    m = np.array(rows, dtype=np.float64)
    if not np.all(np.isfinite(m)):
        raise at.error("must be finite")
    if abs(np.linalg.det(m)) < 1e-300:
        raise at.error("must be invertible")
    return m.tolist()


def times(v, at):
    """Key times in seconds: a non-empty list of strictly increasing finite numbers."""
    if not isinstance(v, list) or not v or not all(_is_number(x) for x in v):
        raise at.error(f"must be a non-empty list of numbers (seconds), got {_show(v)}")
    t = [float(x) for x in v]
    if not all(math.isfinite(x) for x in t) or any(b <= a for a, b in itertools.pairwise(t)):
        raise at.error("must be finite and strictly increasing")
    return t

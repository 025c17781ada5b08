"""Turning per-corner index tuples (OBJ's v/vt/vn, VRML's coordIndex/texCoordIndex/...) into
per-vertex attributes, splitting a position wherever its corners disagree (a UV seam).
"""

from __future__ import annotations

import numpy as np

__all__ = ["split_corners", "rows_at"]


def rows_at(table: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``table[idx]`` : (len(idx), k) float64, zeros where ``idx`` is -1 or past the table
    (a vertex with no such attribute, an unused position)."""
    ok = (idx >= 0) & (idx < len(table))
    rows = table[np.where(ok, idx, 0)] if len(table) else np.zeros((len(idx), table.shape[1]))
    return np.where(ok[:, None], rows, 0.0)


def _dense_ids(cols: list[np.ndarray]) -> np.ndarray:
    """(c,) int64 ids, equal exactly where every column of ``cols`` is equal (-1 allowed)."""
    ids = np.zeros(len(cols[0]), dtype=np.int64)
    for col in cols:
        span = int(col.max()) + 2 if len(col) else 1
        _, ids = np.unique(ids * span + (col + 1), return_inverse=True)
        ids = ids.reshape(-1)
    return ids


def split_corners(n_positions: int, pos: np.ndarray, attrs: list[np.ndarray]):
    """One vertex per distinct (position, attribute indices) combination.

    n_positions : number of positions; every position is kept, unused ones too.
    pos : (c,) int64 position index of each corner.
    attrs : list of (c,) int64 attribute indices per corner (-1 where a corner has none).
    Returns (vertex_of_corner : (c,) int64, vertex_pos : (n,) int64, vertex_attrs : list of
    (n,) int64), vertices ordered by position, then by attribute indices. When no position has
    two different combinations, n == n_positions and vertex_pos is the identity.
    """
    attrs = [a for a in attrs if a is not None]
    if not attrs:
        return pos, np.arange(n_positions, dtype=np.int64), []
    combo = _dense_ids(attrs)
    n_combo = int(combo.max()) + 1 if len(combo) else 0
    # each position's set of combinations; unused positions get a combination of their own
    used = np.zeros(n_positions, dtype=bool)
    used[pos] = True
    spare = np.flatnonzero(~used)
    key = np.concatenate((pos * (n_combo + 1) + combo, spare * (n_combo + 1) + n_combo))
    uniq, inverse = np.unique(key, return_inverse=True)
    vertex_pos = uniq // (n_combo + 1)
    vertex_combo = uniq % (n_combo + 1)
    vertex_of_corner = inverse.reshape(-1)[: len(pos)]
    # attribute index of each combination (spare positions: -1)
    first = np.full(n_combo + 1, -1, dtype=np.int64)
    first[combo[::-1]] = np.arange(len(combo))[::-1]  # any corner with that combination
    out = []
    for a in attrs:
        table = np.append(a[first[:-1]], -1) if n_combo else np.full(1, -1, np.int64)
        out.append(table[vertex_combo])
    return vertex_of_corner, vertex_pos, out

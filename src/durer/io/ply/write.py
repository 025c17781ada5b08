"""PLY writer: binary little-endian by default, ASCII on request.

Vertex x y z (float32, or float64 with ``double=True``), nx ny nz, s t, and red green blue
[alpha] as uchar; faces as ``list uchar int vertex_indices``. Groups and materials have no
place in PLY and are not written.
"""

from __future__ import annotations

import numpy as np

from durer.geometry.mesh import TriangleMesh
from durer.io.atomic import atomic_write

__all__ = ["write_ply"]


def _vertex_layout(mesh: TriangleMesh, real: str):
    """[(property name, PLY type, numpy code)] and the (n, k) float table behind them."""
    names = [("x", "y", "z")]
    cols = [mesh.vertices]
    if mesh.normals is not None:
        names.append(("nx", "ny", "nz"))
        cols.append(mesh.normals)
    if mesh.uvs is not None:
        names.append(("s", "t"))
        cols.append(mesh.uvs)
    layout = [(n, real) for group in names for n in group]
    table = np.hstack(cols) if cols else np.zeros((0, 3))
    colours = None
    if mesh.colors is not None:
        chans = ("red", "green", "blue", "alpha")[: mesh.colors.shape[1]]
        layout += [(c, "uchar") for c in chans]
        colours = np.clip(np.rint(mesh.colors * 255.0), 0, 255).astype(np.uint8)
    return layout, table, colours


def _header(mesh, layout, fmt: str) -> bytes:
    lines = ["ply", f"format {fmt} 1.0", "comment written by durer"]
    if mesh.name:
        lines.append(f"comment name {' '.join(str(mesh.name).split())}")
    lines.append(f"element vertex {mesh.n_vertices}")
    lines += [f"property {t} {n}" for n, t in layout]
    lines += [f"element face {mesh.n_faces}", "property list uchar int vertex_indices", "end_header"]
    return ("\n".join(lines) + "\n").encode("ascii")


def _binary_body(mesh, layout, table, colours, real_code) -> bytes:
    vdt = np.dtype([(n, "u1" if t == "uchar" else real_code) for n, t in layout])
    v = np.zeros(mesh.n_vertices, dtype=vdt)
    k = table.shape[1]
    for j, (n, _) in enumerate(layout[:k]):
        v[n] = table[:, j]
    for j, (n, _) in enumerate(layout[k:]):
        v[n] = colours[:, j]
    f = np.zeros(mesh.n_faces, dtype=[("n", "u1"), ("i", "<i4", (3,))])
    f["n"] = 3
    f["i"] = mesh.faces
    return v.tobytes() + f.tobytes()


def _ascii_body(mesh, table, colours, double: bool) -> bytes:
    rows = table if double else table.astype(np.float32).astype(np.float64)
    line = " ".join(["%r"] * rows.shape[1])
    if colours is not None:
        line += " %d" * colours.shape[1]
        flat = [x for r, c in zip(rows.tolist(), colours.tolist()) for x in r + c]
    else:
        flat = rows.ravel().tolist()
    body = ((line + "\n") * len(rows)) % tuple(flat) if len(rows) else ""
    body += ("3 %d %d %d\n" * mesh.n_faces) % tuple(mesh.faces.ravel().tolist()) if mesh.n_faces else ""
    return body.encode("ascii")


def write_ply(mesh: TriangleMesh, path, *, ascii: bool = False, double: bool | None = None):
    """Write ``mesh`` as a PLY file at ``path``, atomically.

    ascii : write text instead of binary little-endian.
    double : store coordinates, normals and uvs as float64 ("double"); the default is float32
        for binary files and float64 for ASCII ones (written at repr precision, so an ASCII
        round trip is exact).
    """
    double = ascii if double is None else double
    real, code = ("double", "<f8") if double else ("float", "<f4")
    layout, table, colours = _vertex_layout(mesh, real)
    fmt = "ascii" if ascii else "binary_little_endian"
    body = _ascii_body(mesh, table, colours, double) if ascii else _binary_body(mesh, layout, table, colours, code)
    with atomic_write(path, "wb") as f:
        f.write(_header(mesh, layout, fmt))
        f.write(body)

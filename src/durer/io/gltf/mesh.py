"""glTF 2.0 mesh primitives <-> durer TriangleMesh.

Read: POSITION, NORMAL, TEXCOORD_0 and COLOR_0 (any component type, normalized integers
scaled, strided or sparse), indices of any unsigned type (none: 0..n-1). Modes 4 (triangles),
5 (triangle strip, alternate triangles flipped so all keep the strip's winding, degenerate ones
dropped) and 6 (triangle fan) become triangles; points and lines (modes 0-3) have no surface
and are skipped with a warning. glTF's texture coordinates start at the image's top left, durer's
at the bottom left: v becomes 1 - v (and back when writing).

Morph targets (``targets``, glTF 2.0 3.7.2.2) are applied with the weights the file gives for a
static mesh (the node's ``weights``, else the mesh's, else zeros): POSITION, NORMAL, TEXCOORD_0
and COLOR_0 each become base + sum_i w_i delta_i (normals renormalised), the mesh as authored.

Write: positions, normals, texture coordinates and colours as float32 (glTF has no float64),
indices as uint16 or uint32.
"""

from __future__ import annotations

import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import TriangleMesh
from durer.io.gltf.data import BufferBuilder, GltfFile

__all__ = ["fan_triangles", "read_primitive", "strip_triangles", "write_primitive"]

_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_MODES = {
    0: "points",
    1: "lines",
    2: "line loop",
    3: "line strip",
    4: "triangles",
    5: "triangle strip",
    6: "triangle fan",
}


def strip_triangles(idx: np.ndarray) -> np.ndarray:
    """(n - 2, 3) triangles of a strip: {v_i, v_i+1+i%2, v_i+2-i%2} (glTF 2.0, 3.7.2.1)."""
    n = len(idx) - 2
    if n <= 0:
        return np.zeros((0, 3), np.int64)
    i = np.arange(n)
    odd = i % 2
    return np.stack([idx[i], idx[i + 1 + odd], idx[i + 2 - odd]], axis=1)


def fan_triangles(idx: np.ndarray) -> np.ndarray:
    """(n - 2, 3) triangles of a fan: {v_i+1, v_i+2, v_0}."""
    n = len(idx) - 2
    if n <= 0:
        return np.zeros((0, 3), np.int64)
    i = np.arange(n)
    return np.stack([idx[i + 1], idx[i + 2], np.full(n, idx[0])], axis=1)


_MORPHED = {"POSITION": (3,), "NORMAL": (3,), "TEXCOORD_0": (2,), "COLOR_0": (3, 4)}


def _attribute(f: GltfFile, attrs, key, widths, n, where):
    """(n, width) values of attribute ``key`` of ``attrs`` (at ``where``), or None."""
    if key not in attrs:
        return None
    a = f.accessor(attrs[key], f"{where}.{key}")
    if a.shape[1] not in widths or len(a) != n:
        raise f.error(
            f"{where}.{key}",
            f"expected {n} elements of {' or '.join(map(str, widths))} components, got shape {a.shape}",
        )
    if not np.all(np.isfinite(a)):
        raise f.data_error(f"{where}.{key}", "holds values that are not finite")
    return a


def _morph(f: GltfFile, prim, where, base: dict, weights) -> dict:
    """``base`` attributes (key -> (n, k) array) plus the weighted deltas of the targets."""
    targets = f.list_of(prim, "targets", where)
    if not targets or not any(weights):
        return base
    if len(weights) != len(targets):
        raise f.error(where, f"{len(targets)} morph targets but {len(weights)} weights")
    out = {k: None if v is None else v.astype(np.float64) for k, v in base.items()}
    n = len(base["POSITION"])
    for i, (w, t) in enumerate(zip(weights, targets)):
        here = f"{where}.targets[{i}]"
        if not isinstance(t, dict):
            raise f.error(here, "must be a JSON object")
        for key, widths in _MORPHED.items():
            d = _attribute(f, t, key, widths, n, here) if w and out[key] is not None else None
            if d is not None:
                if d.shape[1] != out[key].shape[1]:
                    raise f.error(
                        f"{here}.{key}", f"has {d.shape[1]} components, the base attribute {out[key].shape[1]}"
                    )
                out[key] = out[key] + w * d
    if out["NORMAL"] is not None:
        length = np.linalg.norm(out["NORMAL"], axis=1, keepdims=True)
        out["NORMAL"] = np.divide(out["NORMAL"], length, out=np.zeros_like(out["NORMAL"]), where=length > 0)
    return out


def _faces(f: GltfFile, prim, n, where):
    mode = prim.get("mode", 4)
    if isinstance(mode, bool) or not isinstance(mode, int) or mode not in _MODES:
        raise f.error(where, f"unknown mode {mode!r}")
    if mode < 4:
        warnings.warn(
            f"{f.path}: {where}: {_MODES[mode]} skipped (durer draws surfaces only)", DurerWarning, stacklevel=4
        )
        return None
    if "indices" in prim:
        idx = f.accessor(prim["indices"], f"{where}.indices", normalize=False)
        if idx.shape[1] != 1 or not np.issubdtype(idx.dtype, np.integer):
            raise f.error(f"{where}.indices", "must be a SCALAR accessor of unsigned integers")
        idx = idx[:, 0]
        if len(idx) and (idx.min() < 0 or idx.max() >= n):
            raise MeshFormatError(f"{where}.indices: index {int(idx.max())} out of range ({n} vertices)", f.path)
    else:
        idx = np.arange(n, dtype=np.int64)
    if mode == 4:
        if len(idx) % 3:
            raise MeshFormatError(f"{where}: {len(idx)} indices is not a multiple of 3", f.path)
        tris = idx.reshape(-1, 3)
    else:
        tris = strip_triangles(idx) if mode == 5 else fan_triangles(idx)
        ok = (tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 0] != tris[:, 2])
        tris = tris[ok]  # strips join with degenerate triangles: they draw nothing
    return tris


def read_primitive(f: GltfFile, prim: dict, where: str, name: str, weights=()) -> TriangleMesh | None:
    """The TriangleMesh of one primitive, its morph targets applied with ``weights`` (floats,
    one per target; empty: none), or None when it draws no surface (points, lines)."""
    if not isinstance(prim, dict):
        raise f.error(where, "must be a JSON object")
    for ext in f.dict_of(prim, "extensions", where):
        if ext in ("KHR_draco_mesh_compression", "EXT_meshopt_compression"):
            raise f.error(where, f"compressed geometry ({ext}) is not supported")
    f.required(prim, "attributes", where)
    attrs = f.dict_of(prim, "attributes", where)
    if "POSITION" not in attrs:
        raise f.error(f"{where}.attributes", "missing POSITION")
    pos = f.accessor(attrs["POSITION"], f"{where}.attributes.POSITION")
    if pos.shape[1] != 3:
        raise f.error(f"{where}.attributes.POSITION", "must be a VEC3 accessor")
    if not np.all(np.isfinite(pos)):
        raise f.data_error(f"{where}.attributes.POSITION", "holds values that are not finite")
    n = len(pos)
    faces = _faces(f, prim, n, where)
    if faces is None:
        return None
    a = {key: _attribute(f, attrs, key, widths, n, f"{where}.attributes") for key, widths in _MORPHED.items()}
    a = _morph(f, prim, where, a, weights)
    uv = a["TEXCOORD_0"]
    if uv is not None:
        uv = np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])
    colors = a["COLOR_0"]
    if colors is not None:
        colors = np.clip(colors, 0.0, None)
    return TriangleMesh(a["POSITION"], faces, normals=a["NORMAL"], uvs=uv, colors=colors, name=name)


def write_primitive(buf: BufferBuilder, mesh: TriangleMesh, faces: np.ndarray | None = None) -> dict:
    """The JSON of a triangles primitive for ``mesh`` (or only its ``faces`` (m, 3)), its arrays
    appended to ``buf``. Vertices the faces do not use are dropped."""
    faces = mesh.faces if faces is None else faces
    used = np.arange(mesh.n_vertices)
    if faces is not mesh.faces:
        used, inverse = np.unique(faces, return_inverse=True)
        faces = inverse.reshape(-1, 3)
    attrs = {"POSITION": buf.accessor(mesh.vertices[used], target=_ARRAY_BUFFER, bounds=True)}
    if mesh.normals is not None:
        attrs["NORMAL"] = buf.accessor(mesh.normals[used], target=_ARRAY_BUFFER)
    if mesh.uvs is not None:
        uv = mesh.uvs[used]
        attrs["TEXCOORD_0"] = buf.accessor(np.column_stack([uv[:, 0], 1.0 - uv[:, 1]]), target=_ARRAY_BUFFER)
    if mesh.colors is not None:
        attrs["COLOR_0"] = buf.accessor(mesh.colors[used], target=_ARRAY_BUFFER)
    itype = np.uint16 if len(used) < 65536 else np.uint32
    return {
        "attributes": attrs,
        "mode": 4,
        "indices": buf.accessor(faces.reshape(-1), dtype=itype, target=_ELEMENT_ARRAY_BUFFER),
    }

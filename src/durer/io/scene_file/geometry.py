"""The geometry a scene description names, as triangle meshes: mesh files (relative to the scene
file), meshes held as data, meshes built from durer.geometry.primitives (the analytic shapes, as the
rasterizer tessellates them, are durer.geometry.shapes.tessellate)."""

from __future__ import annotations

import os

from durer.errors import DurerError, SceneError
from durer.geometry import primitives as prim
from durer.geometry.mesh import TriangleMesh
from durer.geometry.pointcloud import LineSet, PointCloud

__all__ = ["geometry_mesh", "resolve_path", "source_folder"]

_PRIMITIVES = {
    "uv_sphere": prim.uv_sphere,
    "icosphere": prim.icosphere,
    "cylinder": prim.cylinder,
    "cone": prim.cone,
    "torus": prim.torus,
    "grid": prim.plane_grid,
    "cuboid": prim.box,
}


def source_folder(description: dict) -> str:
    """The folder a description's file references are relative to."""
    src = description.get("_source")
    return os.path.dirname(os.path.abspath(src)) if src else os.getcwd()


def resolve_path(ref: str, folder: str) -> str:
    """A file reference from a scene file, made absolute against the scene's folder."""
    ref = os.path.expanduser(ref)
    return ref if os.path.isabs(ref) else os.path.normpath(os.path.join(folder, ref))


def _params(geom: dict) -> dict:
    return {k: v for k, v in geom.items() if k not in ("type", "uv_scale", "name") and not k.startswith("_")}


def geometry_mesh(geom: dict, folder: str, *, cache: dict | None = None) -> TriangleMesh:
    """The TriangleMesh of a mesh or primitive geometry dict (see durer.io.scene_file).

    Mesh files are read with durer.io.load (once per path when ``cache`` is given); ``uv_scale``
    multiplies the texture coordinates (a texture repeated that many times).
    """
    kind = geom.get("type")
    if kind in ("points", "lines"):  # a PointCloud or a LineSet an importer made
        want = PointCloud if kind == "points" else LineSet
        if not isinstance(geom.get("data"), want):
            raise SceneError(f"{kind} data must be a {want.__name__}, got {type(geom.get('data')).__name__}")
        return geom["data"]
    if kind == "mesh" and "data" in geom:
        mesh = geom["data"]
        if not isinstance(mesh, TriangleMesh):
            raise SceneError(f"mesh data must be a TriangleMesh, got {type(mesh).__name__}")
    elif kind == "mesh":
        from durer.io.registry import load

        path = resolve_path(geom["file"], folder)
        if cache is not None and path in cache:
            mesh = cache[path]
        else:
            if not os.path.exists(path):
                raise SceneError(f"mesh file {geom['file']!r} not found (looked for {path})")
            mesh = load(path)
            if cache is not None:
                cache[path] = mesh
    elif kind in _PRIMITIVES:
        try:
            mesh = _PRIMITIVES[kind](**_params(geom))
        except (DurerError, TypeError) as e:
            raise SceneError(f"{kind}: {e}") from None
    else:
        raise SceneError(f"geometry type {kind!r} is not a mesh (mesh, {', '.join(_PRIMITIVES)})")
    k = geom.get("uv_scale")
    if k is not None and mesh.uvs is not None:
        mesh = TriangleMesh(
            mesh.vertices,
            mesh.faces,
            normals=mesh.normals,
            uvs=mesh.uvs * k,
            colors=mesh.colors,
            face_groups=mesh.face_groups,
            group_names=mesh.group_names,
            materials=mesh.materials,
            name=mesh.name,
        )
    return mesh

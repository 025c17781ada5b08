"""Geometric data and the quantities derived from it: meshes, polygons, primitives, point clouds."""

from durer.geometry.mesh import MeshMaterial, TriangleMesh, concatenate
from durer.geometry.pointcloud import PointCloud, sample_point_cloud
from durer.geometry.primitives import box, cone, cylinder, icosphere, plane_grid, torus, uv_sphere
from durer.geometry.sampling import sample_surface

__all__ = [
    "TriangleMesh",
    "MeshMaterial",
    "concatenate",
    "PointCloud",
    "sample_point_cloud",
    "sample_surface",
    "box",
    "uv_sphere",
    "icosphere",
    "cylinder",
    "cone",
    "torus",
    "plane_grid",
]

"""Varying interpolation: per-vertex attributes blended at fragments by their barycentrics.

This is the generic step between rasterization and a fragment shader: a user's numpy shader
receives its varyings through it (a G-buffer of interpolated attributes).
"""

from __future__ import annotations

import math

from durer.kernels._jit import pjit, pjit_contract, prange

__all__ = ["interpolate_kernel", "normals_kernel"]


@pjit
def interpolate_kernel(face, bary, faces, attribute, out):
    """out[i] = sum_c bary[i, c] * attribute[faces[face[i], c]].

    face : (F,) int32 face of each fragment; bary : (F, 3) float32 or float64 barycentrics;
    faces : (M, 3) int32; attribute : (N, k) float32 or float64; out : (F, k), filled.
    """
    k = attribute.shape[1]
    for i in prange(face.shape[0]):
        f = face[i]
        a = faces[f, 0]
        b = faces[f, 1]
        c = faces[f, 2]
        w0 = bary[i, 0]
        w1 = bary[i, 1]
        w2 = bary[i, 2]
        for j in range(k):
            out[i, j] = w0 * attribute[a, j] + w1 * attribute[b, j] + w2 * attribute[c, j]


@pjit_contract
def normals_kernel(face, bary, positions, normals, faces, out):
    """Interpolated vertex normals, renormalised; out : (F, 3) float32, filled.

    face (F,) int; bary (F, 3) float32; positions, normals (N, 3) float64; faces (M, 3) int.
    Where the interpolated normal vanishes, the face's geometric normal (counter-clockwise),
    and (0, 0, 1) for a degenerate face.
    """
    for i in prange(face.shape[0]):
        f = face[i]
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        w0, w1, w2 = float(bary[i, 0]), float(bary[i, 1]), float(bary[i, 2])
        nx = w0 * normals[a, 0] + w1 * normals[b, 0] + w2 * normals[c, 0]
        ny = w0 * normals[a, 1] + w1 * normals[b, 1] + w2 * normals[c, 1]
        nz = w0 * normals[a, 2] + w1 * normals[b, 2] + w2 * normals[c, 2]
        s = nx * nx + ny * ny + nz * nz
        if not s > 1e-300:
            ex, ey, ez = (positions[b, 0] - positions[a, 0], positions[b, 1] - positions[a, 1],
                          positions[b, 2] - positions[a, 2])
            gx, gy, gz = (positions[c, 0] - positions[a, 0], positions[c, 1] - positions[a, 1],
                          positions[c, 2] - positions[a, 2])
            nx, ny, nz = ey * gz - ez * gy, ez * gx - ex * gz, ex * gy - ey * gx
            s = nx * nx + ny * ny + nz * nz
            if not s > 1e-300:
                nx, ny, nz, s = 0.0, 0.0, 1.0, 1.0
        k = 1.0 / math.sqrt(s)
        out[i, 0] = nx * k
        out[i, 1] = ny * k
        out[i, 2] = nz * k

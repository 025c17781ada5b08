"""Reflection, refraction (Snell's law) and Schlick's Fresnel approximation, for unit vectors.

Reflection R = D - 2 (N.D) N. Refraction by Snell's law n1 sin t1 = n2 sin t2 with
eta = n1 / n2: T = eta D + (eta cos_i - sqrt(k)) N, k = 1 - eta^2 (1 - cos_i^2); k < 0 is total
internal reflection. Schlick's F = R0 + (1 - R0)(1 - cos)^5, cos on the optically thinner side.
"""

from __future__ import annotations

import math

from durer.kernels._jit import njit

__all__ = [
    "reflect",
    "refract",
    "schlick",
]


@njit
def reflect(dx, dy, dz, nx, ny, nz):
    """R = D - 2 (N.D) N."""
    k = 2.0 * (nx * dx + ny * dy + nz * dz)
    return dx - k * nx, dy - k * ny, dz - k * nz


@njit
def refract(dx, dy, dz, nx, ny, nz, eta):
    """Snell: unit D through a surface with unit N facing it (N.D < 0), eta = n1 / n2.

    Returns (tx, ty, tz, cos_t, ok); ok is False on total internal reflection."""
    cos_i = -(nx * dx + ny * dy + nz * dz)
    k = 1.0 - eta * eta * (1.0 - cos_i * cos_i)
    if k < 0.0:
        return 0.0, 0.0, 0.0, 0.0, False
    cos_t = math.sqrt(k)
    a = eta * cos_i - cos_t
    return eta * dx + a * nx, eta * dy + a * ny, eta * dz + a * nz, cos_t, True


@njit
def schlick(cos_i, cos_t, n1, n2):
    """Schlick's Fresnel reflectance; the cosine is taken on the thinner side."""
    r0 = (n1 - n2) / (n1 + n2)
    r0 *= r0
    c = 1.0 - (cos_i if n1 <= n2 else cos_t)
    return r0 + (1.0 - r0) * c * c * c * c * c

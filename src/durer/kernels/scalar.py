"""The lighting equation's per-point pieces, shared by the rasterizer's scalar path
(durer.kernels.shade) and the ray tracer (durer.kernels.lighting): one light's term, its
direction and attenuation, the integer power, the checkerboard parity, clamping.

One light's term, with N, V unit, L the unit direction to the light and att its attenuation
times spot factor (see :func:`light_dir`):

    D_L = kd max(N.L, 0) att I_L,    Spec_L = ks [N.L > 0] spec^n att I_L

spec = max(R.V, 0), R = 2 (N.L) N - L (Phong) or max(N.H, 0), H = normalize(L + V) (Blinn).
The specular colour is left out: callers multiply the sum over the lights by it once.
durer.kernels.deferred is the one vectorised copy of these formulas (tested equal).
"""

from __future__ import annotations

import math

import numpy as np

from durer.kernels import layout as L
from durer.kernels._jit import inline, njit
from durer.kernels.shapes import MISS

__all__ = [
    "checker_odd", "clamp01", "ipow", "light_dir", "light_term", "power", "unit3",
    "whole_exponent",
]

MAX_WHOLE = 1024.0  # exponents up to this, when whole, are taken by repeated squaring


@njit
def ipow(x, n):
    """x ** n for an integer n >= 0 by repeated squaring (x ** 0 = 1, also for x = 0)."""
    r = 1.0
    while n:
        if n & 1:
            r *= x
        x *= x
        n >>= 1
    return r


@njit
def whole_exponent(e):
    """int(e) where e is a whole number in [0, MAX_WHOLE], else -1 (take the float **)."""
    if e >= 0.0 and e <= MAX_WHOLE and e == np.floor(e):
        return int(e)
    return -1


@njit
def power(x, e):
    """x ** e for x >= 0: by squaring when e is a whole number in [0, 1024], else float **.
    A float ** costs about a third of a fragment's shading."""
    n = whole_exponent(e)
    return ipow(x, n) if n >= 0 else x ** e


@njit
def unit3(x, y, z, fx, fy, fz):
    """(x, y, z) normalised, or the fallback (fx, fy, fz) where it has no length."""
    s = x * x + y * y + z * z
    if not s > 1e-300:
        return fx, fy, fz
    k = 1.0 / math.sqrt(s)
    return x * k, y * k, z * k


@njit
def clamp01(x):
    return min(max(x, 0.0), 1.0)


@njit
def checker_odd(u, v, scale):
    """Whether (u, v) lies on an odd square of the checkerboard of squares 1/scale in uv:
    floor(u s) + floor(v s) odd (floats: no int overflow; NaN counts as even)."""
    k = np.floor(u * scale) + np.floor(v * scale)
    return k - 2.0 * np.floor(0.5 * k) == 1.0


@inline
def light_dir(lights, li, px, py, pz, nx, ny, nz):
    """(unit direction to light li (3), its distance, attenuation times spot factor) at point
    p with unit normal n; the distance is MISS for a directional light, the factor 0 outside a
    spot's cone. A point light touching the surface lights it head-on.

    att = 1 / (kc + kl d + kq d^2); the cone is 0 where cos(angle to the axis) < cos_cutoff,
    cos^spot_exponent inside."""
    if int(lights[li, L.L_TYPE]) == L.LIGHT_DIRECTIONAL:
        return -lights[li, L.L_DIRECTION], -lights[li, L.L_DIRECTION + 1], \
            -lights[li, L.L_DIRECTION + 2], MISS, 1.0
    lx = lights[li, L.L_POSITION] - px
    ly = lights[li, L.L_POSITION + 1] - py
    lz = lights[li, L.L_POSITION + 2] - pz
    d = math.sqrt(lx * lx + ly * ly + lz * lz)
    if d > 0.0:
        lx /= d
        ly /= d
        lz /= d
    else:  # the light touches the surface: light it head-on
        lx, ly, lz = nx, ny, nz
    att = 1.0
    kc, kl, kq = lights[li, L.L_KC], lights[li, L.L_KL], lights[li, L.L_KQ]
    if kl != 0.0 or kq != 0.0 or kc != 1.0:  # the default (1, 0, 0) needs no division
        den = kc + kl * d + kq * d * d
        att = 1.0 / den if den > 1e-300 else 1e300  # kc = 0 with the light on the surface
    if int(lights[li, L.L_TYPE]) == L.LIGHT_SPOT:
        cos_a = -(lx * lights[li, L.L_DIRECTION] + ly * lights[li, L.L_DIRECTION + 1]
                  + lz * lights[li, L.L_DIRECTION + 2])
        if cos_a < lights[li, L.L_COS_CUTOFF]:
            return lx, ly, lz, d, 0.0
        att *= power(cos_a, lights[li, L.L_SPOT_EXPONENT])
    return lx, ly, lz, d, att


@inline
def light_term(lights, li, px, py, pz, nx, ny, nz, vx, vy, vz, kd, ks, blinn, ishin, shin):
    """One light's (D_L (3), Spec_L (3) without the specular colour, L (3), distance): see
    the module notes. blinn: Blinn's half vector, else Phong's R.V; ishin the
    :func:`whole_exponent` of the shininess shin. All zero where N.L <= 0 or att = 0."""
    lx, ly, lz, dist, att = light_dir(lights, li, px, py, pz, nx, ny, nz)
    ndl = nx * lx + ny * ly + nz * lz
    if ndl <= 0.0 or att == 0.0:  # [N.L > 0] gates the specular too
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, lx, ly, lz, dist
    ir = att * lights[li, L.L_COLOR]
    ig = att * lights[li, L.L_COLOR + 1]
    ib = att * lights[li, L.L_COLOR + 2]
    dr, dg, db = kd * ndl * ir, kd * ndl * ig, kd * ndl * ib
    if ks == 0.0:
        return dr, dg, db, 0.0, 0.0, 0.0, lx, ly, lz, dist
    if blinn:
        hx, hy, hz = unit3(lx + vx, ly + vy, lz + vz, nx, ny, nz)
        base = nx * hx + ny * hy + nz * hz
    else:  # R.V, R = 2 (N.L) N - L
        base = 2.0 * ndl * (nx * vx + ny * vy + nz * vz) - (lx * vx + ly * vy + lz * vz)
    base = max(base, 0.0)  # no early out: max(R.V, 0)^0 is 1
    k = ks * (ipow(base, ishin) if ishin >= 0 else base ** shin)
    return dr, dg, db, k * ir, k * ig, k * ib, lx, ly, lz, dist

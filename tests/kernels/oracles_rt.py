"""Slow, obviously right references for the ray tracer.

Written from the definitions, not from the kernels: every triangle tried for every ray, the
ellipsoid as a world-space quadric, and a Whitted tracer as the textbook recursion (plain
Python, one ray at a time, its own camera rays and lighting).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# --- triangles ------------------------------------------------------------------------------------


def brute_first(positions, faces, origins, directions, t_min=0.0, t_max=np.inf):
    """Closest hit of every ray against every triangle (Moller-Trumbore, no tolerance).

    Returns t (r,) (inf on a miss), face (r,) int (-1), and the set of faces within 1e-9 of
    the closest t per ray (ties on shared edges), as a list of sets.
    """
    v0 = positions[faces[:, 0]]
    e1 = positions[faces[:, 1]] - v0
    e2 = positions[faces[:, 2]] - v0
    ts, fs, ties = [], [], []
    for o, d in zip(origins, directions):
        t = _hits(v0, e1, e2, o, d, t_min, t_max)
        k = int(np.argmin(t))
        if np.isfinite(t[k]):
            ts.append(t[k])
            fs.append(k)
            ties.append(set(np.flatnonzero(np.abs(t - t[k]) <= 1e-9 * max(1.0, abs(t[k]))).tolist()))
        else:
            ts.append(np.inf)
            fs.append(-1)
            ties.append(set())
    return np.array(ts), np.array(fs), ties


def brute_any(positions, faces, origins, directions, t_min=0.0, t_max=np.inf):
    """(r,) bool: some triangle is hit with t in (t_min, t_max)."""
    t, _, _ = brute_first(positions, faces, origins, directions, t_min, t_max)
    return np.isfinite(t)


def _hits(v0, e1, e2, o, d, t_min, t_max):
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        s = o - v0
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = (q @ d) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
    ok = (det != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > t_min) & (t < t_max)
    return np.where(ok, t, np.inf)


# --- an ellipsoid as a quadric -------------------------------------------------------------------


def ellipsoid_hit(world_from_object, o, d):
    """First t > 0 of the ray on the ellipsoid M(unit sphere), and the unit normal there.

    The ellipsoid is {x : (x - c)^T A (x - c) = 1} with A = L^-T L^-1 (L the linear part of M,
    c its translation); its normal is the gradient A (x - c). Returns (inf, None) on a miss.
    """
    m = np.asarray(world_from_object, float)
    li = np.linalg.inv(m[:3, :3])
    a_mat = li.T @ li
    c = m[:3, 3]
    oc = np.asarray(o, float) - c
    d = np.asarray(d, float)
    a = d @ a_mat @ d
    b = 2.0 * d @ a_mat @ oc
    cc = oc @ a_mat @ oc - 1.0
    disc = b * b - 4 * a * cc
    if disc < 0:
        return np.inf, None
    roots = sorted([(-b - math.sqrt(disc)) / (2 * a), (-b + math.sqrt(disc)) / (2 * a)])
    for t in roots:
        if t > 1e-12:
            x = o + t * d
            g = a_mat @ (x - c)
            return t, g / np.linalg.norm(g)
    return np.inf, None


# --- a textbook Whitted tracer -----------------------------------------------------------------------


@dataclass
class Mat:
    color: tuple = (0.8, 0.8, 0.8)
    ka: float = 0.1
    kd: float = 0.7
    ks: float = 0.2
    shininess: float = 32.0
    kr: float = 0.0
    kt: float = 0.0
    ior: float = 1.0
    checker: tuple | None = None  # second colour of a 1-unit checkerboard in (x, -z)


@dataclass
class Sphere:
    center: tuple
    radius: float
    mat: Mat


@dataclass
class Plane:  # y = height, facing +y
    height: float
    mat: Mat


@dataclass
class World:
    objects: list
    lights: list  # (position (3,), rgb (3,)) point lights without falloff
    ambient: float = 1.0
    background: tuple = (0.0, 0.0, 0.0)
    max_depth: int = 5
    cutoff: float = 1.0 / 255.0
    shadows: bool = True
    transparent_shadows: bool = False
    fresnel: bool = False
    eps: float = 1e-7
    rays: list = field(default_factory=lambda: [0])


def _intersect(obj, o, d):
    if isinstance(obj, Sphere):
        oc = o - np.asarray(obj.center)
        b = oc @ d
        c = oc @ oc - obj.radius**2
        disc = b * b - c
        if disc < 0:
            return np.inf
        r = math.sqrt(disc)
        for t in (-b - r, -b + r):
            if t > 0:
                return t
        return np.inf
    if d[1] == 0:
        return np.inf
    t = (obj.height - o[1]) / d[1]
    return t if t > 0 else np.inf


def _nearest(world, o, d, t_max=np.inf):
    best, hit = t_max, None
    for obj in world.objects:
        t = _intersect(obj, o, d)
        if t < best:
            best, hit = t, obj
    return best, hit


def _normal_and_color(obj, p):
    if isinstance(obj, Sphere):
        n = (p - np.asarray(obj.center)) / obj.radius
        return n, np.asarray(obj.mat.color, float)
    n = np.array([0.0, 1.0, 0.0])
    col = np.asarray(obj.mat.color, float)
    if obj.mat.checker is not None and (math.floor(p[0]) + math.floor(-p[2])) % 2 == 1:
        col = np.asarray(obj.mat.checker, float)
    return n, col


def _light_passes(world, p, to_light, dist):
    """Share of a light reaching p: 0 / 1, or the product of transmittances kt."""
    o = p.copy()
    f = 1.0
    while True:
        t, obj = _nearest(world, o, to_light, dist)
        if obj is None:
            return f
        if not world.transparent_shadows:
            return 0.0
        f *= obj.mat.kt
        if f < world.cutoff:
            return 0.0
        q = o + t * to_light
        n, _ = _normal_and_color(obj, q)
        o = q + (world.eps if n @ to_light > 0 else -world.eps) * n
        dist -= t


def get_color(world, o, d, depth=1, weight=1.0, ior=1.0):
    """GetColor of the textbook: local Phong + shadow rays + kr reflection + kt refraction."""
    world.rays[0] += 1
    t, obj = _nearest(world, o, d)
    if obj is None:
        return np.asarray(world.background, float)
    m = obj.mat
    p = o + t * d
    n_out, col = _normal_and_color(obj, p)
    n = n_out if n_out @ d < 0 else -n_out  # faces the incoming ray
    c = m.ka * world.ambient * col
    for pos, rgb in world.lights:
        to_l = np.asarray(pos, float) - p
        dist = np.linalg.norm(to_l)
        l_dir = to_l / dist
        ndl = n @ l_dir
        if ndl <= 0:
            continue
        s = 1.0
        if world.shadows:
            s = _light_passes(world, p + (world.eps if n_out @ l_dir > 0 else -world.eps) * n_out, l_dir, dist)
        r = 2 * ndl * n - l_dir
        spec = max(r @ -d, 0.0) ** m.shininess if m.ks else 0.0
        c = c + s * (m.kd * ndl * col + m.ks * spec) * np.asarray(rgb, float)
    if depth >= world.max_depth:
        return c
    kr, kt = m.kr, m.kt
    if kt > 0 and weight * kt >= world.cutoff:
        entering = n_out @ d < 0
        n1, n2 = ior, (m.ior if entering else 1.0)
        eta = n1 / n2
        cos_i = -(n @ d)
        k = 1 - eta * eta * (1 - cos_i * cos_i)
        if k < 0:
            kr += kt  # total internal reflection
        else:
            tdir = eta * d + (eta * cos_i - math.sqrt(k)) * n
            wt = kt
            if world.fresnel:
                r0 = ((n1 - n2) / (n1 + n2)) ** 2
                cos = cos_i if n1 <= n2 else math.sqrt(k)
                f = r0 + (1 - r0) * (1 - cos) ** 5
                kr, wt = kr + kt * f, kt * (1 - f)
            if weight * wt >= world.cutoff:
                q = p + (world.eps if n_out @ tdir > 0 else -world.eps) * n_out
                c = c + wt * get_color(world, q, tdir, depth + 1, weight * wt, n2)
    if kr > 0 and weight * kr >= world.cutoff:
        rdir = d - 2 * (n @ d) * n
        q = p + (world.eps if n_out @ rdir > 0 else -world.eps) * n_out
        c = c + kr * get_color(world, q, rdir, depth + 1, weight * kr, ior)
    return c


def render(world, eye, target, fov_y_deg, width, height):
    """(h, w, 3) float64: one ray per pixel centre from the eye, each sample clamped to [0, 1]."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    f = (target - eye) / np.linalg.norm(target - eye)
    r = np.cross(f, [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    tan = math.tan(math.radians(fov_y_deg) / 2)
    img = np.zeros((height, width, 3))
    for i in range(height):
        for j in range(width):
            x = (2 * (j + 0.5) / width - 1) * tan * width / height
            y = (1 - 2 * (i + 0.5) / height) * tan
            d = x * r + y * u + f
            img[i, j] = np.clip(get_color(world, eye, d / np.linalg.norm(d)), 0, 1)
    return img

"""Packing a RenderScene's materials, lights and textures into the kernels' tables.

The column layout is :mod:`durer.kernels.layout`; this is the only place that writes it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from durer.kernels import layout as L
from durer.render.texture import pack_textures
from durer.scene.light import AmbientLight, DirectionalLight, PointLight, SpotLight
from durer.scene.material import FILTERS, SHADINGS, SPECULARS, WRAPS

__all__ = ["Tables", "material_table", "light_table", "scene_tables"]

_SHADING_ID = {name: getattr(L, f"SHADE_{name.upper()}") for name in SHADINGS}
_SPECULAR_ID = {name: getattr(L, f"SPEC_{name.upper()}") for name in SPECULARS}
_FILTER_ID = {name: getattr(L, f"FILTER_{name.upper()}") for name in FILTERS}
_WRAP_ID = {name: getattr(L, f"WRAP_{name.upper()}") for name in WRAPS}


@dataclass(frozen=True)
class Tables:
    """Everything a shading kernel needs besides the geometry."""

    materials: np.ndarray  # (k, MAT_FIELDS) float64
    lights: np.ndarray  # (l, LIGHT_FIELDS) float64
    texels: np.ndarray  # (t, 4) float32
    levels: np.ndarray  # (nl, 3) int64
    textures: np.ndarray  # (nt, 2) int64
    derivatives: bool  # some textured material filters trilinearly: fragments need d(bary)/dx, dy
    opaque: np.ndarray | None  # (m,) bool faces drawn in the opaque pass; None when all are


def material_table(materials, shading_override=None):
    """(k, MAT_FIELDS) float64 rows, and the list of texture images they refer to.

    Returns (table, images, srgb): texture ids index ``images``; ``srgb`` says which images hold
    sRGB-encoded colour (diffuse textures) rather than linear data (normal and bump maps).
    """
    table = np.zeros((max(len(materials), 1), L.MAT_FIELDS), np.float64)
    images, srgb, seen = [], [], {}

    def texture_id(img, is_colour):
        if img is None:
            return -1
        key = (id(img), is_colour)
        if key not in seen:
            seen[key] = len(images)
            images.append(img)
            srgb.append(is_colour)
        return seen[key]

    for k, m in enumerate(materials):
        row = table[k]
        row[L.M_COLOR : L.M_COLOR + 3] = m.color
        row[L.M_KA], row[L.M_KD], row[L.M_KS], row[L.M_SHININESS] = m.ka, m.kd, m.ks, m.shininess
        row[L.M_EMISSIVE : L.M_EMISSIVE + 3] = m.emissive
        row[L.M_OPACITY] = m.opacity
        row[L.M_SHADING] = _SHADING_ID[shading_override or m.shading]
        row[L.M_SPECULAR_MODEL] = _SPECULAR_ID[m.specular]
        row[L.M_DIFFUSE_TEX] = texture_id(m.texture, True)
        row[L.M_NORMAL_TEX] = texture_id(m.normal_map, False)
        row[L.M_NORMAL_KIND] = 0 if m.normal_map_kind == "normal" else 1
        row[L.M_BUMP_SCALE] = m.bump_scale
        row[L.M_FILTER] = _FILTER_ID[m.filter]
        row[L.M_WRAP] = _WRAP_ID[m.wrap]
        row[L.M_SPECULAR_COLOR : L.M_SPECULAR_COLOR + 3] = m.specular_color
        row[L.M_KR], row[L.M_KT], row[L.M_IOR] = m.kr, m.kt, m.ior
        row[L.M_CHECKER_SCALE] = m.checker_scale
        row[L.M_CHECKER_COLOR : L.M_CHECKER_COLOR + 3] = m.checker_color
        row[L.M_DOUBLE_SIDED] = 1.0 if m.double_sided else 0.0
    if not materials:  # one neutral row, so that kernels can always index row 0
        table[0, L.M_COLOR : L.M_COLOR + 3] = 0.8
        table[0, L.M_IOR] = 1.0
    return table, images, srgb


def light_table(lights):
    """(l, LIGHT_FIELDS) float64 rows, one per light (world space)."""
    table = np.zeros((len(lights), L.LIGHT_FIELDS), np.float64)
    for k, light in enumerate(lights):
        row = table[k]
        row[L.L_COLOR : L.L_COLOR + 3] = light.radiance
        row[L.L_KC], row[L.L_KL], row[L.L_KQ] = 1.0, 0.0, 0.0
        row[L.L_SHADOWS] = 1.0 if light.cast_shadows else 0.0
        if isinstance(light, AmbientLight):
            row[L.L_TYPE] = L.LIGHT_AMBIENT
        elif isinstance(light, DirectionalLight):
            row[L.L_TYPE] = L.LIGHT_DIRECTIONAL
            row[L.L_DIRECTION : L.L_DIRECTION + 3] = light.direction
        elif isinstance(light, PointLight):
            row[L.L_TYPE] = L.LIGHT_SPOT if isinstance(light, SpotLight) else L.LIGHT_POINT
            row[L.L_POSITION : L.L_POSITION + 3] = light.position
            row[L.L_KC : L.L_KQ + 1] = light.attenuation
            if isinstance(light, SpotLight):
                row[L.L_DIRECTION : L.L_DIRECTION + 3] = light.direction
                row[L.L_COS_CUTOFF] = np.cos(np.radians(light.cutoff_deg))
                row[L.L_SPOT_EXPONENT] = light.exponent
        else:
            raise TypeError(f"unknown light type {type(light).__name__}")
    return table


def scene_tables(scene, shading_override=None) -> Tables:
    """The material, light and texture tables of a RenderScene (cached per shading override)."""
    key = ("tables", shading_override)
    if key not in scene._cache:
        mats, images, srgb = material_table(scene.materials, shading_override)
        # only trilinear filtering reads the mipmap levels: without it, level 0 alone
        trilinear = bool(np.any(mats[:, L.M_FILTER] == L.FILTER_TRILINEAR))
        texels, levels, textures = pack_textures(images, srgb=srgb, mipmaps=trilinear)
        textured = (mats[:, L.M_DIFFUSE_TEX] >= 0) | (mats[:, L.M_NORMAL_TEX] >= 0)
        derivatives = bool(np.any(textured & (mats[:, L.M_FILTER] == L.FILTER_TRILINEAR)))
        opaque = mats[:, L.M_OPACITY][scene.face_material] >= 1.0
        scene._cache[key] = Tables(
            mats, light_table(scene.lights), texels, levels, textures, derivatives, None if opaque.all() else opaque
        )
    return scene._cache[key]

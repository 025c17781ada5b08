"""Surface materials: the parameters of the lighting equation and of texturing.

Per light, I = Ie + ka C Ia + sum_L att_L spot_L (kd (N.L) C + ks (R.V)^n S) I_L, where C is
``color`` times the vertex colour times the diffuse texture, S the ``specular_color`` (white:
highlights take the light's colour, not the surface's) and R = 2 (N.L) N - L. With
``specular="blinn"`` the highlight is (N.H)^n, H = normalize(L + V). Colours are linear RGB.

| parameter | type | default | meaning |
|---|---|---|---|
| color | 3 floats | (0.8, 0.8, 0.8) | base (diffuse) colour C |
| ka, kd, ks | float >= 0 | 0.1, 0.7, 0.2 | ambient, diffuse, specular coefficients |
| shininess | float >= 0 | 32 | Phong exponent n |
| emissive | 3 floats | (0, 0, 0) | emitted colour Ie |
| opacity | float in [0, 1] | 1 | below 1 the surface is blended over what is behind |
| shading | str | "phong" | flat, gouraud, phong, unlit, normals, depth |
| specular | str | "phong" | phong (R.V) or blinn (N.H) |
| specular_color | 3 floats | (1, 1, 1) | S |
| texture | image or None | None | diffuse texture: (h, w, c) array, row 0 the top |
| normal_map | image or None | None | tangent-space normal map, or a height map |
| normal_map_kind | str | "normal" | "normal" (RGB normals) or "bump" (heights) |
| bump_scale | float | 1 | strength of the normal or bump map |
| filter | str | "trilinear" | nearest, bilinear, trilinear (mipmapped) |
| wrap | str | "repeat" | repeat or clamp texture coordinates |
| kr, kt, ior | floats | 0, 0, 1 | mirror reflection, transmission, index of refraction (ray tracing) |
| checker_scale | float | 0 | > 0: a procedural checkerboard of that many squares per uv unit |
| checker_color | 3 floats | (0.2, 0.2, 0.2) | the checkerboard's second colour |
| double_sided | bool | False | light back faces with the flipped normal |
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from durer.errors import SceneError

__all__ = ["DEFAULT_MATERIAL", "FILTERS", "SHADINGS", "SPECULARS", "WRAPS", "Material"]

SHADINGS = ("flat", "gouraud", "phong", "unlit", "normals", "depth")
SPECULARS = ("phong", "blinn")
FILTERS = ("nearest", "bilinear", "trilinear")
WRAPS = ("repeat", "clamp")
_KINDS = ("normal", "bump")


@dataclass
class Material:
    color: tuple = (0.8, 0.8, 0.8)
    ka: float = 0.1
    kd: float = 0.7
    ks: float = 0.2
    shininess: float = 32.0
    emissive: tuple = (0.0, 0.0, 0.0)
    opacity: float = 1.0
    shading: str = "phong"
    specular: str = "phong"
    specular_color: tuple = (1.0, 1.0, 1.0)
    texture: np.ndarray | None = field(default=None, repr=False)
    normal_map: np.ndarray | None = field(default=None, repr=False)
    normal_map_kind: str = "normal"
    bump_scale: float = 1.0
    filter: str = "trilinear"
    wrap: str = "repeat"
    kr: float = 0.0
    kt: float = 0.0
    ior: float = 1.0
    checker_scale: float = 0.0
    checker_color: tuple = (0.2, 0.2, 0.2)
    double_sided: bool = False
    name: str | None = None

    def __post_init__(self):
        who = f"material {self.name!r}" if self.name else "material"
        for name in ("color", "emissive", "specular_color", "checker_color"):
            v = np.asarray(getattr(self, name), dtype=np.float64)
            if v.shape == ():
                v = np.full(3, float(v))
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.any(v < 0):
                raise SceneError(f"{who}: {name} must be 3 non-negative numbers, got {getattr(self, name)!r}")
            setattr(self, name, tuple(float(x) for x in v))
        for name in ("ka", "kd", "ks", "shininess", "kr", "kt", "checker_scale", "bump_scale"):
            v = float(getattr(self, name))
            if not (math.isfinite(v) and v >= 0):
                raise SceneError(f"{who}: {name} must be a non-negative number, got {getattr(self, name)!r}")
            setattr(self, name, v)
        if not (0.0 <= float(self.opacity) <= 1.0):
            raise SceneError(f"{who}: opacity must be between 0 and 1, got {self.opacity}")
        if not (float(self.ior) > 0 and math.isfinite(float(self.ior))):
            raise SceneError(f"{who}: ior must be > 0, got {self.ior}")
        for name, allowed in (
            ("shading", SHADINGS),
            ("specular", SPECULARS),
            ("filter", FILTERS),
            ("wrap", WRAPS),
            ("normal_map_kind", _KINDS),
        ):
            if getattr(self, name) not in allowed:
                raise SceneError(f"{who}: {name} must be one of {', '.join(allowed)}, got {getattr(self, name)!r}")
        for name in ("texture", "normal_map"):
            img = getattr(self, name)
            if img is not None:
                a = np.asarray(img)
                if a.ndim not in (2, 3) or a.shape[0] < 1 or a.shape[1] < 1 or (a.ndim == 3 and a.shape[2] > 4):
                    raise SceneError(f"{who}: {name} must be an (h, w) or (h, w, c<=4) image, got {a.shape}")
                setattr(self, name, a)

    @property
    def transparent(self) -> bool:
        return self.opacity < 1.0

    def replace(self, **changes) -> Material:
        """A copy with some parameters changed."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values.update(changes)
        return Material(**values)

    @classmethod
    def from_mesh_material(cls, m) -> Material:
        """The Phong material closest to a mesh file's (MTL-like) material.

        Kd becomes the base colour with kd = 1 and ka = 1 scaled to Ka / Kd where Kd is non-zero
        (so ka C = Ka); Ks becomes the specular colour with ks = 1; Ns the shininess; Ke the
        emission; d (or 1 - Tr) the opacity.
        """
        kd_col = np.clip(np.asarray(m.kd, dtype=np.float64), 0, None)
        ka_col = np.clip(np.asarray(m.ka, dtype=np.float64), 0, None)
        ks_col = np.clip(np.asarray(m.ks, dtype=np.float64), 0, None)
        mean_kd = float(kd_col.mean())
        ka = float(ka_col.mean() / mean_kd) if mean_kd > 1e-9 else 0.1
        ks = 1.0 if ks_col.max() > 0 else 0.0
        return cls(
            color=tuple(kd_col),
            ka=min(ka, 1.0),
            kd=1.0,
            ks=ks,
            shininess=max(float(m.ns), 1.0) if ks else 32.0,
            emissive=tuple(np.clip(m.ke, 0, None)),
            opacity=float(np.clip(m.opacity, 0, 1)),
            specular_color=tuple(ks_col) if ks else (1.0, 1.0, 1.0),
            texture=m.diffuse_image,
            name=m.name,
        )


#: The material of faces that have none: none given, none inherited, none in their mesh file.
DEFAULT_MATERIAL = Material(name="default")

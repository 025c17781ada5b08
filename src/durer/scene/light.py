"""Light sources: ambient, directional, point and spot, in world space.

Every light has a linear RGB ``color`` and a scalar ``intensity``; what reaches a surface is
``color * intensity`` times the light's attenuation and cone. Point and spot lights fall off as
1 / (kc + kl d + kq d^2) with d the distance in world units (default (1, 0, 0): no falloff).
A spot light lights a cone of half-angle ``cutoff_deg`` around ``direction``, brighter towards the
axis: (cos angle)^exponent inside the cone, 0 outside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from durer.errors import SceneError

__all__ = ["Light", "AmbientLight", "DirectionalLight", "PointLight", "SpotLight"]


def _vec3(owner, name, value, unit=False):
    a = np.asarray(value, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise SceneError(f"{owner}: {name} must be 3 finite numbers, got {value!r}")
    if unit:
        n = np.linalg.norm(a)
        if n < 1e-12:
            raise SceneError(f"{owner}: {name} must not be the zero vector")
        a = a / n
    return a


@dataclass
class Light:
    """Base of all lights: colour (linear RGB) and intensity (a scale factor, >= 0)."""

    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    name: str | None = None
    cast_shadows: bool = True

    kind = "light"

    def __post_init__(self):
        self.color = _vec3(self.label, "color", self.color)
        if np.any(self.color < 0):
            raise SceneError(f"{self.label}: color must be non-negative, got {self.color.tolist()}")
        if not (math.isfinite(float(self.intensity)) and float(self.intensity) >= 0):
            raise SceneError(f"{self.label}: intensity must be >= 0, got {self.intensity}")
        self.intensity = float(self.intensity)

    @property
    def label(self) -> str:
        return f"{self.kind} light {self.name!r}" if self.name else f"{self.kind} light"

    @property
    def radiance(self) -> np.ndarray:
        """color * intensity, (3,) float64."""
        return self.color * self.intensity

    def transformed(self, world_from_local) -> Light:
        """The light moved by a (4, 4) matrix (positions as points, directions as vectors)."""
        return self


@dataclass
class AmbientLight(Light):
    """Light arriving equally from everywhere: the Ia of the ambient term ka C Ia."""

    kind = "ambient"


@dataclass
class DirectionalLight(Light):
    """A light at infinity; ``direction`` is the way its light travels (the sun's rays)."""

    direction: tuple = (0.0, -1.0, 0.0)
    kind = "directional"

    def __post_init__(self):
        super().__post_init__()
        self.direction = _vec3(self.label, "direction", self.direction, unit=True)

    def transformed(self, m):
        d = np.asarray(m, dtype=np.float64)[:3, :3] @ self.direction
        return DirectionalLight(self.color, self.intensity, self.name, self.cast_shadows, d)


@dataclass
class PointLight(Light):
    """A light at ``position`` shining in all directions, attenuated by (kc, kl, kq)."""

    position: tuple = (0.0, 0.0, 0.0)
    attenuation: tuple = (1.0, 0.0, 0.0)
    kind = "point"

    def __post_init__(self):
        super().__post_init__()
        self.position = _vec3(self.label, "position", self.position)
        att = np.asarray(self.attenuation, dtype=np.float64)
        if att.shape != (3,) or np.any(att < 0) or not np.all(np.isfinite(att)) or att.sum() <= 0:
            raise SceneError(
                f"{self.label}: attenuation must be 3 non-negative numbers (kc, kl, kq), "
                f"not all zero, got {self.attenuation!r}"
            )
        self.attenuation = att

    def _moved(self, m):
        m = np.asarray(m, dtype=np.float64)
        return m[:3, :3] @ self.position + m[:3, 3]

    def transformed(self, m):
        return PointLight(self.color, self.intensity, self.name, self.cast_shadows, self._moved(m), self.attenuation)


@dataclass
class SpotLight(PointLight):
    """A point light limited to a cone of half-angle ``cutoff_deg`` (0, 90] around ``direction``."""

    direction: tuple = (0.0, -1.0, 0.0)
    cutoff_deg: float = 30.0
    exponent: float = 8.0
    kind = "spot"

    def __post_init__(self):
        super().__post_init__()
        self.direction = _vec3(self.label, "direction", self.direction, unit=True)
        if not (0.0 < float(self.cutoff_deg) <= 90.0):
            raise SceneError(f"{self.label}: cutoff must be between 0 and 90 degrees, got {self.cutoff_deg}")
        if not (float(self.exponent) >= 0 and math.isfinite(float(self.exponent))):
            raise SceneError(f"{self.label}: exponent must be >= 0, got {self.exponent}")
        self.cutoff_deg, self.exponent = float(self.cutoff_deg), float(self.exponent)

    def transformed(self, m):
        d = np.asarray(m, dtype=np.float64)[:3, :3] @ self.direction
        return SpotLight(
            self.color,
            self.intensity,
            self.name,
            self.cast_shadows,
            self._moved(m),
            self.attenuation,
            d,
            self.cutoff_deg,
            self.exponent,
        )

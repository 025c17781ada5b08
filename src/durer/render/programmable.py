"""The programmable fragment stage: a plain numpy function over every covered pixel at once.

The rasterizer interpolates the varyings of the visible fragments (perspective-correct) into a
G-buffer and calls the user's function once with all of them::

    def toon(f):
        light = np.array([1.0, 1.0, 1.0]) / np.sqrt(3.0)        # towards the light
        ndotl = np.clip(f.normal @ light, 0.0, 1.0)
        bands = np.floor(ndotl * 3.0 + 0.5) / 3.0              # three flat tones
        return f.base_color * (0.2 + 0.8 * bands)[:, None]      # (n, 3) linear RGB

    durer.render(mesh, fragment_shader=toon)

The function receives a :class:`FragmentInputs` and returns (n, 3) RGB or (n, 4) RGBA in linear
[0, 1]. Nothing is recompiled; the cost is numpy's (several times the built-in shaders').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from durer.errors import RenderError
from durer.render.shading import interpolate

__all__ = ["FragmentInputs", "run_fragment_shader"]


@dataclass
class FragmentInputs:
    """The varyings of n visible fragments, world space, float64 unless stated.

    position (n, 3); normal (n, 3) unit, interpolated; uv (n, 2); color (n, 3) vertex colour;
    base_color (n, 3) the material's colour; material (n,) int32 index into ``materials``;
    face (n,) int32; pixel (n, 2) int64 (row, column); depth (n,) float32 window depth in [0, 1];
    view_dir (n, 3) unit vectors towards the eye; eye (3,); lights and materials: the scene's.
    """

    position: np.ndarray
    normal: np.ndarray
    uv: np.ndarray
    color: np.ndarray
    base_color: np.ndarray
    material: np.ndarray
    face: np.ndarray
    pixel: np.ndarray
    depth: np.ndarray
    view_dir: np.ndarray
    eye: np.ndarray
    lights: tuple
    materials: tuple

    def __len__(self) -> int:
        return len(self.face)


def _unit(v):
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def run_fragment_shader(shader, scene, camera, face, frags, width) -> np.ndarray:
    """Interpolate the varyings, call ``shader``, check and return its (n, 4) float32 RGBA."""
    pos = interpolate(face, frags.bary, scene.faces, scene.positions).astype(np.float64)
    inputs = FragmentInputs(
        position=pos,
        normal=_unit(interpolate(face, frags.bary, scene.faces, scene.normals).astype(np.float64)),
        uv=interpolate(face, frags.bary, scene.faces, scene.uvs).astype(np.float64),
        color=interpolate(face, frags.bary, scene.faces, scene.colors).astype(np.float64),
        base_color=np.array([m.color for m in scene.materials], np.float64).reshape(-1, 3)[scene.face_material[face]],
        material=scene.face_material[face],
        face=face,
        pixel=np.stack([frags.pixel // width, frags.pixel % width], axis=1),
        depth=frags.depth,
        view_dir=_unit(camera.eye[None, :] - pos),
        eye=camera.eye,
        lights=scene.lights,
        materials=scene.materials,
    )
    n = len(face)
    try:
        out = shader(inputs)
    except RenderError:
        raise
    except Exception as exc:  # the user's code: say where it failed
        raise RenderError(f"the fragment shader raised {type(exc).__name__}: {exc}") from exc
    out = np.asarray(out, dtype=np.float32)
    if out.shape == (n, 3):
        opacity = np.array([m.opacity for m in scene.materials], np.float32)[scene.face_material[face]]
        out = np.concatenate([out, opacity[:, None]], axis=1)
    if out.shape != (n, 4):
        raise RenderError(f"the fragment shader must return an ({n}, 3) or ({n}, 4) array, got {out.shape}")
    if not np.all(np.isfinite(out)):
        raise RenderError("the fragment shader returned NaN or infinite values")
    return np.clip(out, 0.0, 1.0)

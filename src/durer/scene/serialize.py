"""Scene values as plain data, and back: the one place where materials, lights, small arrays,
tuples and numpy scalars become dicts, lists and numbers.

Nodes describe themselves with ``Node.to_dict`` (through :func:`plain`); ``node_from_dict``
(durer.scene.graph) reads them back. Materials become dicts of all their fields, lights the same
with a ``"type"`` key; :func:`material_fields` and :func:`light_fields` give only the fields
that differ from the defaults, as scene files store them (durer.scene.export). Images and other
large arrays stay the arrays they are.
"""

from __future__ import annotations

import inspect
from dataclasses import fields

import numpy as np

from durer.errors import SceneError
from durer.scene.light import (
    AmbientLight,
    DirectionalLight,
    Light,
    PointLight,
    SpotLight,
)
from durer.scene.material import Material

__all__ = [
    "LIGHT_TYPES",
    "call_checked",
    "light_fields",
    "light_from_dict",
    "material_fields",
    "material_from_dict",
    "plain",
    "same",
]

LIGHT_TYPES = {c.kind: c for c in (AmbientLight, DirectionalLight, PointLight, SpotLight)}

_FIELD_DEFAULTS = Material()  # the default of every material field, name None


def plain(v):
    """``v`` as plain data: a Material or Light as a dict of its fields, an array of at most 16
    numbers (at most 2-D) as nested lists, a tuple as a list, a numpy scalar as a number."""
    if isinstance(v, Material):
        return {f.name: plain(getattr(v, f.name)) for f in fields(v)}
    if isinstance(v, Light):
        return {"type": v.kind, **{f.name: plain(getattr(v, f.name)) for f in fields(v)}}
    if isinstance(v, np.ndarray) and v.ndim <= 2 and v.size <= 16:
        return v.tolist()
    if isinstance(v, tuple):
        return [plain(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v


def same(a, b) -> bool:
    """Whether two parameter values are equal (images and None: only when they are one object)."""
    if a is None or b is None or isinstance(a, np.ndarray) and a.ndim >= 2:
        return a is b
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return a == b


def material_fields(m: Material, defaults: bool = False) -> dict:
    """The fields of a Material that differ from the defaults, or all that are set with
    ``defaults`` (images kept as arrays)."""
    return {
        f.name: plain(getattr(m, f.name))
        for f in fields(m)
        if getattr(m, f.name) is not None
        and (defaults or not same(getattr(m, f.name), getattr(_FIELD_DEFAULTS, f.name)))
    }


def light_fields(light, defaults: bool = False) -> dict:
    """``{"type": kind, fields...}`` of a durer light, fields at their defaults left out
    unless ``defaults``."""
    default = type(light)()
    out = {"type": light.kind}
    for f in fields(light):
        v = getattr(light, f.name)
        if v is not None and (defaults or not same(v, getattr(default, f.name))):
            out[f.name] = plain(v)
    return out


def call_checked(cls, what, args):
    """``cls(**args)``, or a SceneError naming ``what`` and the parameters it does take."""
    sig = inspect.signature(cls.__init__ if isinstance(cls, type) else cls)
    names = [p for p in sig.parameters if p != "self"]
    unknown = sorted(set(args) - set(names))
    if unknown:
        raise SceneError(f"{what} has no parameter {', '.join(map(repr, unknown))}; it takes {', '.join(names)}")
    return cls(**args)


def material_from_dict(d) -> Material:
    """A Material from a dict of its fields (or a Material as it is)."""
    if isinstance(d, Material):
        return d
    if not isinstance(d, dict):
        raise SceneError(f"a material is a Material or a dict of its fields, got {type(d).__name__}")
    return call_checked(Material, "a material", dict(d))


def light_from_dict(d) -> Light:
    """A light from ``{"type": "point", ...fields}`` (or a Light as it is)."""
    if isinstance(d, Light):
        return d
    if not isinstance(d, dict) or d.get("type") not in LIGHT_TYPES:
        raise SceneError(f"a light dict needs a 'type' among {', '.join(LIGHT_TYPES)}, got {d!r}")
    args = {k: v for k, v in d.items() if k != "type"}
    return call_checked(LIGHT_TYPES[d["type"]], f"a {d['type']} light", args)

"""Wavefront MTL material libraries: read into MeshMaterial, write back.

Read: Ka, Kd, Ks, Ke (rgb; one value means grey), Ns, d or Tr, illum, map_Kd, map_bump / bump.
Map options (``-bm 0.5``, ``-o u v w``, ``-clamp on``...) are skipped with their arguments;
the rest of the line is the file name, resolved against the MTL's folder. Other statements
(Ni, Tf, map_Ks, refl, ...) are ignored.

Opacity: ``d`` is the opacity and wins whenever it is given; a ``Tr`` that disagrees with it
(Tr != 1 - d) is a DurerWarning. ``Tr`` alone means 1 - opacity, except that ``Tr 1`` (or
more), which would make the material invisible, is read as the exporters' other convention
(Tr 1 = opaque): opacity 1, with a DurerWarning.

Highlight: ``Ns`` is the Phong exponent n of ``Ks (R.V)^n``. Ns 0 (or no Ns) would make that
term the full Ks on every lit pixel, so such a material has no highlight: its Ks is read as
black. Exponents between 0 and 1 are raised to 1 when the material is rendered
(:meth:`durer.scene.material.Material.from_mesh_material`).

Text: a line that is not UTF-8 (a Latin-1 name or comment from an older exporter) is read as
Latin-1, with one DurerWarning naming the file and the first such line; see
:func:`utf8_or_latin1`.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from durer.errors import DurerWarning, MeshFormatError
from durer.geometry.mesh import MeshMaterial
from durer.io._text import number, read_bytes, resolve, utf8_or_latin1
from durer.io.atomic import atomic_write

__all__ = ["load_texture", "read_mtl", "token_name", "write_mtl"]

# map options and how many arguments each takes (-o, -s, -t take one to three numbers)
_OPTION_ARGS = {
    "-blendu": 1,
    "-blendv": 1,
    "-bm": 1,
    "-boost": 1,
    "-cc": 1,
    "-clamp": 1,
    "-imfchan": 1,
    "-mm": 2,
    "-texres": 1,
    "-type": 1,
    "-o": 3,
    "-s": 3,
    "-t": 3,
}
_COLOURS = {"ka": "ka", "kd": "kd", "ks": "ks", "ke": "ke"}


def _is_number(token: str) -> bool:
    try:
        float(token)
        return True
    except ValueError:
        return False


def map_file_name(args: list[str]) -> str | None:
    """The file name of a ``map_*`` statement, its options skipped (None if there is none)."""
    i = 0
    while i < len(args) and args[i].startswith("-") and args[i].lower() in _OPTION_ARGS:
        want = _OPTION_ARGS[args[i].lower()]
        i += 1
        if want == 3:  # up to three numbers
            j = 0
            while j < 3 and i < len(args) - 1 and _is_number(args[i]):
                i, j = i + 1, j + 1
        else:
            i += want
    rest = " ".join(args[i:])
    return rest or None


def load_texture(path: str, cache: dict | None = None) -> np.ndarray | None:
    """The decoded texture at ``path`` as (h, w, c) uint8, or None with a DurerWarning."""
    from durer.io.image import read_image

    if cache is not None and path in cache:
        return cache[path]
    img = None
    try:
        img = read_image(path)
        if img.dtype != np.uint8:  # 16-bit or float textures: keep 8 bits, as MeshMaterial holds
            img = (
                (img >> 8).astype(np.uint8)
                if img.dtype == np.uint16
                else np.clip(np.rint(img * 255.0), 0, 255).astype(np.uint8)
            )
    except MeshFormatError as e:
        warnings.warn(f"texture not loaded: {e}", DurerWarning, stacklevel=3)
    if cache is not None:
        cache[path] = img
    return img


def _colour(args, path, line, key):
    if not args:
        raise MeshFormatError(f"{key} needs a colour", path, line=line)
    if args[0].lower() in ("spectral", "xyz"):
        raise MeshFormatError(f"{key} {args[0]} colours are not supported", path, line=line)
    vals = [number(a, path, line, key) for a in args[:3]]
    return tuple(vals * 3) if len(vals) == 1 else tuple(vals + [vals[-1]] * (3 - len(vals)))


def _apply(mat: MeshMaterial, key: str, args, path, line, folder, textures, cache, seen):
    """Set one statement on ``mat``; ``d`` and ``Tr`` go to ``seen`` as (value, line)."""
    if key in _COLOURS:
        setattr(mat, _COLOURS[key], _colour(args, path, line, key))
    elif key in ("ns", "d", "tr", "illum"):
        if not args:
            raise MeshFormatError(f"{key} needs a value", path, line=line)
        vals = [a for a in args if a != "-halo"]
        if not vals:
            raise MeshFormatError(f"{key} needs a value", path, line=line)
        if key == "illum":
            mat.illum = number(vals[0], path, line, key, int)
        else:
            v = number(vals[0], path, line, key)
            if key == "ns":
                mat.ns = v
            else:
                seen[key] = (v, line)
    elif key in ("map_kd", "map_bump", "bump"):
        name = map_file_name(args)
        if name is None:
            raise MeshFormatError(f"{key} needs a file name", path, line=line)
        full = resolve(folder, name)
        image = load_texture(full, cache) if textures else None
        if key == "map_kd":
            mat.diffuse_map, mat.diffuse_image = full, image
        else:
            mat.bump_map, mat.bump_image = full, image


def _finish(mat: MeshMaterial, seen: dict, notes: dict) -> None:
    """Settle ``mat``'s opacity from its d / Tr and its highlight from Ns (module docstring);
    the lines of ambiguous statements go to ``notes``."""
    d, tr = seen.get("d"), seen.get("tr")
    if d is not None:
        mat.opacity = d[0]
        if tr is not None and abs(tr[0] - (1.0 - d[0])) > 1e-6:
            notes["disagree"].append(tr[1])
    elif tr is not None:
        if tr[0] >= 1.0:  # opacity 0 would hide the material: the Tr-as-opacity convention
            mat.opacity = 1.0
            notes["tr1"].append(tr[1])
        else:
            mat.opacity = 1.0 - tr[0]
    if mat.ns <= 0.0 and max(mat.ks) > 0.0:  # (R.V)^0 = 1: Ks on every lit pixel
        mat.ks = (0.0, 0.0, 0.0)
    seen.clear()


def _warn_notes(notes: dict, path) -> None:
    messages = {
        "disagree": "'Tr' is not 1 - 'd'; d is used",
        "tr1": "'Tr 1' alone read as opaque (the exporters that write Tr as opacity)",
    }
    for kind, lines in notes.items():
        if lines:
            n = len(lines)
            warnings.warn(
                f"{path}:{lines[0]}: {messages[kind]} ({n} material{'s' * (n > 1)})", DurerWarning, stacklevel=3
            )


def read_mtl(path, *, textures: bool = True, cache: dict | None = None) -> dict[str, MeshMaterial]:
    """Materials of the MTL file at ``path``, by name, in file order.

    textures : decode the texture images (a missing one is a DurerWarning, the map path stays).
    d / Tr and Ns are settled as the module docstring says (ambiguous ones warn once per kind).
    Raises MeshFormatError on a malformed statement, naming the line.
    """
    data = utf8_or_latin1(read_bytes(path), path)
    folder = os.path.dirname(os.path.abspath(path))
    cache = {} if cache is None else cache
    mats: dict[str, MeshMaterial] = {}
    mat, seen, notes = None, {}, {"disagree": [], "tr1": []}
    # split at newlines only: splitlines() also breaks at U+0085, which Latin-1 0x85 becomes
    for n, raw in enumerate(data.decode("utf-8").split("\n"), start=1):
        text = raw.split("#", 1)[0].strip() if not raw.lstrip().startswith("map") else raw.strip()
        if not text or text.startswith("#"):
            continue
        parts = text.split()
        key, args = parts[0].lower(), parts[1:]
        if key == "newmtl":
            if mat is not None:
                _finish(mat, seen, notes)
            name = " ".join(args) or "default"
            mat = mats[name] = MeshMaterial(name=name)
        elif mat is None:
            if key in _COLOURS or key in ("ns", "d", "tr", "illum", "map_kd", "map_bump", "bump"):
                raise MeshFormatError(f"'{parts[0]}' before any newmtl", path, line=n)
        else:
            _apply(mat, key, args, path, n, folder, textures, cache, seen)
    if mat is not None:
        _finish(mat, seen, notes)
    _warn_notes(notes, path)
    return mats


def token_name(name) -> str:
    """A material or group name as one whitespace-free token, as other readers expect."""
    return "_".join(str(name).split()) or "default"


def _rel(path: str, folder: str) -> str:
    try:
        return os.path.relpath(path, folder).replace(os.sep, "/")
    except ValueError:  # another drive (Windows)
        return path


def _fmt(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def write_mtl(path, materials, *, texture_names: dict | None = None) -> None:
    """Write ``materials`` (MeshMaterial list) as an MTL file, atomically.

    texture_names : optional {material name: file name} overriding each ``map_Kd`` entry (for
    textures the caller has just written beside the file). Map paths are written relative to
    the MTL's folder.
    """
    folder = os.path.dirname(os.path.abspath(path))
    texture_names = texture_names or {}
    out = ["# written by durer"]
    for m in materials:
        out += [
            "",
            f"newmtl {token_name(m.name)}",
            f"Ka {_fmt(m.ka)}",
            f"Kd {_fmt(m.kd)}",
            f"Ks {_fmt(m.ks)}",
            f"Ke {_fmt(m.ke)}",
            f"Ns {float(m.ns)!r}",
            f"d {float(m.opacity)!r}",
            f"illum {int(m.illum)}",
        ]
        kd = texture_names.get(m.name) or (m.diffuse_map and _rel(m.diffuse_map, folder))
        if kd:
            out.append(f"map_Kd {kd}")
        if m.bump_map:
            out.append(f"map_bump {_rel(m.bump_map, folder)}")
    with atomic_write(path, "w", newline="\n") as f:
        f.write("\n".join(out) + "\n")

"""durer's YAML scene files: read into a plain description (with line numbers), write back.

The format is documented in docs/scene-format.md, the description it reads into in
:mod:`durer.io.scene_file`. Reading parses the YAML with PyYAML's
composer, so that every mapping and list knows the line it starts on and the line of each of its
keys, then checks it against the schema (:mod:`durer.io.scene_file.schema`). Errors are
:class:`~durer.errors.SceneError` naming the file and the line::

    scene.yaml:14: light 'key': cutoff_deg must be between 0 and 90 degrees, got 120
"""

from __future__ import annotations

import os

import numpy as np
import yaml

from durer.config import SHAPE_KINDS
from durer.errors import SceneError
from durer.io._text import not_utf8, read_file
from durer.io.atomic import write_text_atomic
from durer.io.scene_file.check import scene_error
from durer.io.scene_file.schema import scene_description

__all__ = ["dump_scene_yaml", "parse_scene_yaml", "read_scene_yaml", "write_scene_yaml"]


class _Map(dict):
    """A YAML mapping that knows its line (``line``) and the line of each key (``lines``)."""

    line = 1
    lines: dict


class _Seq(list):
    """A YAML list that knows its line and the line of each item."""

    line = 1
    lines: list


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """PyYAML's safe loader building _Map and _Seq, refusing duplicate keys."""


def _construct_map(loader, node):
    seen = {}
    for key_node, _ in node.value:  # duplicates written in this mapping (merged keys may repeat)
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        if not isinstance(key, (str, int, float, bool)) and key is not None:
            raise scene_error(loader.name, line, f"a key must be a plain value, got {type(key).__name__}")
        if key in seen:
            raise scene_error(loader.name, line, f"duplicate key {key!r} (first at line {seen[key]})")
        seen[key] = line
    loader.flatten_mapping(node)  # '<<' merge keys first, this mapping's own keys override them
    m = _Map()
    m.line, m.lines = node.start_mark.line + 1, {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        m[key] = loader.construct_object(value_node, deep=True)
        m.lines[key] = key_node.start_mark.line + 1
    return m


def _construct_seq(loader, node):
    s = _Seq(loader.construct_object(child, deep=True) for child in node.value)
    s.line, s.lines = node.start_mark.line + 1, [c.start_mark.line + 1 for c in node.value]
    return s


_Loader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_Loader.add_constructor("tag:yaml.org,2002:seq", _construct_seq)


def parse_scene_yaml(text: str, source=None) -> dict:
    """The plain description of a YAML scene held in ``text``; ``source`` names it in messages
    and is the folder file references are relative to (None: the working folder)."""
    loader = _Loader(text)
    loader.name = str(source) if source is not None else "<scene>"
    try:
        doc = loader.get_single_data()
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = mark.line + 1 if mark is not None else None
        raise scene_error(source, line, f"not valid YAML: {e.problem or e.context}") from None
    except yaml.YAMLError as e:
        raise scene_error(source, None, f"not valid YAML: {e}") from None
    finally:
        loader.dispose()
    if doc is None:
        raise scene_error(source, None, "empty scene file")
    if not isinstance(doc, dict):
        raise scene_error(
            source,
            getattr(doc, "line", 1),
            "a scene file is a mapping with keys such as nodes, materials, meshes, camera",
        )
    return scene_description(doc, source)


def read_scene_yaml(path) -> dict:
    """The plain description of the YAML scene file at ``path`` (see the module notes)."""
    data = read_file(path, kind="scene file", error=lambda message: SceneError(f"{path}: {message}"))
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise scene_error(path, *not_utf8(data, e)) from None
    return parse_scene_yaml(text, os.fspath(path))


# --- writing ---------------------------------------------------------------------------------
class _Dumper(yaml.SafeDumper):
    """Block style for mappings, flow style for short lists of numbers (vectors, matrix rows)."""


def _represent_list(dumper, data):
    flat = all(isinstance(x, (int, float, str, bool)) or x is None for x in data)
    rows = data and all(isinstance(x, list) and len(x) <= 4 for x in data) and len(data) <= 4
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=bool(flat or rows))


_Dumper.add_representer(list, _represent_list)


def _clean(value):
    """A YAML-ready copy: Python scalars, lists and dicts, bookkeeping keys dropped."""
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items() if not (k.startswith("_") or k == "id")}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    if isinstance(value, np.ndarray):
        return _clean(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _yaml_node(d: dict) -> dict:
    """A description node as the YAML format writes it (lights flattened, geometry shortened)."""
    out = {"type": d["type"]}
    if d.get("name") is not None:
        out["name"] = d["name"]
    for k, v in d.items():
        if k in ("type", "name", "children") or k.startswith("_") or k == "id" or v is None:
            continue
        if k == "light":
            out["kind"] = v["type"]
            out.update({lk: lv for lk, lv in v.items() if lk not in ("type", "name") and lv is not None})
        elif k == "geometry" and v.get("type") in SHAPE_KINDS and len([x for x in v if not x.startswith("_")]) == 1:
            out["geometry"] = v["type"]
        else:
            out[k] = _clean(v)
    if "children" in d:
        out["children"] = [_yaml_node(c) for c in d["children"]]
    return out


def _nodes(node):
    yield node
    for c in node.get("children", ()):
        yield from _nodes(c)


def _name_targets(description: dict) -> None:
    """Make every track target a node name that only its node has (naming nodes as needed),
    as YAML files refer to nodes by name."""
    nodes = list(_nodes(description["root"]))
    count = {}
    for n in nodes:
        if n.get("name"):
            count[n["name"]] = count.get(n["name"], 0) + 1
    by_id = {n["id"]: n for n in nodes if n.get("id")}
    by_name = {n["name"]: n for n in reversed(nodes) if n.get("name")}
    for anim in description.get("animations", ()):
        for track in anim.get("tracks", ()):
            node = by_id.get(track["target"]) or by_name.get(track["target"])
            if node is None:
                raise SceneError(f"track target {track['target']!r}: no node has that name or id")
            if count.get(node.get("name"), 0) != 1:
                base, k = node.get("name") or node["type"], 1
                name = base
                while name in count:
                    k += 1
                    name = f"{base}_{k}"
                node["name"], count[name] = name, 1
            track["target"] = node["name"]


def dump_scene_yaml(description: dict) -> str:
    """YAML text of a description whose meshes and textures are all file references
    (:func:`write_scene_yaml` writes the inline ones to files first)."""
    from durer.io.scene_file.assets import copy_description

    description = copy_description(description)
    _name_targets(description)
    doc = {}
    if description.get("name"):
        doc["name"] = description["name"]
    if description.get("active_camera"):
        doc["camera"] = description["active_camera"]
    for key in ("render", "hmd", "headlight"):
        if description.get(key):
            doc[key] = _clean(description[key])
    for key in ("materials", "meshes"):  # tables keyed by name: a name may start with '_'
        if description.get(key):
            doc[key] = {name: _clean(v) for name, v in description[key].items()}
    doc["nodes"] = [_yaml_node(c) for c in description["root"].get("children", [])]
    if description.get("animations"):
        doc["animations"] = _clean(description["animations"])
    text = yaml.dump(doc, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=100)
    return "# durer scene (see docs/scene-format.md)\n" + text


def write_scene_yaml(description: dict, path, *, assets: str | None = None) -> None:
    """Write a description as a YAML scene file at ``path``, atomically.

    Meshes held as data (from glTF or VRML files) are written as binary PLY files (float64
    positions, normals and texture coordinates; colours as 8-bit), and textures held as images
    as PNG files, in the folder ``assets`` (default ``<name>_assets`` beside the file); file
    references are rewritten relative to the new file's folder.
    """
    from durer.io.scene_file.assets import externalize

    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    stem = os.path.splitext(os.path.basename(path))[0]
    assets = assets or os.path.join(folder, f"{stem}_assets")
    text = dump_scene_yaml(externalize(description, folder, assets))
    write_text_atomic(path, text)

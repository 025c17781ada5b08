"""The parsed VRML 2.0 tree: generic nodes (type, fields by name) and the document holding them.

A field's value has the shape it was written in: numbers a 1D float64 array, TRUE / FALSE a
bool, a string str (a bracketed list of them a list), a node VrmlNode (a bracketed list of
them a list), NULL None, ``[]`` an empty list (an empty array where a PROTO interface typed it
as numbers). The accessors below read a field in the form a consumer expects.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["VrmlDocument", "VrmlNode"]


@dataclass(eq=False)
class VrmlNode:
    """One node of a built-in type.

    type : the node type ("Transform", ...); PROTO instances are already expanded, an Inline
        is a "Group" holding the inlined file's top-level nodes as its children (its url and
        bbox fields kept).
    fields : field name -> value, as the file gave them (absent fields take the spec default).
    name : its DEF name, or None.
    line : the line it starts on, in the file ``source``: for a node of a PROTO body, the file
        and line of the PROTO's text (source is None for text given without a path).
    proto : for the first node of an expanded PROTO instance, the PROTO's name, else None.
    hidden : for that same node, the PROTO body's other nodes: they exist (ROUTE and Script
        targets) but are not rendered, so they stand in no field.
    """

    type: str
    fields: dict = field(default_factory=dict)
    name: str | None = None
    line: int = 0
    source: str | None = None
    proto: str | None = None
    hidden: list = field(default_factory=list)

    def get(self, key: str, default=None):
        return self.fields.get(key, default)

    def floats(self, key: str, default=None) -> np.ndarray | None:
        """A numeric field as a float64 array (``[]`` gives an empty one), else ``default``."""
        v = self.fields.get(key)
        if isinstance(v, np.ndarray):
            return v
        if isinstance(v, list) and not v:
            return np.zeros(0)
        return None if default is None else np.asarray(default, dtype=np.float64)

    def node(self, key: str) -> VrmlNode | None:
        v = self.fields.get(key)
        return v if isinstance(v, VrmlNode) else None

    def nodes(self, key: str) -> list:
        v = self.fields.get(key)
        if isinstance(v, VrmlNode):
            return [v]
        return [n for n in v if isinstance(n, VrmlNode)] if isinstance(v, list) else []

    def flag(self, key: str, default: bool) -> bool:
        v = self.fields.get(key)
        return v if isinstance(v, bool) else default

    def strings(self, key: str) -> list[str]:
        v = self.fields.get(key)
        if isinstance(v, str):
            return [v]
        return [s for s in v if isinstance(s, str)] if isinstance(v, list) else []


@dataclass
class VrmlDocument:
    """A parsed file with its PROTOs and Inlines expanded.

    nodes : the top-level nodes (built-in types only).
    defs : DEF name -> node of the file's own top level (PROTO bodies and inlined files keep
        their own names apart).
    routes : (from VrmlNode, from field, to VrmlNode, to field), ROUTEs of the file, of every
        PROTO instance and of every inlined file. Field names are kept as written
        (``set_translation``, ``fraction_changed``); a ROUTE to or from a PROTO instance's
        interface stands for one ROUTE per inner field that interface is IS-bound to, named
        as written at that IS.
    protos : PROTO / EXTERNPROTO name -> declaration, of the file's top level.
    dropped : what could not be loaded, for the whole load (this file, its inlines and
        EXTERNPROTO files), by kind -> count: "Inline" (not found or remote: an empty
        Group stands in), "EXTERNPROTO <name>" (instances left out), "ROUTE" (ROUTEs with an
        end left out, or to a PROTO interface field that no IS binds). Each file or PROTO
        that could not be found was also warned, once.
    path : the file, or None for text given without a path.
    """

    nodes: list
    defs: dict
    routes: list
    protos: dict = field(default_factory=dict)
    dropped: dict = field(default_factory=dict)
    path: str | None = None

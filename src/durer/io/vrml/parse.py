"""VRML97 (VRML 2.0) syntax: a tokenizer and parser into a small generic node tree.

Entry points:

- ``parse_vrml(data, path=None) -> VrmlDocument``: the text or bytes (gzip or not) of a file;
  ``path`` names it in messages and is the folder that Inline and EXTERNPROTO URLs are
  relative to (without it they are warned as unresolvable and left out).
- ``load_vrml(path) -> VrmlDocument``: the same for the file at ``path``.

The parser knows the grammar, not the node catalogue: a field's value is read by its shape
(see :mod:`durer.io.vrml.node`); a PROTO's fields by the type its interface declares. DEF
names are kept; USE gives the very node that was defined. What a consumer walks holds only
built-in nodes: PROTO instances are expanded where they stand (:mod:`durer.io.vrml.proto`),
an Inline becomes a Group of the inlined file's nodes, an EXTERNPROTO is looked up in a local
file (:mod:`durer.io.vrml.document`). ROUTEs are resolved to nodes in the scope they stand
in (the file, or one PROTO body, instanced with it); the DEF may come after the ROUTE, but a
name that no DEF of the scope defines is an error naming the ROUTE's line. Nodes keep their
line and their file (``source``), so an error in an inlined file names that file.

Tokens come from :mod:`durer.io.vrml.lex`, which hands a bracketed list of numbers to numpy
in one piece: the bulk of real files.
"""

from __future__ import annotations

import os
import warnings

import numpy as np

from durer.errors import DurerWarning
from durer.io.vrml.document import Files
from durer.io.vrml.lex import Lexer, number, string
from durer.io.vrml.node import VrmlDocument, VrmlNode
from durer.io.vrml.proto import (
    FIELD_TYPES,
    VALUE_ACCESS,
    ExternProto,
    Is,
    interface_field,
    read_externproto,
    read_proto,
    typed,
)

__all__ = ["VrmlDocument", "VrmlNode", "load_vrml", "parse_vrml"]
#: VRML 1.0 names some exporters still write in VRML 2.0 interfaces: the same types
_OLD_TYPES = {"SFLong": "SFInt32", "MFLong": "MFInt32"}

_DECLARATIONS = ("eventIn", "eventOut", "field", "exposedField")
_STATEMENTS = ("ROUTE", "PROTO", "EXTERNPROTO")  # may stand among a node's fields too


class _Scope:
    """A namespace: a file's top level, or one PROTO body."""

    def __init__(self, protos: dict, proto=None):
        self.defs: dict = {}
        self.events: dict = {}  # DEF name -> (interface, events) of a PROTO instance
        self.protos = dict(protos)  # a body sees the PROTOs declared before it, then its own
        self.proto = proto  # the PROTO whose body this is: what IS refers to
        self.routes: list = []
        self.pending: list = []  # ROUTEs naming a DEF not seen yet: resolved at the scope's end


class _Parser:
    def __init__(self, lexer: Lexer, files: Files):
        self.lx, self.files = lexer, files
        self.source = None if lexer.path is None else os.fspath(lexer.path)
        self.scope = _Scope({})
        self.warned_loose = False

    def document(self) -> VrmlDocument:
        nodes = []
        while True:
            kind, tok, _ = self.lx.peek()
            if kind == "eof":
                break
            if not self.declaration(kind, tok):
                node = self.statement()
                if node is not None:
                    nodes.append(node)
        s = self.close(self.scope)
        return VrmlDocument(nodes, s.defs, s.routes, s.protos, self.files.dropped, self.source)

    def declaration(self, kind, tok) -> bool:
        """Parse the ROUTE, PROTO or EXTERNPROTO statement starting here, if one does."""
        if kind != "word" or tok not in _STATEMENTS:
            return False
        if tok == "ROUTE":
            self.route()
        else:
            proto = read_proto(self) if tok == "PROTO" else read_externproto(self)
            self.scope.protos[proto.name] = proto
        return True

    def body(self, proto) -> tuple[list, list]:
        """A PROTO body's statements up to '}', in a scope of its own: (nodes, ROUTEs)."""
        outer, scope = self.scope, _Scope(self.scope.protos, proto)
        self.scope, nodes = scope, []
        try:
            while True:
                kind, tok, line = self.lx.peek()
                if kind == "punct" and tok == "}":
                    self.lx.next()
                    break
                if kind == "eof":
                    raise self.lx.error(f"file ends inside the body of PROTO {proto.name}", line)
                if not self.declaration(kind, tok):
                    nodes.append(self.statement())
            self.close(scope)
        finally:
            self.scope = outer
        return nodes, scope.routes

    # --- ROUTEs -----------------------------------------------------------------------------
    def route(self):
        self.lx.next()
        src = self.lx.next()
        self.lx.expect("TO", "in a ROUTE")
        dst = self.lx.next()[1]
        if "." not in src[1] or "." not in dst:
            raise self.lx.error("a ROUTE joins node.field TO node.field")
        route = (*src[1].split(".", 1), *dst.split(".", 1), src[2])
        if route[0] in self.scope.defs and route[2] in self.scope.defs:
            self.connect(self.scope, route)
        else:
            self.scope.pending.append(route)

    def connect(self, scope: _Scope, route):
        a, f, b, g, line = route
        ends = []
        for name, fld in ((a, f), (b, g)):
            if name not in scope.defs:
                where = f"the body of PROTO {scope.proto.name}" if scope.proto else "this file"
                raise self.lx.error(f"ROUTE {a}.{f} TO {b}.{g}: no node is DEF {name!r} in {where}", line)
            ends.append(self.ends(scope, name, fld, line))
        if not (ends[0] and ends[1]):
            self.files.drop("ROUTE")
            return
        scope.routes += [(n, x, m, y) for n, x in ends[0] for m, y in ends[1]]

    def ends(self, scope: _Scope, name: str, fld: str, line: int) -> list:
        """The (node, field)s a ROUTE's end names: one, or those a PROTO instance's interface
        field is IS-bound to (none for an instance left out)."""
        node = scope.defs[name]
        if node is None or name not in scope.events:
            return [] if node is None else [(node, fld)]
        interface, events = scope.events[name]
        d = interface_field(interface, fld)
        if d is None:
            raise self.lx.error(f"ROUTE: {name}, an instance of {node.proto}, has no field {fld!r}", line)
        return events.get(d.name, [])

    def close(self, scope: _Scope) -> _Scope:
        for route in scope.pending:
            self.connect(scope, route)
        scope.pending = []
        return scope

    # --- nodes ------------------------------------------------------------------------------
    def statement(self):
        """A node, ``DEF name node``, ``USE name`` or ``NULL`` (None, as is an instance of an
        EXTERNPROTO that could not be found)."""
        kind, tok, line = self.lx.next()
        if tok == "NULL":
            return None
        if tok == "USE":
            kind, name, line = self.lx.next()
            if name not in self.scope.defs:
                raise self.lx.error(f"USE of {name!r}, which no DEF defined before", line)
            return self.scope.defs[name]
        if tok == "DEF":
            _, name, _ = self.lx.next()
            self.scope.events.pop(name, None)
            node = self.scope.defs[name] = self.node(*self.lx.next(), name=name)
            return node
        return self.node(kind, tok, line)

    def fields(self, owner: str):
        """After '{': (kind, name, line) of each field up to '}', statements among them
        parsed on the way."""
        while True:
            kind, key, line = self.lx.next()
            if key == "}" and kind == "punct":
                return
            if kind != "word":
                raise self.lx.error(f"expected a field name in {owner}, found {key or 'the end of the file'!r}", line)
            if key in _STATEMENTS:
                self.lx.peeked.insert(0, (kind, key, line))
                self.declaration(kind, key)
                continue
            yield kind, key, line

    def node(self, kind, tok, line, name=None) -> VrmlNode | None:
        if kind != "word" or tok in _STATEMENTS:
            raise self.lx.error(f"expected a node, found {tok or 'the end of the file'!r}", line)
        proto = self.scope.protos.get(tok)
        if proto is not None:
            return self.instance(proto, line, name)
        self.lx.expect("{", f"after {tok}")
        node = VrmlNode(tok, name=name, line=line, source=self.source)
        for _, key, fline in self.fields(tok):
            if key in ("DEF", "USE") or self.lx.peek()[1:2] == ("{",):
                self.loose_child(node, key, fline)  # a node where a field name belongs
                continue
            ftype = None
            if key in _DECLARATIONS:  # a Script's interface: 'field SFFloat x 1'
                access, ftype, key = key, self.field_type(), self.lx.next()[1]
                if access in ("eventIn", "eventOut"):  # events carry no value
                    if self.at_is():
                        self.is_target(key, ftype)[0].append((node, key))
                    continue
            if self.at_is():
                links, d = self.is_target(key, ftype)
                links.append((node, key))
                if d.access in VALUE_ACCESS:
                    node.fields[key] = Is(d.name)
            elif ftype is None:
                value = self.value(tok, key)
                if key == "children" and isinstance(node.fields.get(key), list):  # after loose ones
                    value = node.fields[key] + (value if isinstance(value, list) else [value])
                node.fields[key] = value
            else:
                node.fields[key] = self.typed_value(ftype, tok, key)
        if tok == "Inline" and not isinstance(node.fields.get("url"), Is):
            self.scope.routes += self.files.inline(node)
        return node

    def loose_child(self, node: VrmlNode, key: str, line: int) -> None:
        """A node written in a grouping node without ``children``: read as one of its children,
        as browsers do, with one warning per file."""
        self.lx.peeked.insert(0, ("word", key, line))
        child = self.statement()
        kids = node.fields.get("children")
        node.fields["children"] = ([] if kids is None else kids if isinstance(kids, list) else [kids]) + [child]
        if not self.warned_loose:
            self.warned_loose = True
            warnings.warn(
                f"{self.source or '<vrml>'}:{line}: {node.type} holds a node without a field "
                "name: read as one of its children",
                DurerWarning,
                stacklevel=2,
            )

    def instance(self, proto, line: int, name: str | None) -> VrmlNode | None:
        """``Name { field value ... }`` of a PROTO or EXTERNPROTO, expanded."""
        self.lx.expect("{", f"after {proto.name}")
        values, links = {}, []  # links: (links of the enclosing body's field, inner field)
        for _, key, fline in self.fields(proto.name):
            d = interface_field(proto.interface, key)
            if d is None:
                raise self.lx.error(
                    f"{proto.name} has no field {key!r} (its interface: {', '.join(proto.interface) or 'empty'})", fline
                )
            if self.at_is():
                outer, od = self.is_target(key, d.type)
                links.append((outer, d.name))
                if od.access in VALUE_ACCESS and d.access in VALUE_ACCESS:
                    values[d.name] = Is(od.name)
            elif d.access in VALUE_ACCESS:
                values[d.name] = self.typed_value(d.type, proto.name, key)
            else:
                raise self.lx.error(f"{proto.name}.{key} is an {d.access}: it takes no value", fline)
        target = self.files.extern(proto) if isinstance(proto, ExternProto) else proto
        made = None if target is None else target.instantiate(values, self.files.inline)
        if made is None:  # unresolved, or its body's first node was itself left out
            self.files.drop(f"{'EXTERNPROTO' if target is None else 'PROTO'} {proto.name}")
            return None
        for outer, inner in links:
            outer += made.events.get(inner, [])
        self.scope.routes += made.routes
        if name is not None:
            made.root.name = name
            self.scope.events[name] = (proto.interface, made.events)
        return made.root

    def at_is(self) -> bool:
        kind, tok, _ = self.lx.peek()
        return kind == "word" and tok == "IS"

    def is_target(self, key: str, ftype: str | None):
        """``IS name`` after field ``key`` (of type ``ftype`` where known): the enclosing
        PROTO's link list for ``name`` and its declaration."""
        _, _, line = self.lx.next()
        _, name, nline = self.lx.next()
        proto = self.scope.proto
        if proto is None:
            raise self.lx.error(f"{key} IS {name}: IS is only valid inside a PROTO body", line)
        d = proto.interface.get(name)
        if d is None:
            raise self.lx.error(
                f"{key} IS {name}: PROTO {proto.name} declares no {name!r} "
                f"(its interface: {', '.join(proto.interface) or 'empty'})",
                nline,
            )
        if ftype is not None and ftype != d.type:
            raise self.lx.error(f"{key} IS {name}: a {ftype} cannot stand for the {d.type} {name}", nline)
        return proto.links.setdefault(name, []), d

    # --- values -----------------------------------------------------------------------------
    def field_type(self) -> str:
        _, t, line = self.lx.next()
        t = _OLD_TYPES.get(t, t)
        if t not in FIELD_TYPES:
            raise self.lx.error(f"unknown field type {t or 'the end of the file'!r}", line)
        return t

    def typed_value(self, ftype: str, owner: str, name: str):
        """The value of field ``name`` as its declared type requires, or a MeshFormatError."""
        line = self.lx.peek()[2]
        value, problem = typed(ftype, self.value(owner, name))
        if problem:
            raise self.lx.error(f"{owner}.{name} ({ftype}) {problem}", line)
        return value

    def value(self, owner: str, name: str):
        kind, tok, line = self.lx.peek()
        if tok == "IS" and kind == "word":
            raise self.lx.error(f"{owner}.{name}: IS may only stand for a field's value inside a PROTO body", line)
        if kind == "punct" and tok == "[":
            self.lx.next()
            return self.mf_value(owner, name)
        if kind == "number":
            out = []
            while self.lx.peek()[0] == "number":
                out.append(number(self.lx.next()[1]))
            return np.array(out, dtype=np.float64)
        if kind == "string":
            return string(self.lx.next()[1])
        if tok in ("TRUE", "FALSE"):
            self.lx.next()
            return tok == "TRUE"
        if kind == "word":
            return self.statement()
        raise self.lx.error(f"field {owner}.{name} has no value (found {tok or 'the end'!r})", line)

    def mf_value(self, owner: str, name: str):
        fast = self.lx.numeric_list()
        if fast is not None:
            return fast
        numbers, items = [], []
        while True:
            kind, tok, line = self.lx.peek()
            if kind == "punct" and tok == "]":
                self.lx.next()
                break
            if kind == "eof":
                raise self.lx.error(f"file ends inside {owner}.{name} [ ... ]", line)
            if kind == "number":
                numbers.append(number(self.lx.next()[1]))
            elif tok == "ROUTE":
                self.route()
            elif kind == "string":
                items.append(string(self.lx.next()[1]))
            elif tok in ("TRUE", "FALSE"):
                items.append(self.lx.next()[1] == "TRUE")
            elif kind == "word" and (tok in ("DEF", "USE", "NULL") or self.lx.peek(1)[1] == "{"):
                items.append(self.statement())
            else:
                raise self.lx.error(f"unexpected {tok!r} in {owner}.{name}", line)
        if numbers and items:
            raise self.lx.error(f"{owner}.{name} mixes numbers with other values")
        return np.array(numbers, dtype=np.float64) if numbers else items


def _parse_text(text: str, path, files: Files) -> VrmlDocument:
    return _Parser(Lexer(text, path), files).document()


def parse_vrml(data: bytes | str, path=None) -> VrmlDocument:
    """Parse a VRML 2.0 file's contents (bytes: UTF-8, or gzip of it), PROTOs and Inlines
    expanded (see the module notes).

    Raises MeshFormatError naming the file and line: a missing or wrong ``#VRML V2.0``
    header, bad syntax, a USE before its DEF, a ROUTE naming no DEF, an IS naming no
    interface field, an instance field its PROTO does not declare, a value not of its
    declared type, files that inline each other, bytes that are not UTF-8. A remote or
    missing Inline or EXTERNPROTO file is a DurerWarning (see ``VrmlDocument.dropped``).
    """
    return Files(_parse_text).load(path, data=data)


def load_vrml(path) -> VrmlDocument:
    """The VRML 2.0 file at ``path`` (plain or gzip), parsed as :func:`parse_vrml` does."""
    return Files(_parse_text).load(path)

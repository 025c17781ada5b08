"""VRML97 PROTO and EXTERNPROTO (ISO/IEC 14772-1, 4.8 and 4.9): interfaces, typed values,
and instances as copies of the body.

A PROTO's body is parsed once, where it is declared, into a template: ordinary VrmlNodes in
which a field bound by ``IS`` holds an :class:`Is` marker. A PROTO instanced inside the body is
expanded right there, so a template holds built-in nodes only, and a PROTO cannot instance
itself (its name is not declared until its body ends). Instancing copies the whole body
(every DEF a fresh node, every ROUTE between the copies) and puts the instance's field values,
or the interface defaults, where the markers stood. The copy's first node is the instance; the
others hang on its ``hidden`` list. An IS on an event (or an exposedField) is a link: a ROUTE
to the instance's interface field goes to every inner field bound to it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from durer.io.vrml.node import VrmlNode

__all__ = [
    "FIELD_TYPES",
    "Decl",
    "ExternProto",
    "Instance",
    "Is",
    "Proto",
    "extern_mismatch",
    "interface_field",
    "read_externproto",
    "read_proto",
    "typed",
]

#: numbers per value of each numeric type (0: any number, SFImage); MF types take a multiple
_WIDTH = {
    "Float": 1,
    "Int32": 1,
    "Time": 1,
    "Double": 1,
    "Vec2f": 2,
    "Vec2d": 2,
    "Vec3f": 3,
    "Vec3d": 3,
    "Color": 3,
    "Rotation": 4,
    "ColorRGBA": 4,
    "Vec4f": 4,
    "Vec4d": 4,
    "Matrix3f": 9,
    "Matrix3d": 9,
    "Matrix4f": 16,
    "Matrix4d": 16,
}
FIELD_TYPES = frozenset([p + t for p in ("SF", "MF") for t in (*_WIDTH, "Bool", "String", "Node")] + ["SFImage"])
VALUE_ACCESS = ("field", "exposedField")  # the kinds of declaration that hold a value
NO_VALUE = object()  # the default of an event, or of an EXTERNPROTO field (not known here)


@dataclass(frozen=True)
class Is:
    """In a PROTO body's template: this field takes the value of interface field ``name``."""

    name: str


@dataclass(eq=False)
class Decl:
    """One interface declaration: ``access type name [default]``."""

    access: str  # field, exposedField, eventIn or eventOut
    type: str
    name: str
    line: int
    default: object = NO_VALUE


@dataclass(eq=False)
class Proto:
    """A PROTO: its interface and its body as a template (see the module notes)."""

    name: str
    interface: dict  # name -> Decl, in the order declared
    line: int
    source: str | None
    body: list = field(default_factory=list)  # template nodes; the first is the instance
    routes: list = field(default_factory=list)  # (node, field, node, field) within the body
    links: dict = field(default_factory=dict)  # interface name -> [(template node, field)]

    def instantiate(self, values: dict, expand) -> Instance | None:
        """A fresh copy of the body, ``values`` (interface name -> value) bound, or None when
        the body's first node was itself left out. ``expand(inline_node) -> routes`` loads an
        Inline whose url an IS gave."""
        binds: dict = {}
        copy = _Copier(binds, expand)
        for d in self.interface.values():
            if d.access in VALUE_ACCESS:
                binds[d.name] = values[d.name] if d.name in values else copy.value(d.default)
        body = [copy.value(n) for n in self.body]
        root = body[0]
        if not isinstance(root, VrmlNode):
            return None
        root.proto = self.name
        root.hidden = root.hidden + [n for n in body[1:] if isinstance(n, VrmlNode)]
        events = {k: [(copy.node(n), f) for n, f in v] for k, v in self.links.items()}
        routes = [(copy.node(a), f, copy.node(b), g) for a, f, b, g in self.routes]
        return Instance(root, events, routes + copy.routes)


@dataclass(eq=False)
class ExternProto:
    """An EXTERNPROTO: an interface without defaults and where the PROTO lives.

    target is the resolved PROTO once looked up (None if it could not be); state is "new",
    "resolving" or "done".
    """

    name: str
    interface: dict
    urls: list
    line: int
    source: str | None
    target: Proto | None = None
    state: str = "new"


@dataclass(eq=False)
class Instance:
    """An expanded instance: its node, interface field -> inner (node, field)s, its ROUTEs."""

    root: VrmlNode
    events: dict
    routes: list


class _Copier:
    """Deep copies of template nodes, one per template node (so USE stays shared), with every
    Is marker replaced by its binding (not copied: it is the instance's own value)."""

    def __init__(self, binds: dict, expand):
        self.binds, self.expand = binds, expand
        self.memo: dict = {}
        self.routes: list = []  # ROUTEs of Inlines loaded while copying

    def value(self, v):
        if isinstance(v, VrmlNode):
            return self.node(v)
        if isinstance(v, list):
            return [self.value(x) for x in v]
        return v  # arrays, strings, bools, None: shared, nothing changes them

    def node(self, n: VrmlNode) -> VrmlNode:
        new = self.memo.get(id(n))
        if new is not None:
            return new
        new = self.memo[id(n)] = replace(n, fields={}, hidden=[])
        for k, v in n.fields.items():
            if isinstance(v, Is):
                if v.name in self.binds:
                    new.fields[k] = self.binds[v.name]
            else:
                new.fields[k] = self.value(v)
        new.hidden = [self.node(h) for h in n.hidden]
        if new.type == "Inline" and not isinstance(new.fields.get("url"), Is):
            self.routes += self.expand(new)
        return new


def typed(ftype: str, v):
    """A value parsed by its shape, checked against ``ftype``: (value, None) or (None, what is
    wrong). MF values come out as lists (nodes, strings, bools) or 1D float64 arrays."""
    kind, mf = ftype[2:], ftype.startswith("MF")
    if kind == "Node":
        if not mf:
            ok = v is None or isinstance(v, VrmlNode)
            return (v, None) if ok else (None, "needs a node or NULL")
        items = v if isinstance(v, list) else [v]
        if all(n is None or isinstance(n, VrmlNode) for n in items):
            return [n for n in items if n is not None], None  # None: an instance left out
        return None, "needs nodes"
    for name, t in (("Bool", bool), ("String", str)):
        if kind == name:
            if isinstance(v, t):
                return ([v] if mf else v), None
            if mf and isinstance(v, list) and all(isinstance(x, t) for x in v):
                return v, None
            return None, f"needs {'TRUE or FALSE' if t is bool else 'a string'}"
    if mf and isinstance(v, list) and not v:
        v = np.zeros(0)
    if not isinstance(v, np.ndarray):
        return None, "needs numbers"
    width = _WIDTH.get(kind, 0)
    if width and (len(v) % width if mf else len(v) != width):
        return None, f"needs {'a multiple of ' if mf else ''}{width} numbers, got {len(v)}"
    if kind == "Image" and (len(v) < 3 or len(v) != 3 + v[:2].prod()):
        return None, "needs width, height, components and width * height pixels"
    if kind == "Int32" and np.any(v != np.round(v)):
        return None, "needs integers"
    return v, None


def interface_field(interface: dict, name: str) -> Decl | None:
    """The declaration ``name`` refers to: itself, or ``set_x`` / ``x_changed`` of an
    exposedField x."""
    d = interface.get(name)
    if d is not None:
        return d
    base = name[4:] if name.startswith("set_") else name[:-8] if name.endswith("_changed") else None
    d = interface.get(base) if base else None
    return d if d is not None and d.access == "exposedField" else None


def extern_mismatch(ext: ExternProto, proto: Proto) -> str | None:
    """Why ``proto`` cannot stand for ``ext`` (a field it lacks or types apart), or None."""
    for d in ext.interface.values():
        got = proto.interface.get(d.name)
        if got is None:
            return f"EXTERNPROTO {ext.name} declares {d.name}, which the PROTO lacks"
        if got.type != d.type:
            return f"EXTERNPROTO {ext.name} declares {d.type} {d.name}, the PROTO {got.type} {d.name}"
    return None


def _interface(p, owner: str, extern: bool) -> dict:
    """``[ declarations ]`` of a PROTO (with defaults) or EXTERNPROTO (without)."""
    p.lx.expect("[", f"after PROTO {owner}")
    out: dict = {}
    while True:
        kind, access, line = p.lx.next()
        if kind == "punct" and access == "]":
            return out
        if access not in ("field", "exposedField", "eventIn", "eventOut") or kind != "word":
            raise p.lx.error(
                f"expected a declaration in the interface of {owner}, found {access or 'the end of the file'!r}", line
            )
        ftype = p.field_type()
        kind, name, line = p.lx.next()
        if kind != "word":
            raise p.lx.error(f"expected a field name in the interface of {owner}", line)
        if name in out:
            raise p.lx.error(f"{owner} declares {name!r} twice", line)
        d = out[name] = Decl(access, ftype, name, line)
        if access in VALUE_ACCESS and not extern:
            d.default = p.typed_value(ftype, owner, name)


def read_proto(p) -> Proto:
    """``PROTO name [ interface ] { body }``, the parser ``p`` standing on PROTO."""
    _, _, line = p.lx.next()
    kind, name, nline = p.lx.next()
    if kind != "word":
        raise p.lx.error(f"expected the PROTO's name, found {name!r}", nline)
    proto = Proto(name, _interface(p, name, False), line, p.source)
    p.lx.expect("{", f"to open the body of PROTO {name}")
    proto.body, proto.routes = p.body(proto)
    if not proto.body:
        raise p.lx.error(f"PROTO {name} has an empty body (it needs a node)", line)
    return proto


def read_externproto(p) -> ExternProto:
    """``EXTERNPROTO name [ interface ] url``, the parser ``p`` standing on EXTERNPROTO."""
    _, _, line = p.lx.next()
    kind, name, nline = p.lx.next()
    if kind != "word":
        raise p.lx.error(f"expected the EXTERNPROTO's name, found {name!r}", nline)
    interface = _interface(p, name, True)
    urls, problem = typed("MFString", p.value("EXTERNPROTO " + name, "url"))
    if problem:
        raise p.lx.error(f"EXTERNPROTO {name}: its url {problem}", line)
    return ExternProto(name, interface, urls, line, p.source)

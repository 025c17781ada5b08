"""VRML97 (VRML 2.0) syntax: a tokenizer and parser into a small generic node tree.

The parser knows the grammar, not the node catalogue: a field's value is read by its shape.
Numbers become a 1D float64 array (one for ``translation 1 2 3``, one for a whole
``point [ ... ]`` list), TRUE / FALSE become bools, strings str (a bracketed list of them a
list), nodes VrmlNode (a bracketed list of them a list), NULL None, ``[]`` an empty list.
DEF names are kept; USE gives the very node that was defined. ROUTEs are collected. PROTO and
EXTERNPROTO are refused with a clear error.

Big numeric lists are the bulk of real files, so a bracketed list holding only numbers is
handed to numpy's parser in one piece.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from durer.errors import MeshFormatError
from durer.io._text import count_tokens, parse_block

__all__ = ["VrmlNode", "VrmlDocument", "parse_vrml"]

_TOKEN = re.compile(r"""
    (?P<space>[\s,]+)
  | (?P<comment>\#[^\n]*)
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<punct>[\[\]{}])
  | (?P<number>[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?))
  | (?P<word>[^\x00-\x20"\#',\[\\\]{}0-9+\-.][^\x00-\x20"\#',\[\\\]{}]*)
""", re.VERBOSE)
_NUMERIC_LIST = re.compile(r"[0-9eE+\-.\s,]*\]")  # a list body with only numbers in it
_DECLARATIONS = ("eventIn", "eventOut", "field", "exposedField")


@dataclass(eq=False)
class VrmlNode:
    """One node: its type, its fields as parsed, its DEF name and the line it starts on."""

    type: str
    fields: dict = field(default_factory=dict)
    name: str | None = None
    line: int = 0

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
    """A parsed file: its top-level nodes, DEF names and ROUTE statements."""

    nodes: list
    defs: dict
    routes: list  # (from node, from field, to node, to field) names


class _Lexer:
    """Tokens on demand, with the line number kept up to date."""

    def __init__(self, text: str, path):
        self.text, self.path, self.pos, self.line = text, path, 0, 1
        self.peeked: list = []

    def error(self, message: str, line: int | None = None):
        return MeshFormatError(message, self.path, line=line or self.line)

    def _scan(self):
        text = self.text
        while self.pos < len(text):
            m = _TOKEN.match(text, self.pos)
            if m is None:
                raise self.error(f"unexpected character {text[self.pos]!r}")
            self.pos = m.end()
            kind = m.lastgroup
            if kind in ("space", "comment"):
                self.line += m.group().count("\n")
                continue
            return kind, m.group(), self.line
        return "eof", "", self.line

    def peek(self, k: int = 0):
        while len(self.peeked) <= k:
            self.peeked.append(self._scan())
        return self.peeked[k]

    def next(self):
        return self.peeked.pop(0) if self.peeked else self._scan()

    def expect(self, value: str, what: str):
        kind, tok, line = self.next()
        if tok != value or kind == "string":
            raise self.error(f"expected {value!r} {what}, found {tok or 'the end of the file'!r}",
                             line)

    def numeric_list(self) -> np.ndarray | None:
        """Right after '[': the whole list if it holds only numbers (then ']' is consumed)."""
        if self.peeked:
            return None
        m = _NUMERIC_LIST.match(self.text, self.pos)
        if m is None:
            return None
        raw = self.text[self.pos:m.end() - 1]
        body = raw.replace(",", " ").encode("ascii")  # the pattern let only ASCII through
        n = count_tokens(body)
        if n == 0:
            return None  # '[]': its type is unknown, the caller makes it an empty list
        integral = not any(c in raw for c in ".eE")  # an index list: the faster integer parse
        values = parse_block(body, np.int64 if integral else np.float64, n)
        if values is None:
            return None  # let the token by token path name the bad token
        self.line += raw.count("\n")
        self.pos = m.end()
        return values.astype(np.float64) if integral else values


def _number(tok: str) -> float:
    return float(int(tok, 16)) if tok.lstrip("+-")[:2].lower() == "0x" else float(tok)


def _string(tok: str) -> str:
    return re.sub(r"\\(.)", r"\1", tok[1:-1])


class _Parser:
    def __init__(self, lexer: _Lexer):
        self.lx = lexer
        self.defs: dict = {}
        self.routes: list = []

    def document(self) -> list:
        nodes = []
        while True:
            kind, tok, line = self.lx.peek()
            if kind == "eof":
                return nodes
            if tok in ("PROTO", "EXTERNPROTO"):
                raise self.lx.error(f"{tok} is not supported (define the nodes in the file "
                                    "instead)", line)
            if tok == "ROUTE":
                self.route()
                continue
            nodes.append(self.statement())

    def route(self):
        self.lx.next()
        src = self.lx.next()[1]
        self.lx.expect("TO", "in a ROUTE")
        dst = self.lx.next()[1]
        if "." not in src or "." not in dst:
            raise self.lx.error("a ROUTE joins node.field TO node.field")
        self.routes.append(tuple(src.split(".", 1)) + tuple(dst.split(".", 1)))

    def statement(self):
        """A node, ``DEF name node``, ``USE name`` or ``NULL``."""
        kind, tok, line = self.lx.next()
        if tok == "NULL":
            return None
        if tok == "USE":
            kind, name, line = self.lx.next()
            if name not in self.defs:
                raise self.lx.error(f"USE of {name!r}, which no DEF defined before", line)
            return self.defs[name]
        if tok == "DEF":
            _, name, _ = self.lx.next()
            node = self.node(*self.lx.next())
            node.name = name
            self.defs[name] = node
            return node
        return self.node(kind, tok, line)

    def node(self, kind, tok, line) -> VrmlNode:
        if kind != "word":
            raise self.lx.error(f"expected a node, found {tok or 'the end of the file'!r}", line)
        if tok in ("PROTO", "EXTERNPROTO"):
            raise self.lx.error(f"{tok} is not supported", line)
        self.lx.expect("{", f"after {tok}")
        node = VrmlNode(tok, line=line)
        while True:
            kind, name, fline = self.lx.next()
            if name == "}" and kind == "punct":
                return node
            if kind != "word":
                raise self.lx.error(f"expected a field name in {tok}, found "
                                    f"{name or 'the end of the file'!r}", fline)
            if name == "ROUTE":  # a ROUTE may stand among the fields
                self.lx.peeked.insert(0, (kind, name, fline))
                self.route()
                continue
            if name in ("PROTO", "EXTERNPROTO"):
                raise self.lx.error(f"{name} is not supported", fline)
            if name in _DECLARATIONS:  # a Script's interface: 'field SFFloat x 1'
                self.lx.next()  # the field type
                decl, name = name, self.lx.next()[1]
                if decl in ("eventIn", "eventOut"):
                    continue  # events carry no value
            node.fields[name] = self.value(tok, name)

    def value(self, owner: str, name: str):
        kind, tok, line = self.lx.peek()
        if tok == "IS":
            raise self.lx.error("IS is only valid inside a PROTO, which is not supported", line)
        if kind == "punct" and tok == "[":
            self.lx.next()
            return self.mf_value(owner, name)
        if kind == "number":
            out = []
            while self.lx.peek()[0] == "number":
                out.append(_number(self.lx.next()[1]))
            return np.array(out, dtype=np.float64)
        if kind == "string":
            return _string(self.lx.next()[1])
        if tok in ("TRUE", "FALSE"):
            self.lx.next()
            return tok == "TRUE"
        if kind == "word":
            return self.statement()
        raise self.lx.error(f"field {owner}.{name} has no value (found {tok or 'the end'!r})",
                            line)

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
                numbers.append(_number(self.lx.next()[1]))
            elif tok == "ROUTE":
                self.route()
            elif kind == "string":
                items.append(_string(self.lx.next()[1]))
            elif tok in ("TRUE", "FALSE"):
                items.append(self.lx.next()[1] == "TRUE")
            elif kind == "word" and (tok in ("DEF", "USE", "NULL") or self.lx.peek(1)[1] == "{"):
                items.append(self.statement())
            else:
                raise self.lx.error(f"unexpected {tok!r} in {owner}.{name}", line)
        if numbers and items:
            raise self.lx.error(f"{owner}.{name} mixes numbers with other values")
        return np.array(numbers, dtype=np.float64) if numbers else items


def parse_vrml(data: bytes | str, path=None) -> VrmlDocument:
    """Parse a VRML 2.0 file's contents (bytes are decoded as UTF-8).

    Raises MeshFormatError naming the line: a missing or wrong ``#VRML V2.0`` header, bad
    syntax, a USE before its DEF, PROTO / EXTERNPROTO, bytes that are not UTF-8.
    """
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError as e:
            raise MeshFormatError(f"byte 0x{data[e.start]:02x} is not UTF-8 text", path,
                                  line=data.count(b"\n", 0, e.start) + 1) from None
    else:
        text = data
    text = text.lstrip("\ufeff")
    if not text.strip():
        raise MeshFormatError("empty file", path)
    first = text.split("\n", 1)[0]
    if not first.startswith("#VRML V2.0"):
        what = "VRML 1.0 is not supported" if first.startswith("#VRML V1.0") else \
            "not a VRML 2.0 file: the first line must be '#VRML V2.0 utf8'"
        raise MeshFormatError(what, path, line=1)
    parser = _Parser(_Lexer(text, path))
    nodes = parser.document()
    return VrmlDocument(nodes, parser.defs, parser.routes)

"""VRML97 tokens: words, numbers, strings, brackets, with the line number kept up to date.

Big numeric lists are the bulk of real files, so a bracketed list holding only numbers is
handed to numpy's parser in one piece (:meth:`Lexer.numeric_list`).
"""

from __future__ import annotations

import re

import numpy as np

from durer.errors import MeshFormatError
from durer.io._text import count_tokens, parse_block

__all__ = ["Lexer", "number", "string"]

_SKIP = r"(?:[\s,]+|\#[^\n]*)*+"  # space, commas, comments; possessive: no backtracking
_TOKEN = re.compile(
    _SKIP
    + r"""(?:
    (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<punct>[\[\]{}])
  | (?P<number>[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?))
  | (?P<word>[^\x00-\x20"\#',\[\\\]{}0-9+\-.][^\x00-\x20"\#',\[\\\]{}]*)
  | (?P<eof>\Z))""",
    re.VERBOSE,
)  # one match per token, what comes before it included
_NUMERIC_LIST = re.compile(r"[0-9eE+\-.\s,]*\]")  # a list body with only numbers in it


class Lexer:
    """Tokens on demand, with the line number kept up to date."""

    def __init__(self, text: str, path):
        self.text, self.path, self.pos, self.line = text, path, 0, 1
        self.peeked: list = []

    def error(self, message: str, line: int | None = None):
        return MeshFormatError(message, self.path, line=line or self.line)

    def _scan(self):
        text, pos = self.text, self.pos
        m = _TOKEN.match(text, pos)
        if m is None:
            self.pos = re.compile(_SKIP).match(text, pos).end()
            self.line += text.count("\n", pos, self.pos)
            raise self.error(f"unexpected character {text[self.pos]!r}")
        kind = m.lastgroup
        self.line += text.count("\n", pos, m.start(kind))
        line, tok, self.pos = self.line, m.group(kind), m.end()
        if kind == "string":
            self.line += tok.count("\n")  # a string may span lines
        return kind, tok, line

    def peek(self, k: int = 0):
        while len(self.peeked) <= k:
            self.peeked.append(self._scan())
        return self.peeked[k]

    def next(self):
        return self.peeked.pop(0) if self.peeked else self._scan()

    def expect(self, value: str, what: str):
        kind, tok, line = self.next()
        if tok != value or kind == "string":
            raise self.error(f"expected {value!r} {what}, found {tok or 'the end of the file'!r}", line)

    def numeric_list(self) -> np.ndarray | None:
        """Right after '[': the whole list if it holds only numbers (then ']' is consumed)."""
        if self.peeked:
            return None
        m = _NUMERIC_LIST.match(self.text, self.pos)
        if m is None:
            return None
        raw = self.text[self.pos : m.end() - 1]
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


def number(tok: str) -> float:
    return float(int(tok, 16)) if tok.lstrip("+-")[:2].lower() == "0x" else float(tok)


def string(tok: str) -> str:
    return re.sub(r"\\(.)", r"\1", tok[1:-1])

"""The tree every scene-graph node lives in: :class:`Node` (name, parent, life cycle, cached
bounds) and :class:`Group` (ordered children). The concrete nodes are in
:mod:`durer.scene.node`, which re-exports these two.
"""

from __future__ import annotations

import numpy as np

from durer.errors import SceneError
from durer.math.bounds import transform_box, union_boxes
from durer.scene.serialize import plain

__all__ = ["Node", "Group", "IDENTITY"]

IDENTITY = np.eye(4)
IDENTITY.flags.writeable = False


def _name(value):
    if value is not None and (not isinstance(value, str) or "/" in value or not value):
        raise SceneError(f"a node name must be a non-empty string without '/', got {value!r}")
    return value


class Node:
    """The base of every node: a name, a parent link, a life cycle.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | name | str or None | None | for lookup (``Scene.find``) and paths; no ``/`` |

    ``parent`` is set when the node is added to a group; ``children`` is empty for leaves.
    """

    type_name = "node"

    def __init__(self, *, name=None):
        self._name = _name(name)
        self._parent = None
        self._summary = None  # cached (bounds, shape count, holds lights or cameras)
        self._started = False
        self.on_start = None
        self.on_update = None
        self.on_late_update = None

    # --- structure ------------------------------------------------------------------------
    name = property(lambda self: self._name, lambda self, v: setattr(self, "_name", _name(v)))

    @property
    def parent(self):
        return self._parent

    @property
    def children(self) -> tuple:
        return ()

    @property
    def local_matrix(self) -> np.ndarray:
        """(4, 4) float64 parent_from_node, read-only: the identity for all but Transforms."""
        return IDENTITY

    @property
    def root(self) -> Node:
        node = self
        while node._parent is not None:
            node = node._parent
        return node

    @property
    def path(self) -> str:
        """'root/car/mirror': the names from the root down; an unnamed node is ``#index``."""
        parts, node = [], self
        while node is not None:
            p = node._parent
            parts.append(node._name or (f"#{p._children.index(node)}" if p else "#0"))
            node = p
        return "/".join(reversed(parts))

    def traverse(self):
        """Every node of the subtree, this one first, depth first, left to right."""
        stack = [self]
        while stack:
            node = stack.pop()
            yield node
            stack.extend(reversed(node.children))

    def world_matrix(self) -> np.ndarray:
        """(4, 4) float64 world_from_node: the local matrices from the root down, multiplied."""
        chain, node = [], self
        while node is not None:
            if node.local_matrix is not IDENTITY:
                chain.append(node.local_matrix)
            node = node._parent
        m = np.eye(4)
        for local in reversed(chain):
            m = m @ local
        return m

    def _invalidate(self):
        """Drop the cached bounds here and above (a node without a cache has none above it)."""
        node = self
        while node is not None and node._summary is not None:
            node._summary = None
            node = node._parent

    # --- bounds ---------------------------------------------------------------------------
    def _own_summary(self):
        return None, 0, False

    def summary(self):
        """(bounds (2, 3) float64 or None, number of shapes, holds lights or cameras) of the
        subtree, in this node's frame; cached until something below changes."""
        if self._summary is None:
            self._summary = self._own_summary()
        return self._summary

    def bounds(self):
        """(2, 3) float64 box of the subtree's geometry in this node's frame, or None when it
        has none. Conservative (boxes of transformed boxes), as culling needs."""
        return self.summary()[0]

    # --- life cycle -----------------------------------------------------------------------
    def start(self):
        """Called once, before the node's first frame."""
        if self.on_start is not None:
            self.on_start(self)

    def update(self, t: float, dt: float):
        """Called every frame at time ``t`` seconds, ``dt`` after the previous frame."""
        if self.on_update is not None:
            self.on_update(self, t, dt)

    def late_update(self, t: float, dt: float):
        """Called every frame after every node's ``update`` (to read where things ended up)."""
        if self.on_late_update is not None:
            self.on_late_update(self, t, dt)

    # --- description ----------------------------------------------------------------------
    def params(self) -> dict:
        """The constructor's keyword arguments with their current values (no children)."""
        return {"name": self._name}

    def to_dict(self) -> dict:
        """A plain description, ``{"type": ..., parameters...}``, that
        ``durer.scene.graph.node_from_dict`` reads back (a Group adds ``"children"``)."""
        return {"type": self.type_name, **{k: plain(v) for k, v in self.params().items()}}

    def _parameter_owner(self, attribute: str):
        """The object an animated parameter of this name lives on (the node or its payload)."""
        return self

    def __repr__(self) -> str:
        name = f" {self._name!r}" if self._name else ""
        return f"<{type(self).__name__}{name}>"


class Group(Node):
    """A node with children, drawn in order; a separator for inherited properties.

    | parameter | type | default | meaning |
    |---|---|---|---|
    | children | iterable of Node | () | the subtrees, left to right |
    | name | str or None | None | |
    """

    type_name = "group"

    def __init__(self, children=(), *, name=None):
        super().__init__(name=name)
        self._children = []
        for c in children:
            self.add(c)

    @property
    def children(self) -> tuple:
        return tuple(self._children)

    def add(self, node: Node) -> Node:
        """Append ``node`` as the last child; returns it."""
        return self.insert(len(self._children), node)

    def insert(self, index: int, node: Node) -> Node:
        """Insert ``node`` before child ``index``; returns it."""
        if not isinstance(node, Node):
            raise SceneError(f"a group's children must be nodes, got {type(node).__name__}")
        if node._parent is not None:
            raise SceneError(
                f"{node!r} already has a parent; remove it there first (shapes may share one mesh instead of one node)"
            )
        if node is self or any(a is node for a in _ancestors(self)):
            raise SceneError(f"adding {node!r} under {self!r} would make a cycle")
        self._children.insert(index, node)
        node._parent = self
        self._invalidate()
        return node

    def remove(self, node: Node) -> Node:
        """Detach the child ``node``; returns it."""
        if node._parent is not self:
            raise SceneError(f"{node!r} is not a child of {self!r}")
        self._children.remove(node)
        node._parent = None
        self._invalidate()
        return node

    def clear(self):
        """Detach every child."""
        for c in list(self._children):
            self.remove(c)

    def to_dict(self) -> dict:
        return {**super().to_dict(), "children": [c.to_dict() for c in self._children]}

    def _own_summary(self):
        boxes, count, emits = [], 0, False
        for c in self._children:
            b, n, e = c.summary()
            if b is not None:
                m = c.local_matrix
                boxes.append(b if m is IDENTITY else transform_box(m, b))
            count, emits = count + n, emits or e
        return (union_boxes(*boxes) if boxes else None), count, emits


def _ancestors(node):
    node = node._parent
    while node is not None:
        yield node
        node = node._parent

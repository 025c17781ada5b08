"""The layering of the package: who may import whom (see the architecture notes).

Walks every module's import statements (without importing it) and checks each durer import
against the table of allowed dependencies.
"""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "durer"

ALLOWED = {
    "config": set(),
    "errors": set(),
    "math": {"config", "errors"},
    "kernels": {"config", "kernels"},
    "geometry": {"math", "config", "errors", "geometry"},
    "io": {"geometry", "math", "errors", "io", "config"},
    "scene": {"geometry", "math", "errors", "io", "scene", "config"},
    "render": {"scene", "geometry", "math", "kernels", "config", "errors", "render"},
}


def _durer_imports(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        else:
            continue
        for name in names:
            parts = name.split(".")
            if parts[0] == "durer" and len(parts) > 1:
                yield node.lineno, parts[1]


def _modules():
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC)
        top = rel.parts[0].removesuffix(".py")
        if top in ALLOWED:
            yield top, path


@pytest.mark.parametrize("top,path", list(_modules()), ids=lambda v: str(v) if isinstance(v, str) else v.name)
def test_imports_follow_the_layering(top, path):
    allowed = ALLOWED[top] | {top}
    bad = [(line, target) for line, target in _durer_imports(path) if target not in allowed]
    assert not bad, f"{path.relative_to(SRC)} imports {bad} but {top} may only import {sorted(ALLOWED[top])}"


def test_scene_imports_io_only_to_build():
    for path in (SRC / "scene").rglob("*.py"):
        targets = {t for _, t in _durer_imports(path)}
        if "io" in targets:
            assert path.stem == "build", f"{path.name}: only scene.build may read files"


def test_numba_only_in_kernels():
    for path in SRC.rglob("*.py"):
        if path.relative_to(SRC).parts[0] == "kernels" or path.name == "cli.py":
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                assert all(not a.name.startswith("numba") for a in node.names), path
            elif isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith("numba"), path


# --- import cycles ------------------------------------------------------------------------------
def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _import_graph() -> dict:
    """durer module -> the durer modules it imports, by every import statement in it: at the
    top and inside functions alike (an import deferred into a function still closes a cycle)."""
    paths = {_module_name(p): p for p in SRC.rglob("*.py")}
    graph = {}
    for name, path in paths.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets |= {a.name for a in node.names if a.name in paths}
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:  # relative: from the package, one level up per extra dot
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                for a in node.names:  # "from pkg import module" imports the module
                    target = f"{base}.{a.name}" if f"{base}.{a.name}" in paths else base
                    if target in paths:
                        targets.add(target)
        graph[name] = targets - {name}
    return graph


def _cycles(graph: dict) -> list:
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def test_the_cycle_finder_finds_cycles_and_only_cycles():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []
    assert _cycles({"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"c", "a"}}) == [["a", "b"], ["c", "d"]]


def test_the_import_graph_sees_relative_and_deferred_imports():
    graph = _import_graph()
    assert "durer.scene.node" in graph["durer.scene.lod"]  # from durer.scene.node import Shape
    assert "durer.scene.build" in graph["durer.api"]  # imported inside a function
    assert "durer.io" in graph["durer.api"]  # from durer.io import load: the package


def test_no_import_cycles_among_durer_modules():
    cycles = _cycles(_import_graph())
    assert not cycles, "import cycles: " + "; ".join(" <-> ".join(c) for c in cycles)


# --- private names ------------------------------------------------------------------------------
def _private_imports(path: Path, name: str) -> list:
    """(line, what) for each import in module ``name`` of another module's private name
    (``from m import _x``) or of a private module from outside the package that holds it
    (``durer.kernels._jit`` from durer.render)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("durer"):
            modules, names = [node.module], [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            modules, names = [a.name for a in node.names if a.name.startswith("durer")], []
        else:
            continue
        found += [(node.lineno, f"{node.module}.{n}") for n in names if n.startswith("_") and not n.startswith("__")]
        for module in modules:
            parts = module.split(".")
            for i, part in enumerate(parts):
                holder = ".".join(parts[:i])
                if part.startswith("_") and not (package == holder or package.startswith(holder + ".")):
                    found.append((node.lineno, module))
    return found


def test_the_private_name_finder_finds_them(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        "from durer.kernels.surface import _lift, closest_hit\n"
        "from durer.kernels._jit import njit\n"
        "import durer.io._text\n"
        "from durer.io import load\n"
    )
    assert _private_imports(module, "durer.render.m") == [
        (1, "durer.kernels.surface._lift"),
        (2, "durer.kernels._jit"),
        (3, "durer.io._text"),
    ]
    assert _private_imports(module, "durer.kernels.m")[1:] == [(3, "durer.io._text")]  # _jit: its own package


def test_no_module_imports_another_modules_private_names():
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        name = _module_name(path)
        bad += [f"{path.relative_to(SRC)}:{line} imports {what}" for line, what in _private_imports(path, name)]
    assert not bad, "private names used across modules:\n" + "\n".join(bad)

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

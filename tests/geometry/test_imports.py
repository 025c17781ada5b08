"""durer.geometry may import from durer only math, config, errors and itself, and no numba."""

import ast
import pathlib

import durer.geometry

ALLOWED = ("durer.math", "durer.config", "durer.errors", "durer.geometry")


def imported_modules(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.module


def test_geometry_imports_follow_the_layering():
    files = sorted(pathlib.Path(durer.geometry.__file__).parent.glob("*.py"))
    assert len(files) >= 8
    for path in files:
        for name in imported_modules(path):
            assert not name.startswith("numba"), f"{path.name} imports {name}"
            if name == "durer" or name.startswith("durer."):
                assert name.startswith(ALLOWED), f"{path.name} imports {name}"


def test_public_names_are_exported():
    for name in durer.geometry.__all__:
        assert hasattr(durer.geometry, name)

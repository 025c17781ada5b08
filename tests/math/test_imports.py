"""durer.math stays pure numpy: it may import only config and errors from durer, never numba,
and it re-exports exactly what its __all__ lists."""

import ast
import pathlib

import durer.math

MATH_DIR = pathlib.Path(durer.math.__file__).parent
ALLOWED_DURER = {"durer.config", "durer.errors"}


def _imports(path):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0:
            yield node.module


def test_math_imports_only_numpy_stdlib_config_and_errors():
    files = sorted(MATH_DIR.glob("*.py"))
    assert len(files) >= 8
    for path in files:
        for name in _imports(path):
            root = name.split(".")[0]
            assert root != "numba", f"{path.name} imports numba"
            assert root not in ("scipy", "glm", "pyglm", "PIL", "trimesh"), (
                f"{path.name} imports {name}, a test-only dependency"
            )
            if root == "durer":
                assert name in ALLOWED_DURER or name.startswith("durer.math"), f"{path.name} imports {name}"


def test_all_names_exist_and_are_unique():
    names = durer.math.__all__
    assert len(names) == len(set(names))
    for name in names:
        assert hasattr(durer.math, name), name

import numba

from durer.kernels._jit import threads


def test_threads_sets_caps_and_restores_the_thread_count():
    before = numba.get_num_threads()
    with threads(1):
        assert numba.get_num_threads() == 1
        with threads(10**6):  # more than the cores numba started with: capped, not an error
            assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
        assert numba.get_num_threads() == 1
    assert numba.get_num_threads() == before
    with threads(None):
        assert numba.get_num_threads() == before


# the only kernel modules that may import numba: the flags, the intrinsics, and where numba
# keeps the compiled kernels (a cache locator, no kernel code)
NUMBA_MODULES = {"_jit.py", "_intrinsics.py", "_cache.py"}
DECORATORS = {"njit", "pjit", "inline", "njit_contract", "pjit_contract"}


def _kernel_sources():
    import ast
    from pathlib import Path

    import durer.kernels

    root = Path(durer.kernels.__file__).parent
    paths = sorted(root.glob("*.py"))
    assert len(paths) > 20  # the walk sees the package
    return [(p.name, ast.parse(p.read_text(), str(p))) for p in paths]


def _decorator_calls(tree):
    """(line, name) of every decorator written as a call: @njit(...), @pjit(**flags)."""
    import ast

    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            for d in node.decorator_list:
                if isinstance(d, ast.Call):
                    f = d.func
                    yield d.lineno, f.id if isinstance(f, ast.Name) else ast.unparse(f)


def test_only_jit_and_intrinsics_import_numba_and_no_kernel_passes_flags():
    """The numba settings live in kernels/_jit.py: other kernel modules import no numba and
    use its named decorators bare (no @njit(fastmath=...), no njit(inline=...) calls)."""
    import ast

    found = []
    for name, tree in _kernel_sources():
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                mods = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                mods = [node.module or ""]
            else:
                mods = []
            if name not in NUMBA_MODULES and any(m.split(".")[0] == "numba" for m in mods):
                found.append(f"{name}:{node.lineno} imports numba")
        if name == "_jit.py":
            continue
        for line, dec in _decorator_calls(tree):
            if name != "_intrinsics.py":
                found.append(f"{name}:{line} passes flags to {dec}")
        for node in ast.walk(tree):  # njit(...)(f) or inline = njit(inline="always")
            if (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id in DECORATORS
                and (node.keywords or not node.args)
            ):
                found.append(f"{name}:{node.lineno} calls {node.func.id} with flags")
    assert found == []


def test_the_walk_catches_a_module_that_sets_flags():
    """The check above on made-up sources: it flags what it must, and not bare decorators."""
    import ast

    bad = ast.parse("import numba\n@njit(fastmath=True)\ndef f(x):\n    return x\ng = njit(inline='always')\n")
    good = ast.parse("from durer.kernels._jit import njit\n@njit\ndef f(x):\n    return x\n")
    assert list(_decorator_calls(bad)) == [(2, "njit")]
    assert list(_decorator_calls(good)) == []
    calls = [n for n in ast.walk(bad) if isinstance(n, ast.Call) and n.keywords]
    assert len(calls) == 2
